//! The one system type ([`casimir_core::unified`]): each kind answers the
//! same questions, its run and its fates come back in one shape, and a
//! refusal names the argument; and the sweep of a typed or ℝⁿ system's
//! parameter over it: attractors matched by distance from value to value,
//! shards that name them as the whole sweep does.

use casimir_core::Case;
use casimir_core::integrators::Method;
use casimir_core::studies::formula_sweep::{FormulaSweep, Text, match_names};
use casimir_core::sweep::{Range, transitions};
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
    let flat =
        casimir_core::unified::fates_sliced(&top, &x0, Starts::Grid(4, 4), 1.0, (2, 2), 10.0, 1)
            .expect_err("one variable spans no plane");
    assert!(flat.starts_with("slice: "), "{flat}");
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

fn rotor(count: usize) -> FormulaSweep {
    let (system, x0) = System::preset("rotor", 1.0).expect("preset");
    let System::Poisson(_, spec) = system else {
        panic!("the rotor is on R^n")
    };
    FormulaSweep {
        text: Text::Poisson(spec),
        gain: 1.0,
        x0,
        parameter: "k".to_owned(),
        range: Range {
            start: 0.1,
            end: 0.9,
            count,
        },
        starts: Starts::Count(24),
        radius: 0.3,
        axes: (0, 1),
        t_max: 400.0,
    }
}

#[test]
fn names_follow_the_nearest_point_not_the_list_order() {
    let before = vec![
        ("A1".to_owned(), vec![1.0, 0.0, 0.0]),
        ("A2".to_owned(), vec![-1.0, 0.0, 0.0]),
        ("A3".to_owned(), vec![0.0, 5.0, 0.0]),
    ];
    // The list comes back in the other order, A1 and A2 moved a little, A3
    // gone, and one new point far from every old one.
    let now = vec![
        vec![-0.95, 0.05, 0.0],
        vec![0.0, 0.0, 9.0],
        vec![1.02, 0.0, 0.01],
    ];
    let mut named = 3;
    let names: Vec<String> = match_names(&before, now, 0.5, &mut named)
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    assert_eq!(names, ["A2", "A4", "A1"]);
    assert_eq!(named, 4, "the new one took the next name");
    // Two new points near one old one: the nearer keeps the name.
    let mut named = 3;
    let two = match_names(
        &before[..1],
        vec![vec![1.3, 0.0, 0.0], vec![1.1, 0.0, 0.0]],
        0.5,
        &mut named,
    );
    assert_eq!(two[1].0, "A1");
    assert_eq!(two[0].0, "A4");
}

#[test]
fn the_rotor_trades_its_attractor_as_k_passes_a_third() {
    let sweep = rotor(5);
    sweep.check().expect("k is the rotor's parameter");
    let rows = sweep.rows(&(0..5).collect::<Vec<_>>(), 2);
    let fate_at = |i: usize| -> Vec<&str> {
        rows.iter()
            .filter(|r| r.index == i)
            .map(|r| r.fate.as_str())
            .collect()
    };
    assert_eq!(fate_at(0), ["A1"]);
    assert_eq!(fate_at(1), ["A1"], "k = 0.3 < 1/3");
    assert_eq!(fate_at(2), ["A2"], "k = 0.5 > 1/3");
    for i in 0..5 {
        let total: f64 = rows
            .iter()
            .filter(|r| r.index == i)
            .map(|r| r.fraction)
            .sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
    let said = transitions("k", &rows);
    assert!(
        said.contains(&"A2 appears at k = 0.5".to_owned()),
        "{said:?}"
    );
    assert!(
        said.contains(&"A1 vanishes after k = 0.3".to_owned()),
        "{said:?}"
    );
    // The chain holds the names the rows use: A1 is an attracting point at
    // k = 0.3 and no longer one at k = 0.5, where A2 is.
    let chain = sweep.chain(4);
    assert_eq!(chain.len(), 5);
    let names = |i: usize| -> Vec<&str> { chain[i].iter().map(|(n, _)| n.as_str()).collect() };
    assert!(
        names(1).contains(&"A1") && !names(2).contains(&"A1"),
        "{chain:?}"
    );
    assert!(names(2).contains(&"A2"), "{chain:?}");
}

#[test]
fn shards_name_their_values_as_the_whole_sweep_does() {
    let sweep = rotor(5);
    let whole = sweep.rows(&(0..5).collect::<Vec<_>>(), 1);
    let mut parts: Vec<_> = (0..3)
        .flat_map(|i| sweep.rows(&sweep.shard_indices((i, 3)).expect("shard"), 1))
        .collect();
    parts.sort_by(|a, b| (a.index, &a.fate).cmp(&(b.index, &b.fate)));
    assert_eq!(parts, whole);
}

#[test]
fn a_parameter_the_system_lacks_is_refused_by_name() {
    let mut sweep = rotor(3);
    sweep.parameter = "q".to_owned();
    let e = sweep.check().expect_err("no q");
    assert!(
        e.contains("\"q\"") && e.contains("k") && e.contains("gain"),
        "{e}"
    );
    sweep.parameter = "gain".to_owned();
    sweep.check().expect("the gain is always there");
    assert_ne!(rotor(3).key(), sweep.key(), "the key follows the parameter");
}
