//! Many independent rigid-body trajectories advanced with RK4, vectorised.
//!
//! Layout: structure of arrays (`x₁`, `x₂`, `x₃` each contiguous). The work is
//! cut into blocks of [`BLOCK`] particles that stay in L1 through *all*
//! requested steps, so memory traffic is two passes over the arrays however many
//! steps are taken; each step sweeps a block in chunks of [`LANES`] particles
//! (loaded into registers, stepped, stored back), and consecutive chunks are
//! independent work the CPU overlaps. Inside a chunk the scalar RK4 step is
//! written once and applied lane by lane in a loop of fixed length, stage by
//! stage (all lanes' `k₁`, then all lanes' `x + h/2·k₁`, …), which LLVM turns
//! into SIMD; the field is `c + g·(c × ω)` with `c = x × ω` (18 operations a
//! lane, see `rhs_block`). On x86-64 the kernel is also compiled for
//! AVX-512F + FMA and for AVX2 + FMA (using `mul_add`), and the best the CPU
//! has is chosen at run time; everywhere else (and on wasm32) the portable copy
//! runs. The ensemble does not check for non-finite values (it is a throughput
//! kernel); [`Ensemble::count_non_finite`] tells afterwards.
//! Chunks are shared among threads with `std::thread::scope`.

use crate::systems::rigid_body::RigidBody;

/// Particles per chunk (four AVX-512 registers of `f64` a component). Measured
/// with `bench_figures`, blocked as below: 8 lanes 2.1×10⁸ particle-steps/s,
/// 16 lanes 3.2×10⁸, 32 lanes 3.3×10⁸, 64 lanes 3.2×10⁸.
pub const LANES: usize = 32;

/// The constants of the right-hand side, copied into registers.
#[derive(Clone, Copy, Debug)]
struct Params {
    inv: [f64; 3],
    /// `k·a` and `k·b` with `φ′(C₀) = a + b·C₀`.
    ka: f64,
    kb: f64,
}

/// An ensemble of rigid-body momenta, structure-of-arrays.
#[derive(Clone, Debug, Default)]
pub struct Ensemble {
    /// First components.
    pub x1: Vec<f64>,
    /// Second components.
    pub x2: Vec<f64>,
    /// Third components.
    pub x3: Vec<f64>,
}

impl Ensemble {
    /// An ensemble from a list of states.
    #[must_use]
    pub fn from_states(states: &[[f64; 3]]) -> Self {
        Self {
            x1: states.iter().map(|s| s[0]).collect(),
            x2: states.iter().map(|s| s[1]).collect(),
            x3: states.iter().map(|s| s[2]).collect(),
        }
    }

    /// `n` particles spread along a short segment through the paper's `x₀`:
    /// the benchmark's workload (the bench and the `bench_figures` example
    /// share it).
    #[must_use]
    pub fn benchmark(n: usize) -> Self {
        let states: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let s = i as f64 / n as f64;
                [-0.1 + 0.01 * s, 0.2 - 0.02 * s, 0.175 + 0.01 * s]
            })
            .collect();
        Self::from_states(&states)
    }

    /// Number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.x1.len()
    }

    /// Whether there are no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.x1.is_empty()
    }

    /// How many particles have a non-finite component.
    #[must_use]
    pub fn count_non_finite(&self) -> usize {
        (0..self.len())
            .filter(|&i| !self.state(i).iter().all(|v| v.is_finite()))
            .count()
    }

    /// State of particle `i`.
    #[must_use]
    pub fn state(&self, i: usize) -> [f64; 3] {
        [self.x1[i], self.x2[i], self.x3[i]]
    }

    /// Advances every particle by `steps` RK4 steps of size `dt`, on `threads`
    /// threads (1 = the calling thread only), with the fastest kernel this CPU
    /// runs ([`Kernel::best`]).
    pub fn rk4(&mut self, body: &RigidBody, dt: f64, steps: usize, threads: usize) {
        self.rk4_with(Kernel::best(), body, dt, steps, threads);
    }

    /// [`Ensemble::rk4`] with a chosen kernel; one this CPU cannot run falls
    /// back to [`Kernel::Portable`].
    pub fn rk4_with(
        &mut self,
        kernel: Kernel,
        body: &RigidBody,
        dt: f64,
        steps: usize,
        threads: usize,
    ) {
        let kernel = if Kernel::available().contains(&kernel) {
            kernel
        } else {
            Kernel::Portable
        };
        let (a, b) = body.case().phi_prime_coefficients(body.major_moment());
        let k = body.effective_gain();
        let inertia = body.inertia();
        let params = Params {
            inv: inertia.map(|i| 1.0 / i),
            ka: k * a,
            kb: k * b,
        };
        let n = self.len();
        let threads = threads.clamp(1, n.div_ceil(LANES).max(1));
        if threads == 1 {
            advance_slices(
                kernel,
                &params,
                dt,
                steps,
                &mut self.x1,
                &mut self.x2,
                &mut self.x3,
            );
            return;
        }
        let per_thread = n.div_ceil(threads).div_ceil(LANES) * LANES;
        std::thread::scope(|scope| {
            let parts = self
                .x1
                .chunks_mut(per_thread)
                .zip(self.x2.chunks_mut(per_thread))
                .zip(self.x3.chunks_mut(per_thread));
            for ((x1, x2), x3) in parts {
                scope.spawn(move || advance_slices(kernel, &params, dt, steps, x1, x2, x3));
            }
        });
    }
}

/// The ensemble's RK4 kernels: the same arithmetic, compiled for different
/// instruction sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// Plain Rust, no FMA: runs everywhere (wasm32 included).
    Portable,
    /// AVX2 + FMA (x86-64).
    Avx2,
    /// AVX-512F + FMA (x86-64).
    Avx512,
}

impl Kernel {
    /// The kernels this CPU can run, slowest first.
    #[must_use]
    pub fn available() -> Vec<Self> {
        #[allow(unused_mut, reason = "only x86-64 adds kernels")]
        let mut kernels = vec![Self::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                kernels.push(Self::Avx2);
            }
            if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma") {
                kernels.push(Self::Avx512);
            }
        }
        kernels
    }

    /// The fastest kernel this CPU can run.
    #[must_use]
    pub fn best() -> Self {
        Self::available().last().copied().unwrap_or(Self::Portable)
    }
}

fn advance_slices(
    kernel: Kernel,
    p: &Params,
    dt: f64,
    steps: usize,
    x1: &mut [f64],
    x2: &mut [f64],
    x3: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    match kernel {
        Kernel::Avx512 => {
            // SAFETY: `rk4_with` only passes kernels in `Kernel::available()`,
            // which checked that the CPU supports AVX-512F and FMA.
            #[allow(unsafe_code, reason = "a target-feature call, checked at run time")]
            unsafe {
                advance_avx512(p, dt, steps, x1, x2, x3);
            }
            return;
        }
        Kernel::Avx2 => {
            // SAFETY: as above, for AVX2 and FMA.
            #[allow(unsafe_code, reason = "a target-feature call, checked at run time")]
            unsafe {
                advance_avx2(p, dt, steps, x1, x2, x3);
            }
            return;
        }
        Kernel::Portable => {}
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = kernel;
    advance_case::<false>(p, dt, steps, x1, x2, x3);
}

/// Picks the kernel without the `C₀` term when `φ′` is constant (Cases I, II, free).
#[inline(always)]
fn advance_case<const FMA: bool>(
    p: &Params,
    dt: f64,
    steps: usize,
    x1: &mut [f64],
    x2: &mut [f64],
    x3: &mut [f64],
) {
    if p.kb == 0.0 {
        advance_generic::<FMA, false>(p, dt, steps, x1, x2, x3);
    } else {
        advance_generic::<FMA, true>(p, dt, steps, x1, x2, x3);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn advance_avx512(
    p: &Params,
    dt: f64,
    steps: usize,
    x1: &mut [f64],
    x2: &mut [f64],
    x3: &mut [f64],
) {
    advance_case::<true>(p, dt, steps, x1, x2, x3);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn advance_avx2(p: &Params, dt: f64, steps: usize, x1: &mut [f64], x2: &mut [f64], x3: &mut [f64]) {
    advance_case::<true>(p, dt, steps, x1, x2, x3);
}

/// Three components of `LANES` particles.
type Block = [[f64; LANES]; 3];

/// Particles advanced together through all the steps: 256 of each component
/// (6 KiB) stay in L1 while every step sweeps them [`LANES`] at a time, so
/// consecutive chunks are independent work the CPU overlaps (one chunk's step
/// depends on its previous step only).
pub const BLOCK: usize = 256;

#[inline(always)]
fn advance_generic<const FMA: bool, const QUARTIC: bool>(
    p: &Params,
    dt: f64,
    steps: usize,
    x1: &mut [f64],
    x2: &mut [f64],
    x3: &mut [f64],
) {
    let n = x1.len();
    // The whole chunks, a block at a time, in place.
    let whole = n / LANES * LANES;
    let mut start = 0;
    while start < whole {
        let end = (start + BLOCK).min(whole);
        for _ in 0..steps {
            let mut chunk = start;
            while chunk < end {
                let range = chunk..chunk + LANES;
                let mut x: Block = [[0.0; LANES]; 3];
                x[0].copy_from_slice(&x1[range.clone()]);
                x[1].copy_from_slice(&x2[range.clone()]);
                x[2].copy_from_slice(&x3[range.clone()]);
                rk4_block::<FMA, QUARTIC>(p, dt, &mut x);
                x1[range.clone()].copy_from_slice(&x[0]);
                x2[range.clone()].copy_from_slice(&x[1]);
                x3[range].copy_from_slice(&x[2]);
                chunk += LANES;
            }
        }
        start = end;
    }
    // The last, partial chunk: its spare lanes hold zeros, a state the field
    // maps to zero.
    let len = n - whole;
    if len > 0 {
        let range = whole..n;
        let mut x: Block = [[0.0; LANES]; 3];
        x[0][..len].copy_from_slice(&x1[range.clone()]);
        x[1][..len].copy_from_slice(&x2[range.clone()]);
        x[2][..len].copy_from_slice(&x3[range.clone()]);
        for _ in 0..steps {
            rk4_block::<FMA, QUARTIC>(p, dt, &mut x);
        }
        x1[range.clone()].copy_from_slice(&x[0][..len]);
        x2[range.clone()].copy_from_slice(&x[1][..len]);
        x3[range].copy_from_slice(&x[2][..len]);
    }
}

#[inline(always)]
fn fma<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// `ẋ = x × ω + k·φ′(C₀)·(ω(ω·x) − |ω|²x)` for every lane; each statement is a
/// loop over lanes with no branches, which LLVM vectorises.
///
/// Written as `c + g·(c × ω)` with `c = x × ω` and `g = k·φ′(C₀)`: since
/// `ω × (ω × x) = ω(ω·x) − |ω|²x`, the torque is `g·ω × (ω × x) = g·(c × ω)`.
/// Two cross products and three FMAs: 18 operations a lane where the dot
/// products of the direct form took 26 (the C baseline's Case I, with `g = 1`
/// folded in, takes 21).
#[inline(always)]
fn rhs_block<const FMA: bool, const QUARTIC: bool>(p: &Params, x: &Block, out: &mut Block) {
    for l in 0..LANES {
        let (a, b, c) = (x[0][l], x[1][l], x[2][l]);
        let w0 = a * p.inv[0];
        let w1 = b * p.inv[1];
        let w2 = c * p.inv[2];
        // c = x × ω
        let c0 = fma::<FMA>(b, w2, -(c * w1));
        let c1 = fma::<FMA>(c, w0, -(a * w2));
        let c2 = fma::<FMA>(a, w1, -(b * w0));
        // d = c × ω
        let d0 = fma::<FMA>(c1, w2, -(c2 * w1));
        let d1 = fma::<FMA>(c2, w0, -(c0 * w2));
        let d2 = fma::<FMA>(c0, w1, -(c1 * w0));
        let g = if QUARTIC {
            let casimir = 0.5 * fma::<FMA>(a, a, fma::<FMA>(b, b, c * c));
            fma::<FMA>(p.kb, casimir, p.ka)
        } else {
            p.ka
        };
        out[0][l] = fma::<FMA>(g, d0, c0);
        out[1][l] = fma::<FMA>(g, d1, c1);
        out[2][l] = fma::<FMA>(g, d2, c2);
    }
}

/// `out = x + h·k` for every lane and component.
#[inline(always)]
fn axpy_block<const FMA: bool>(x: &Block, h: f64, k: &Block, out: &mut Block) {
    for d in 0..3 {
        for l in 0..LANES {
            out[d][l] = fma::<FMA>(h, k[d][l], x[d][l]);
        }
    }
}

#[inline(always)]
fn rk4_block<const FMA: bool, const QUARTIC: bool>(p: &Params, dt: f64, x: &mut Block) {
    let half = 0.5 * dt;
    let sixth = dt / 6.0;
    let mut k1 = [[0.0; LANES]; 3];
    let mut k2 = [[0.0; LANES]; 3];
    let mut k3 = [[0.0; LANES]; 3];
    let mut k4 = [[0.0; LANES]; 3];
    let mut y = [[0.0; LANES]; 3];
    rhs_block::<FMA, QUARTIC>(p, x, &mut k1);
    axpy_block::<FMA>(x, half, &k1, &mut y);
    rhs_block::<FMA, QUARTIC>(p, &y, &mut k2);
    axpy_block::<FMA>(x, half, &k2, &mut y);
    rhs_block::<FMA, QUARTIC>(p, &y, &mut k3);
    axpy_block::<FMA>(x, dt, &k3, &mut y);
    rhs_block::<FMA, QUARTIC>(p, &y, &mut k4);
    for d in 0..3 {
        for l in 0..LANES {
            let sum = k1[d][l] + 2.0 * (k2[d][l] + k3[d][l]) + k4[d][l];
            x[d][l] = fma::<FMA>(sixth, sum, x[d][l]);
        }
    }
}
