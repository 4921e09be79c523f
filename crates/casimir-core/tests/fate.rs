//! The fate map: the lattice lies on the level, every Case III start of the
//! limit-cycle setting ends on the critical sphere, fates respect the π
//! rotations about the principal axes, and they agree with a far more
//! accurate integration.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir_core::fate::{
    Fate, classify, classify_with, critical_casimir, critical_curves, lattice, map,
};
use casimir_core::{Case, RigidBody};

fn body(case: Case) -> RigidBody {
    RigidBody::new([4.0, 1.5, 1.0], case, 1.0).unwrap()
}

#[test]
fn the_lattice_lies_on_the_energy_level() {
    let rb = body(Case::I);
    let h = rb.energy(&[-0.1, 0.2, 0.175]);
    let points = lattice(&rb, h, 1000);
    assert_eq!(points.len(), 1000);
    for x in &points {
        assert!(((rb.energy(x) - h) / h).abs() < 1e-14);
    }
    // Spread over both hemispheres of every axis.
    for k in 0..3 {
        let up = points.iter().filter(|x| x[k] > 0.0).count();
        assert!((400..=600).contains(&up), "axis {k}: {up}");
    }
}

/// The Case III setting: M₀ = 0.25, x₀ = (0.1, 0.2, 0.5) — the
/// critical sphere C₀ = M₀²/2 + 1/(2I₁) = 0.15625 cuts the level, and every
/// start ends on it.
#[test]
fn every_start_of_the_case_iii_cycle_setting_ends_on_the_critical_sphere() {
    let rb = body(Case::III { m0: 0.25 });
    let h = rb.energy(&[0.1, 0.2, 0.5]);
    let c = critical_casimir(&rb, h).expect("the sphere cuts the level");
    assert!((c - 0.15625).abs() < 1e-15, "{c}");
    let outcomes = map(&rb, &lattice(&rb, h, 60), 3000.0, 2);
    for o in &outcomes {
        assert_eq!(o.fate, Fate::Cycle, "{:?}", o.start);
        assert!(o.t_settle >= 0.0);
    }
}

/// Case I: the minor axis, keeping the sign of x₃ for starts inside the
/// separatrix (C₀ < I₂h), and nothing else.
#[test]
fn case_i_ends_on_the_minor_axis() {
    let rb = body(Case::I);
    let h = rb.energy(&[-0.1, 0.2, 0.175]);
    let outcomes = map(&rb, &lattice(&rb, h, 80), 3000.0, 2);
    let mut settled = 0;
    for o in &outcomes {
        match o.fate {
            Fate::AxisEnd { axis: 2, sign } => {
                settled += 1;
                if RigidBody::standard_casimir(&o.start) < 1.5 * h {
                    assert_eq!(f64::from(sign), o.start[2].signum(), "{:?}", o.start);
                }
            }
            Fate::Unsettled => {}
            other => panic!("{:?} → {other:?}", o.start),
        }
    }
    assert!(settled >= 78, "{settled} of 80 settled");
}

/// f(Rx) = R·f(x) for R a π-rotation about each principal axis.
#[test]
fn fates_respect_the_pi_rotations() {
    for case in [Case::I, Case::II, Case::III { m0: 0.6 }] {
        let rb = body(case);
        let h = rb.energy(&[0.5, 0.1, -0.08]);
        for x in lattice(&rb, h, 12) {
            let fate = classify(&rb, &x, 3000.0).fate;
            for k in 0..3 {
                let mut y = x.map(|v| -v);
                y[k] = x[k];
                let rotated = classify(&rb, &y, 3000.0).fate;
                assert_eq!(
                    rotated,
                    fate.rotated_about(k),
                    "{case}: {x:?} about axis {k}"
                );
            }
        }
    }
}

/// Against DP5(4) at rtol 1e-12: the same fate on ≥ 99 % of the points and
/// t_settle within 2 %.
#[test]
fn fates_agree_with_an_accurate_integration() {
    for case in [
        Case::I,
        Case::IC1 { m0: 0.25 },
        Case::II,
        Case::III { m0: 0.6 },
    ] {
        let rb = body(case);
        let h = rb.energy(&[-0.1, 0.2, 0.175]);
        let points = lattice(&rb, h, 50);
        let mut same = 0;
        for x in &points {
            let (a, b) = (
                classify(&rb, x, 3000.0),
                classify_with(&rb, x, 3000.0, 1e-12),
            );
            if a.fate == b.fate {
                same += 1;
                if b.t_settle > 0.0 {
                    assert!(
                        ((a.t_settle - b.t_settle) / b.t_settle).abs() <= 0.02,
                        "{case} {x:?}: {} vs {}",
                        a.t_settle,
                        b.t_settle
                    );
                }
            }
        }
        assert!(
            same * 100 >= 99 * points.len(),
            "{case}: {same} of {}",
            points.len()
        );
    }
}

#[test]
fn labels() {
    assert_eq!(Fate::AxisEnd { axis: 2, sign: 1 }.label(), "+3");
    assert_eq!(Fate::AxisEnd { axis: 0, sign: -1 }.label(), "-1");
    assert_eq!(Fate::Cycle.label(), "cycle");
    assert_eq!(Fate::Unsettled.label(), "none");
    let free = body(Case::Free);
    assert_eq!(
        classify(&free, &[0.1, 0.2, 0.3], 10.0).fate,
        Fate::Unsettled
    );
}

#[test]
fn the_summary_counts_and_takes_the_median() {
    use casimir_core::fate::{Outcome, summary};
    let o = |fate, t_settle| Outcome {
        start: [0.0; 3],
        fate,
        t_settle,
    };
    let up = Fate::AxisEnd { axis: 2, sign: 1 };
    let down = Fate::AxisEnd { axis: 2, sign: -1 };
    let s = summary(&[
        o(up, 10.0),
        o(down, 30.0),
        o(up, 20.0),
        o(Fate::Unsettled, -1.0),
        o(up, 40.0),
    ]);
    assert_eq!(
        s.counts,
        vec![
            ("+3".to_owned(), 3),
            ("-3".to_owned(), 1),
            ("none".to_owned(), 1)
        ]
    );
    assert_eq!(s.settled, 0.8);
    assert_eq!(s.median_t_settle, Some(25.0));
    assert_eq!(summary(&[]).median_t_settle, None);
}

/// The critical curves lie on both the level and the critical sphere, for a
/// c* below the middle level (circling the minor axis) and above it.
#[test]
fn the_critical_curves_lie_on_the_level_and_the_sphere() {
    // Both levels cut the critical sphere C₀ = c* (M₀ = 0.6: c* = 0.305,
    // between I₃h = 0.141 and I₁h = 0.565 for x₀ = (0.5, 0.3, 0.4)).
    for (m0, x0) in [(0.25, [0.1, 0.2, 0.5]), (0.6, [0.5, 0.3, 0.4])] {
        let rb = body(Case::III { m0 });
        let h = rb.energy(&x0);
        let c = critical_casimir(&rb, h).unwrap_or_else(|| panic!("m0 {m0}: no critical sphere"));
        let curves = critical_curves(&rb, h, 64);
        assert_eq!(curves.len(), 2, "m0 {m0}");
        for curve in &curves {
            assert_eq!(curve.len(), 65);
            for x in curve {
                assert!(((rb.energy(x) - h) / h).abs() < 1e-12, "{x:?}");
                assert!(
                    ((RigidBody::standard_casimir(x) - c) / c).abs() < 1e-12,
                    "{x:?}"
                );
            }
        }
    }
    assert!(critical_curves(&body(Case::I), 0.03, 64).is_empty());
    // A level that does not reach the sphere (c* = 0.305 > I₁h): none.
    let rb = body(Case::III { m0: 0.6 });
    let h = rb.energy(&[0.5, 0.1, -0.08]);
    assert!(critical_casimir(&rb, h).is_none());
    assert!(critical_curves(&rb, h, 64).is_empty());
}
