//! Starts/s of a typed system's fate map, side by side in one run: every
//! start followed by itself (`classify`, one point of the field at a time:
//! the path before blocks) against all of them in lock step over blocks
//! (`custom_fate::map` on one thread: the path `fate`, `fate --grid`, the
//! sweep and the viewer's map now take). `scripts/bench_compare.sh` prints
//! it; the figures go into docs/performance.md.
//!
//! Before timing, the two are checked to give the same fates and settle
//! times to the bit. Every figure is the best of three interleaved runs.
//!
//! Then the same for each system on ℝⁿ (presets): every start followed by
//! DOP853 through the scalar field (`poisson_fates_one_by_one`, the path
//! before blocks) against DOP853 in lock step over blocks of the field
//! (`poisson_fates`, the path of `fate --n`, `fate --grid`, the sweep and
//! the viewer's map on ℝⁿ), both on one thread. The block field rounds
//! differently, so these two are checked for the same fates and settle
//! times, and the largest distance between their ends is printed.

use std::time::Instant;

use casimir_core::Vector;
use casimir_core::custom::{CustomSystem, PRESETS, SystemSpec, view_radius};
use casimir_core::custom_fate::{CustomSettler, classify, map, starts};

const STARTS: usize = 256;
const T_MAX: f64 = 3000.0;
/// Starts and the time limit of the fate maps on ℝⁿ.
const RN_STARTS: usize = 64;
const RN_T_MAX: f64 = 400.0;

fn seconds(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

fn main() {
    let mut systems: Vec<(String, SystemSpec, Vector<3>)> = PRESETS
        .iter()
        .map(|p| (p.key.to_owned(), p.spec(), p.x0))
        .collect();
    systems.push((
        "functions".into(),
        SystemSpec {
            hamiltonian: "x^2/8 + y^2/3 + z^2/2 + sin(x)*exp(-y^2)/10 + abs(z)/20".into(),
            casimir: "(x^2 + y^2 + z^2)/2".into(),
            phi: "c".into(),
            parameters: vec![],
        },
        [0.4, -0.3, 0.6],
    ));
    // An argument keeps only the systems whose name holds it.
    let only = std::env::args().nth(1).unwrap_or_default();
    typed(systems, &only);
    on_rn(&only);
}

fn on_rn(only: &str) {
    use casimir_core::custom::Stability;
    use casimir_core::poisson::presets::POISSON_PRESETS;
    use casimir_core::poisson_fate::{poisson_fates, poisson_fates_one_by_one, poisson_starts};
    for p in POISSON_PRESETS.iter().filter(|p| p.key.contains(only)) {
        let Ok(system) = p.spec().compile(1.0) else {
            eprintln!("{}: does not compile", p.key);
            continue;
        };
        let s = poisson_starts(&system, p.x0, RN_STARTS, 0.5);
        let critical = system.critical_points(p.x0, &[]);
        let one_by_one = || {
            let mut c = critical.clone();
            let f = poisson_fates_one_by_one(&system, p.x0, &s, &mut c, RN_T_MAX, 1);
            (f, c)
        };
        let blocked = || {
            let mut c = critical.clone();
            let f = poisson_fates(&system, p.x0, &s, &mut c, RN_T_MAX, 1);
            (f, c)
        };
        let ((a, ca), (b, cb)) = (one_by_one(), blocked());
        // The same fate: the same point, or on a family of rest points
        // (Newton's method may find two of its members from two ends a
        // rounding apart) the same family, by its stability and `C`.
        let same_point = |u: Option<usize>, v: Option<usize>| match (u, v) {
            (Some(i), Some(j)) => {
                let (p, q) = (&ca[i], &cb[j]);
                p.stability == q.stability
                    && if p.stability == Stability::Undecided {
                        (p.casimir - q.casimir).abs() < 1e-6
                    } else {
                        i == j
                    }
            }
            (u, v) => u == v,
        };
        let same = a.len() == b.len()
            && a.iter()
                .zip(&b)
                .all(|(p, q)| same_point(p.fate, q.fate) && p.t_settle == q.t_settle);
        if !same {
            eprintln!("{}: the lock step's fates differ from one by one's", p.key);
            std::process::exit(1);
        }
        let apart = a
            .iter()
            .zip(&b)
            .map(|(p, q)| {
                let scale = p.end.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
                let d = p
                    .end
                    .iter()
                    .zip(&q.end)
                    .fold(0.0_f64, |m, (u, v)| m.max((u - v).abs()));
                d / scale
            })
            .fold(0.0_f64, f64::max);
        let (mut ta, mut tb) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..3 {
            ta = ta.min(seconds(|| drop(std::hint::black_box(one_by_one()))));
            tb = tb.min(seconds(|| drop(std::hint::black_box(blocked()))));
        }
        let n = s.len() as f64;
        println!(
            "fate_map_rn_{}_starts_per_s one_by_one {:.1} lock_step {:.1} ratio {:.2} ends_apart {apart:.1e}",
            p.key,
            n / ta,
            n / tb,
            ta / tb
        );
    }
}

fn typed(systems: Vec<(String, SystemSpec, Vector<3>)>, only: &str) {
    for (name, spec, x0) in systems.into_iter().filter(|s| s.0.contains(only)) {
        let system: CustomSystem = match spec.compile(1.0) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{name}: {e}");
                continue;
            }
        };
        let h = system.energy(&x0);
        let view = view_radius(&x0);
        let settler = CustomSettler::new(&system.equilibria(h, view), view);
        let (s, _) = starts(&system, &x0, 0.4, STARTS);
        let one_by_one = || {
            s.iter()
                .map(|x| classify(&system, &settler, x, T_MAX))
                .collect::<Vec<_>>()
        };
        let blocked = || map(&system, &settler, &s, T_MAX, 1);
        let (a, b) = (one_by_one(), blocked());
        let same = a.len() == b.len()
            && a.iter()
                .zip(&b)
                .all(|(p, q)| p.fate == q.fate && p.t_settle.to_bits() == q.t_settle.to_bits());
        if !same {
            eprintln!("{name}: the block map's fates differ from classify's");
            std::process::exit(1);
        }
        let (mut ta, mut tb) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..3 {
            ta = ta.min(seconds(|| drop(std::hint::black_box(one_by_one()))));
            tb = tb.min(seconds(|| drop(std::hint::black_box(blocked()))));
        }
        let n = s.len() as f64;
        // `map` takes blocks only where they pay (formulas on the stack
        // machine); for a polynomial field it is the one-by-one path too.
        let path = if system.blocks_pay() {
            "blocks"
        } else {
            "one_by_one"
        };
        println!(
            "fate_map_{name}_starts_per_s one_by_one {:.1} map({path}) {:.1} ratio {:.2}",
            n / ta,
            n / tb,
            ta / tb
        );
    }
}
