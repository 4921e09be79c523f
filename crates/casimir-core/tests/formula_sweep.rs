//! The sweep of a typed or ℝⁿ system's parameter: attractors matched by
//! distance from value to value, shards that name them as the whole sweep
//! does, and refusals that name the parameter.

use casimir_core::studies::formula_sweep::{FormulaSweep, Text, match_names};
use casimir_core::sweep::{Range, transitions};
use casimir_core::unified::System;
use casimir_core::unified::fates::Starts;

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
