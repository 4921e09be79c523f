//! The attitude of a top on se(3)* from a run's samples: where the body is
//! in space, which the state `(Π, Γ)` alone does not say.
//!
//! `Π` is the body angular momentum and `Γ` the vertical seen from the
//! body, so an attitude `R` (body to space) has `Rᵀ e_z = Γ`, and the body
//! turns with `Ω = ∂H/∂Π`: `Ṙ = R Ω̂` (then `Γ̇ = Γ × Ω`, the heavy top's
//! second equation). [`top_attitudes`] starts from the rotation taking
//! `Γ(0)` to `e_z` by the shortest arc and steps from sample to sample with
//! `R ← R exp(Ω̂ dt)`, `Ω` the mean of the two samples' (second order in the
//! spacing); after each step a rotation about a horizontal axis, as small as
//! possible, makes `Rᵀ e_z = Γ` hold exactly again. Without dissipation it
//! corrects only the stepping error; the dissipation also moves `Γ` off
//! `Γ × Ω` (along `P∇C`), and that part is carried by the correction. The
//! angle about the vertical (the precession) is the part the integration
//! supplies. [`Attitudes::largest_correction`] says how far any step was off.

use glam::{DQuat, DVec3};

use crate::runs::poisson_run::PoissonSample;
use crate::systems::poisson::PoissonSystem;

/// The attitudes along a run, one per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Attitudes {
    /// Body to space, per sample.
    pub rotations: Vec<DQuat>,
    /// The largest correction angle a step needed (radians).
    pub largest_correction: f64,
}

/// The attitude at each of `times`, given `Ω` (body angular velocity) and
/// `Γ` (the vertical in the body frame, any length but 0) there, from
/// `start` at the first sample (a run continued: its last attitude) or the
/// shortest arc taking `Γ(0)` up. Samples with a non-finite or zero `Γ`
/// keep the previous attitude.
#[must_use]
pub fn top_attitudes(
    start: Option<DQuat>,
    times: &[f64],
    omega: &[[f64; 3]],
    gamma: &[[f64; 3]],
) -> Attitudes {
    let n = times.len().min(omega.len()).min(gamma.len());
    let unit = |g: &[f64; 3]| {
        let v = DVec3::from_array(*g);
        let len = v.length();
        (len.is_finite() && len > 0.0).then(|| v / len)
    };
    let mut rotations = Vec::with_capacity(n);
    let mut largest: f64 = 0.0;
    if n == 0 {
        return Attitudes {
            rotations,
            largest_correction: 0.0,
        };
    }
    let mut q = match (start, unit(&gamma[0])) {
        (Some(q), Some(g)) => (DQuat::from_rotation_arc(q * g, DVec3::Z) * q).normalize(),
        (Some(q), None) => q,
        (None, g) => g.map_or(DQuat::IDENTITY, |g| DQuat::from_rotation_arc(g, DVec3::Z)),
    };
    rotations.push(q);
    for k in 1..n {
        let dt = times[k] - times[k - 1];
        let w = (DVec3::from_array(omega[k - 1]) + DVec3::from_array(omega[k])) * 0.5;
        if dt.is_finite() && w.is_finite() {
            q = (q * DQuat::from_scaled_axis(w * dt)).normalize();
        }
        if let Some(g) = unit(&gamma[k]) {
            let seen = q * g;
            largest = largest.max(seen.angle_between(DVec3::Z));
            q = (DQuat::from_rotation_arc(seen, DVec3::Z) * q).normalize();
        }
        rotations.push(q);
    }
    Attitudes {
        rotations,
        largest_correction: largest,
    }
}

/// [`top_attitudes`] along samples of a top on se(3)* (`x = (Π, Γ)`):
/// `Ω = ∂H/∂Π`, the first three components of `∇H`, and `Γ` the last three.
#[must_use]
pub fn of_samples(
    system: &PoissonSystem,
    samples: &[PoissonSample],
    start: Option<DQuat>,
) -> Attitudes {
    let times: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let omega: Vec<[f64; 3]> = samples
        .iter()
        .map(|s| {
            let g = system.grad_energy(&s.x);
            [g[0], g[1], g[2]]
        })
        .collect();
    let gamma: Vec<[f64; 3]> = samples.iter().map(|s| [s.x[3], s.x[4], s.x[5]]).collect();
    top_attitudes(start, &times, &omega, &gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric top spinning steadily about its tilted axis does not
    /// move; one spinning about the vertical keeps its axis and turns by
    /// `Ωt` about it.
    #[test]
    fn steady_spins_are_reconstructed() {
        let times: Vec<f64> = (0..=100).map(|i| f64::from(i) * 0.05).collect();
        let spin = 2.0;
        let omega = vec![[0.0, 0.0, spin]; times.len()];
        let gamma = vec![[0.0, 0.0, 1.0]; times.len()];
        let a = top_attitudes(None, &times, &omega, &gamma);
        assert!(a.largest_correction < 1e-12);
        let end = a.rotations[100];
        let x = end * DVec3::X;
        let angle = x.y.atan2(x.x);
        let want = (spin * 5.0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!((angle - want).abs() < 1e-9, "{angle} vs {want}");
        assert!((end * DVec3::Z - DVec3::Z).length() < 1e-12);
    }

    /// Γ is always the vertical seen from the body, whatever the samples.
    #[test]
    fn the_vertical_is_gamma_exactly() {
        let times: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.1).collect();
        let omega: Vec<[f64; 3]> = times.iter().map(|t| [t.sin(), 1.0, t.cos()]).collect();
        let gamma: Vec<[f64; 3]> = times
            .iter()
            .map(|t| [0.3 * t.cos(), 0.4 * t.sin(), 0.8])
            .collect();
        let a = top_attitudes(None, &times, &omega, &gamma);
        for (q, g) in a.rotations.iter().zip(&gamma) {
            let g = DVec3::from_array(*g).normalize();
            assert!((q.inverse() * DVec3::Z - g).length() < 1e-12);
        }
        assert!(a.largest_correction > 0.01, "these samples are no top's");
        // Continued from its own attitude at sample 20, the run is the same.
        let rest = top_attitudes(
            Some(a.rotations[20]),
            &times[20..],
            &omega[20..],
            &gamma[20..],
        );
        for (p, q) in rest.rotations.iter().zip(&a.rotations[20..]) {
            // As rotations (q and −q are the same one).
            for e in [DVec3::X, DVec3::Z] {
                assert!((*p * e - *q * e).length() < 1e-9);
            }
        }
    }
}
