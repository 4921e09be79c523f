//! Particle-steps/s of the RK4 ensemble for systems typed as formulas,
//! side by side with their references in one run (`scripts/bench_compare.sh`
//! prints the ratios; the figures go into docs/performance.md):
//!
//! - (a) the rigid body built in (the SIMD ensemble kernel, one thread);
//! - (b) the same rigid body typed as formulas, through the typed cloud's
//!   blocked RK4 ([`casimir_core::custom_cloud::rk4_block`]);
//! - (c) a typed field with `sin`, `exp` and `abs` in its `H`, against the
//!   same field written by hand in Rust, stepped by the same blocked RK4;
//! - (d) the heavy top typed (the `heavy-top` preset on ℝ⁶, through the
//!   ℝⁿ block kernel [`casimir_core::rn_ensemble::rk4_block_rn`]) against
//!   the heavy top written by hand.
//!
//! Beside them, (b) and (c) as they ran before blocks: the scalar field
//! point by point in the same loop (`_scalar`).
//!
//! Every figure is the best of five interleaved repetitions (the machine's
//! load falls on all alike). Before timing, the hand-written twin is checked
//! to be the typed field (to 1e-12), so the comparison is of one field.

use std::hint::black_box;
use std::time::Instant;

use casimir_core::custom::{CustomSystem, FIELD_LANES as LANES, FieldLanes as Lanes, SystemSpec};
use casimir_core::custom_cloud::rk4_block;
use casimir_core::ensemble::Ensemble;
use casimir_core::expr::BlockScratch;
use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::presets::PoissonPreset;
use casimir_core::rn_ensemble::{RnScratch, rk4_block_rn};
use casimir_core::{Case, RigidBody, Vector, VectorField};

const N: usize = 1 << 16;
const STEPS: u32 = 20;
const DT: f64 = 0.01;

fn starts() -> Vec<Vector<3>> {
    (0..N)
        .map(|i| {
            let s = i as f64 / N as f64;
            [-0.1 + 0.01 * s, 0.2 - 0.02 * s, 0.175 + 0.01 * s]
        })
        .collect()
}

fn seconds(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

/// The typed system's ensemble: what the typed cloud runs.
fn typed_ensemble(system: &CustomSystem, xs: &mut [Vector<3>]) {
    let mut scratch = BlockScratch::default();
    for block in xs.chunks_mut(LANES) {
        rk4_block(system, block, DT, STEPS, &mut scratch);
    }
}

/// The same blocked RK4 over a hand-written field (lane by lane), on ℝᴺ.
fn hand_ensemble<const D: usize>(field: impl Fn(&[f64; D]) -> [f64; D], xs: &mut [[f64; D]]) {
    for block in xs.chunks_mut(LANES) {
        let m = block.len();
        let mut x: [Lanes; D] =
            std::array::from_fn(|i| std::array::from_fn(|l| block[l.min(m - 1)][i]));
        let zero = [[0.0; LANES]; D];
        let (mut k1, mut k2, mut k3, mut k4, mut y) = (zero, zero, zero, zero, zero);
        let eval = |y: &[Lanes; D], k: &mut [Lanes; D]| {
            for l in 0..LANES {
                let f = field(&std::array::from_fn(|i| y[i][l]));
                for i in 0..D {
                    k[i][l] = f[i];
                }
            }
        };
        for _ in 0..STEPS {
            eval(&x, &mut k1);
            for i in 0..D {
                for l in 0..LANES {
                    y[i][l] = x[i][l] + 0.5 * DT * k1[i][l];
                }
            }
            eval(&y, &mut k2);
            for i in 0..D {
                for l in 0..LANES {
                    y[i][l] = x[i][l] + 0.5 * DT * k2[i][l];
                }
            }
            eval(&y, &mut k3);
            for i in 0..D {
                for l in 0..LANES {
                    y[i][l] = x[i][l] + DT * k3[i][l];
                }
            }
            eval(&y, &mut k4);
            for i in 0..D {
                for l in 0..LANES {
                    x[i][l] += DT / 6.0 * (k1[i][l] + 2.0 * (k2[i][l] + k3[i][l]) + k4[i][l]);
                }
            }
        }
        for (l, p) in block.iter_mut().enumerate() {
            *p = std::array::from_fn(|i| x[i][l]);
        }
    }
}

/// The heavy top (preset `heavy-top`: `I = (2, 1.6, 1)`, `Mgl = 1`, gain 1)
/// written by hand: `ṁ = m × Ω + Γ × (0, 0, Mgl)`, `Γ̇ = Γ × Ω`, plus
/// `−‖∇H‖² P∇C` with `∇C = −(Γ, m)` and `P` the projector off `∇H` and
/// `∇|Γ|² = (0, 2Γ)`, by Gram–Schmidt on the two.
fn hand_heavy_top(x: &[f64; 6]) -> [f64; 6] {
    const I: [f64; 3] = [2.0, 1.6, 1.0];
    const MGL: f64 = 1.0;
    let (m, g) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
    let w = [m[0] / I[0], m[1] / I[1], m[2] / I[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let mw = cross(m, w);
    let gz = cross(g, [0.0, 0.0, MGL]);
    let gw = cross(g, w);
    let dot = |a: &[f64; 6], b: &[f64; 6]| -> f64 { (0..6).map(|i| a[i] * b[i]).sum() };
    let gh = [w[0], w[1], w[2], 0.0, 0.0, MGL];
    let gk = [0.0, 0.0, 0.0, 2.0 * g[0], 2.0 * g[1], 2.0 * g[2]];
    let gc = [-g[0], -g[1], -g[2], -m[0], -m[1], -m[2]];
    let nh = dot(&gh, &gh);
    let q1: [f64; 6] = std::array::from_fn(|i| gh[i] / nh.sqrt());
    let a = dot(&q1, &gk);
    let r: [f64; 6] = std::array::from_fn(|i| gk[i] - a * q1[i]);
    let nr = dot(&r, &r).sqrt();
    let q2: [f64; 6] = std::array::from_fn(|i| r[i] / nr);
    let (c1, c2) = (dot(&q1, &gc), dot(&q2, &gc));
    let p: [f64; 6] = std::array::from_fn(|i| gc[i] - c1 * q1[i] - c2 * q2[i]);
    let free = [
        mw[0] + gz[0],
        mw[1] + gz[1],
        mw[2] + gz[2],
        gw[0],
        gw[1],
        gw[2],
    ];
    std::array::from_fn(|i| free[i] - nh * p[i])
}

/// The heavy top typed (the preset), stepped by the ℝⁿ block kernel.
fn typed_rn_ensemble(system: &PoissonSystem, xs: &mut [f64]) {
    let mut scratch = RnScratch::default();
    for block in xs.chunks_mut(casimir_core::expr::LANES * 6) {
        rk4_block_rn(system, block, DT, STEPS, &mut scratch);
    }
}

/// `H = x²/8 + y²/3 + z²/2 + sin(x)·exp(−y²)/10 + |z|/20`, `K = ½|x|²`,
/// `C = K`, gain 1, written by hand: `∇K × ∇H + (∇H·∇K)∇H − ‖∇H‖²∇K`.
fn hand_field(x: &Vector<3>) -> Vector<3> {
    let (s, c) = x[0].sin_cos();
    let e = (-x[1] * x[1]).exp();
    let gh = [
        x[0] / 4.0 + 0.1 * c * e,
        2.0 * x[1] / 3.0 - 0.2 * x[1] * s * e,
        x[2] + if x[2] < 0.0 { -0.05 } else { 0.05 },
    ];
    let gk = *x;
    let along = gh[0] * gk[0] + gh[1] * gk[1] + gh[2] * gk[2];
    let norm2 = gh[0] * gh[0] + gh[1] * gh[1] + gh[2] * gh[2];
    [
        gk[1] * gh[2] - gk[2] * gh[1] + gh[0] * along - norm2 * gk[0],
        gk[2] * gh[0] - gk[0] * gh[2] + gh[1] * along - norm2 * gk[1],
        gk[0] * gh[1] - gk[1] * gh[0] + gh[2] * along - norm2 * gk[2],
    ]
}

fn typed(hamiltonian: &str) -> CustomSystem {
    SystemSpec {
        hamiltonian: hamiltonian.into(),
        casimir: "(x^2 + y^2 + z^2)/2".into(),
        phi: "c".into(),
        parameters: vec![],
    }
    .compile(1.0)
    .expect("compiles")
}

fn main() {
    let body = RigidBody::new([4.0, 1.5, 1.0], Case::I, 1.0).expect("valid");
    let rigid_typed = typed("x^2/8 + y^2/3 + z^2/2");
    let functions = typed("x^2/8 + y^2/3 + z^2/2 + sin(x)*exp(-y^2)/10 + abs(z)/20");
    for x in starts().iter().step_by(997) {
        let (a, b) = (functions.eval(x), hand_field(x));
        for i in 0..3 {
            assert!(
                (a[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0),
                "the twin is not the typed field at {x:?}: {a:?} vs {b:?}"
            );
        }
    }
    let top = PoissonPreset::named("heavy-top").expect("preset");
    let top_typed = top.spec().compile(1.0).expect("compiles");
    let top_starts: Vec<[f64; 6]> = (0..N)
        .map(|i| {
            std::array::from_fn(|k| top.x0[k] + 0.1 * (i as f64 / N as f64) * (k as f64 - 2.5))
        })
        .collect();
    for x in top_starts.iter().step_by(997) {
        let (a, b) = (top_typed.field(x), hand_heavy_top(x));
        for i in 0..6 {
            assert!(
                (a[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0),
                "the twin is not the heavy top at {x:?}: {a:?} vs {b:?}"
            );
        }
    }
    let work = (N as f64) * f64::from(STEPS);
    let mut best = [f64::INFINITY; 9];
    for _ in 0..5 {
        let mut ens = Ensemble::benchmark(N);
        best[0] = best[0].min(seconds(|| ens.rk4(&body, DT, STEPS as usize, 1)));
        black_box(&ens);
        let mut xs = starts();
        best[1] = best[1].min(seconds(|| typed_ensemble(&rigid_typed, &mut xs)));
        black_box(&xs);
        let mut xs = starts();
        best[2] = best[2].min(seconds(|| typed_ensemble(&functions, &mut xs)));
        black_box(&xs);
        let mut xs = starts();
        best[3] = best[3].min(seconds(|| hand_ensemble(hand_field, &mut xs)));
        black_box(&xs);
        // Before blocks: the scalar field point by point in the same loop.
        let mut xs = starts();
        best[4] = best[4].min(seconds(|| hand_ensemble(|x| rigid_typed.eval(x), &mut xs)));
        black_box(&xs);
        let mut xs = starts();
        best[5] = best[5].min(seconds(|| hand_ensemble(|x| functions.eval(x), &mut xs)));
        black_box(&xs);
        let mut flat: Vec<f64> = top_starts.iter().flatten().copied().collect();
        best[6] = best[6].min(seconds(|| typed_rn_ensemble(&top_typed, &mut flat)));
        black_box(&flat);
        let mut xs = top_starts.clone();
        best[7] = best[7].min(seconds(|| hand_ensemble(hand_heavy_top, &mut xs)));
        black_box(&xs);
        // Today's scalar field allocates at every call: 1/64 of the starts.
        let mut xs = top_starts[..N / 64].to_vec();
        best[8] = best[8].min(
            64.0 * seconds(|| {
                hand_ensemble(
                    |x: &[f64; 6]| std::array::from_fn(|i| top_typed.field(x)[i]),
                    &mut xs,
                );
            }),
        );
        black_box(&xs);
    }
    let [a, b, c, c_hand, b_scalar, c_scalar, d, d_hand, d_scalar] = best.map(|t| work / t);
    println!("formula_ensemble_a_rigid_builtin_particle_steps_per_s {a:.4e}");
    println!("formula_ensemble_b_rigid_typed_particle_steps_per_s {b:.4e}");
    println!("formula_ensemble_c_functions_typed_particle_steps_per_s {c:.4e}");
    println!("formula_ensemble_c_functions_hand_particle_steps_per_s {c_hand:.4e}");
    println!("formula_ensemble_b_scalar_particle_steps_per_s {b_scalar:.4e}");
    println!("formula_ensemble_c_scalar_particle_steps_per_s {c_scalar:.4e}");
    println!("formula_ensemble_b_over_a {:.3}", b / a);
    println!("formula_ensemble_b_scalar_over_a {:.3}", b_scalar / a);
    println!(
        "formula_ensemble_c_scalar_over_hand {:.3}",
        c_scalar / c_hand
    );
    println!("formula_ensemble_c_over_hand {:.3}", c / c_hand);
    println!("formula_ensemble_d_heavy_top_typed_particle_steps_per_s {d:.4e}");
    println!("formula_ensemble_d_heavy_top_hand_particle_steps_per_s {d_hand:.4e}");
    println!("formula_ensemble_d_scalar_particle_steps_per_s {d_scalar:.4e}");
    println!("formula_ensemble_d_over_hand {:.3}", d / d_hand);
    println!(
        "formula_ensemble_d_scalar_over_hand {:.3}",
        d_scalar / d_hand
    );
}
