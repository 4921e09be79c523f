//! The discrete-gradient method keeps the paper's two facts step by step:
//! `H` and every kept Casimir constant to round-off and `C` never rising, at
//! `dt` = 0.01, 0.1, 1 and 5, on Case I, Case III (`M₀ = 0.6`), Maxwell–Bloch
//! typed, the heavy top with `|Γ|²` kept and so(4); it is of order 2; it
//! reaches the paper's limit at a step where RK4 does not; and each of these
//! tests fails on the faults it guards (no `Q`, no `P`, the midpoint gradient
//! for a non-quadratic `H` or `C`, an unconverged step accepted).

#![allow(clippy::unwrap_used, reason = "tests")]

use casimir_core::base::paper::{PAPER_INERTIA, PAPER_X0};
use casimir_core::custom::{Preset, SystemSpec};
use casimir_core::integrators::Faults;
use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::presets::PoissonPreset;
use casimir_core::poisson_run::Padded;
use casimir_core::trajectory::sample;
use casimir_core::vector::Vector;
use casimir_core::{
    Case, DiscreteGradient, Dop853, Integrator, RigidBody, VectorField, WithAttitude,
};

const STEPS: [f64; 4] = [0.01, 0.1, 1.0, 5.0];

/// What a run of `steps` steps showed, step by step.
#[derive(Debug, Default)]
struct Report {
    /// Largest `|H − H₀|/|H₀|`.
    h_drift: f64,
    /// Largest `|Kⱼ − Kⱼ₀|/max(|Kⱼ₀|, 1)` over the kept Casimirs.
    k_drift: f64,
    /// Largest rise `C(xₙ₊₁) − C(xₙ)` in units of `8ε|C(xₙ)|` (≤ 1 passes).
    c_rise: f64,
    /// Steps rejected and retried at half the step.
    rejected: u64,
    /// The error that ended the run, if any.
    error: Option<String>,
}

impl Report {
    fn keeps(&self) -> bool {
        self.error.is_none() && self.h_drift <= 1e-13 && self.k_drift <= 1e-13 && self.c_rise <= 1.0
    }
}

fn run<const N: usize, F: VectorField<N>>(
    f: &F,
    x0: Vector<N>,
    dt: f64,
    steps: usize,
    faults: Faults,
) -> Report {
    let parts = f
        .paper_parts()
        .expect("a dissipated Hamilton–Poisson field");
    let mut integrator = DiscreteGradient::with_faults(dt, faults);
    let h0 = parts.h_value(&x0);
    let k0: Vec<f64> = (0..parts.kept()).map(|j| parts.k_value(j, &x0)).collect();
    let mut report = Report::default();
    let (mut t, mut x) = (0.0, x0);
    let mut c = parts.c_value(&x);
    for _ in 0..steps {
        match integrator.step(f, t, &x, dt) {
            Ok(step) => {
                t += step.h;
                x = step.x;
            }
            Err(e) => {
                report.error = Some(e.to_string());
                break;
            }
        }
        let h = parts.h_value(&x);
        report.h_drift = report.h_drift.max((h - h0).abs() / h0.abs());
        for (j, k0) in k0.iter().enumerate() {
            let k = parts.k_value(j, &x);
            report.k_drift = report.k_drift.max((k - k0).abs() / k0.abs().max(1.0));
        }
        let c1 = parts.c_value(&x);
        let allowed = 8.0 * f64::EPSILON * c.abs().max(f64::MIN_POSITIVE);
        report.c_rise = report.c_rise.max((c1 - c) / allowed);
        c = c1;
        if !report.h_drift.is_finite() {
            report.error = Some("H not finite".into());
            break;
        }
    }
    report.rejected = Integrator::<N>::work(&integrator).rejected;
    report
}

fn body(case: Case) -> RigidBody {
    RigidBody::new(PAPER_INERTIA, case, 1.0).unwrap()
}

fn typed(key: &str) -> casimir_core::custom::CustomSystem {
    Preset::named(key).unwrap().spec().compile(1.0).unwrap()
}

fn poisson(key: &str) -> PoissonSystem {
    PoissonPreset::named(key)
        .unwrap()
        .spec()
        .compile(1.0)
        .unwrap()
}

fn start(key: &str) -> Vector<9> {
    let x0 = PoissonPreset::named(key).unwrap().x0;
    std::array::from_fn(|i| x0.get(i).copied().unwrap_or(0.0))
}

/// A typed system whose `H` holds a sine (not a polynomial).
fn sine_top() -> casimir_core::custom::CustomSystem {
    SystemSpec {
        hamiltonian: "x^2/8 + y^2/3 + z^2/2 + 0.3*sin(2*x + z)".into(),
        casimir: "(x^2 + y^2 + z^2)/2".into(),
        phi: "c".into(),
        parameters: Vec::new(),
    }
    .compile(1.0)
    .unwrap()
}

/// A typed system with a quartic `K` (so `Π(x̄)∇̄K ≠ 0`: the case `Q` is
/// for), and `C = φ(K)` with a critical level `φ′ = 0` at `K = 0.425` that
/// the level `H = h` crosses: the motion settles on a free orbit there,
/// where the dissipation vanishes and only `Q` keeps `C` from rising.
fn quartic_k() -> casimir_core::custom::CustomSystem {
    SystemSpec {
        hamiltonian: "x^2/8 + y^2/3 + z^2/2".into(),
        casimir: "(x^2 + y^2 + z^2)/2 + ((x^2 + y^2 + z^2)/2)^2 + x*y*z/4".into(),
        phi: "(c - 0.3)^2 - c/4".into(),
        parameters: Vec::new(),
    }
    .compile(1.0)
    .unwrap()
}

/// Every run of the issue at one step size, each with its name.
fn all_runs(dt: f64, steps: usize, faults: Faults) -> Vec<(&'static str, Report)> {
    let case_i = body(Case::I);
    let case_iii = body(Case::parse("III", 0.6).unwrap());
    let cycle = body(Case::parse("III", 0.25).unwrap());
    let mb = typed("maxwell-bloch");
    let heavy = poisson("heavy-top");
    let so4 = poisson("so4");
    vec![
        ("Case I", run(&case_i, PAPER_X0, dt, steps, faults)),
        ("Case III", run(&case_iii, PAPER_X0, dt, steps, faults)),
        (
            "Case III, M₀ = 0.25 (limit cycle)",
            run(&cycle, [0.1, 0.2, 0.5], dt, steps, faults),
        ),
        (
            "Maxwell–Bloch",
            run(
                &mb,
                Preset::named("maxwell-bloch").unwrap().x0,
                dt,
                steps,
                faults,
            ),
        ),
        (
            "heavy top",
            run(&Padded::new(&heavy), start("heavy-top"), dt, steps, faults),
        ),
        (
            "so(4)",
            run(&Padded::new(&so4), start("so4"), dt, steps, faults),
        ),
        (
            "sin H",
            run(&sine_top(), [0.8, 0.5, -0.6], dt, steps, faults),
        ),
        (
            "quartic K",
            run(&quartic_k(), [0.5, 0.4, 0.3], dt, steps, faults),
        ),
    ]
}

#[test]
fn h_and_kept_casimirs_hold_to_1e_13_and_c_never_rises_at_every_step_size() {
    for dt in STEPS {
        for (name, report) in all_runs(dt, 10_000, Faults::default()) {
            eprintln!("dt = {dt}: {name}: {report:?}");
            assert!(report.keeps(), "dt = {dt}, {name}: {report:?}");
        }
    }
}

/// Whether some run at some step size breaks the method's promises.
fn some_run_breaks(faults: Faults) -> bool {
    STEPS.iter().any(|&dt| {
        all_runs(dt, 2_000, faults).iter().any(|(name, report)| {
            let broken = !report.keeps();
            if broken {
                eprintln!("{faults:?}, dt = {dt}: {name} breaks: {report:?}");
            }
            broken
        })
    })
}

#[test]
fn the_checks_fail_without_q() {
    assert!(some_run_breaks(Faults {
        drop_q: true,
        ..Faults::default()
    }));
}

#[test]
fn the_checks_fail_without_p() {
    assert!(some_run_breaks(Faults {
        drop_p: true,
        ..Faults::default()
    }));
}

#[test]
fn the_checks_fail_with_the_midpoint_gradient_on_a_quartic_c_and_a_sine_h() {
    let faults = Faults {
        midpoint_gradient: true,
        ..Faults::default()
    };
    // Case III at M₀ = 0.25 settles on the critical sphere φ′(C₀) = 0, where
    // a midpoint step overshoots C's minimum along the sphere's normal.
    let case_iii = body(Case::parse("III", 0.25).unwrap());
    let quartic = STEPS
        .iter()
        .any(|&dt| !run(&case_iii, [0.1, 0.2, 0.5], dt, 2_000, faults).keeps());
    assert!(
        STEPS
            .iter()
            .all(|&dt| run(&case_iii, [0.1, 0.2, 0.5], dt, 2_000, Faults::default()).keeps()),
        "Case III at M₀ = 0.25 breaks the discrete gradient itself"
    );
    let sine = STEPS
        .iter()
        .any(|&dt| !run(&sine_top(), [0.8, 0.5, -0.6], dt, 2_000, faults).keeps());
    assert!(
        quartic,
        "Case III's quartic C passes with the midpoint gradient"
    );
    assert!(sine, "a sine in H passes with the midpoint gradient");
}

#[test]
fn the_checks_fail_when_an_unconverged_step_is_accepted() {
    assert!(some_run_breaks(Faults {
        accept_unconverged: true,
        ..Faults::default()
    }));
}

/// `|x(t_end) − x_ref(t_end)|` at `dt`, against DOP853 at rtol 1e-13.
fn end_error<F: VectorField<3>>(f: &F, x0: Vector<3>, t_end: f64, dt: f64) -> f64 {
    let mut reference = x0;
    sample(f, &mut Dop853::new(1e-13, 1e-15), &x0, &[t_end], |_, x| {
        reference = *x;
    })
    .unwrap();
    let mut end = x0;
    sample(f, &mut DiscreteGradient::new(dt), &x0, &[t_end], |_, x| {
        end = *x
    })
    .unwrap();
    (0..3)
        .map(|i| (end[i] - reference[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn it_is_of_order_two() {
    for (name, ratios) in [
        ("Case I", order_ratios(&body(Case::I), PAPER_X0)),
        (
            "Case III",
            order_ratios(&body(Case::parse("III", 0.6).unwrap()), PAPER_X0),
        ),
        ("sin H", order_ratios(&sine_top(), [0.8, 0.5, -0.6])),
    ] {
        eprintln!("{name}: error ratios on halving dt: {ratios:?}");
        for r in ratios {
            assert!((3.8..=4.2).contains(&r), "{name}: ratio {r}");
        }
    }
}

fn order_ratios<F: VectorField<3>>(f: &F, x0: Vector<3>) -> Vec<f64> {
    let errors: Vec<f64> = [0.04, 0.02, 0.01, 0.005]
        .iter()
        .map(|&dt| end_error(f, x0, 4.0, dt))
        .collect();
    errors.windows(2).map(|w| w[0] / w[1]).collect()
}

#[test]
fn case_i_at_dt_5_reaches_the_minor_axis_where_rk4_does_not() {
    let b = body(Case::I);
    let h0 = b.energy(&PAPER_X0);
    let limit = (2.0 * PAPER_INERTIA[2] * h0).sqrt();
    let mut dg = DiscreteGradient::new(5.0);
    let mut end = PAPER_X0;
    let mut worst = 0.0_f64;
    let times: Vec<f64> = (1..=400).map(|i| f64::from(i) * 5.0).collect();
    sample(&b, &mut dg, &PAPER_X0, &times, |_, x| {
        worst = worst.max((b.energy(x) - h0).abs() / h0);
        end = *x;
    })
    .unwrap();
    assert!(worst <= 1e-13, "H drifted by {worst}");
    assert!(
        end[0].abs() < 1e-9 && end[1].abs() < 1e-9 && (end[2].abs() - limit).abs() < 1e-9,
        "the discrete gradient ends at {end:?}, not (0, 0, ±{limit})"
    );
    // RK4 at the same step leaves the level: it ends on the axis of another
    // energy (measured: |H − H₀|/H₀ = 5.6e-4 at the end).
    let mut rk4_drift = 0.0_f64;
    let rk4 = sample(
        &b,
        &mut casimir_core::Rk4::new(5.0),
        &PAPER_X0,
        &times,
        |_, x| rk4_drift = rk4_drift.max((b.energy(x) - h0).abs() / h0),
    );
    eprintln!("RK4 at dt = 5: {rk4:?}, largest |H − H₀|/H₀ = {rk4_drift:.2e}");
    assert!(
        rk4.is_err() || rk4_drift.is_nan() || rk4_drift > 1e-5,
        "RK4 at dt = 5 kept H to {rk4_drift:e}"
    );
}

#[test]
fn with_the_attitude_the_quaternion_stays_a_unit_and_the_momentum_is_the_same() {
    let b = body(Case::I);
    let x7 = [PAPER_X0[0], PAPER_X0[1], PAPER_X0[2], 1.0, 0.0, 0.0, 0.0];
    let report = run(&WithAttitude(&b), x7, 0.5, 2_000, Faults::default());
    assert!(report.keeps(), "{report:?}");
    let mut seven = x7;
    sample(
        &WithAttitude(&b),
        &mut DiscreteGradient::new(0.5),
        &x7,
        &[50.0],
        |_, x| {
            seven = *x;
        },
    )
    .unwrap();
    let mut three = PAPER_X0;
    sample(
        &b,
        &mut DiscreteGradient::new(0.5),
        &PAPER_X0,
        &[50.0],
        |_, x| three = *x,
    )
    .unwrap();
    let q = seven[3..].iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((q - 1.0).abs() < 1e-12, "|q| = {q}");
    for i in 0..3 {
        assert!(
            (seven[i] - three[i]).abs() < 1e-12,
            "{seven:?} against {three:?}"
        );
    }
}

#[test]
fn a_field_without_the_papers_pieces_is_refused_with_a_message() {
    struct Plain;
    impl VectorField<2> for Plain {
        fn eval(&self, x: &Vector<2>) -> Vector<2> {
            [x[1], -x[0]]
        }
    }
    let e = DiscreteGradient::new(0.1)
        .step(&Plain, 0.0, &[1.0, 0.0], 0.1)
        .unwrap_err();
    assert!(e.to_string().contains("discrete-gradient"), "{e}");
}
