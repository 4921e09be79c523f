//! A cloud of particles for a custom system ([`crate::systems::custom`]), in f64 on
//! the CPU.
//!
//! The particles start in a ball of radius `r·|x₀|` around `x₀`, each pushed
//! onto the level `H = h` by Newton's method along `∇H` (a custom `H` is not
//! homogeneous, so the rigid body's radial push does not apply); a level can
//! be unbounded, so "the whole level" is seeded as a ball of radius 0.5. They
//! advance with fixed-step RK4, [`SAMPLE_DT`] per sample in `m` steps, where
//! `m` makes a step at most 1/8 of the fastest rate `|ẋ|/|x − x*|` seen at the
//! starts. After each sample an unsettled particle is tested against the
//! asymptotically stable equilibria of the level (Theorem 3.4): it has
//! settled on the `j`-th when `|x − x_j| ≤ 10⁻³·max(|x_j|, R/10)` (fate code
//! `j + 1`, at most [`MAX_TARGETS`]). A particle whose state stops being
//! finite is frozen where it was.

use std::sync::Arc;

use crate::base::expr::BlockScratch;
use crate::base::vector::{Vector, norm, sub};
use crate::dissipation::system::VectorField;
use crate::ensembles::cloud::{CloudStats, ball};
use crate::ensembles::fate::SAMPLE_DT;
use crate::ensembles::wide::wide_fn;
use crate::systems::custom::{CustomSystem, FIELD_LANES as LANES, FieldLanes as Lanes};

/// The most distinct targets a cloud tells apart (fate codes 1…7).
pub const MAX_TARGETS: usize = 7;

/// `x` moved onto `H = h` by Newton's method along `∇H`; `None` if it does
/// not get there in 30 iterations.
#[must_use]
pub fn onto_custom_level(system: &CustomSystem, x: &Vector<3>, h: f64) -> Option<Vector<3>> {
    let mut x = *x;
    let tol = 1e-13 * h.abs().max(1e-300);
    for _ in 0..30 {
        let jet = system.hamiltonian_jet(&x);
        let miss = jet.v - h;
        if miss.abs() <= tol {
            return Some(x);
        }
        let g2 = jet.g.iter().map(|g| g * g).sum::<f64>();
        if g2 == 0.0 || !g2.is_finite() {
            return None;
        }
        x = std::array::from_fn(|i| x[i] - miss * jet.g[i] / g2);
    }
    let miss = system.energy(&x) - h;
    (miss.abs() <= 1e-9 * h.abs().max(1e-300)).then_some(x)
}

/// How close a state must come to the equilibrium `x` of a level shown in
/// the cube `|xᵢ| ≤ view` to have settled there: `10⁻³·max(|x|, view/10)`
/// (the fate map, the CPU cloud and the GPU kernel all take it).
#[must_use]
pub fn settle_tolerance(x: &Vector<3>, view: f64) -> f64 {
    1e-3 * norm(x).max(0.1 * view)
}

/// RK4 steps per [`SAMPLE_DT`] for `starts` heading for `targets` (module
/// docs): a step is at most 1/8 of the fastest rate `|ẋ|/|x − x*|` among (a
/// sample of) the starts, `x*` the nearest target (or the origin), at least
/// `10⁻³·view` away. The CPU cloud and the GPU kernel of a typed system
/// both take it.
#[must_use]
pub fn steps_per_sample(
    system: &CustomSystem,
    starts: &[Vector<3>],
    targets: &[Vector<3>],
    view: f64,
) -> u32 {
    let rate = starts
        .iter()
        .step_by((starts.len() / 64).max(1))
        .map(|x| {
            let speed = norm(&system.eval(x));
            let near = targets
                .iter()
                .map(|t| norm(&sub(x, t)))
                .fold(norm(x), f64::min)
                .max(1e-3 * view);
            speed / near
        })
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max);
    ((8.0 * SAMPLE_DT * rate).ceil() as u32).clamp(1, 4096)
}

/// The particles of a custom system's cloud.
#[derive(Clone, Debug)]
pub struct CustomCloud {
    system: Arc<CustomSystem>,
    targets: Vec<Vector<3>>,
    tolerance: Vec<f64>,
    steps_per_sample: u32,
    /// The start points.
    pub starts: Vec<Vector<3>>,
    /// The particles now.
    pub x: Vec<Vector<3>>,
    /// Each particle's fate code: 0 unsettled, `j + 1` settled on target `j`.
    pub fate: Vec<u32>,
    /// Each particle's settling time (−1 while unsettled).
    pub t_settle: Vec<f64>,
    samples: u64,
}

impl CustomCloud {
    /// `n` particles in the ball of radius `radius·|x₀|` around `x0` on the
    /// level of `x0`, heading for `targets` (the level's asymptotically stable
    /// equilibria); `view` is the half side of the view box.
    #[must_use]
    pub fn new(
        system: Arc<CustomSystem>,
        x0: &Vector<3>,
        radius: f64,
        n: usize,
        targets: &[Vector<3>],
        view: f64,
    ) -> Self {
        let h = system.energy(x0);
        let starts: Vec<Vector<3>> = ball(x0, radius * norm(x0), n)
            .iter()
            .map(|p| onto_custom_level(&system, p, h).unwrap_or(*x0))
            .collect();
        let targets: Vec<Vector<3>> = targets.iter().take(MAX_TARGETS).copied().collect();
        let tolerance = targets.iter().map(|t| settle_tolerance(t, view)).collect();
        let steps_per_sample = steps_per_sample(&system, &starts, &targets, view);
        let mut cloud = Self {
            system,
            targets,
            tolerance,
            steps_per_sample,
            x: starts.clone(),
            fate: vec![0; starts.len()],
            t_settle: vec![-1.0; starts.len()],
            starts,
            samples: 0,
        };
        for i in 0..cloud.x.len() {
            cloud.settle(i, 0.0);
        }
        cloud
    }

    fn settle(&mut self, i: usize, t: f64) {
        if self.fate[i] != 0 || self.system.gain == 0.0 {
            return;
        }
        let x = self.x[i];
        if let Some(j) =
            (0..self.targets.len()).find(|&j| norm(&sub(&x, &self.targets[j])) <= self.tolerance[j])
        {
            self.fate[i] = j as u32 + 1;
            self.t_settle[i] = t;
        }
    }

    /// The cloud's time.
    #[must_use]
    pub fn t(&self) -> f64 {
        self.samples as f64 * SAMPLE_DT
    }

    /// RK4 steps per sample.
    #[must_use]
    pub fn steps_per_sample(&self) -> u32 {
        self.steps_per_sample
    }

    /// Each target's settle tolerance, in the order of [`CustomCloud::targets`].
    #[must_use]
    pub fn tolerances(&self) -> &[f64] {
        &self.tolerance
    }

    /// Particle-steps one sample costs.
    #[must_use]
    pub fn cost_per_sample(&self) -> u64 {
        self.x.len() as u64 * u64::from(self.steps_per_sample)
    }

    /// The targets, in fate-code order (code `j + 1` is `targets()[j]`).
    #[must_use]
    pub fn targets(&self) -> &[Vector<3>] {
        &self.targets
    }

    /// Advances by `samples` samples of [`SAMPLE_DT`]: the particles in
    /// blocks of [`LANES`], each block's field on the block machine
    /// ([`CustomSystem::eval_block`]), every particle bit for bit what its
    /// own RK4 steps would give.
    pub fn advance(&mut self, samples: u64) {
        let dt = SAMPLE_DT / f64::from(self.steps_per_sample);
        let system = Arc::clone(&self.system);
        let mut scratch = BlockScratch::default();
        for _ in 0..samples {
            for block in self.x.chunks_mut(LANES) {
                rk4_block(&system, block, dt, self.steps_per_sample, &mut scratch);
            }
            self.samples += 1;
            let t = self.t();
            for i in 0..self.x.len() {
                self.settle(i, t);
            }
        }
    }

    /// Counts per fate code and the median settling time.
    #[must_use]
    pub fn stats(&self) -> CloudStats {
        CloudStats::of(self.fate.iter().copied(), &self.t_settle)
    }
}

wide_fn!(
    /// `steps` RK4 steps of `dt` for the particles of `block` (at most
    /// [`LANES`]; a short block's spare lanes repeat its last particle and
    /// are dropped). A particle whose next state is not finite stays where
    /// it was for the rest of the call, as [`CustomCloud::advance`]
    /// documents. The loops run with the widest vectors the CPU has
    /// (`ensembles/wide.rs`), which round as the scalar field does.
    pub fn rk4_block(
        system: &CustomSystem,
        block: &mut [Vector<3>],
        dt: f64,
        steps: u32,
        scratch: &mut BlockScratch,
    ) => rk4_block_body
);

#[inline(always)]
fn rk4_block_body(
    system: &CustomSystem,
    block: &mut [Vector<3>],
    dt: f64,
    steps: u32,
    scratch: &mut BlockScratch,
) {
    let m = block.len();
    if m == 0 {
        return;
    }
    let mut x: [Lanes; 3] =
        std::array::from_fn(|i| std::array::from_fn(|l| block[l.min(m - 1)][i]));
    // 1 where a lane moves, 0 where it stopped: a float, so that the test
    // below is one vector loop (with a `bool` a lane, it stayed scalar and
    // took a quarter of the rigid body typed's time).
    let mut moving: Lanes = std::array::from_fn(|l| if l < m { 1.0 } else { 0.0 });
    let zero = [[0.0; LANES]; 3];
    let (mut k1, mut k2, mut k3, mut k4, mut y) = (zero, zero, zero, zero, zero);
    let half = 0.5 * dt;
    for _ in 0..steps {
        if !moving.contains(&1.0) {
            break;
        }
        system.eval_block(&x, scratch, &mut k1);
        for i in 0..3 {
            for l in 0..LANES {
                y[i][l] = x[i][l] + half * k1[i][l];
            }
        }
        system.eval_block(&y, scratch, &mut k2);
        for i in 0..3 {
            for l in 0..LANES {
                y[i][l] = x[i][l] + half * k2[i][l];
            }
        }
        system.eval_block(&y, scratch, &mut k3);
        for i in 0..3 {
            for l in 0..LANES {
                y[i][l] = x[i][l] + dt * k3[i][l];
            }
        }
        system.eval_block(&y, scratch, &mut k4);
        let sixth = dt / 6.0;
        for i in 0..3 {
            for l in 0..LANES {
                y[i][l] = x[i][l] + sixth * (k1[i][l] + 2.0 * (k2[i][l] + k3[i][l]) + k4[i][l]);
            }
        }
        // Branch-free, so that it vectorises: a lane moves on while its
        // next state is finite (`0·v` is 0 for a finite `v`, NaN for the
        // rest).
        for l in 0..LANES {
            let finite = 0.0 * y[0][l] + 0.0 * y[1][l] + 0.0 * y[2][l] == 0.0;
            moving[l] = if (moving[l] == 1.0) & finite {
                1.0
            } else {
                0.0
            };
        }
        for i in 0..3 {
            for l in 0..LANES {
                x[i][l] = if moving[l] == 1.0 { y[i][l] } else { x[i][l] };
            }
        }
    }
    for (l, p) in block.iter_mut().enumerate() {
        *p = [x[0][l], x[1][l], x[2][l]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::custom::{Preset, Stability, view_radius};

    fn cloud_of(key: &str, n: usize) -> CustomCloud {
        let p = Preset::named(key).expect("preset");
        let system = Arc::new(p.spec().compile(1.0).expect("compiles"));
        let h = system.energy(&p.x0);
        let view = view_radius(&p.x0);
        let targets: Vec<_> = system
            .equilibria(h, view)
            .iter()
            .filter(|e| e.stability == Stability::Asymptotic)
            .map(|e| e.x)
            .collect();
        CustomCloud::new(system, &p.x0, 0.3, n, &targets, view)
    }

    #[test]
    fn starts_are_on_the_level_and_the_cloud_settles_on_the_stable_equilibria() {
        let mut cloud = cloud_of("lotka-volterra", 200);
        let h = cloud.system.energy(&cloud.starts[0]);
        for x in &cloud.starts {
            assert!((cloud.system.energy(x) - h).abs() <= 1e-12 * h, "{x:?}");
        }
        assert_eq!(cloud.targets().len(), 1);
        assert_eq!(cloud.stats().settled(), 0.0);
        cloud.advance(400);
        let stats = cloud.stats();
        assert!(stats.settled() > 0.99, "{stats:?}");
        assert!(stats.median_t_settle.is_some_and(|t| t > 0.0));
        // Every particle is on (1, 1, 1) within the tolerance.
        for x in &cloud.x {
            assert!(norm(&sub(x, &[1.0; 3])) < 2e-3, "{x:?}");
        }
    }

    #[test]
    fn the_rigid_body_as_formulas_splits_between_the_two_minor_ends() {
        let mut cloud = cloud_of("rigid-body", 300);
        assert_eq!(cloud.targets().len(), 2, "±minor axis");
        cloud.advance(2000);
        let s = cloud.stats();
        assert!(s.settled() > 0.95, "{s:?}");
        // A ball around x₀ = (−0.1, 0.2, 0.175): most go to +x₃, as x₀ does,
        // and the part of the ball across the separatrix to −x₃.
        let plus = cloud
            .targets()
            .iter()
            .position(|t| t[2] > 0.0)
            .expect("+x3");
        let minus = 1 - plus;
        eprintln!("counts {:?}, +x3 is target {plus}", s.counts);
        assert!(s.counts[plus + 1] > s.counts[minus + 1], "{s:?}");
        assert!(s.counts[minus + 1] > 0, "nothing goes to −x₃: {s:?}");
        // Each settled particle is where its fate says.
        for (x, &f) in cloud.x.iter().zip(&cloud.fate) {
            if f > 0 {
                let target = cloud.targets()[f as usize - 1];
                assert!(norm(&sub(x, &target)) < 2e-3, "{x:?} is not at {target:?}");
            }
        }
    }

    /// One particle's RK4 steps as the cloud took them before blocks: the
    /// reference the blocked cloud must equal bit for bit.
    fn scalar_rk4(system: &CustomSystem, x: &mut Vector<3>, dt: f64, steps: u32) {
        let f = |x: &Vector<3>| system.eval(x);
        for _ in 0..steps {
            let k1 = f(x);
            let k2 = f(&std::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]));
            let k3 = f(&std::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]));
            let k4 = f(&std::array::from_fn(|i| x[i] + dt * k3[i]));
            let next: Vector<3> =
                std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
            if !next.iter().all(|v| v.is_finite()) {
                break;
            }
            *x = next;
        }
    }

    #[test]
    fn the_blocked_cloud_is_every_particle_s_own_rk4_bit_for_bit() {
        use crate::systems::custom::{PRESETS, SystemSpec};
        let functions = SystemSpec {
            hamiltonian: "x^2/8 + sin(y)^2/3 + abs(z)^3/2".into(),
            casimir: "(x^2 + y^2 + z^2)/2".into(),
            phi: "c + c^2/4".into(),
            parameters: vec![],
        };
        let mut systems: Vec<(String, SystemSpec, Vector<3>)> = PRESETS
            .iter()
            .map(|p| (p.key.to_owned(), p.spec(), p.x0))
            .collect();
        systems.push(("functions".into(), functions, [0.4, -0.3, 0.6]));
        // 37 particles: two whole blocks and a short one.
        for (name, spec, x0) in systems {
            let system = Arc::new(spec.compile(1.0).expect("compiles"));
            let mut cloud =
                CustomCloud::new(Arc::clone(&system), &x0, 0.3, 37, &[], view_radius(&x0));
            let dt = SAMPLE_DT / f64::from(cloud.steps_per_sample());
            let mut want = cloud.x.clone();
            cloud.advance(3);
            for x in &mut want {
                for _ in 0..3 {
                    scalar_rk4(&system, x, dt, cloud.steps_per_sample());
                }
            }
            for (got, want) in cloud.x.iter().zip(&want) {
                assert!(
                    got.iter()
                        .zip(want)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{name}: blocked {got:?}, scalar {want:?}"
                );
            }
        }
        // A state that blows up stops where it was, in a block as alone:
        // everywhere at once (`∇H` is infinite at the start), and in `z`
        // alone (free, `ż = −2x·e^(x²)` ≈ −1.0·10³⁰⁸ is finite, RK4's
        // `2(k₂ + k₃)` is not).
        for (h, k, start, gain) in [
            ("exp(exp(x^2))", "y", [2.5, 0.1, 0.2], 1.0),
            ("exp(x^2)", "y", [26.556, 0.1, 0.2], 0.0),
        ] {
            let blow = SystemSpec {
                hamiltonian: h.into(),
                casimir: k.into(),
                phi: "c".into(),
                parameters: vec![],
            }
            .compile(gain)
            .expect("compiles");
            let mut block = vec![start, [0.1, 0.2, 0.3]];
            let mut want = block.clone();
            rk4_block(&blow, &mut block, 0.1, 5, &mut BlockScratch::default());
            for x in &mut want {
                scalar_rk4(&blow, x, 0.1, 5);
            }
            assert_eq!(block, want, "H = {h}, K = {k}");
            assert!(
                block.iter().flatten().all(|v| v.is_finite()),
                "H = {h}, K = {k}"
            );
        }
    }

    #[test]
    fn newton_reaches_the_level_or_says_it_cannot() {
        let p = Preset::named("maxwell-bloch").expect("preset");
        let system = p.spec().compile(1.0).expect("compiles");
        let y = onto_custom_level(&system, &[0.3, 0.2, 0.1], 0.7).expect("reaches");
        assert!((system.energy(&y) - 0.7).abs() < 1e-12);
        // H = x²/2 + z has ∇H ≠ 0 everywhere; xyz = −1 from the positive octant
        // cannot be reached along ∇H without crossing a coordinate plane in one step.
        let lv = Preset::named("lotka-volterra")
            .expect("preset")
            .spec()
            .compile(1.0)
            .expect("ok");
        assert!(
            onto_custom_level(&lv, &[0.0, 0.0, 0.0], 1.0).is_none(),
            "∇H = 0 at the origin"
        );
    }
}
