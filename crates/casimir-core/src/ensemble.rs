//! Many independent rigid-body trajectories advanced with RK4, vectorised.
//!
//! Layout: structure of arrays (`x₁`, `x₂`, `x₃` each contiguous). The work is
//! cut into chunks of [`LANES`] particles; a chunk is loaded into registers,
//! advanced through *all* requested steps, and stored back, so memory traffic is
//! two passes over the arrays however many steps are taken. Inside a chunk the
//! scalar RK4 step is written once and applied lane by lane in a loop of fixed
//! length, which LLVM turns into SIMD. On x86-64 a second copy of the kernel is
//! compiled with AVX2 + FMA (using `mul_add`) and chosen at run time when the
//! CPU has them; everywhere else (and on wasm32) the portable copy runs.
//! Chunks are shared among threads with `std::thread::scope`.

use crate::rigid_body::RigidBody;

/// Particles per chunk (two AVX2 registers of `f64`).
pub const LANES: usize = 8;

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

    /// State of particle `i`.
    #[must_use]
    pub fn state(&self, i: usize) -> [f64; 3] {
        [self.x1[i], self.x2[i], self.x3[i]]
    }

    /// Advances every particle by `steps` RK4 steps of size `dt`, on `threads`
    /// threads (1 = the calling thread only).
    pub fn rk4(&mut self, body: &RigidBody, dt: f64, steps: usize, threads: usize) {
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
            advance_slices(&params, dt, steps, &mut self.x1, &mut self.x2, &mut self.x3);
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
                scope.spawn(move || advance_slices(&params, dt, steps, x1, x2, x3));
            }
        });
    }
}

fn advance_slices(
    p: &Params,
    dt: f64,
    steps: usize,
    x1: &mut [f64],
    x2: &mut [f64],
    x3: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe { advance_avx2(p, dt, steps, x1, x2, x3) };
            return;
        }
    }
    advance_generic::<false>(p, dt, steps, x1, x2, x3);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn advance_avx2(p: &Params, dt: f64, steps: usize, x1: &mut [f64], x2: &mut [f64], x3: &mut [f64]) {
    advance_generic::<true>(p, dt, steps, x1, x2, x3);
}

#[inline(always)]
fn advance_generic<const FMA: bool>(
    p: &Params,
    dt: f64,
    steps: usize,
    x1: &mut [f64],
    x2: &mut [f64],
    x3: &mut [f64],
) {
    let n = x1.len();
    let full = n / LANES * LANES;
    let mut start = 0;
    while start < full {
        let mut a = [0.0; LANES];
        let mut b = [0.0; LANES];
        let mut c = [0.0; LANES];
        a.copy_from_slice(&x1[start..start + LANES]);
        b.copy_from_slice(&x2[start..start + LANES]);
        c.copy_from_slice(&x3[start..start + LANES]);
        for _ in 0..steps {
            for l in 0..LANES {
                let s = rk4_step::<FMA>(p, dt, [a[l], b[l], c[l]]);
                a[l] = s[0];
                b[l] = s[1];
                c[l] = s[2];
            }
        }
        x1[start..start + LANES].copy_from_slice(&a);
        x2[start..start + LANES].copy_from_slice(&b);
        x3[start..start + LANES].copy_from_slice(&c);
        start += LANES;
    }
    for i in full..n {
        let mut s = [x1[i], x2[i], x3[i]];
        for _ in 0..steps {
            s = rk4_step::<FMA>(p, dt, s);
        }
        x1[i] = s[0];
        x2[i] = s[1];
        x3[i] = s[2];
    }
}

#[inline(always)]
fn fma<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// `ẋ = x × ω + k·φ′(C₀)·(ω(ω·x) − |ω|²x)`, branch-free.
#[inline(always)]
fn rhs<const FMA: bool>(p: &Params, x: [f64; 3]) -> [f64; 3] {
    let w = [x[0] * p.inv[0], x[1] * p.inv[1], x[2] * p.inv[2]];
    let wx = fma::<FMA>(w[0], x[0], fma::<FMA>(w[1], x[1], w[2] * x[2]));
    let ww = fma::<FMA>(w[0], w[0], fma::<FMA>(w[1], w[1], w[2] * w[2]));
    let c0 = 0.5 * fma::<FMA>(x[0], x[0], fma::<FMA>(x[1], x[1], x[2] * x[2]));
    let g = fma::<FMA>(p.kb, c0, p.ka);
    let gwx = g * wx;
    let gww = g * ww;
    [
        fma::<FMA>(x[1], w[2], -x[2] * w[1]) + fma::<FMA>(gwx, w[0], -gww * x[0]),
        fma::<FMA>(x[2], w[0], -x[0] * w[2]) + fma::<FMA>(gwx, w[1], -gww * x[1]),
        fma::<FMA>(x[0], w[1], -x[1] * w[0]) + fma::<FMA>(gwx, w[2], -gww * x[2]),
    ]
}

#[inline(always)]
fn rk4_step<const FMA: bool>(p: &Params, dt: f64, x: [f64; 3]) -> [f64; 3] {
    let half = 0.5 * dt;
    let k1 = rhs::<FMA>(p, x);
    let k2 = rhs::<FMA>(p, std::array::from_fn(|i| fma::<FMA>(half, k1[i], x[i])));
    let k3 = rhs::<FMA>(p, std::array::from_fn(|i| fma::<FMA>(half, k2[i], x[i])));
    let k4 = rhs::<FMA>(p, std::array::from_fn(|i| fma::<FMA>(dt, k3[i], x[i])));
    let sixth = dt / 6.0;
    std::array::from_fn(|i| fma::<FMA>(sixth, k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i], x[i]))
}
