//! Many starts of a system on ℝⁿ stepped together: fixed-step RK4 over
//! blocks of [`LANES`] particles, the field of each block on the block
//! machine ([`PoissonSystem::field_block`]), the loops with the widest
//! vectors the CPU has (`ensembles/wide.rs`). What the formula benchmark's (d)
//! measures, and the kernel of the cloud on ℝⁿ ([`RnCloud`]).
//!
//! [`RnCloud`] is the typed cloud's rule on ℝⁿ: starts in the ball of radius
//! `r·|x₀|` around `x₀` (uniform in the radius's `n`-th power, directions
//! from a fixed pseudo-random sequence), each moved onto the level
//! `{H = h, Kⱼ = kⱼ}` by Newton's minimum-norm step
//! ([`crate::poisson_fate::onto_level`]; a start that does not get there is
//! dropped); [`SAMPLE_DT`] a sample in `m` RK4 steps, `m` making a step at
//! most 1/8 of the fastest rate `|ẋ|/|x − x*|` at the starts; after each
//! sample a particle within `10⁻³·max(|x_j|, |x₀|/10)` of the `j`-th target
//! (the level's asymptotically stable equilibria at rest) has settled there
//! (fate code `j + 1`, at most [`MAX_TARGETS`]). The list of critical points
//! a run starts with need not hold every copy of a stable point (the other
//! end of an axis, on another piece of the level): a particle that comes to
//! rest away from every target (it moved less than `10⁻⁷·(1 + |x|)` in a
//! sample) is handed once to Newton's method
//! ([`PoissonSystem::extend_critical`]), and where that finds a new
//! asymptotically stable point at rest it becomes the next target.

use std::sync::Arc;

use crate::base::expr::{LANES, Lanes};
use crate::base::linalg;
use crate::base::linalg::distance;
use crate::ensembles::cloud::CloudStats;
use crate::ensembles::custom_cloud::MAX_TARGETS;
use crate::ensembles::fate::SAMPLE_DT;
use crate::ensembles::poisson_fate::{PoissonFate, onto_level, settled_at};
use crate::ensembles::wide::wide_fn;
use crate::systems::poisson::equilibria::Critical;
use crate::systems::poisson::structure::points_in_cube;
use crate::systems::poisson::{FieldScratch, PoissonSystem};

const ZERO: Lanes = [0.0; LANES];

/// The fate code, in a state advanced elsewhere ([`RnCloud::adopt`]), of a
/// particle at rest away from every target (so at most `AT_REST − 1`
/// targets are told apart there).
pub const AT_REST: u32 = 7;

/// The block's states and stages, kept between calls.
#[derive(Clone, Debug, Default)]
pub struct RnScratch {
    field: FieldScratch,
    /// `x`, `y`, `k1`…`k4`: six blocks of `n` rows.
    rows: Vec<Lanes>,
}

wide_fn!(
    /// `steps` RK4 steps of `dt` for the particles of `block` (row-major,
    /// `n = system.dim()` numbers a particle, at most [`LANES`] particles;
    /// a short block's spare lanes repeat its last particle and are
    /// dropped). A particle whose next state is not finite stays where it
    /// was for the rest of the call.
    ///
    /// # Panics
    /// If `block.len()` is not a multiple of `n`, or holds more than
    /// [`LANES`] particles.
    pub fn rk4_block_rn(
        system: &PoissonSystem,
        block: &mut [f64],
        dt: f64,
        steps: u32,
        scratch: &mut RnScratch,
    ) => rk4_body
);

#[inline(always)]
fn rk4_body(
    system: &PoissonSystem,
    block: &mut [f64],
    dt: f64,
    steps: u32,
    scratch: &mut RnScratch,
) {
    let n = system.dim();
    assert!(
        block.len().is_multiple_of(n),
        "{} numbers are not particles of {n}",
        block.len()
    );
    let m = block.len() / n;
    assert!(m <= LANES, "{m} particles in a block of {LANES}");
    if m == 0 {
        return;
    }
    scratch.rows.resize(6 * n, ZERO);
    let (x, rest) = scratch.rows.split_at_mut(n);
    let (y, rest) = rest.split_at_mut(n);
    let (k1, rest) = rest.split_at_mut(n);
    let (k2, rest) = rest.split_at_mut(n);
    let (k3, k4) = rest.split_at_mut(n);
    for (i, row) in x.iter_mut().enumerate() {
        *row = std::array::from_fn(|l| block[l.min(m - 1) * n + i]);
    }
    let field = &mut scratch.field;
    let mut moving: [bool; LANES] = std::array::from_fn(|l| l < m);
    let half = 0.5 * dt;
    let sixth = dt / 6.0;
    let stage = |y: &mut [Lanes], x: &[Lanes], k: &[Lanes], h: f64| {
        for ((yi, xi), ki) in y.iter_mut().zip(x).zip(k) {
            for l in 0..LANES {
                yi[l] = xi[l] + h * ki[l];
            }
        }
    };
    for _ in 0..steps {
        if !moving.contains(&true) {
            break;
        }
        system.field_block(x, field, k1);
        stage(y, x, k1, half);
        system.field_block(y, field, k2);
        stage(y, x, k2, half);
        system.field_block(y, field, k3);
        stage(y, x, k3, dt);
        system.field_block(y, field, k4);
        for i in 0..n {
            for l in 0..LANES {
                y[i][l] = x[i][l] + sixth * (k1[i][l] + 2.0 * (k2[i][l] + k3[i][l]) + k4[i][l]);
            }
        }
        let mut ok = moving;
        for row in y.iter() {
            for l in 0..LANES {
                ok[l] &= row[l].is_finite();
            }
        }
        for (xi, yi) in x.iter_mut().zip(y.iter()) {
            for l in 0..LANES {
                xi[l] = if ok[l] { yi[l] } else { xi[l] };
            }
        }
        moving = ok;
    }
    for l in 0..m {
        for i in 0..n {
            block[l * n + i] = x[i][l];
        }
    }
}

fn norm(v: &[f64]) -> f64 {
    linalg::dot(v, v).sqrt()
}

/// The particles of a cloud on ℝⁿ (module docs).
#[derive(Clone, Debug)]
pub struct RnCloud {
    system: Arc<PoissonSystem>,
    x0: Vec<f64>,
    /// The critical points known, the run's list first (targets are
    /// numbered by their place here).
    critical: Vec<Critical>,
    /// Each target's place in `critical`.
    target_at: Vec<usize>,
    targets: Vec<Vec<f64>>,
    tolerance: Vec<f64>,
    view: f64,
    /// Each particle's state at the last sample, and whether it was handed
    /// to Newton's method at rest.
    previous: Vec<f64>,
    tried: Vec<bool>,
    steps_per_sample: u32,
    /// The start points, `dim` numbers each.
    pub starts: Vec<f64>,
    /// The particles now, `dim` numbers each.
    pub x: Vec<f64>,
    /// Each particle's fate code: 0 unsettled, `j + 1` settled on target `j`.
    pub fate: Vec<u32>,
    /// Each particle's settling time (−1 while unsettled).
    pub t_settle: Vec<f64>,
    samples: u64,
    scratch: RnScratch,
}

impl RnCloud {
    /// Up to `n` particles in the ball of radius `radius·|x₀|` around `x0` on
    /// its level, heading for the asymptotically stable points at rest of
    /// `critical` (the run's list; module docs).
    #[must_use]
    pub fn new(
        system: Arc<PoissonSystem>,
        x0: &[f64],
        radius: f64,
        n: usize,
        critical: &[Critical],
    ) -> Self {
        let dim = system.dim();
        let h = system.energy(x0);
        let k = system.kept_values(x0);
        let reach = radius * norm(x0).max(1e-3);
        let starts: Vec<f64> = points_in_cube(dim, n, 0x0c10_0d5e_ed00)
            .iter()
            .enumerate()
            .filter_map(|(i, u)| {
                let length = norm(u);
                if length == 0.0 || x0.len() != dim {
                    return None;
                }
                let rho = reach * ((i as f64 + 0.5) / n as f64).powf(1.0 / dim as f64);
                let x: Vec<f64> = x0
                    .iter()
                    .zip(u)
                    .map(|(c, ui)| c + rho * ui / length)
                    .collect();
                onto_level(&system, &x, h, &k)
            })
            .flatten()
            .collect();
        Self::of_starts(system, x0, starts, critical)
    }

    /// A cloud of the given `starts` (`dim` numbers each, on the level of
    /// `x0`), heading for the asymptotically stable points at rest of
    /// `critical` (`casimir fate --device gpu` on ℝⁿ: a slice's cells).
    #[must_use]
    pub fn of_starts(
        system: Arc<PoissonSystem>,
        x0: &[f64],
        starts: Vec<f64>,
        critical: &[Critical],
    ) -> Self {
        let dim = system.dim();
        let target_at: Vec<usize> = (0..critical.len())
            .filter(|&i| critical[i].is_attractor())
            .take(MAX_TARGETS)
            .collect();
        let targets: Vec<Vec<f64>> = target_at.iter().map(|&i| critical[i].x.clone()).collect();
        let view = norm(x0).max(1e-3);
        let tolerance = targets
            .iter()
            .map(|t| 1e-3 * norm(t).max(0.1 * view))
            .collect();
        let rate = starts
            .chunks(dim.max(1))
            .step_by((starts.len() / dim.max(1) / 64).max(1))
            .map(|x| {
                let near = targets
                    .iter()
                    .map(|t| distance(x, t))
                    .fold(norm(x), f64::min)
                    .max(1e-3 * view);
                norm(&system.field(x)) / near
            })
            .filter(|r| r.is_finite())
            .fold(0.0, f64::max);
        let count = starts.len() / dim.max(1);
        let mut cloud = Self {
            steps_per_sample: ((8.0 * SAMPLE_DT * rate).ceil() as u32).clamp(1, 4096),
            system,
            x0: x0.to_vec(),
            critical: critical.to_vec(),
            target_at,
            targets,
            tolerance,
            view,
            previous: starts.clone(),
            tried: vec![false; count],
            x: starts.clone(),
            fate: vec![0; count],
            t_settle: vec![-1.0; count],
            starts,
            samples: 0,
            scratch: RnScratch::default(),
        };
        cloud.settle(0.0);
        cloud
    }

    /// The coordinates per particle.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.system.dim()
    }

    /// Particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.fate.len()
    }

    /// Whether there are none (no start reached the level).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.fate.is_empty()
    }

    /// Particle `i` now.
    #[must_use]
    pub fn particle(&self, i: usize) -> &[f64] {
        let n = self.dim();
        &self.x[i * n..(i + 1) * n]
    }

    /// The targets, in fate-code order (code `j + 1` is `targets()[j]`).
    #[must_use]
    pub fn targets(&self) -> &[Vec<f64>] {
        &self.targets
    }

    /// Each target's label, `eq<k>` with `k` its 1-based place in the list
    /// of critical points (the run's, then those found at rest), as
    /// `casimir fate` numbers them.
    #[must_use]
    pub fn target_labels(&self) -> Vec<String> {
        self.target_at
            .iter()
            .map(|i| format!("eq{}", i + 1))
            .collect()
    }

    /// RK4 steps per sample.
    #[must_use]
    pub fn steps_per_sample(&self) -> u32 {
        self.steps_per_sample
    }

    /// Particle-steps one sample costs.
    #[must_use]
    pub fn cost_per_sample(&self) -> u64 {
        self.len() as u64 * u64::from(self.steps_per_sample)
    }

    /// The cloud's time.
    #[must_use]
    pub fn t(&self) -> f64 {
        self.samples as f64 * SAMPLE_DT
    }

    fn settle(&mut self, t: f64) {
        if self.system.gain == 0.0 {
            return;
        }
        let n = self.dim();
        for i in 0..self.fate.len() {
            if self.fate[i] != 0 {
                continue;
            }
            let x = &self.x[i * n..(i + 1) * n];
            let near = |targets: &[Vec<f64>], tolerance: &[f64]| {
                (0..targets.len()).find(|&j| distance(x, &targets[j]) <= tolerance[j])
            };
            let mut found = near(&self.targets, &self.tolerance);
            let at_rest = t > 0.0
                && distance(x, &self.previous[i * n..(i + 1) * n]) <= 1e-7 * (1.0 + norm(x));
            if found.is_none() && at_rest && !self.tried[i] && self.targets.len() < MAX_TARGETS {
                self.tried[i] = true;
                let listed = self.critical.len();
                self.system
                    .extend_critical(&mut self.critical, &self.x0, &[x.to_vec()]);
                for k in listed..self.critical.len() {
                    if self.critical[k].is_attractor() && self.targets.len() < MAX_TARGETS {
                        let p = self.critical[k].x.clone();
                        self.tolerance.push(1e-3 * norm(&p).max(0.1 * self.view));
                        self.targets.push(p);
                        self.target_at.push(k);
                    }
                }
                found = near(&self.targets, &self.tolerance);
            }
            if let Some(j) = found {
                self.fate[i] = j as u32 + 1;
                self.t_settle[i] = t;
            }
        }
        self.previous.clone_from(&self.x);
    }

    /// Advances by `samples` samples of [`SAMPLE_DT`], the particles in
    /// blocks of [`LANES`] ([`rk4_block_rn`]).
    pub fn advance(&mut self, samples: u64) {
        let n = self.dim();
        let dt = SAMPLE_DT / f64::from(self.steps_per_sample);
        for _ in 0..samples {
            for block in self.x.chunks_mut(LANES * n) {
                rk4_block_rn(
                    &self.system,
                    block,
                    dt,
                    self.steps_per_sample,
                    &mut self.scratch,
                );
            }
            self.samples += 1;
            self.settle(self.t());
        }
    }

    /// Each target's tolerance: a particle within it of the target has
    /// settled there.
    #[must_use]
    pub fn tolerances(&self) -> &[f64] {
        &self.tolerance
    }

    /// The critical points known (the list the cloud was made with, then
    /// any found at rest); a target `j` is `critical()[target_index(j)]`.
    #[must_use]
    pub fn critical(&self) -> &[Critical] {
        &self.critical
    }

    /// Takes over a state advanced elsewhere to `samples` samples (the GPU's,
    /// in f32): the particles (`dim` numbers each), each one's fate code
    /// (0 unsettled, `j + 1` settled on target `j`, [`AT_REST`] at rest away
    /// from every target) and settling time. A particle at rest is named as
    /// [`crate::poisson_fate::poisson_fates`] names a start at rest: the
    /// critical point it lies within 10⁻³ of, or the family (an undecided
    /// point) whose `C` it has; those at no listed point are handed to
    /// Newton's method together ([`PoissonSystem::extend_critical`]) first.
    /// The point becomes a target if it is not one (up to [`MAX_TARGETS`]),
    /// and the particle settles there at the time it came to rest; a
    /// particle at rest at no critical point stays unsettled.
    pub fn adopt(&mut self, x: Vec<f64>, codes: &[u32], t_settle: &[f64], samples: u64) {
        let n = self.dim();
        self.x = x;
        self.samples = samples;
        let resting: Vec<Vec<f64>> = (0..self.fate.len())
            .filter(|&i| codes.get(i) == Some(&AT_REST))
            .map(|i| self.x[i * n..(i + 1) * n].to_vec())
            .collect();
        let unlisted: Vec<Vec<f64>> = resting
            .iter()
            .filter(|x| settled_at(&self.critical, x, self.system.casimir(x)).is_none())
            .cloned()
            .collect();
        self.system
            .extend_critical(&mut self.critical, &self.x0, &unlisted);
        for i in 0..self.fate.len() {
            let code = codes.get(i).copied().unwrap_or(0);
            let t = t_settle.get(i).copied().unwrap_or(-1.0);
            self.tried[i] = code == AT_REST;
            (self.fate[i], self.t_settle[i]) = if code == AT_REST {
                let x = self.x[i * n..(i + 1) * n].to_vec();
                match settled_at(&self.critical, &x, self.system.casimir(&x))
                    .and_then(|k| self.target_of(k))
                {
                    Some(j) => (j as u32 + 1, t),
                    None => (0, -1.0),
                }
            } else if code as usize <= self.targets.len() && code > 0 {
                (code, t)
            } else {
                (0, -1.0)
            };
        }
        self.previous.clone_from(&self.x);
    }

    /// The target at critical point `k`, made one if it is not (while
    /// there is room).
    fn target_of(&mut self, k: usize) -> Option<usize> {
        if let Some(j) = self.target_at.iter().position(|&t| t == k) {
            return Some(j);
        }
        if self.targets.len() >= MAX_TARGETS {
            return None;
        }
        let p = self.critical.get(k)?.x.clone();
        self.tolerance.push(1e-3 * norm(&p).max(0.1 * self.view));
        self.targets.push(p);
        self.target_at.push(k);
        Some(self.targets.len() - 1)
    }

    /// Every particle as a [`PoissonFate`]: its start, where it is now, the
    /// index in [`RnCloud::critical`] of the point it settled on, and when.
    #[must_use]
    pub fn fates(&self) -> Vec<PoissonFate> {
        let n = self.dim();
        (0..self.fate.len())
            .map(|i| {
                let code = self.fate[i] as usize;
                PoissonFate {
                    start: self.starts[i * n..(i + 1) * n].to_vec(),
                    end: self.x[i * n..(i + 1) * n].to_vec(),
                    fate: code.checked_sub(1).map(|j| self.target_at[j]),
                    t_settle: (code > 0).then_some(self.t_settle[i]),
                }
            })
            .collect()
    }

    /// Counts per fate code and the median settling time.
    #[must_use]
    pub fn stats(&self) -> CloudStats {
        CloudStats::of(self.fate.iter().copied(), &self.t_settle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensembles::poisson_fate::poisson_fates;
    use crate::systems::poisson::presets::PoissonPreset;

    /// The rotor's cloud: every start on its level (`H` and any kept
    /// Casimir as at x0), and each particle settles on the end of the middle axis that
    /// DOP853 takes the same start to (`poisson_fates`), within its
    /// tolerance of it.
    #[test]
    fn the_rotor_s_cloud_settles_where_each_start_s_own_run_does() {
        let p = PoissonPreset::named("rotor").expect("preset");
        let system = Arc::new(p.spec().compile(1.0).expect("compiles"));
        let mut critical = system.critical_points(p.x0, &[]);
        let mut cloud = RnCloud::new(Arc::clone(&system), p.x0, 1.0, 40, &critical);
        assert_eq!(
            cloud.targets().len(),
            1,
            "the run's list: the middle axis's end near x0"
        );
        assert_eq!(cloud.len(), 40);
        let (h, k) = (system.energy(p.x0), system.kept_values(p.x0));
        for i in 0..cloud.len() {
            let x = cloud.particle(i);
            assert!((system.energy(x) - h).abs() <= 1e-12 * (1.0 + h.abs()));
            for (a, b) in system.kept_values(x).iter().zip(&k) {
                assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()));
            }
        }
        cloud.advance(800);
        let stats = cloud.stats();
        assert_eq!(stats.counts[0], 0, "all settled by t = 200: {stats:?}");
        assert!(
            stats.counts[1] > 0 && stats.counts[2] > 0,
            "a ball of radius |x0| reaches both ends: {stats:?}"
        );
        let targets = cloud.targets().to_vec();
        assert!(
            distance(
                &targets[0],
                &targets[1].iter().map(|v| -v).collect::<Vec<_>>()
            ) < 1e-9
        );
        assert_eq!(
            cloud.target_labels()[1],
            format!("eq{}", critical.len() + 1)
        );
        let starts: Vec<Vec<f64>> = cloud.starts.chunks(3).map(<[f64]>::to_vec).collect();
        let runs = poisson_fates(&system, p.x0, &starts, &mut critical, 400.0, 1);
        for (i, run) in runs.iter().enumerate() {
            let j = cloud.fate[i] as usize - 1;
            let at = &critical[run.fate.expect("settles")].x;
            assert!(
                distance(at, &targets[j]) < 1e-6,
                "start {i}: {at:?} vs {:?}",
                targets[j]
            );
            assert!(distance(cloud.particle(i), &targets[j]) <= cloud.tolerance[j]);
        }
    }

    /// A state advanced elsewhere (as the GPU hands it back): the particles
    /// on a target keep their codes, those at rest elsewhere are named by
    /// Newton's method (the other end of the rotor's middle axis, which the
    /// run's list lacks), and a "resting" particle far from any stable point
    /// stays unsettled.
    #[test]
    fn an_adopted_state_names_its_resting_particles() {
        let p = PoissonPreset::named("rotor").expect("preset");
        let system = Arc::new(p.spec().compile(1.0).expect("compiles"));
        let critical = system.critical_points(p.x0, &[]);
        let mut cpu = RnCloud::new(Arc::clone(&system), p.x0, 1.0, 40, &critical);
        cpu.advance(800);
        assert!(cpu.fate.iter().all(|&f| f > 0) && cpu.targets().len() == 2);
        let mut other = RnCloud::new(Arc::clone(&system), p.x0, 1.0, 40, &critical);
        assert_eq!(other.targets().len(), 1, "the run's list: one end");
        let codes: Vec<u32> = cpu
            .fate
            .iter()
            .map(|&f| if f == 1 { 1 } else { AT_REST })
            .collect();
        assert!(codes.contains(&AT_REST) && codes.contains(&1));
        other.adopt(cpu.x.clone(), &codes, &cpu.t_settle, 800);
        assert_eq!(other.fate, cpu.fate);
        assert_eq!(other.t_settle, cpu.t_settle);
        assert!((other.t() - 200.0).abs() < 1e-9);
        let (a, b) = (other.fates(), cpu.fates());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.fate, y.fate);
            assert_eq!(x.end, y.end);
        }
        // At rest, said the other engine, but at the starts: nowhere near.
        let mut third = RnCloud::new(Arc::clone(&system), p.x0, 1.0, 40, &critical);
        let starts = third.starts.clone();
        third.adopt(starts, &[AT_REST; 40], &[0.0; 40], 1);
        assert!(third.fate.iter().all(|&f| f == 0), "{:?}", third.fate);
        assert!(
            third
                .fates()
                .iter()
                .all(|f| f.fate.is_none() && f.t_settle.is_none())
        );
    }

    #[test]
    fn the_heavy_top_s_block_follows_each_start_s_own_rk4() {
        let p = PoissonPreset::named("heavy-top").expect("preset");
        let system = p.spec().compile(1.0).expect("compiles");
        let n = system.dim();
        // 5 particles: a short block.
        let starts: Vec<Vec<f64>> = (0..5)
            .map(|j| p.x0.iter().map(|v| v + 0.02 * f64::from(j)).collect())
            .collect();
        let mut block: Vec<f64> = starts.iter().flatten().copied().collect();
        let (dt, steps) = (0.01, 200);
        rk4_block_rn(&system, &mut block, dt, steps, &mut RnScratch::default());
        for (j, start) in starts.iter().enumerate() {
            let mut x = start.clone();
            for _ in 0..steps {
                let k1 = system.field(&x);
                let at = |k: &[f64], h: f64| -> Vec<f64> {
                    x.iter().zip(k).map(|(a, b)| a + h * b).collect()
                };
                let k2 = system.field(&at(&k1, 0.5 * dt));
                let k3 = system.field(&at(&k2, 0.5 * dt));
                let k4 = system.field(&at(&k3, dt));
                x = (0..n)
                    .map(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]))
                    .collect();
            }
            for i in 0..n {
                let got = block[j * n + i];
                assert!(
                    (got - x[i]).abs() <= 1e-12 * x[i].abs().max(1.0),
                    "start {j}, x{i}: {got} vs {}",
                    x[i]
                );
            }
            // It moved: H and |Γ|² kept, C lower.
            let end = &block[j * n..(j + 1) * n];
            assert!((system.energy(end) - system.energy(start)).abs() < 1e-6);
            assert!(system.casimir(end) < system.casimir(start));
        }
    }
}
