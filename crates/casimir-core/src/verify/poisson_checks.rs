//! The §2 claims checked on a system on ℝⁿ with kept Casimirs
//! ([`crate::systems::poisson`]), where `G = −‖∇H‖²P`.
//!
//! Lemma 2.1 and 2.2 are checked on 2 000 fixed pseudo-random states of the
//! cube `[−1.5, 1.5]ⁿ` (where the formulas are finite), each figure divided by
//! the size of its terms: `G∇H = 0` and `G∇Kⱼ = 0`; `∇C·G∇C = −‖∇H‖²‖P∇C‖²
//! ≤ 0`; `Ḣ = K̇ⱼ = 0` and `Ċ ≤ 0` along the field. Prop. 2.3 is checked at
//! the equilibria found ([`crate::systems::poisson::equilibria`]): the field
//! and `P∇C` vanish there. Each returns a [`Check`] as the rigid body's do.

use crate::base::linalg::dot;
use crate::systems::poisson::PoissonSystem;
use crate::systems::poisson::structure::points_in_cube;
use crate::verify::checks::Check;

/// How many random states Lemma 2.1 and 2.2 are checked on.
const STATES: usize = 2000;

fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

/// The four §2 checks of a system on ℝⁿ, Prop. 2.3 at `equilibria`.
#[must_use]
pub fn poisson_checks(system: &PoissonSystem, equilibria: &[Vec<f64>]) -> Vec<Check> {
    checks_with_g(system, equilibria, |gh, gk, v| system.apply_g(gh, gk, v))
}

/// [`poisson_checks`] of Lemma 2.1 with the dissipation matrix `apply_g`
/// (the system's own; the tests give it a faulty one to see the lines fail).
fn checks_with_g(
    system: &PoissonSystem,
    equilibria: &[Vec<f64>],
    apply_g: impl Fn(&[f64], &[Vec<f64>], &[f64]) -> Vec<f64>,
) -> Vec<Check> {
    let n = system.dim();
    let states: Vec<Vec<f64>> = points_in_cube(n, STATES, 0x5eed_0f02)
        .into_iter()
        .filter(|x| {
            let p = system.pieces(x);
            p.grad_h
                .iter()
                .chain(&p.grad_c)
                .chain(p.grad_k.iter().flatten())
                .chain(&p.hamiltonian_part)
                .all(|v| v.is_finite())
        })
        .collect();
    let (mut g_h, mut g_k, mut q_closed, mut q_positive) =
        (0.0_f64, 0.0_f64, 0.0_f64, f64::NEG_INFINITY);
    let (mut dh, mut dk, mut dc) = (0.0_f64, 0.0_f64, f64::NEG_INFINITY);
    for x in &states {
        let p = system.pieces(x);
        let nh = norm(&p.grad_h);
        let nc = norm(&p.grad_c);
        let scale_h = (nh * nh * nh).max(1e-300);
        g_h = g_h.max(norm(&apply_g(&p.grad_h, &p.grad_k, &p.grad_h)) / scale_h);
        for gk in &p.grad_k {
            let s = (nh * nh * norm(gk)).max(1e-300);
            g_k = g_k.max(norm(&apply_g(&p.grad_h, &p.grad_k, gk)) / s);
        }
        let scale = (nh * nh * nc * nc).max(1e-300);
        let q = dot(&p.grad_c, &apply_g(&p.grad_h, &p.grad_k, &p.grad_c));
        let projected = crate::base::linalg::project_out(
            &crate::base::linalg::orthonormal(
                &std::iter::once(p.grad_h.clone())
                    .chain(p.grad_k.iter().cloned())
                    .collect::<Vec<_>>(),
            ),
            &p.grad_c,
        );
        q_closed = q_closed.max((q + nh * nh * dot(&projected, &projected)).abs() / scale);
        q_positive = q_positive.max(q / scale);
        let r = system.rates(x);
        let speed = norm(&system.field(x));
        dh = dh.max(r.h.abs() / (nh * speed).max(1e-300));
        for (rk, gk) in r.k.iter().zip(&p.grad_k) {
            dk = dk.max(rk.abs() / (norm(gk) * speed).max(1e-300));
        }
        dc = dc.max(r.c / (nc * speed).max(1e-300));
    }
    let tested = states.len();
    let kept = system.kept();
    vec![
        Check::new(
            "Lemma 2.1 (i) with kept Casimirs: G∇H = 0 and G∇K_j = 0 (G = −‖∇H‖²P)",
            tested > 0 && g_h <= 1e-13 && g_k <= 1e-13,
            format!(
                "max |G∇H|/|∇H|³ = {g_h:.1e}, max |G∇K_j|/(|∇H|²|∇K_j|) = {g_k:.1e} ({kept} kept) on {tested} random states"
            ),
        ),
        Check::new(
            "Lemma 2.1 (ii): ∇C·G∇C = −‖∇H‖²‖P∇C‖² ≤ 0",
            tested > 0 && q_closed <= 1e-13 && q_positive <= 1e-15,
            format!(
                "max |∇C·G∇C + ‖∇H‖²‖P∇C‖²|/(|∇H|²|∇C|²) = {q_closed:.1e}, max ∇C·G∇C/(|∇H|²|∇C|²) = {q_positive:.1e} on {tested} random states"
            ),
        ),
        Check::new(
            "Lemma 2.2: dH/dt = 0, dK_j/dt = 0 and dC/dt ≤ 0 along the field",
            tested > 0 && dh <= 1e-13 && dk <= 1e-13 && dc <= 1e-15,
            format!(
                "max |dH/dt|/(|∇H||ẋ|) = {dh:.1e}, max |dK_j/dt|/(|∇K_j||ẋ|) = {dk:.1e}, max (dC/dt)/(|∇C||ẋ|) = {dc:.1e} on {tested} random states"
            ),
        ),
        proposition_2_3(system, equilibria),
    ]
}

fn proposition_2_3(system: &PoissonSystem, equilibria: &[Vec<f64>]) -> Check {
    let (mut speed, mut off_span) = (0.0_f64, 0.0_f64);
    for x in equilibria {
        let p = system.pieces(x);
        let nh = norm(&p.grad_h);
        let size = nh * (norm(&p.grad_c) * system.gain + nh + norm(&p.hamiltonian_part));
        speed = speed.max(norm(&system.field(x)) / size.max(1e-300));
        off_span = off_span.max(norm(&p.dissipation) / (nh * nh * norm(&p.grad_c)).max(1e-300));
    }
    Check::new(
        "Prop. 2.3: at the equilibria found, ẋ = 0 and ∇C ∈ span{∇H, ∇K_j} (P∇C = 0)",
        !equilibria.is_empty() && speed <= 1e-10 && off_span <= 1e-10,
        format!(
            "{} equilibria: max |ẋ| (relative) = {speed:.1e}, max |P∇C|/|∇C| = {off_span:.1e}",
            equilibria.len()
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::poisson::presets::POISSON_PRESETS;
    use crate::verify::checks::Status;

    #[test]
    fn every_preset_passes_at_its_own_equilibria_and_a_moving_point_fails() {
        for p in &POISSON_PRESETS {
            let s = p.spec().compile(1.0).expect("compiles");
            let eq: Vec<Vec<f64>> = s
                .critical_points(p.x0, &[])
                .into_iter()
                .filter(|c| c.at_rest())
                .map(|c| c.x)
                .collect();
            for check in poisson_checks(&s, &eq) {
                assert_eq!(check.status, Status::Pass, "{}: {check:?}", p.key);
            }
            let moving = poisson_checks(&s, &[p.x0.to_vec()]);
            assert_eq!(moving[3].status, Status::Fail, "{}: {:?}", p.key, moving[3]);
        }
    }

    #[test]
    fn a_g_that_forgets_the_kept_casimir_fails_lemma_2_1_i() {
        // The heavy top compiled without its kept |Γ|² has the paper's G,
        // which moves |Γ|²: checked against a system that declares it kept
        // but applies the other G, the line fails.
        let heavy =
            crate::systems::poisson::presets::PoissonPreset::named("heavy-top").expect("preset");
        let s = heavy.spec().compile(1.0).expect("compiles");
        let x = [0.3, -0.2, 0.9, 0.6, 0.0, 0.8];
        let p = s.pieces(&x);
        let paper_g = s.apply_g(&p.grad_h, &[], &p.grad_k[0]);
        assert!(norm(&paper_g) > 1e-3, "the paper's G does not keep |Γ|²");
        let kept_g = s.apply_g(&p.grad_h, &p.grad_k, &p.grad_k[0]);
        assert!(norm(&kept_g) < 1e-13);
        // The check itself: with the system's G every line passes, with the
        // paper's G (which forgets the kept |Γ|²) Lemma 2.1 (i) fails.
        let eq: Vec<Vec<f64>> = s
            .critical_points(heavy.x0, &[])
            .into_iter()
            .filter(|c| c.at_rest())
            .map(|c| c.x)
            .collect();
        let own = checks_with_g(&s, &eq, |gh, gk, v| s.apply_g(gh, gk, v));
        assert_eq!(own[0].status, Status::Pass, "{:?}", own[0]);
        let forgetful = checks_with_g(&s, &eq, |gh, _, v| s.apply_g(gh, &[], v));
        assert_eq!(forgetful[0].status, Status::Fail, "{:?}", forgetful[0]);
        assert!(forgetful[0].claim.contains("Lemma 2.1 (i)"));
    }
}
