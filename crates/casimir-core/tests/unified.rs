//! The one system type ([`casimir_core::unified`]): each kind answers the
//! same questions, its run and its fates come back in one shape, and a
//! refusal names the argument.

use casimir_core::Case;
use casimir_core::integrators::Method;
use casimir_core::unified::fates::{Starts, fates};
use casimir_core::unified::{Kind, System, simulate};

fn kinds() -> Vec<(System, Vec<f64>)> {
    let body = System::rigid_body([4.0, 1.5, 1.0], Case::I, 1.0).expect("the paper's body");
    let x0 = body.default_start().expect("the paper's start");
    let (typed, t0) = System::preset("maxwell-bloch", 1.0).expect("a typed preset");
    let (top, h0) = System::preset("heavy-top", 1.0).expect("an R^n preset");
    vec![(body, x0), (typed, t0), (top, h0)]
}

#[test]
fn every_kind_runs_in_one_shape_and_keeps_h() {
    let times: Vec<f64> = (0..=20).map(f64::from).collect();
    for (system, x0) in kinds() {
        let run = simulate(&system, &x0, Method::default(), &times, 1_000_000).expect("runs");
        assert_eq!(run.len(), times.len(), "{:?}", system.kind());
        assert_eq!(run.x.len(), run.len() * system.dim());
        assert_eq!(run.k.len(), run.len() * system.kept_names().len());
        assert_eq!(run.l.is_some(), system.kind() == Kind::RigidBody);
        let h0 = run.h[0];
        let drift = run.h.iter().map(|h| (h - h0).abs()).fold(0.0, f64::max);
        assert!(
            drift <= 1e-9 * h0.abs().max(1.0),
            "{:?}: H drifts {drift}",
            system.kind()
        );
        let rises = run.c.windows(2).filter(|w| w[1] > w[0] + 1e-12).count();
        assert_eq!(rises, 0, "{:?}: C rises", system.kind());
        assert_eq!(
            &run.x[..system.dim()],
            &x0[..],
            "the first row is the start"
        );
        assert_eq!(run.failure(&Method::default()), None);
    }
}

#[test]
fn every_kind_has_fates_whose_shares_add_up_to_one() {
    for (system, x0) in kinds() {
        let table = fates(&system, &x0, Starts::Count(24), 0.3, 200.0, 2).expect("fates");
        assert!(!table.is_empty());
        assert_eq!(table.starts.len(), table.len() * system.dim());
        let total: f64 = table.fractions().iter().map(|f| f.1).sum();
        assert!((total - 1.0).abs() < 1e-12);
        for label in &table.labels {
            if let Some(k) = label.strip_prefix("eq") {
                let k: usize = k.parse().expect("a number");
                assert!(
                    k >= 1 && k <= table.criticals.len(),
                    "{label} names a listed point"
                );
            }
        }
    }
}

#[test]
fn case_i_sends_the_lattice_to_the_minor_axis() {
    let body = System::rigid_body([4.0, 1.5, 1.0], Case::I, 1.0).expect("body");
    let x0 = body.default_start().expect("start");
    let table = fates(&body, &x0, Starts::Count(200), 0.3, 3000.0, 2).expect("fates");
    let shares = table.fractions();
    let minor: f64 = shares
        .iter()
        .filter(|(l, _)| l == "+3" || l == "-3")
        .map(|s| s.1)
        .sum();
    assert!(minor > 0.99, "{shares:?}");
    let certified: Vec<&str> = table.certified.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(
        certified,
        ["+3", "-3"],
        "Theorem 3.4 certifies the minor ends"
    );
    for c in &table.certified {
        assert!(c.inside.iter().any(|&i| i) && c.share > 0.0 && c.share < 0.5);
        assert_eq!(
            c.ending_elsewhere(&table),
            0,
            "every start inside ends there"
        );
    }
    let stable: Vec<_> = body
        .criticals(&x0)
        .into_iter()
        .filter(|c| c.stability == "asymptotically stable")
        .collect();
    assert_eq!(stable.len(), 2);
    assert!(stable.iter().all(|c| c.x[0] == 0.0 && c.x[1] == 0.0));
}

#[test]
fn refusals_name_the_argument() {
    let (top, x0) = System::preset("heavy-top", 1.0).expect("preset");
    let grid = fates(&top, &x0, Starts::Grid(4, 4), 0.3, 10.0, 1).expect_err("no chart yet");
    assert!(grid.starts_with("grid: "), "{grid}");
    let short = fates(&top, &x0[..3], Starts::Count(4), 0.3, 10.0, 1).expect_err("short x0");
    assert!(short.starts_with("x0: "), "{short}");
    let none = System::preset("no-such", 1.0).expect_err("unknown");
    assert!(
        none.contains("heavy-top") && none.contains("maxwell-bloch"),
        "{none}"
    );
    let body = System::rigid_body([4.0, 1.5, 1.0], Case::I, 1.0).expect("body");
    let zero = fates(&body, &[0.0; 3], Starts::Count(4), 0.3, 10.0, 1).expect_err("x0 = 0");
    assert!(zero.starts_with("x0: "), "{zero}");
    let exact = simulate(&top, &x0, Method::Exact, &[0.0, 1.0], 100).expect_err("exact on R^n");
    assert_eq!(exact.key(), "integrator");
}
