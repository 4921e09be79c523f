//! The cloud of a system on ℝⁿ in the app: the core's [`RnCloud`] (RK4 over
//! blocks of the formulas, in f64 on the CPU), drawn in three of its
//! coordinates.
//!
//! Its particles have `n` coordinates; a view of a run on ℝⁿ shows three
//! ([`crate::scene::poisson::Triple`]), so [`Cloud::draw_rn_into`] names
//! them before each draw and the sprites are the particles' coordinates
//! there, in the view's scale. The renderer draws one cloud a frame: it goes
//! into the view of the structure's first triple. Where the device computes,
//! the cloud runs on the GPU: the system's formulas and field compiled to
//! WGSL ([`RnKernel`], the first view's coordinates drawn), f32 RK4 with the CPU
//! cloud's schedule and targets; a particle at rest away from every listed
//! point counts as "at rest elsewhere" (the CPU path names such points as it
//! finds them). A system the kernel does not take runs on the CPU and
//! [`Cloud::gpu_refused`] says why; the CPU path is capped to this machine's
//! speed as the typed cloud is (a probe of 64 particles timed).
//! The targets are the level's asymptotically stable critical points at
//! rest, the run's list first, then any the cloud finds at rest
//! ([`RnCloud`]); labels `eq<k>` number them as `casimir fate` does.

use std::sync::Arc;

use casimir_core::cloud::CloudStats;
use casimir_core::custom_cloud::CustomCloud;
use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::rn_ensemble::{AT_REST, RnCloud};

use super::{
    CPU_SAMPLE_BUDGET_S, Cloud, CloudPath, CloudRequest, DeviceChoice, NEXT_ID, check_size,
};
use crate::render::cloud::{CloudSeed, start_color};
use crate::render::kernels::AdvanceKernel;
use crate::render::rn_kernel::RnKernel;

/// What the frame loop asks of a cloud of formulas on the CPU (typed on
/// ℝ³ or on ℝⁿ), so that both advance and draw on one path.
pub(super) trait FormulaCloud {
    fn cost_per_sample(&self) -> u64;
    fn len(&self) -> usize;
    fn advance(&mut self, samples: u64);
    fn stats(&self) -> CloudStats;
    fn t(&self) -> f64;
    /// The particles as sprites: three coordinates (`coords` on ℝⁿ) and the
    /// fate code.
    fn particles(&self, coords: [Option<usize>; 3]) -> Vec<[f32; 4]>;
    /// Labels that change as the cloud runs (the targets it found), if any.
    fn labels(&self) -> Option<Vec<String>>;
    /// Whether its particles have more coordinates than a view shows.
    fn on_rn(&self) -> bool;
}

macro_rules! forward {
    ($t:ty) => {
        fn cost_per_sample(&self) -> u64 {
            <$t>::cost_per_sample(self)
        }
        fn advance(&mut self, samples: u64) {
            <$t>::advance(self, samples);
        }
        fn stats(&self) -> CloudStats {
            <$t>::stats(self)
        }
        fn t(&self) -> f64 {
            <$t>::t(self)
        }
    };
}

impl FormulaCloud for CustomCloud {
    forward!(CustomCloud);
    fn len(&self) -> usize {
        self.x.len()
    }
    fn particles(&self, _: [Option<usize>; 3]) -> Vec<[f32; 4]> {
        self.x
            .iter()
            .zip(&self.fate)
            .map(|(x, &f)| [x[0] as f32, x[1] as f32, x[2] as f32, f as f32])
            .collect()
    }
    fn labels(&self) -> Option<Vec<String>> {
        None
    }
    fn on_rn(&self) -> bool {
        false
    }
}

impl FormulaCloud for RnCloud {
    forward!(RnCloud);
    fn len(&self) -> usize {
        RnCloud::len(self)
    }
    fn particles(&self, coords: [Option<usize>; 3]) -> Vec<[f32; 4]> {
        let at = |x: &[f64], c: Option<usize>| c.and_then(|i| x.get(i)).map_or(0.0, |v| *v as f32);
        (0..self.len())
            .map(|i| {
                let x = self.particle(i);
                let c = coords;
                [at(x, c[0]), at(x, c[1]), at(x, c[2]), self.fate[i] as f32]
            })
            .collect()
    }
    fn labels(&self) -> Option<Vec<String>> {
        Some(self.target_labels())
    }
    fn on_rn(&self) -> bool {
        true
    }
}

impl Cloud {
    /// A cloud of the system on ℝⁿ `system` around `x0`, heading for the
    /// stable critical points of `critical` (module docs): on the GPU where
    /// `gpu` (the adapter computes), the request allows and the formulas
    /// compile to WGSL (drawn in the coordinates `shown`), else on the CPU,
    /// where `interactive` caps N to this machine's speed.
    ///
    /// # Errors
    /// `n` above [`super::MAX_CLOUD`].
    pub fn rn(
        system: &Arc<PoissonSystem>,
        x0: &[f64],
        critical: &[Critical],
        request: CloudRequest,
        (gpu, shown): (bool, [Option<usize>; 3]),
        interactive: bool,
    ) -> Result<Self, String> {
        check_size(request.n)?;
        let radius = super::formula_seed_radius(request.seeding);
        let make = |n: usize| RnCloud::new(Arc::clone(system), x0, radius, n, critical);
        let wants_gpu = gpu && request.device == DeviceChoice::Auto;
        let mut n = request.n;
        let (mut seconds_per_step, mut capped_from) = (0.0, None);
        if interactive && n > 0 && !wants_gpu {
            (seconds_per_step, capped_from, n) = super::cap_formula(make, n);
        }
        let cloud = make(n);
        let (kernel, gpu_refused) = if wants_gpu {
            match RnKernel::new(system, x0, &cloud, shown) {
                Ok(kernel) => (Some(Arc::new(kernel)), None),
                Err(why) => (None, Some(format!("{why}: the cloud runs on the CPU"))),
            }
        } else {
            (None, None)
        };
        // Refused the GPU: the CPU path, capped as it always is.
        let cloud = if gpu_refused.is_some() && interactive && n > 0 {
            (seconds_per_step, capped_from, n) = super::cap_formula(make, n);
            make(n)
        } else {
            cloud
        };
        let path = if kernel.is_some() {
            CloudPath::Gpu
        } else {
            CloudPath::Cpu
        };
        let project =
            |x: &[f64]| -> [f64; 3] { shown.map(|i| i.and_then(|i| x.get(i)).map_or(0.0, |v| *v)) };
        let starts: Vec<[f64; 3]> = cloud
            .starts
            .chunks(cloud.dim().max(1))
            .map(project)
            .collect();
        let seed = CloudSeed {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            particles: starts
                .iter()
                .zip(&cloud.fate)
                .map(|(x, &f)| [x[0] as f32, x[1] as f32, x[2] as f32, f as f32])
                .collect(),
            colors: Arc::new(starts.iter().map(start_color).collect()),
            // Not integrated: the kernel, or the CPU, runs the system on ℝⁿ.
            body: casimir_core::RigidBody::paper(),
            h: system.energy(x0),
            rescale: true,
            kernel: kernel.map(|k| -> Arc<dyn AdvanceKernel> { k }),
        };
        let stats = cloud.stats();
        let mut labels = cloud.target_labels();
        if path == CloudPath::Gpu {
            // Code AT_REST: at rest away from every listed point (the CPU
            // cloud names such points as it finds them; the GPU's cannot).
            labels.resize(AT_REST as usize - 1, String::new());
            labels.push("at rest elsewhere".to_owned());
        }
        let (lo, hi) = starts
            .iter()
            .map(|x| 0.5 * casimir_core::vector::norm_squared(x))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        Ok(Self {
            request,
            path,
            capped_from,
            history: vec![[0.0, stats.settled()]],
            stats,
            stats_t: 0.0,
            seed: Arc::new(seed),
            cpu: None,
            formula: (path == CloudPath::Cpu).then(|| Box::new(cloud) as Box<dyn FormulaCloud>),
            coords: shown,
            labels: Some(labels),
            gpu_refused,
            threads: 1,
            samples: 0,
            pending: 0,
            frames_since_read: 0,
            seconds_per_step,
            frame_budget_s: CPU_SAMPLE_BUDGET_S,
            interactive,
            c_range: [lo as f32, hi.max(lo + 1e-12) as f32],
        })
    }

    /// Puts a cloud on ℝⁿ into `view`, drawn in the coordinates `coords`
    /// (the view's triple; `None`: the axis is 0) at `scale` view units a
    /// unit, at `ppp` pixels a point. No effect for other clouds (they go
    /// into the momentum view).
    pub fn draw_rn_into(
        &mut self,
        view: &mut crate::render::View3d,
        coords: [Option<usize>; 3],
        scale: f32,
        ppp: f32,
    ) {
        if !self.is_rn() {
            return;
        }
        if self.path == CloudPath::Gpu && coords != self.coords {
            // The kernel writes the coordinates it was made with: a cloud
            // made for another view is not drawn in this one.
            return;
        }
        self.coords = coords;
        let size_px = super::sprite_size(self.len()) * ppp;
        view.cloud = Some(self.draw(scale, size_px));
    }

    /// Whether this is a cloud on ℝⁿ.
    #[must_use]
    pub fn is_rn(&self) -> bool {
        self.formula.as_ref().is_some_and(|c| c.on_rn())
            || self
                .seed
                .kernel
                .as_ref()
                .is_some_and(|k| k.states().is_some())
    }
}
