//! casimir's DOP853 against the ode_solvers crate's DOP853 on the paper's
//! Case I run (`I = (4, 1.5, 1)`, `x₀ = (−0.1, 0.2, 0.175)`, to t = 200,
//! rtol 1e-10, atol 1e-12), in one process: RHS evaluations, best-of-50 wall
//! time, and the end states against a DOP853 run at rtol 1e-14. Prints
//! `key value` lines for scripts/bench_compare.sh.

use std::time::Instant;

use casimir_core::trajectory::sample;
use casimir_core::{Dop853, Integrator, RigidBody, VectorField};
use ode_solvers::{System, Vector3};

struct Paper(RigidBody);

impl System<f64, Vector3<f64>> for Paper {
    fn system(&self, _t: f64, y: &Vector3<f64>, dy: &mut Vector3<f64>) {
        let f = self.0.eval(&[y[0], y[1], y[2]]);
        dy.copy_from_slice(&f);
    }
}

fn main() {
    let body = RigidBody::paper();
    let x0 = [-0.1, 0.2, 0.175];
    let (rtol, atol, t_end) = (1e-10, 1e-12, 200.0);
    let mut reference = x0;
    sample(&body, &mut Dop853::new(1e-14, 1e-16), &x0, &[t_end], |_, x| reference = *x).unwrap();

    let mut ours = (0u64, f64::INFINITY, x0);
    for _ in 0..50 {
        let start = Instant::now();
        let mut d = Dop853::new(rtol, atol);
        let mut end = x0;
        sample(&body, &mut d, &x0, &[t_end], |_, x| end = *x).unwrap();
        let ms = start.elapsed().as_secs_f64() * 1e3;
        ours = (d.work().rhs_evals, ours.1.min(ms), end);
    }
    let mut peer = (0u64, f64::INFINITY, x0);
    for _ in 0..50 {
        let start = Instant::now();
        let mut stepper = ode_solvers::Dop853::new(
            Paper(body),
            0.0,
            t_end,
            t_end,
            Vector3::new(x0[0], x0[1], x0[2]),
            rtol,
            atol,
        );
        // Sparse output: the state at every step, no dense-output stages
        // (casimir builds its dense output only where a sample needs it).
        stepper.set_output(ode_solvers::dop_shared::OutputType::Sparse);
        let stats = stepper.integrate().expect("ode_solvers integrates");
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let last = stepper.y_out().last().copied().expect("an end state");
        peer = (stats.num_eval as u64, peer.1.min(ms), [last[0], last[1], last[2]]);
    }
    let diff = |a: &[f64; 3], b: &[f64; 3]| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
    println!("casimir_dop853_rhs_evals {}", ours.0);
    println!("casimir_dop853_wall_ms {:.4}", ours.1);
    println!("ode_solvers_dop853_rhs_evals {}", peer.0);
    println!("ode_solvers_dop853_wall_ms {:.4}", peer.1);
    println!("casimir_dop853_error {:.2e}", diff(&ours.2, &reference));
    println!("ode_solvers_dop853_error {:.2e}", diff(&peer.2, &reference));
    println!("dop853_end_difference {:.2e}", diff(&ours.2, &peer.2));
}
