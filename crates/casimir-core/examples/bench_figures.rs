//! Prints the core's speed figures in a fixed format, for
//! `scripts/bench_compare.sh` (which runs the C and SciPy baselines beside it).
//! Each figure is the best of several repetitions (least disturbed by the
//! machine's other load).

use std::hint::black_box;
use std::time::Instant;

use casimir_core::ensemble::Ensemble;
use casimir_core::trajectory::sample;
use casimir_core::{Case, Dp54, Integrator, RigidBody, VectorField};

fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    (0..reps)
        .map(|_| {
            let start = Instant::now();
            black_box(f());
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// `evals` evaluations of `field` at (about) `x0`, summed so none is
/// optimised away.
fn field_loop<F: VectorField<3>>(field: &F, x0: [f64; 3], evals: usize) -> f64 {
    let mut x = x0;
    let mut acc = 0.0;
    for _ in 0..evals {
        let v = field.eval(black_box(&x));
        acc += v[0];
        x[0] = black_box(x[0]);
    }
    acc
}

fn main() {
    let body = RigidBody::new([4.0, 1.5, 1.0], Case::I, 1.0).expect("valid");
    let x0 = [-0.1, 0.2, 0.175];

    let evals = 10_000_000;
    // The same field typed as formulas (issue: within 2× of the built-in).
    let typed = casimir_core::custom::SystemSpec {
        hamiltonian: "x^2/8 + y^2/3 + z^2/2".into(),
        casimir: "(x^2 + y^2 + z^2)/2".into(),
        phi: "c".into(),
        parameters: vec![],
    }
    .compile(1.0)
    .expect("compiles");
    // Interleaved, built-in and typed in turn, best of seven each: the
    // machine's load falls on both alike.
    let (mut t, mut t_formula) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..7 {
        t = t.min(best_of(1, || field_loop(&body, x0, evals)));
        t_formula = t_formula.min(best_of(1, || field_loop(&typed, x0, evals)));
    }
    println!("rhs_evals_per_s {:.4e}", evals as f64 / t);
    println!("formula_rhs_evals_per_s {:.4e}", evals as f64 / t_formula);
    println!("formula_rhs_slowdown {:.2}", t_formula / t);
    // Not a polynomial (abs), so the stack machine runs: the figure for
    // formulas with functions in them.
    let interpreted = casimir_core::custom::SystemSpec {
        hamiltonian: "abs(x)^2/8 + abs(y)^2/3 + abs(z)^2/2".into(),
        casimir: "(abs(x)^2 + abs(y)^2 + abs(z)^2)/2".into(),
        phi: "c".into(),
        parameters: vec![],
    }
    .compile(1.0)
    .expect("compiles");
    let t_interpreted = best_of(5, || {
        let mut x = x0;
        let mut acc = 0.0;
        for _ in 0..evals {
            let f = interpreted.eval(black_box(&x));
            acc += f[0];
            x[0] = black_box(x[0]);
        }
        acc
    });
    println!(
        "formula_interpreted_rhs_evals_per_s {:.4e}",
        evals as f64 / t_interpreted
    );
    println!("formula_interpreted_rhs_slowdown {:.2}", t_interpreted / t);

    let n = 1_000_000;
    let steps = 20;
    let threads = std::thread::available_parallelism().map_or(1, |p| p.get());
    for th in [1, threads] {
        let mut ens = Ensemble::benchmark(n);
        let t = best_of(5, || ens.rk4(&body, 0.01, steps, th));
        println!(
            "ensemble_particle_steps_per_s_{th}_threads {:.4e}",
            (n * steps) as f64 / t
        );
    }

    let mut probe = Dp54::new(1e-10, 1e-12);
    let mut end = x0;
    sample(&body, &mut probe, &x0, &[200.0], |_, x| end = *x).expect("integrates");
    println!("dp54_rhs_evals {}", probe.work().rhs_evals);
    println!("dp54_steps {}", probe.work().steps);
    let t = best_of(200, || {
        let mut integrator = Dp54::new(1e-10, 1e-12);
        let mut end = x0;
        sample(&body, &mut integrator, &x0, &[200.0], |_, x| end = *x).expect("integrates");
        end
    });
    println!("dp54_wall_ms {:.4}", t * 1e3);
    println!("dp54_end {:.15e} {:.15e} {:.15e}", end[0], end[1], end[2]);

    // The fate map of `casimir fate` at its defaults (N = 20 000, t_max = 3000)
    // on the paper's level, on every core.
    let h = body.energy(&x0);
    let starts = casimir_core::fate::lattice(&body, h, 20_000);
    let threads = std::thread::available_parallelism().map_or(1, |p| p.get());
    let start = std::time::Instant::now();
    let outcomes = casimir_core::fate::map(&body, &starts, 3000.0, threads);
    println!(
        "fate_map_20000_seconds_{threads}_threads {:.3}",
        start.elapsed().as_secs_f64()
    );
    let unsettled = outcomes
        .iter()
        .filter(|o| o.fate == casimir_core::fate::Fate::Unsettled)
        .count();
    println!("fate_map_20000_unsettled {unsettled}");
}
