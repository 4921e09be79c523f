//! Starts/s of a typed system's fate map, side by side in one run: every
//! start followed by itself (`classify`, one point of the field at a time:
//! the path before blocks) against all of them in lock step over blocks
//! (`custom_fate::map` on one thread: the path `fate`, `fate --grid`, the
//! sweep and the viewer's map now take). `scripts/bench_compare.sh` prints
//! it; the figures go into docs/performance.md.
//!
//! Before timing, the two are checked to give the same fates and settle
//! times to the bit. Every figure is the best of three interleaved runs.

use std::time::Instant;

use casimir_core::Vector;
use casimir_core::custom::{CustomSystem, PRESETS, SystemSpec, view_radius};
use casimir_core::custom_fate::{CustomSettler, classify, map, starts};

const STARTS: usize = 256;
const T_MAX: f64 = 3000.0;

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
    for (name, spec, x0) in systems.into_iter().filter(|s| s.0.contains(&only)) {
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
