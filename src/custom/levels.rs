//! A custom system's picture, computed a slice per frame: its equilibria on
//! the energy level and the meshes of the level surfaces `H = h` and
//! `K = K(x(t))`.
//!
//! [`LevelJob::step`] spends at most a given budget per call. It first runs
//! Newton's method from the seeds of [`casimir_core::custom::seeds`], a few per
//! call, and classifies what it finds (Theorem 3.4). Then it samples `H − h` on
//! a [`GRID`]³ grid of the view box a slab of `z` at a time and extracts the
//! surface with Naive Surface Nets (the `fast-surface-nets` crate), with
//! normals from the formula's exact gradient. The grid is the view box, so a
//! surface that leaves the box is clipped at its faces. Once the equilibria
//! are known, Theorem 3.4's certified neighbourhoods are computed once
//! ([`certify`]) for the panel's lines and the view's outlines. `K` decreases along the
//! run, so its surface is extracted again whenever `K(x(t))` has moved by more
//! than [`RELEVEL`] of the range `K` takes on the grid: visibly, and never
//! every frame.

use std::sync::Arc;

use casimir_core::custom::{CustomSystem, Equilibrium, seeds, view_radius};
use fast_surface_nets::ndshape::{RuntimeShape, Shape};
use fast_surface_nets::{SurfaceNetsBuffer, surface_nets};
use web_time::Instant;

use crate::live::run::Run;
use crate::render::geometry::Vertex;

/// Grid points per side of the view box.
pub const GRID: u32 = 40;
/// A new `K` surface once `K` has moved by this fraction of its range on the grid.
pub const RELEVEL: f64 = 0.02;
/// The budget of one frame's share of the work, in seconds.
pub const FRAME_BUDGET_S: f64 = 0.004;

/// One extracted level surface, in momentum units.
#[derive(Clone, Debug)]
pub struct LevelMesh {
    /// Identifies this mesh (a new one gets a new id).
    pub id: u64,
    /// The level it was extracted at.
    pub level: f64,
    /// The range of the function on the grid (for [`RELEVEL`]).
    pub range: f64,
    /// Vertices: positions and unit normals.
    pub vertices: Arc<Vec<Vertex>>,
    /// Triangles.
    pub indices: Arc<Vec<u32>>,
}

/// Which function a surface is a level of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Which {
    Energy,
    Casimir,
}

/// A grid being sampled.
#[derive(Debug)]
struct Extraction {
    which: Which,
    level: f64,
    values: Vec<f32>,
    next_slab: u32,
    min: f64,
    max: f64,
}

/// The state of one custom run's picture.
#[derive(Debug, Default)]
pub struct LevelJob {
    system: Option<Arc<CustomSystem>>,
    h: f64,
    /// Half the side of the view box.
    pub radius: f64,
    seeds_done: usize,
    found: Vec<Equilibrium>,
    /// The equilibria on the level, once every seed has run.
    pub equilibria: Option<Vec<Equilibrium>>,
    /// The surface `H = h`.
    pub energy: Option<LevelMesh>,
    /// The surface `K = K(x(t))` (of some recent `t`).
    pub casimir: Option<LevelMesh>,
    work: Option<Extraction>,
    /// Theorem 3.4's certified neighbourhoods, once the equilibria are known.
    pub certified: Option<Arc<TypedCertified>>,
}

/// Theorem 3.4's certified neighbourhoods of a typed level (the core's
/// `typed_neighbourhood` on a [`CERTIFIED_GRID`]³ mesh of the view box).
#[derive(Clone, Debug, Default)]
pub struct TypedCertified {
    /// One line each, as `casimir fate` prints it.
    pub lines: Vec<String>,
    /// Their boundaries on the level, as polylines in momentum units.
    pub contours: Vec<Vec<[f64; 3]>>,
}

/// The grid of the app's certified-neighbourhood mesh (the command line's
/// is 64³): a few tens of milliseconds, once per level.
pub const CERTIFIED_GRID: u32 = 40;

/// The certified neighbourhoods of `system`'s level `h` with these
/// equilibria, in the view box of half side `radius`.
#[must_use]
pub fn certify(
    system: &CustomSystem,
    h: f64,
    radius: f64,
    equilibria: &[Equilibrium],
) -> TypedCertified {
    let Some((level, hoods)) = casimir_core::typed_neighbourhood::typed_neighbourhoods_on(
        system,
        h,
        radius,
        equilibria,
        CERTIFIED_GRID,
    ) else {
        return TypedCertified::default();
    };
    TypedCertified {
        lines: hoods
            .iter()
            .map(|(_, n)| crate::cloud::certified::describe(n, None))
            .collect(),
        contours: hoods.iter().flat_map(|(_, n)| level.contour(n)).collect(),
    }
}

/// Mesh ids, unique over the whole program: the renderer keeps a slot's mesh
/// until it sees a new id, so a job started afresh (another system, a
/// headless render) must never hand out an id an earlier job used.
static NEXT_MESH_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl LevelJob {
    /// Whether there is nothing left to do until the run moves on.
    #[must_use]
    pub fn idle(&self) -> bool {
        self.equilibria.is_some()
            && self.certified.is_some()
            && self.energy.is_some()
            && self.casimir.is_some()
            && self.work.is_none()
    }

    /// Does up to `budget_s` seconds of work for `run` (nothing for a rigid
    /// body run, whose surfaces are closed forms). A new system or level
    /// starts over.
    pub fn step(&mut self, run: &Run, budget_s: f64) {
        let Some(system) = run.sim().custom_system() else {
            if self.system.is_some() {
                *self = Self::default();
            }
            return;
        };
        let h = run.sim().initial_energy();
        let same = self
            .system
            .as_ref()
            .is_some_and(|s| Arc::ptr_eq(s, system) && self.h == h);
        if !same {
            *self = Self {
                system: Some(system.clone()),
                h,
                radius: view_radius(&run.setting().x0),
                ..Self::default()
            };
        }
        let start = Instant::now();
        let within = || start.elapsed().as_secs_f64() < budget_s;
        let system = system.clone();
        if self.equilibria.is_none() {
            let seeds = seeds(self.radius);
            while self.seeds_done < seeds.len() && within() {
                if let Some(x) = system.equilibrium_from(seeds[self.seeds_done], h, self.radius) {
                    system.insert_equilibrium(&mut self.found, x, self.radius);
                }
                self.seeds_done += 1;
            }
            if self.seeds_done == seeds.len() {
                self.equilibria = Some(std::mem::take(&mut self.found));
            }
        }
        if self.certified.is_none()
            && within()
            && let Some(list) = &self.equilibria
        {
            self.certified = Some(Arc::new(certify(&system, h, self.radius, list)));
        }
        let k_now = system.poisson_casimir(&run.sim().momentum());
        while within() {
            if self.work.is_none() {
                if self.energy.is_none() {
                    self.work = Some(Extraction::new(Which::Energy, h));
                } else if self
                    .casimir
                    .as_ref()
                    .is_none_or(|m| (k_now - m.level).abs() > RELEVEL * m.range)
                    && k_now.is_finite()
                {
                    self.work = Some(Extraction::new(Which::Casimir, k_now));
                }
            }
            let Some(work) = &mut self.work else { break };
            if work.sample_slab(&system, self.radius) {
                continue;
            }
            let Some(work) = self.work.take() else { break };
            let which = work.which;
            let id = NEXT_MESH_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let mesh = work.mesh(&system, self.radius, id);
            match which {
                Which::Energy => self.energy = Some(mesh),
                Which::Casimir => self.casimir = Some(mesh),
            }
        }
    }
}

fn grid_point(i: [u32; 3], radius: f64) -> [f64; 3] {
    let step = 2.0 * radius / f64::from(GRID - 1);
    i.map(|k| -radius + step * f64::from(k))
}

impl Extraction {
    fn new(which: Which, level: f64) -> Self {
        Self {
            which,
            level,
            values: Vec::with_capacity((GRID * GRID * GRID) as usize),
            next_slab: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    fn value(&self, system: &CustomSystem, x: &[f64; 3]) -> f64 {
        match self.which {
            Which::Energy => system.energy(x),
            Which::Casimir => system.poisson_casimir(x),
        }
    }

    /// Samples the next slab of `z`; whether there are more.
    fn sample_slab(&mut self, system: &CustomSystem, radius: f64) -> bool {
        if self.next_slab >= GRID {
            return false;
        }
        let z = self.next_slab;
        for y in 0..GRID {
            for x in 0..GRID {
                let v = self.value(system, &grid_point([x, y, z], radius));
                if v.is_finite() {
                    self.min = self.min.min(v);
                    self.max = self.max.max(v);
                }
                // Outside the domain (NaN) counts as "above the level".
                let d = if v.is_finite() {
                    v - self.level
                } else {
                    f64::MAX
                };
                self.values.push(d.clamp(-1e30, 1e30) as f32);
            }
        }
        self.next_slab += 1;
        true
    }

    /// Extracts the surface of the sampled grid.
    fn mesh(self, system: &CustomSystem, radius: f64, id: u64) -> LevelMesh {
        let shape = RuntimeShape::<u32, 3>::new([GRID, GRID, GRID]);
        debug_assert_eq!(shape.size() as usize, self.values.len());
        let mut buffer = SurfaceNetsBuffer::default();
        surface_nets(&self.values, &shape, [0; 3], [GRID - 1; 3], &mut buffer);
        let step = 2.0 * radius / f64::from(GRID - 1);
        let vertices: Vec<Vertex> = buffer
            .positions
            .iter()
            .zip(&buffer.normals)
            .map(|(p, n)| {
                let x = p.map(|c| -radius + step * f64::from(c));
                let g = match self.which {
                    Which::Energy => system.hamiltonian_jet(&x).g,
                    Which::Casimir => system.poisson_casimir_gradient(&x),
                };
                let len = casimir_core::vector::norm(&g);
                // The exact gradient; the grid's estimate where it vanishes.
                let normal = if len > 0.0 && len.is_finite() {
                    g.map(|v| (v / len) as f32)
                } else {
                    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-30);
                    n.map(|v| v / l)
                };
                Vertex {
                    position: x.map(|v| v as f32),
                    normal,
                }
            })
            .collect();
        LevelMesh {
            id,
            level: self.level,
            range: (self.max - self.min).max(0.0),
            vertices: Arc::new(vertices),
            indices: Arc::new(buffer.indices),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use casimir_core::Setting;
    use casimir_core::custom::Preset;

    fn run_of(key: &str) -> Run {
        let p = Preset::named(key).expect("preset");
        let setting = Setting {
            x0: p.x0,
            ..Setting::paper()
        };
        Run::with_system(setting, Some(&p.spec()), 100).expect("valid")
    }

    fn finish(job: &mut LevelJob, run: &Run) -> usize {
        let mut calls = 0;
        while !job.idle() {
            job.step(run, 0.002);
            calls += 1;
            assert!(calls < 10_000, "the job finishes");
        }
        calls
    }

    #[test]
    fn the_rigid_body_level_is_its_ellipsoid_and_the_axes_are_found() {
        let run = run_of("rigid-body");
        let mut job = LevelJob::default();
        let calls = finish(&mut job, &run);
        assert!(calls > 1, "spread over several frames ({calls})");
        let eq = job.equilibria.as_ref().expect("found");
        assert_eq!(eq.len(), 6, "{eq:?}");
        let mesh = job.energy.as_ref().expect("meshed");
        assert!(mesh.indices.len() > 3000, "{} indices", mesh.indices.len());
        let h = run.sim().initial_energy();
        let p = Preset::named("rigid-body").expect("preset");
        let system = p.spec().compile(1.0).expect("compiles");
        let step = 2.0 * job.radius / f64::from(GRID - 1);
        for v in mesh.vertices.iter() {
            let x = v.position.map(f64::from);
            // On the ellipsoid to within a grid cell's worth of H.
            let g = system.hamiltonian_jet(&x).g;
            let off = (system.energy(&x) - h).abs() / casimir_core::vector::norm(&g);
            assert!(off < 0.5 * step, "{x:?} is {off} off the level");
            // Outward normals of the ellipsoid: along x/I.
            let n = v.normal;
            let outward = x[0] / 4.0 * f64::from(n[0])
                + x[1] / 1.5 * f64::from(n[1])
                + x[2] * f64::from(n[2]);
            assert!(outward > 0.0);
        }
        assert!(job.casimir.is_some());
    }

    #[test]
    fn a_fresh_job_never_reuses_an_earlier_jobs_mesh_ids() {
        // The renderer keeps a slot's mesh until the id changes: two jobs
        // (two systems, or the same one after a rigid-body interlude) must
        // not both hand out id 1.
        let (a, b) = (run_of("maxwell-bloch"), run_of("lotka-volterra"));
        let mut first = LevelJob::default();
        finish(&mut first, &a);
        let mut second = LevelJob::default();
        finish(&mut second, &b);
        let ids = |j: &LevelJob| {
            [
                j.energy.as_ref().expect("H").id,
                j.casimir.as_ref().expect("K").id,
            ]
        };
        let (x, y) = (ids(&first), ids(&second));
        assert!(x.iter().all(|i| !y.contains(i)), "{x:?} {y:?}");
    }

    #[test]
    fn a_level_leaving_the_box_is_clipped_and_k_is_remeshed_as_it_falls() {
        let mut run = run_of("maxwell-bloch");
        let mut job = LevelJob::default();
        finish(&mut job, &run);
        let first = job.casimir.as_ref().expect("meshed").clone();
        for v in job.energy.as_ref().expect("meshed").vertices.iter() {
            assert!(
                v.position
                    .iter()
                    .all(|c| f64::from(c.abs()) <= job.radius * 1.0001)
            );
        }
        run.advance(20.0);
        job.step(&run, 1.0);
        let second = job.casimir.as_ref().expect("meshed");
        assert!(
            second.id != first.id && second.level < first.level,
            "{} → {}",
            first.level,
            second.level
        );
        // Without motion, no new mesh.
        let id = second.id;
        job.step(&run, 1.0);
        assert_eq!(job.casimir.as_ref().expect("meshed").id, id);
    }
}
