//! A cloud of particles on one energy level, advanced together: the CPU path
//! of the app's cloud, and the numbers the GPU path shares with it.
//!
//! **Seeding** ([`seed`]): either the fate map's Fibonacci lattice on the
//! level `H = h` ([`Seeding::Level`]), or a ball of radius `r·|x₀|` around
//! `x₀` filled by the R₃ low-discrepancy sequence (Roberts 2018) and pushed
//! radially onto the level, `x ← x·√(h/H(x))` ([`Seeding::Ball`]). Both are
//! deterministic, so a cloud and its screenshot are reproducible.
//!
//! **Stepping.** Every particle takes fixed RK4 steps of [`step_size`]
//! (a whole fraction of [`SAMPLE_DT`], about 1/20 of the fastest time scale
//! on the level: the rotation `|x|/I_min` plus the dissipation
//! `k·|φ′|·|ω|²`), through the core's vectorised [`Ensemble`] in f64. After
//! every sample (`SAMPLE_DT` of time) each particle that has not settled is
//! tested with the fate map's [`Settler`]; its first settled sample is its
//! `t_settle`, and its fate is kept from then on. H is quadratic and
//! homogeneous, so a particle can be put back on its level exactly by the
//! rescale `x ← x·√(h/H(x))`; the f64 path does so once per sample
//! (`tests/cloud.rs` shows the drift without it), the f32 GPU path after
//! every step.

use crate::base::vector::Vector;
use crate::ensembles::ensemble::Ensemble;
pub use crate::ensembles::fate::median;
use crate::ensembles::fate::{self, Fate, SAMPLE_DT, Settler};
use crate::systems::rigid_body::RigidBody;

/// How the particles are placed at `t = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Seeding {
    /// The Fibonacci lattice on the whole energy level (as `casimir fate`).
    Level,
    /// A ball of radius `radius·|x₀|` around `x₀`, pushed onto the level.
    Ball {
        /// The radius relative to `|x₀|`.
        radius: f64,
    },
}

/// `n` start points on the level of `x0` (module docs).
#[must_use]
pub fn seed(body: &RigidBody, x0: &Vector<3>, n: usize, seeding: Seeding) -> Vec<Vector<3>> {
    let h = body.energy(x0);
    match seeding {
        Seeding::Level => fate::lattice(body, h, n),
        Seeding::Ball { radius } => ball(x0, radius * crate::base::vector::norm(x0), n)
            .iter()
            .map(|p| onto_level(body, p, h).unwrap_or(*x0))
            .collect(),
    }
}

/// `n` points filling the ball of radius `r` around `x0` evenly: the R₃
/// low-discrepancy sequence (fractional parts of `i·(1/g, 1/g², 1/g³)`,
/// `g³ = g + 1`) mapped to the ball.
#[must_use]
pub fn ball(x0: &Vector<3>, r: f64, n: usize) -> Vec<Vector<3>> {
    let g = 1.220_744_084_605_759_5_f64;
    let alpha = [1.0 / g, 1.0 / (g * g), 1.0 / (g * g * g)];
    (0..n)
        .map(|i| {
            let u = alpha.map(|a| (0.5 + a * i as f64).fract());
            // Uniform in the ball: radius ∝ u₀^(1/3), direction from (u₁, u₂).
            let z = 2.0 * u[1] - 1.0;
            let s = (1.0 - z * z).max(0.0).sqrt();
            let phi = std::f64::consts::TAU * u[2];
            let rho = r * u[0].cbrt();
            [
                x0[0] + rho * s * phi.cos(),
                x0[1] + rho * s * phi.sin(),
                x0[2] + rho * z,
            ]
        })
        .collect()
}

/// `x` pushed radially onto `H = h` (`None` at the origin or for a bad value).
#[must_use]
pub fn onto_level(body: &RigidBody, x: &Vector<3>, h: f64) -> Option<Vector<3>> {
    let e = body.energy(x);
    let s = (h / e).sqrt();
    (e > 0.0 && s.is_finite()).then(|| x.map(|v| v * s))
}

/// The fixed RK4 step of a cloud on the level `h` (module docs): `SAMPLE_DT / m`
/// for the smallest whole `m` that makes it at most 1/20 of the fastest time
/// scale.
#[must_use]
pub fn step_size(body: &RigidBody, h: f64) -> f64 {
    SAMPLE_DT / steps_per_sample(body, h) as f64
}

/// Steps per [`SAMPLE_DT`] (see [`step_size`]), at least 1, at most 4096.
#[must_use]
pub fn steps_per_sample(body: &RigidBody, h: f64) -> u32 {
    let inertia = body.inertia();
    let i_min = inertia.iter().copied().fold(f64::INFINITY, f64::min);
    let i_max = body.major_moment();
    let x_max = (2.0 * i_max * h).sqrt();
    let w_max = (2.0 * h / i_min).sqrt();
    let (a, b) = body.case().phi_prime_coefficients(i_max);
    let phi_max = a.abs() + b.abs() * i_max * h;
    let rate = x_max / i_min + body.effective_gain().abs() * phi_max * w_max * w_max;
    let m = (20.0 * SAMPLE_DT * rate).ceil();
    if m.is_finite() {
        m.clamp(1.0, 4096.0) as u32
    } else {
        4096
    }
}

/// The counts of a cloud's fates and its settling times so far.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CloudStats {
    /// Particles.
    pub n: usize,
    /// Particles per [`Fate::code`] (index 0: not settled yet).
    pub counts: [usize; 8],
    /// The median `t_settle` of the settled particles.
    pub median_t_settle: Option<f64>,
}

impl CloudStats {
    /// The fraction of particles settled, 0–1.
    #[must_use]
    pub fn settled(&self) -> f64 {
        (self.n - self.counts[0]) as f64 / self.n.max(1) as f64
    }

    /// `(label, fraction)` for every fate that some particle has, in code order.
    #[must_use]
    pub fn fractions(&self) -> Vec<(String, f64)> {
        (1..8)
            .filter(|&c| self.counts[c] > 0)
            .map(|c| {
                (
                    Fate::from_code(c as u32).label(),
                    self.counts[c] as f64 / self.n.max(1) as f64,
                )
            })
            .collect()
    }
}

/// The CPU cloud: the particles in f64, their fates and settling times.
#[derive(Clone, Debug)]
pub struct CpuCloud {
    body: RigidBody,
    h: f64,
    steps_per_sample: u32,
    settler: Settler,
    /// The start points.
    pub starts: Vec<Vector<3>>,
    /// The particles now.
    pub ensemble: Ensemble,
    /// Each particle's fate so far.
    pub fate: Vec<Fate>,
    /// Each particle's settling time (−1 while unsettled).
    pub t_settle: Vec<f64>,
    /// Samples taken.
    samples: u64,
    /// Put the particles back on the level after every sample.
    pub rescale: bool,
}

impl CpuCloud {
    /// A cloud of `starts` (all on one level, that of the first) for `body`.
    #[must_use]
    pub fn new(body: &RigidBody, starts: Vec<Vector<3>>) -> Self {
        let h = starts.first().map_or(0.0, |x| body.energy(x));
        let settler = Settler::new(body, h);
        let mut fates = vec![Fate::Unsettled; starts.len()];
        let mut t_settle = vec![-1.0; starts.len()];
        if body.case().is_dissipative() {
            for (i, x) in starts.iter().enumerate() {
                if let Some(f) = settler.fate_of(x) {
                    fates[i] = f;
                    t_settle[i] = 0.0;
                }
            }
        }
        Self {
            body: *body,
            h,
            steps_per_sample: steps_per_sample(body, h),
            settler,
            ensemble: Ensemble::from_states(&starts),
            starts,
            fate: fates,
            t_settle,
            samples: 0,
            rescale: true,
        }
    }

    /// The cloud's time.
    #[must_use]
    pub fn t(&self) -> f64 {
        self.samples as f64 * SAMPLE_DT
    }

    /// The RK4 step.
    #[must_use]
    pub fn dt(&self) -> f64 {
        SAMPLE_DT / f64::from(self.steps_per_sample)
    }

    /// Particle-steps one sample costs.
    #[must_use]
    pub fn cost_per_sample(&self) -> u64 {
        self.ensemble.len() as u64 * u64::from(self.steps_per_sample)
    }

    /// Advances by `samples` samples of [`SAMPLE_DT`] on `threads` threads,
    /// testing every unsettled particle after each.
    pub fn advance(&mut self, samples: u64, threads: usize) {
        let dt = self.dt();
        let dissipative = self.body.case().is_dissipative();
        for _ in 0..samples {
            self.ensemble
                .rk4(&self.body, dt, self.steps_per_sample as usize, threads);
            self.samples += 1;
            let t = self.t();
            for i in 0..self.ensemble.len() {
                let mut x = self.ensemble.state(i);
                if self.rescale
                    && let Some(y) = onto_level(&self.body, &x, self.h)
                {
                    x = y;
                    self.ensemble.x1[i] = y[0];
                    self.ensemble.x2[i] = y[1];
                    self.ensemble.x3[i] = y[2];
                }
                if dissipative
                    && self.fate[i] == Fate::Unsettled
                    && let Some(f) = self.settler.fate_of(&x)
                {
                    self.fate[i] = f;
                    self.t_settle[i] = t;
                }
            }
        }
    }

    /// The largest `|H(x) − h|/h` over the particles.
    #[must_use]
    pub fn energy_drift(&self) -> f64 {
        (0..self.ensemble.len())
            .map(|i| (self.body.energy(&self.ensemble.state(i)) - self.h).abs() / self.h)
            .fold(0.0, f64::max)
    }

    /// Counts and median settling time.
    #[must_use]
    pub fn stats(&self) -> CloudStats {
        CloudStats::of(self.fate.iter().map(|f| f.code()), &self.t_settle)
    }
}

impl CloudStats {
    /// The counts of fate `codes` (one per particle, 0 unsettled, above 7
    /// counted as 7) and the median of the settling times that are set (≥ 0).
    #[must_use]
    pub fn of(codes: impl Iterator<Item = u32>, t_settle: &[f64]) -> Self {
        let mut counts = [0usize; 8];
        let mut n = 0;
        for code in codes {
            counts[(code as usize).min(7)] += 1;
            n += 1;
        }
        let mut times: Vec<f64> = t_settle.iter().copied().filter(|t| *t >= 0.0).collect();
        times.sort_by(f64::total_cmp);
        Self {
            n,
            counts,
            median_t_settle: median(&times),
        }
    }
}
