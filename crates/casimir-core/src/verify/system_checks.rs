//! The §2 claims checked on any system on ℝ³, at that system's own equilibria.
//!
//! [`crate::verify::checks`] checks the paper on the rigid body, whose equilibria are
//! the axes. A custom system ([`crate::systems::custom`]) has its equilibria wherever
//! `∇K × ∇H = 0`, so [`system_checks`] takes them as found by Newton's method
//! ([`crate::systems::custom::CustomSystem::equilibria`]) and checks there what Lemma
//! 2.1 (ii) and Prop. 2.3 say: the dissipation vanishes exactly where the
//! gradients are dependent, and so does the field; just off an equilibrium
//! (10⁻⁹…10⁻³ across the level's normal) neither vanishes, and the speed goes
//! to zero at the rate of the angle between the gradients. Lemma 2.1 (i) and
//! Lemma 2.2 are the rigid body's checks, which are generic already, on random
//! states.

use crate::base::vector::{Vector, dot, norm, norm_squared, wedge_norm_squared};
use crate::verify::checks::{Check, Rng, Subject, lemma_2_1_i, lemma_2_2};

/// Lemma 2.1 (i), 2.1 (ii), 2.2 and Prop. 2.3 on `subject`, with `equilibria`
/// the points where its gradients are dependent (at least one is needed for
/// the claims at equilibria to be tested; with none, those lines fail and say so).
#[must_use]
pub fn system_checks(subject: &dyn Subject, equilibria: &[Vector<3>]) -> Vec<Check> {
    let subjects = [subject];
    vec![
        lemma_2_1_i(&subjects),
        lemma_2_1_ii_at(subject, equilibria),
        lemma_2_2(&subjects),
        proposition_2_3_at(subject, equilibria),
    ]
}

/// `|a ∧ b| / (|a||b|)`, the sine of the angle between two vectors.
fn sine(a: &Vector<3>, b: &Vector<3>) -> f64 {
    (wedge_norm_squared(a, b) / (norm_squared(a) * norm_squared(b)).max(1e-300)).sqrt()
}

/// Whether `∇C` vanishes at `x` (Prop. 2.3's other kind of equilibrium,
/// Maxwell–Bloch's `(±√(2h), 0, 0)`): `|∇C(x)|` below `1e-9` of what it is a
/// short way off, divided by that way (`|∇²C|·|x|` at a critical point).
fn gradient_of_c_vanishes(s: &dyn Subject, x: &Vector<3>) -> bool {
    let reach = norm(x).max(1e-3);
    let r = 1e-3 * reach;
    let nearby = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        .iter()
        .map(|u: &Vector<3>| {
            let y: Vector<3> = std::array::from_fn(|i| x[i] + r * u[i]);
            norm(&s.grad_c(&y)) / 1e-3
        })
        .fold(0.0_f64, f64::max);
    norm(&s.grad_c(x)) <= 1e-9 * nearby
}

/// Lemma 2.1 (ii) on random states, and at the given equilibria.
#[must_use]
pub fn lemma_2_1_ii_at(s: &dyn Subject, equilibria: &[Vector<3>]) -> Check {
    let mut rng = Rng(0x0005_eed0_f212);
    let (mut worst_closed, mut worst_positive) = (0.0_f64, f64::NEG_INFINITY);
    for _ in 0..2000 {
        let x = rng.state();
        let (gh, gc) = (s.grad_h(&x), s.grad_c(&x));
        let scale = (norm_squared(&gc) * norm_squared(&gh)).max(1e-300);
        let q = dot(&gc, &s.apply_g(&gh, &gc));
        let closed = dot(&gc, &gh).powi(2) - norm_squared(&gc) * norm_squared(&gh);
        worst_closed = worst_closed.max((q - closed).abs() / scale);
        worst_positive = worst_positive.max(q / scale);
    }
    let mut at_equilibria = 0.0_f64;
    let mut critical = 0;
    for x in equilibria {
        if gradient_of_c_vanishes(s, x) {
            // ∇C = 0: ∇C·G∇C = 0 with both factors; the ratio means nothing.
            critical += 1;
            continue;
        }
        let (gh, gc) = (s.grad_h(x), s.grad_c(x));
        let scale = (norm_squared(&gc) * norm_squared(&gh)).max(1e-300);
        at_equilibria = at_equilibria.max(dot(&gc, &s.apply_g(&gh, &gc)).abs() / scale);
    }
    Check::new(
        "Lemma 2.1 (ii): ∇C·G∇C = (∇C·∇H)² − ‖∇C‖²‖∇H‖² ≤ 0, and = 0 at the equilibria",
        worst_closed <= 1e-14
            && worst_positive <= 1e-15
            && !equilibria.is_empty()
            && at_equilibria <= 1e-12,
        format!(
            "max |∇C·G∇C − closed form|/(|∇C|²|∇H|²) = {worst_closed:.1e}, max ∇C·G∇C/(|∇C|²|∇H|²) = {worst_positive:.1e} on 2000 random states; at the {} equilibria found: max |∇C·G∇C|/(|∇C|²|∇H|²) = {at_equilibria:.1e}{}",
            equilibria.len(),
            where_c_is_critical(critical)
        ),
    )
}

/// Prop. 2.3 at the given equilibria and just off them.
#[must_use]
pub fn proposition_2_3_at(s: &dyn Subject, equilibria: &[Vector<3>]) -> Check {
    let offsets: [Vector<3>; 3] = [[0.3, -0.5, 0.8], [-0.7, 0.2, 0.4], [0.6, 0.6, -0.5]];
    let (mut worst_speed, mut worst_sine) = (0.0_f64, 0.0_f64);
    let mut near_ok = true;
    let (mut ratio_min, mut ratio_max) = (f64::INFINITY, 0.0_f64);
    let mut critical = 0;
    for x in equilibria {
        let (gh, gc) = (s.grad_h(x), s.grad_c(x));
        let size = norm(&gh) * (norm(&gc) * s.gain().abs() + norm(&s.poisson(x, &gh)) + norm(&gh));
        worst_speed = worst_speed.max(norm(&s.field(x)) / size.max(1e-300));
        if gradient_of_c_vanishes(s, x) {
            // An equilibrium because ∇C = 0, where ∇H ∥ ∇C says nothing.
            critical += 1;
            continue;
        }
        worst_sine = worst_sine.max(sine(&gh, &gc));
        let n = gh.map(|v| v / norm(&gh).max(1e-300));
        let reach = norm(x).max(1e-3);
        for u in &offsets {
            let along = dot(u, &n);
            let across: Vector<3> = std::array::from_fn(|i| u[i] - along * n[i]);
            for eps in [1e-9, 1e-7, 1e-5, 1e-3] {
                let y: Vector<3> = std::array::from_fn(|i| x[i] + eps * reach * across[i]);
                let (gh, gc) = (s.grad_h(&y), s.grad_c(&y));
                let angle = sine(&gh, &gc);
                let speed = norm(&s.field(&y)) / (reach * norm(&gh)).max(1e-300);
                near_ok &= angle > 1e-13 && speed > 1e-13 * angle;
                if angle > 0.0 {
                    ratio_min = ratio_min.min(speed / angle);
                    ratio_max = ratio_max.max(speed / angle);
                }
            }
        }
    }
    let ratio_ok = ratio_max <= 1e6 * ratio_min;
    Check::new(
        "Prop. 2.3: x ∈ E_ξ ⇔ ∇H ∥ ∇C (where ∇C ≠ 0), at the equilibria found and just off them",
        !equilibria.is_empty() && worst_speed <= 1e-12 && worst_sine <= 1e-9 && near_ok && ratio_ok,
        format!(
            "{} equilibria{}: max |ẋ| (relative) = {worst_speed:.1e}, max sin∠(∇H, ∇C) = {worst_sine:.1e}; 10⁻⁹…10⁻³ off them: neither vanishes = {near_ok}, |ẋ|/(|x||∇H| sin∠) ∈ [{ratio_min:.2e}, {ratio_max:.2e}]",
            equilibria.len(),
            where_c_is_critical(critical)
        ),
    )
}

/// ", 2 of them where ∇C = 0", or nothing.
fn where_c_is_critical(count: usize) -> String {
    match count {
        0 => String::new(),
        1 => " (1 of them where ∇C = 0)".to_owned(),
        n => format!(" ({n} of them where ∇C = 0)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::custom::Preset;
    use crate::verify::checks::Status;

    #[test]
    fn every_preset_passes_at_its_own_equilibria() {
        for p in &crate::systems::custom::PRESETS {
            let system = p.spec().compile(1.0).expect("compiles");
            let h = system.energy(&p.x0);
            let eq: Vec<_> = system
                .equilibria(h, crate::systems::custom::view_radius(&p.x0))
                .iter()
                .map(|e| e.x)
                .collect();
            for check in system_checks(&system, &eq) {
                assert_eq!(check.status, Status::Pass, "{}: {check:?}", p.key);
            }
        }
    }

    #[test]
    fn maxwell_bloch_from_the_issue_s_start_has_its_grad_c_zero_attractor_listed() {
        // From x₀ = (0.6, 0.3, 0.1) SciPy's DOP853 (rtol 1e-10) ends at
        // (0.7483, 0, 0): where ∇K = 0 on the level H = 0.28, a strict minimum
        // of C there. It is listed, asymptotically stable, and passes the checks.
        let system = Preset::named("maxwell-bloch")
            .expect("preset")
            .spec()
            .compile(1.0)
            .expect("ok");
        let x0 = [0.6, 0.3, 0.1];
        let h = system.energy(&x0);
        let found = system.equilibria(h, crate::systems::custom::view_radius(&x0));
        let end = (2.0 * h).sqrt();
        let at = found
            .iter()
            .find(|e| (e.x[0] - end).abs() < 1e-9 && e.x[1].abs() < 1e-9 && e.x[2].abs() < 1e-9)
            .unwrap_or_else(|| panic!("(√(2h), 0, 0) not found in {found:?}"));
        assert_eq!(at.stability, crate::systems::custom::Stability::Asymptotic);
        let eq: Vec<_> = found.iter().map(|e| e.x).collect();
        for check in system_checks(&system, &eq) {
            assert_eq!(check.status, Status::Pass, "{check:?}");
        }
        // And the flow goes there: an independent run (DOP853, rtol 1e-12).
        let mut x = x0;
        crate::integrators::trajectory::sample(
            &system,
            &mut crate::integrators::Dop853::new(1e-12, 1e-14),
            &x0,
            &[600.0],
            |_, y| x = *y,
        )
        .expect("runs");
        assert!(
            crate::base::vector::norm(&crate::base::vector::sub(&x, &at.x)) < 1e-4,
            "{x:?}"
        );
    }

    #[test]
    fn a_point_that_is_not_an_equilibrium_fails() {
        let p = Preset::named("maxwell-bloch").expect("preset");
        let system = p.spec().compile(1.0).expect("compiles");
        let not_equilibrium = [p.x0];
        let checks = system_checks(&system, &not_equilibrium);
        assert_eq!(checks[1].status, Status::Fail, "{:?}", checks[1]);
        assert_eq!(checks[3].status, Status::Fail, "{:?}", checks[3]);
        let none = system_checks(&system, &[]);
        assert_eq!(none[3].status, Status::Fail);
    }
}
