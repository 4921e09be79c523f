//! The CPU cloud: its seeds lie on the level (and in the ball), its fates
//! agree with the fate map's adaptive DP5(4) for Cases I, II, III (the cycle
//! setting) and I-C1, its settling times are close, the per-sample rescale
//! keeps H where it is (and without it H drifts), and fate codes round-trip.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir_core::cloud::{CpuCloud, Seeding, seed, steps_per_sample};
use casimir_core::fate::{self, Fate};
use casimir_core::vector::{norm, sub};
use casimir_core::{Case, RigidBody};

fn body(case: Case) -> RigidBody {
    RigidBody::new([4.0, 1.5, 1.0], case, 1.0).unwrap()
}

#[test]
fn seeds_lie_on_the_level_and_in_the_ball() {
    let rb = body(Case::I);
    let x0 = [-0.1, 0.2, 0.175];
    let h = rb.energy(&x0);
    for seeding in [Seeding::Level, Seeding::Ball { radius: 0.1 }] {
        let starts = seed(&rb, &x0, 500, seeding);
        assert_eq!(starts.len(), 500);
        for x in &starts {
            assert!(((rb.energy(x) - h) / h).abs() < 1e-14, "{seeding:?} {x:?}");
        }
        let distinct = starts.windows(2).filter(|w| w[0] != w[1]).count();
        assert!(distinct >= 495, "{seeding:?}: {distinct}");
    }
    // The ball's points stay near x₀: radius 0.1·|x₀| before the push onto the
    // level, which moves a point by at most that much again.
    for x in seed(&rb, &x0, 500, Seeding::Ball { radius: 0.1 }) {
        assert!(norm(&sub(&x, &x0)) <= 0.2 * norm(&x0) + 1e-15, "{x:?}");
    }
}

#[test]
fn fate_codes_round_trip() {
    for code in 0..8 {
        assert_eq!(Fate::from_code(code).code(), code);
    }
    assert_eq!(Fate::from_code(5), Fate::AxisEnd { axis: 2, sign: 1 });
    assert_eq!(Fate::from_code(6).label(), "-3");
    assert_eq!(Fate::from_code(99), Fate::Unsettled);
}

/// The cloud's fixed-step f64 RK4 against `fate::classify` (DP5(4), rtol
/// 1e-9) on a lattice: at least 99 % of the fates agree, and settling times
/// differ by at most a sample plus 2 %.
fn agrees_with_the_fate_map(case: Case, x0: [f64; 3], n: usize, t_max: f64) {
    let rb = body(case);
    let starts = seed(&rb, &x0, n, Seeding::Level);
    let reference = fate::map(&rb, &starts, t_max, 2);
    let mut cloud = CpuCloud::new(&rb, starts);
    let samples = (t_max / fate::SAMPLE_DT) as u64;
    cloud.advance(samples, 2);
    let mut same = 0;
    let mut same_sample = 0;
    for (i, r) in reference.iter().enumerate() {
        if cloud.fate[i] == r.fate {
            same += 1;
            if r.fate != Fate::Unsettled {
                let dt = (cloud.t_settle[i] - r.t_settle).abs();
                if dt < 1e-9 {
                    same_sample += 1;
                }
                assert!(
                    dt <= fate::SAMPLE_DT + 0.02 * r.t_settle,
                    "{case:?} start {i}: t_settle {} vs {}",
                    cloud.t_settle[i],
                    r.t_settle
                );
            }
        }
    }
    assert!(same * 100 >= n * 99, "{case:?}: {same} of {n} fates agree");
    // Both look at the same sample times: most settle at the very same one.
    assert!(
        same_sample * 10 >= same * 9,
        "{case:?}: only {same_sample} of {same} settle at the same sample"
    );
    // The cloud's own statistics: the settled fraction and the median
    // settling time as the fate map's summary has them.
    let (mine, theirs) = (cloud.stats(), fate::summary(&reference));
    assert!(
        (mine.settled() - theirs.settled).abs() <= 0.01,
        "{mine:?} vs {theirs:?}"
    );
    let (m1, m2) = (
        mine.median_t_settle.unwrap(),
        theirs.median_t_settle.unwrap(),
    );
    assert!(
        (m1 - m2).abs() <= fate::SAMPLE_DT + 0.02 * m2,
        "median {m1} vs {m2}"
    );
    let settled = reference
        .iter()
        .filter(|o| o.fate != Fate::Unsettled)
        .count();
    assert!(
        settled * 10 >= n * 9,
        "{case:?}: only {settled} of {n} settle by {t_max}"
    );
}

#[test]
fn case_i_cloud_agrees_with_the_fate_map() {
    agrees_with_the_fate_map(Case::I, [-0.1, 0.2, 0.175], 300, 400.0);
}

#[test]
fn case_ii_cloud_agrees_with_the_fate_map() {
    agrees_with_the_fate_map(Case::II, [-0.1, 0.2, 0.175], 300, 400.0);
}

#[test]
fn case_iii_cycle_cloud_agrees_with_the_fate_map() {
    agrees_with_the_fate_map(Case::III { m0: 0.25 }, [0.1, 0.2, 0.5], 200, 3000.0);
}

#[test]
fn case_i_c1_cloud_agrees_with_the_fate_map() {
    agrees_with_the_fate_map(Case::IC1 { m0: 0.3 }, [-0.1, 0.2, 0.175], 300, 400.0);
}

#[test]
fn the_rescale_keeps_the_level_and_without_it_h_drifts() {
    let rb = body(Case::I);
    let x0 = [-0.1, 0.2, 0.175];
    let starts = seed(&rb, &x0, 64, Seeding::Ball { radius: 0.2 });
    let mut with = CpuCloud::new(&rb, starts.clone());
    let mut without = CpuCloud::new(&rb, starts);
    without.rescale = false;
    with.advance(400, 1);
    without.advance(400, 1);
    assert!(with.energy_drift() < 1e-15, "{}", with.energy_drift());
    assert!(
        without.energy_drift() > 10.0 * with.energy_drift().max(1e-17),
        "{} vs {}",
        without.energy_drift(),
        with.energy_drift()
    );
}

#[test]
fn the_step_resolves_the_fastest_time_scale() {
    let slow = body(Case::I);
    let x0 = [-0.1, 0.2, 0.175];
    let h = slow.energy(&x0);
    let m = steps_per_sample(&slow, h);
    assert!((1..=4096).contains(&m));
    // Four times the energy: |x|/I grows by 2, |ω|² by 4, so more steps.
    assert!(steps_per_sample(&slow, 4.0 * h) > m);
    let fast = RigidBody::new([4.0, 1.5, 1.0], Case::I, 50.0).unwrap();
    assert!(steps_per_sample(&fast, h) > m);
    // The free body has no dissipation: no settling, every particle unsettled.
    let free = body(Case::Free);
    let mut cloud = CpuCloud::new(&free, seed(&free, &x0, 32, Seeding::Level));
    cloud.advance(40, 1);
    assert_eq!(cloud.stats().counts[0], 32);
}

/// The documented step rule, term by term: m = ⌈20·SAMPLE_DT·rate⌉ with
/// rate = √(2I_max h)/I_min + |k|·(|a| + |b|·I_max h)·2h/I_min, for a
/// constant φ′ (Case I) and a quartic one (I-C1) at other gains; a high
/// level and I_min ≠ 1 so that every term moves m.
#[test]
fn the_step_follows_its_rule() {
    let x0 = [-1.0, 2.0, 1.75];
    let inertia = [4.0, 1.5, 0.5];
    for (case, gain) in [
        (Case::I, 1.0),
        (Case::IC1 { m0: 0.3 }, 0.2),
        (Case::II, 0.5),
    ] {
        let rb = RigidBody::new(inertia, case, gain).unwrap();
        let h = rb.energy(&x0);
        let (a, b) = case.phi_prime_coefficients(4.0);
        let rate =
            (2.0 * 4.0 * h).sqrt() / 0.5 + gain * (a.abs() + b.abs() * 4.0 * h) * 2.0 * h / 0.5;
        let m = (20.0 * fate::SAMPLE_DT * rate).ceil() as u32;
        assert!((10..4096).contains(&m), "{case:?}: m = {m}");
        assert_eq!(steps_per_sample(&rb, h), m, "{case:?}");
        let step = casimir_core::cloud::step_size(&rb, h);
        assert!((step - fate::SAMPLE_DT / f64::from(m)).abs() < 1e-15);
    }
    // A level so high that the rule asks for more than 4096 steps is capped.
    assert_eq!(steps_per_sample(&body(Case::I), 1e12), 4096);
}

#[test]
fn stats_count_the_settled_and_every_fate() {
    use casimir_core::cloud::CloudStats;
    let stats = CloudStats {
        n: 10,
        counts: [4, 0, 0, 0, 0, 3, 1, 2],
        median_t_settle: Some(5.0),
    };
    assert!((stats.settled() - 0.6).abs() < 1e-15);
    assert_eq!(
        stats.fractions(),
        vec![
            ("+3".to_owned(), 0.3),
            ("-3".to_owned(), 0.1),
            ("cycle".to_owned(), 0.2)
        ]
    );
    assert_eq!(CloudStats::default().settled(), 0.0);
}

#[test]
fn onto_level_refuses_what_has_no_level() {
    use casimir_core::cloud::onto_level;
    let rb = body(Case::I);
    assert_eq!(onto_level(&rb, &[0.0; 3], 0.03), None);
    assert_eq!(onto_level(&rb, &[0.1, 0.2, 0.3], -1.0), None);
    let y = onto_level(&rb, &[0.1, 0.2, 0.3], 0.03).unwrap();
    assert!((rb.energy(&y) - 0.03).abs() < 1e-16);
}
