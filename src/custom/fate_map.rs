//! The fate map of a typed system, drawn on its level surface: the (θ, φ)
//! grid of the level seen from the origin
//! ([`casimir_core::custom_fate::grid_start`]: a cell's start is where the
//! ray in its direction first meets `H = h` in the view cube), each start
//! classified by the core's [`casimir_core::custom_fate::classify`] (where
//! blocks pay, 32 cells at a time in lock step,
//! [`casimir_core::lockstep::Flock`], kept between frames: a cell's fate is
//! bit for bit `classify`'s either way), and the
//! grid handed to the renderer as the same per-fragment texture as the rigid
//! body's map ([`crate::render::FateTexture`]). The surface shader reads a
//! fragment's cell from the direction of its point from the origin, so on
//! the level's own mesh each point shows the fate of the grid start on its
//! ray: exact where every ray meets the level once (an ellipsoid, `xyz = h`
//! in its octant). Where a ray meets the level again further out the cell
//! is grey there too (its code is 0, "not mapped"), so no farther sheet is
//! shown the nearer's fate.
//!
//! [`TypedFateMap`] computes the levels [`LEVELS`] one after the other
//! within a time budget per frame (it works in the single-threaded page
//! too), each shown when it is complete. The colours are the rigid body's
//! fate codes ([`crate::cloud::fate_map::FATE_COLORS`]): `eq<k>` code `k`
//! for k ≤ 6, a cycle code 7, unsettled, off the level and later
//! equilibria grey ([`code_of`]).

use std::sync::Arc;

use casimir_core::custom::CustomSystem;
use casimir_core::custom_fate::{
    CustomFate, CustomSettler, CycleWatch, RTOL, at_once, classify, grid_start, meets_level_again,
    outcome, settle_test,
};
use casimir_core::lockstep::Flock;

use crate::custom::levels::LevelMesh;
use crate::render::draw_data::LevelSurface;
use crate::render::geometry::Vertex;
use crate::render::{FateTexture, SurfaceDraw, View3d};

/// The grids, coarse to fine: `(rows, cols)`.
pub const LEVELS: [(usize, usize); 5] = [(16, 32), (32, 64), (64, 128), (128, 256), (256, 512)];
/// The longest a start is followed.
pub const T_MAX: f64 = 3000.0;
/// The wall time the job may take per frame.
pub const FRAME_BUDGET_S: f64 = 0.006;
/// The level slot the map's two-sided mesh is uploaded to.
pub const MAP_SLOT: u8 = 2;

/// The texture code of a typed fate (module docs).
#[must_use]
pub fn code_of(fate: CustomFate) -> u8 {
    match fate {
        CustomFate::Equilibrium(k) if k < 6 => k as u8 + 1,
        CustomFate::Cycle => 7,
        _ => 0,
    }
}

/// A level mesh with both sides ([`both_sides`]) and the id of the mesh it
/// was made from.
pub type TwoSided = (u64, Arc<Vec<Vertex>>, Arc<Vec<u32>>);

/// A cell of a finished level for the fates CSV: its start, fate and
/// settling time (`None`: off the level, or met again further out).
pub type CsvCell = Option<([f64; 3], CustomFate, f64)>;

/// One cell: its code and settling time (`None`: off the level, or met
/// again further out).
type Cell = Option<(CustomFate, f64)>;

/// The texture of a grid of cells: each cell's code and its brightness
/// ([`crate::cloud::fate_map::settle_shade`], as the rigid body's map).
#[must_use]
pub fn texture(rows: usize, cols: usize, cells: &[Cell]) -> FateTexture {
    let longest = cells.iter().flatten().map(|c| c.1).fold(1e-9, f64::max);
    FateTexture {
        rows: rows as u32,
        cols: cols as u32,
        texels: cells
            .iter()
            .map(|c| match c {
                Some((fate, t)) if *fate != CustomFate::Unsettled => {
                    let b = crate::cloud::fate_map::settle_shade(*t, longest);
                    [code_of(*fate), (b * 255.0).round() as u8, 0, 0]
                }
                _ => [0, 255, 0, 0],
            })
            .collect(),
    }
}

/// A finished level of the map.
#[derive(Clone, Debug)]
pub struct TypedMapLevel {
    /// Identifies the texture.
    pub id: u64,
    /// Rows and columns.
    pub size: (usize, usize),
    /// The texture.
    pub fates: Arc<FateTexture>,
    /// Cells per code (0: grey).
    pub counts: [usize; 8],
    /// Each cell's start and where it ends, row by row (`None`: off the
    /// level, or met again further out), for the fates CSV.
    pub cells: Arc<Vec<CsvCell>>,
    /// The level's equilibria `eq<k>` names, as written.
    pub equilibria: Arc<Vec<[f64; 3]>>,
}

/// The job computing a typed system's fate map over frames.
#[derive(Default)]
pub struct TypedFateMap {
    key: Option<(CustomSystem, [f64; 3])>,
    system: Option<Arc<CustomSystem>>,
    settler: Option<CustomSettler>,
    h: f64,
    view: f64,
    level: usize,
    /// The level's cells, row by row (`None`: not known yet).
    cells: Vec<Option<Cell>>,
    starts: Vec<Option<[f64; 3]>>,
    /// Cells known, and cells handed to the flock or known at once.
    known: usize,
    opened: usize,
    /// The level's runs under way, in lock step (kept between frames).
    flock: Option<Flock<CycleWatch>>,
    equilibria: Arc<Vec<[f64; 3]>>,
    /// The last complete level.
    pub done: Option<TypedMapLevel>,
    /// The map's two-sided copy of the level mesh, with the id it was made from.
    two_sided: Option<TwoSided>,
}

static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1 << 40);

impl TypedFateMap {
    /// Works on the map of `system` from `x0`'s level for about `budget_s`
    /// seconds (restarting if either changed).
    pub fn step(&mut self, system: &Arc<CustomSystem>, x0: &[f64; 3], budget_s: f64) {
        if self
            .key
            .as_ref()
            .is_none_or(|(s, x)| s != &**system || x != x0)
        {
            let two_sided = self.two_sided.take();
            *self = Self::default();
            self.two_sided = two_sided;
            self.key = Some((CustomSystem::clone(system), *x0));
            self.h = system.energy(x0);
            self.view = casimir_core::custom::view_radius(x0);
            let equilibria = system.equilibria(self.h, self.view);
            self.settler = Some(CustomSettler::new(&equilibria, self.view));
            self.equilibria = Arc::new(written(&equilibria));
            self.system = Some(Arc::clone(system));
        }
        let (Some(system), Some(settler)) = (self.system.clone(), self.settler.clone()) else {
            return;
        };
        let (system, settler) = (&*system, &settler);
        let clock = web_time::Instant::now();
        let mut flock = self.flock.take().unwrap_or_else(|| Flock::new(RTOL, T_MAX));
        let mut look = settle_test(system, settler);
        // Lock step where blocks pay, as `custom_fate::map` (the same cells
        // either way).
        let blocks = system.blocks_pay();
        // At least one round a call, then as many as the budget allows.
        let (mut rounds, mut opened_now) = (0u32, 0usize);
        while let Some(&(rows, cols)) = LEVELS.get(self.level) {
            if !self.h.is_finite() {
                return;
            }
            if self.cells.is_empty() {
                self.cells = vec![None; rows * cols];
                self.starts = vec![None; rows * cols];
                (self.known, self.opened) = (0, 0);
            }
            while flock.has_room() && self.opened < rows * cols {
                // One by one (below) spends the frame's time here, and a
                // level's cells off the level or settled at once cost time
                // too: at least one cell a call, then within the budget.
                if opened_now > 0 && clock.elapsed().as_secs_f64() > budget_s {
                    break;
                }
                opened_now += 1;
                let n = self.opened;
                self.opened += 1;
                let start = grid_start(
                    system,
                    self.h,
                    self.view,
                    (rows, cols),
                    (n / cols, n % cols),
                )
                .filter(|x| !meets_level_again(system, x, self.h, self.view));
                self.starts[n] = start;
                let known = match start {
                    None => Some(None),
                    Some(x) => match at_once(system, settler, &x) {
                        Some(o) => Some(Some((o.fate, o.t_settle))),
                        None if !blocks => {
                            let o = classify(system, settler, &x, T_MAX);
                            Some(Some((o.fate, o.t_settle)))
                        }
                        None => flock.add(n, x, CycleWatch::default()).err().map(|_| None),
                    },
                };
                if let Some(cell) = known {
                    self.cells[n] = Some(cell);
                    self.known += 1;
                }
            }
            if !flock.is_empty() {
                let (cells, known, starts) = (&mut self.cells, &mut self.known, &self.starts);
                flock.round(system, &mut look, &mut |n, verdict| {
                    let o = outcome(&starts[n].unwrap_or([f64::NAN; 3]), verdict);
                    cells[n] = Some(Some((o.fate, o.t_settle)));
                    *known += 1;
                });
                rounds += 1;
            }
            if self.known == rows * cols {
                self.finish_level(rows, cols);
            }
            if rounds.is_multiple_of(32) && clock.elapsed().as_secs_f64() > budget_s {
                break;
            }
        }
        self.flock = Some(flock);
    }

    /// Hands the complete level over ([`TypedFateMap::done`]) and moves to
    /// the next.
    fn finish_level(&mut self, rows: usize, cols: usize) {
        let cells: Vec<Cell> = self.cells.iter().map(|c| c.flatten()).collect();
        let mut counts = [0; 8];
        for c in &cells {
            counts[usize::from(c.map_or(0, |c| code_of(c.0)))] += 1;
        }
        self.done = Some(TypedMapLevel {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            size: (rows, cols),
            fates: Arc::new(texture(rows, cols, &cells)),
            counts,
            cells: Arc::new(
                self.starts
                    .iter()
                    .zip(&cells)
                    .map(|(x, c)| x.zip(*c).map(|(x, (f, t))| (x, f, t)))
                    .collect(),
            ),
            equilibria: Arc::clone(&self.equilibria),
        });
        self.cells.clear();
        self.starts.clear();
        self.level += 1;
    }

    /// Whether every level is done.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.level >= LEVELS.len()
    }

    /// Whether [`TypedFateMap::step`] has work for this system and start:
    /// a level to compute, or a new system or level to start on.
    #[must_use]
    pub fn needs_work(&self, system: &CustomSystem, x0: &[f64; 3]) -> bool {
        !self.finished()
            || self
                .key
                .as_ref()
                .is_none_or(|(s, x)| s != system || x != x0)
    }

    /// The panel's lines: progress, then the last level's cells per fate.
    #[must_use]
    pub fn status(&self) -> Vec<String> {
        let mut lines = Vec::new();
        if let Some(((rows, cols), share)) = self.progress() {
            lines.push(format!(
                "fate map {rows}×{cols}: {:.0} % of the cells",
                100.0 * share
            ));
        }
        if let Some(done) = &self.done {
            let (rows, cols) = done.size;
            let names = ["grey", "eq1", "eq2", "eq3", "eq4", "eq5", "eq6", "cycle"];
            let counts: Vec<String> = (1..8)
                .chain([0])
                .filter(|&c| done.counts[c] > 0)
                .map(|c| format!("{} {}", names[c], done.counts[c]))
                .collect();
            lines.push(format!("{rows}×{cols}: {}", counts.join(", ")));
        }
        lines
    }

    /// The level being computed and its share done, while not finished.
    #[must_use]
    pub fn progress(&self) -> Option<((usize, usize), f64)> {
        LEVELS
            .get(self.level)
            .map(|&(r, c)| ((r, c), self.known as f64 / (r * c) as f64))
    }

    /// Draws the last complete level on `energy`, the level surface, in
    /// `view` ([`attach`]), keeping the mesh's two-sided copy between frames.
    pub fn attach(&mut self, view: &mut View3d, energy: &LevelMesh, scale: f32) {
        let Some(done) = &self.done else { return };
        if self
            .two_sided
            .as_ref()
            .is_none_or(|(id, ..)| *id != energy.id)
        {
            let (vertices, indices) = both_sides(&energy.vertices, &energy.indices);
            self.two_sided = Some((energy.id, Arc::new(vertices), Arc::new(indices)));
        }
        if let Some(two_sided) = &self.two_sided {
            attach(view, two_sided, scale, &done.fates, done.id);
        }
    }
}

/// Puts the fate map `fates` (texture id `id`) on a level surface in `view`
/// (scaled by `scale` view units per unit): the level's translucent glass
/// (slot 0) is replaced by the map on `two_sided`, the level's mesh with
/// both sides ([`both_sides`]; the surface pipeline culls back faces), with
/// the id it was made from.
pub fn attach(
    view: &mut View3d,
    two_sided: &TwoSided,
    scale: f32,
    fates: &Arc<FateTexture>,
    id: u64,
) {
    let (mesh_id, vertices, indices) = two_sided;
    view.meshes
        .retain(|m| m.kind != crate::render::MeshKind::Level(0));
    view.levels.push(LevelSurface {
        slot: MAP_SLOT,
        id: *mesh_id,
        vertices: Arc::clone(vertices),
        indices: Arc::clone(indices),
    });
    view.surface = Some(SurfaceDraw {
        id,
        fates: Arc::clone(fates),
        model: glam::Mat4::from_scale(glam::Vec3::splat(scale)),
        grid: None,
        level: Some(MAP_SLOT),
    });
}

/// A mesh and its mirror image (normals turned, triangles wound the other
/// way), so that a renderer culling back faces shows whichever side faces
/// the camera, lit on that side.
#[must_use]
pub fn both_sides(vertices: &[Vertex], indices: &[u32]) -> (Vec<Vertex>, Vec<u32>) {
    let n = vertices.len() as u32;
    let mut all = vertices.to_vec();
    all.extend(vertices.iter().map(|v| Vertex {
        position: v.position,
        normal: v.normal.map(|c| -c),
    }));
    let mut tris = indices.to_vec();
    for t in indices.chunks_exact(3) {
        tris.extend_from_slice(&[t[0] + n, t[2] + n, t[1] + n]);
    }
    (all, tris)
}

/// The equilibria as `casimir fate` writes them: Newton's round-off below
/// 1e-14 |x| is 0.
#[must_use]
pub fn written(equilibria: &[casimir_core::custom::Equilibrium]) -> Vec<[f64; 3]> {
    equilibria
        .iter()
        .map(|e| {
            let size = casimir_core::vector::norm(&e.x);
            e.x.map(|v| if v.abs() < 1e-14 * size { 0.0 } else { v })
        })
        .collect()
}

/// A typed grid's fates as `casimir fate --grid` writes them: CSV
/// `i,j,x1,x2,x3,fate,t_settle,e1,e2,e3` row by row, a cell off the level
/// `off` with no coordinates; `e` the equilibrium an `eq<k>` names.
///
/// # Errors
/// The writer's.
pub fn write_grid_csv(
    out: &mut dyn std::io::Write,
    cols: usize,
    cells: &[CsvCell],
    equilibria: &[[f64; 3]],
) -> std::io::Result<()> {
    writeln!(out, "i,j,x1,x2,x3,fate,t_settle,e1,e2,e3")?;
    let cols = cols.max(1);
    for (n, cell) in cells.iter().enumerate() {
        let (i, j) = (n / cols, n % cols);
        match cell {
            Some((x, fate, t)) => {
                let e = match fate {
                    CustomFate::Equilibrium(k) => equilibria
                        .get(*k)
                        .map_or(",,".to_owned(), |e| format!("{},{},{}", e[0], e[1], e[2])),
                    _ => ",,".to_owned(),
                };
                let f = fate.label();
                writeln!(out, "{i},{j},{},{},{},{f},{t},{e}", x[0], x[1], x[2])?;
            }
            None => writeln!(out, "{i},{j},,,,off,,,,")?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rigid_body_typed_maps_both_minor_ends_and_nothing_grey() {
        let p = casimir_core::custom::Preset::named("rigid-body").expect("preset");
        let system = Arc::new(p.spec().compile(1.0).expect("compiles"));
        let mut job = TypedFateMap::default();
        while job.done.is_none() {
            job.step(&system, &p.x0, 0.0);
        }
        let done = job.done.as_ref().expect("the first level");
        assert_eq!(done.size, LEVELS[0]);
        // eq2 (−x₃) and eq3 (+x₃) share the ellipsoid; every ray meets it once.
        assert_eq!(done.counts[0], 0, "{:?}", done.counts);
        assert!(
            done.counts[2] > 100 && done.counts[3] > 100,
            "{:?}",
            done.counts
        );
        assert_eq!(done.counts[2] + done.counts[3], 16 * 32);
        // Row 0 (the +x₃ pole) goes to +x₃: eq3, code 3.
        assert_eq!(done.fates.texels[0][0], 3);
    }

    #[test]
    fn a_ray_that_meets_the_level_twice_is_not_mapped() {
        // Maxwell–Bloch's paraboloid z = h − x²/2 below the origin: a ray
        // that descends at a slant enters it and leaves it in the cube; the
        // rigid body's ellipsoid is met once by every ray.
        let twice = |key: &str| {
            let p = casimir_core::custom::Preset::named(key).expect("preset");
            let system = p.spec().compile(1.0).expect("compiles");
            let h = system.energy(&p.x0);
            let view = casimir_core::custom::view_radius(&p.x0);
            (0..16 * 32)
                .filter_map(|n| grid_start(&system, h, view, (16, 32), (n / 32, n % 32)))
                .filter(|x| meets_level_again(&system, x, h, view))
                .count()
        };
        let mb = twice("maxwell-bloch");
        assert!(mb > 10, "{mb} Maxwell–Bloch cells met twice");
        assert_eq!(twice("rigid-body"), 0);
    }

    #[test]
    fn both_sides_mirror_every_triangle() {
        let v = |z: f32| Vertex {
            position: [0.0, 0.0, z],
            normal: [0.0, 0.0, 1.0],
        };
        let (vs, is) = both_sides(&[v(0.0), v(1.0), v(2.0)], &[0, 1, 2]);
        assert_eq!(vs.len(), 6);
        assert_eq!(is, [0, 1, 2, 3, 5, 4]);
        assert_eq!(vs[4].normal, [0.0, 0.0, -1.0]);
    }
}
