//! The fate map drawn on the energy ellipsoid: the starts of a (θ, φ) grid
//! of the level ([`casimir_core::fate_grid`]) classified by the core's
//! [`casimir_core::fate::classify`], and the grid handed to the renderer as
//! a texture ([`FateTexture`]) that the surface shader samples per fragment:
//! each cell's fate colour, darker the longer it takes to settle (as
//! Attractors.jl shades its basins), with the boundary between two fates
//! drawn sharp (`fs_surface` in `shaders/mesh.wgsl`).
//!
//! [`FateMapJob`] computes the map in the background of the app's frames —
//! a slice of the starts per frame, within a time budget, so it works in the
//! single-threaded page too. The first level ([`LEVELS`]`[0]`, 32 × 64) is
//! classified start by start; each next level doubles the resolution and
//! classifies only the cells whose coarse cell or one of its neighbours has
//! another fate, and then the cells next to classified ones of another
//! fate until they agree ([`casimir_core::fate_grid::Refinement`]), so the
//! work follows the boundaries rather than the area. Each level is shown as soon
//! as it is complete. Before a level starts the job estimates its time from
//! the speed it measured so far, and stops (saying so) when that is more
//! than [`LEVEL_LIMIT_S`]. `casimir fate --out` computes the same levels at
//! once on threads ([`refined_grid`]).

use std::sync::Arc;

use casimir_core::fate::{self, Fate, Outcome};
use casimir_core::fate_grid::{FateGrid, Refinement, grid};
use casimir_core::neighbourhood::{LevelGrid, Neighbourhood};
use casimir_core::{RigidBody, Setting};

use crate::render::FateTexture;

/// The grids, coarse to fine: `(rows, cols)`; each twice the one before.
pub const LEVELS: [(usize, usize); 5] = [(32, 64), (64, 128), (128, 256), (256, 512), (512, 1024)];
/// The longest a start is followed on the map.
pub const T_MAX: f64 = 3000.0;
/// The wall time the job may take per frame.
pub const FRAME_BUDGET_S: f64 = 0.006;
/// The job does not start a level it expects to take longer than this (at
/// the speed measured so far, within the frame budget).
pub const LEVEL_LIMIT_S: f64 = 600.0;

/// A list of fewer starts than this is classified on the CPU, a slice a
/// frame, even where the GPU path runs: a GPU batch waits for its slowest
/// start and then its read-back, some frames whatever its size, and the
/// rounds that follow the boundaries a level finds are often tens of cells
/// (Case III at M₀ = 0.6: 8 to 96 a round on its first three levels).
pub const GPU_MIN_BATCH: usize = 64;

/// The CPU's slice of a frame that took `frame_s`: [`FRAME_BUDGET_S`], or
/// the cloud's share of a slow frame (a CPU WebGL2 draws one in ~0.5 s), so
/// that the map does not crawl there.
#[must_use]
pub fn cpu_budget(frame_s: f64) -> f64 {
    cpu_budget_from(FRAME_BUDGET_S, frame_s)
}

/// [`cpu_budget`] with another floor than [`FRAME_BUDGET_S`] (each fate
/// map's own: the typed and the ℝⁿ maps').
#[must_use]
pub fn cpu_budget_from(floor_s: f64, frame_s: f64) -> f64 {
    floor_s.max(crate::cloud::CPU_FRAME_SHARE * frame_s.min(1.0))
}

/// sRGB colours of the fates, by [`Fate::code`]; the same as the cloud's
/// (`PALETTE` in `shaders/common.wgsl`), so the cloud and the map agree.
pub const FATE_COLORS: [[f32; 3]; 8] = [
    [0.55, 0.56, 0.60],
    [0.93, 0.42, 0.36],
    [0.62, 0.12, 0.14],
    [0.45, 0.78, 0.42],
    [0.12, 0.45, 0.20],
    [0.42, 0.62, 0.95],
    [0.13, 0.25, 0.62],
    [0.96, 0.70, 0.08],
];

/// The brightness of a cell: 1 unsettled, else [`settle_shade`].
fn brightness(fate: Fate, t_settle: f64, longest: f64) -> f32 {
    if fate == Fate::Unsettled {
        1.0
    } else {
        settle_shade(t_settle, longest)
    }
}

/// The brightness of a settled cell, `1 − 0.35·√(t / t_longest)`: darker
/// the later it settled (the rigid body's map and a typed system's alike).
#[must_use]
pub fn settle_shade(t_settle: f64, longest: f64) -> f32 {
    1.0 - 0.35 * (t_settle.max(0.0) / longest).sqrt() as f32
}

/// The grid as the renderer's texture.
#[must_use]
pub fn texture_of(grid: &FateGrid) -> FateTexture {
    let longest = grid
        .cells
        .iter()
        .map(|c| c.t_settle)
        .fold(0.0, f64::max)
        .max(1e-9);
    FateTexture {
        rows: grid.rows as u32,
        cols: grid.cols as u32,
        texels: grid
            .cells
            .iter()
            .map(|c| {
                let b = brightness(c.fate, c.t_settle, longest);
                [c.fate.code() as u8, (b * 255.0).round() as u8, 0, 0]
            })
            .collect(),
    }
}

/// The grid as an sRGB image, one pixel per start (row 0 at the `+x₃`
/// pole, column 0 at `φ = 0`): `rows × cols` RGBA pixels.
#[must_use]
pub fn equirect_pixels(grid: &FateGrid) -> Vec<[u8; 4]> {
    texture_of(grid)
        .texels
        .iter()
        .map(|t| {
            let [r, g, b] = FATE_COLORS[usize::from(t[0]).min(7)];
            let k = f32::from(t[1]) / 255.0;
            let c = |v: f32| (v * k * 255.0).round() as u8;
            [c(r), c(g), c(b), 255]
        })
        .collect()
}

/// The outcomes of a grid's cells, row by row, with their starts.
#[must_use]
pub fn grid_outcomes(body: &RigidBody, h: f64, grid: &FateGrid) -> Vec<Outcome> {
    let starts = casimir_core::fate_grid::grid(body, h, grid.rows, grid.cols);
    starts
        .iter()
        .zip(&grid.cells)
        .map(|(x, c)| Outcome {
            start: *x,
            fate: c.fate,
            t_settle: c.t_settle,
        })
        .collect()
}

/// The first level classified outright, then refined up to `levels` levels
/// of [`LEVELS`], on `threads` threads: the grid `casimir fate --out` draws.
#[must_use]
pub fn refined_grid(
    body: &RigidBody,
    h: f64,
    t_max: f64,
    levels: usize,
    threads: usize,
) -> FateGrid {
    let (rows, cols) = LEVELS[0];
    let first = fate::map(body, &grid(body, h, rows, cols), t_max, threads);
    let mut map = FateGrid::from_outcomes(rows, cols, &first);
    for _ in 1..levels.clamp(1, LEVELS.len()) {
        let mut refine = Refinement::of(&map);
        // Rounds: the list grows along the boundaries each one finds.
        while !refine.finished() {
            let starts = refine.remaining(body, h);
            for o in &fate::map(body, &starts, t_max, threads) {
                refine.record(o);
            }
        }
        map = refine.into_grid();
    }
    map
}

/// A complete level of the map.
#[derive(Clone, Debug)]
pub struct FinishedMap {
    /// Its grid.
    pub grid: Arc<FateGrid>,
    /// Its texture.
    pub fates: Arc<FateTexture>,
    /// Identifies it (the renderer re-uploads a new one).
    pub id: u64,
}

/// The fate map computed a slice per frame.
#[derive(Default)]
pub struct FateMapJob {
    setting: Option<Setting>,
    body: Option<RigidBody>,
    h: f64,
    level: usize,
    /// The first level's starts and outcomes so far.
    first: (Vec<[f64; 3]>, Vec<Outcome>),
    /// A later level being refined.
    refine: Option<Refinement>,
    /// The last complete level.
    pub done: Option<FinishedMap>,
    /// Counts per fate label of the last complete level.
    pub summary: Option<fate::Summary>,
    /// Starts classified so far and the seconds they took.
    work: (usize, f64),
    /// Why the job stopped before the finest level, if it did.
    pub stopped: Option<String>,
    /// The GPU path's batch: the starts of the level being computed.
    batch: Option<(crate::render::fate_batch::FateBatch, web_time::Instant)>,
    /// Why the GPU path failed, if it did (the CPU path then takes over).
    pub gpu_error: Option<String>,
    /// Whether the last frame's work went to the GPU ([`FateMapJob::step_gpu`]).
    on_gpu: bool,
    /// The share of each certified neighbourhood's basin on the last
    /// complete level, computed when the level is finished.
    basins: Vec<f64>,
    /// Theorem 3.4's certified neighbourhoods of the level, with the grid
    /// they were computed on (made with the first level).
    pub certified: Option<Arc<(LevelGrid, Vec<Neighbourhood>)>>,
}

impl FateMapJob {
    /// Works on the map of `setting` for about `budget_s` seconds (restarting
    /// if the setting changed).
    pub fn step(&mut self, setting: &Setting, budget_s: f64) {
        if self.setting.as_ref() != Some(setting) {
            *self = Self::default();
            let Ok(body) = setting.body() else { return };
            let h = body.energy(&setting.x0);
            self.setting = Some(*setting);
            self.body = Some(body);
            self.h = h;
            let (rows, cols) = LEVELS[0];
            self.first.0 = grid(&body, h, rows, cols);
        }
        self.on_gpu = false;
        let Some(body) = self.body else { return };
        if self.finished() {
            return;
        }
        let start = web_time::Instant::now();
        let mut classified = 0usize;
        let out_of_time =
            |classified: usize| classified > 0 && start.elapsed().as_secs_f64() > budget_s;
        if self.level == 0 {
            while self.first.1.len() < self.first.0.len() && !out_of_time(classified) {
                let x = self.first.0[self.first.1.len()];
                self.first.1.push(fate::classify(&body, &x, T_MAX));
                classified += 1;
            }
            if self.first.1.len() == self.first.0.len() {
                let (rows, cols) = LEVELS[0];
                self.finish(FateGrid::from_outcomes(rows, cols, &self.first.1));
            }
        } else if let Some(refine) = &mut self.refine {
            while let Some((_, x)) = refine.next_start(&body, self.h) {
                if out_of_time(classified) {
                    break;
                }
                refine.record(&fate::classify(&body, &x, T_MAX));
                classified += 1;
            }
            if refine.finished()
                && let Some(refine) = self.refine.take()
            {
                self.finish(refine.into_grid());
            }
        }
        self.work.0 += classified;
        self.work.1 += start.elapsed().as_secs_f64();
    }

    /// The GPU path's frame: the level's remaining starts as one batch
    /// ([`crate::render::fate_batch::FateBatch`]) advanced a slice per frame
    /// (`frame_s` the last frame's wall time), their outcomes recorded when
    /// they arrive. A failure is kept in [`FateMapJob::gpu_error`] and the
    /// CPU path ([`FateMapJob::step`]) goes on from where it stood. Fewer
    /// than [`GPU_MIN_BATCH`] starts left take the CPU's slice instead.
    pub fn step_gpu(
        &mut self,
        setting: &Setting,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame_s: f64,
    ) {
        if self.gpu_error.is_some() || self.setting.as_ref() != Some(setting) {
            self.batch = None;
            self.step(setting, FRAME_BUDGET_S);
            return;
        }
        self.on_gpu = true;
        let Some(body) = self.body else { return };
        if self.finished() {
            return;
        }
        if self.batch.is_none() && self.left() < GPU_MIN_BATCH {
            self.step(setting, cpu_budget(frame_s));
            return;
        }
        let (batch, started) = self.batch.get_or_insert_with(|| {
            let starts = match &self.refine {
                Some(r) => r.remaining(&body, self.h),
                None => self.first.0[self.first.1.len()..].to_vec(),
            };
            let batch = crate::render::fate_batch::FateBatch::new(device, &body, &starts, T_MAX);
            (batch, web_time::Instant::now())
        });
        let Some(result) = batch.step(device, queue, frame_s) else {
            return;
        };
        // The batch's wall time, over all its frames: the speed the next
        // level's estimate uses.
        let seconds = started.elapsed().as_secs_f64();
        self.batch = None;
        let outcomes = match result {
            Ok(o) => o,
            Err(e) => {
                self.gpu_error = Some(e);
                return;
            }
        };
        self.work.0 += outcomes.len();
        self.work.1 += seconds;
        if let Some(mut refine) = self.refine.take() {
            for o in &outcomes {
                refine.record(o);
            }
            if refine.finished() {
                self.finish(refine.into_grid());
            } else {
                // The list grew along the boundaries found: another batch.
                self.refine = Some(refine);
            }
        } else {
            self.first.1.extend(outcomes);
            let (rows, cols) = LEVELS[0];
            self.finish(FateGrid::from_outcomes(rows, cols, &self.first.1));
        }
    }

    /// The path the last frame's work took: `"gpu"` (batches through the
    /// cloud's compute shader) or `"cpu"` (a slice classified on the CPU).
    #[must_use]
    pub fn path(&self) -> &'static str {
        if self.on_gpu { "gpu" } else { "cpu" }
    }

    /// The starts of the level being computed still to classify.
    fn left(&self) -> usize {
        match &self.refine {
            Some(r) => {
                let (classified, listed) = r.progress();
                listed - classified
            }
            None => self.first.0.len() - self.first.1.len(),
        }
    }

    /// The GPU batch's `(samples advanced, samples to t_max)`, while one runs.
    #[must_use]
    pub fn gpu_progress(&self) -> Option<(u64, u64)> {
        self.batch.as_ref().map(|(b, _)| b.progress())
    }

    /// Shows `grid` and starts the next level, if it fits the limit.
    fn finish(&mut self, grid: FateGrid) {
        let id = self.done.as_ref().map_or(1, |d| d.id + 1);
        self.summary = self
            .body
            .map(|b| fate::summary(&grid_outcomes(&b, self.h, &grid)));
        let grid = Arc::new(grid);
        let mut texture = texture_of(&grid);
        if let Some(body) = &self.body {
            crate::cloud::certified::outline(&mut texture, body, self.h);
            if self.certified.is_none() {
                self.certified = Some(Arc::new(crate::cloud::certified::neighbourhoods(
                    body, self.h,
                )));
            }
        }
        self.basins = self.certified.as_ref().map_or(Vec::new(), |c| {
            let (level, hoods) = &**c;
            hoods
                .iter()
                .map(|n| crate::cloud::certified::basin_share(&grid, level, n.fate))
                .collect()
        });
        self.done = Some(FinishedMap {
            fates: Arc::new(texture),
            grid: Arc::clone(&grid),
            id,
        });
        self.level += 1;
        if self.level >= LEVELS.len() {
            return;
        }
        let refine = Refinement::of(&grid);
        let (_, todo) = refine.progress();
        let per_start = self.work.1 / self.work.0.max(1) as f64;
        let expected = per_start * todo as f64;
        if expected > LEVEL_LIMIT_S {
            let (rows, cols) = LEVELS[self.level];
            self.stopped = Some(format!(
                "stopped at {}×{}: {rows}×{cols} would classify {todo} starts, about {expected:.0} s here",
                grid.rows, grid.cols
            ));
            self.level = LEVELS.len();
            return;
        }
        self.refine = Some(refine);
    }

    /// The level being computed, `(rows, cols)`, and `(classified, to
    /// classify)` in it; `None` when finished.
    #[must_use]
    pub fn progress(&self) -> Option<((usize, usize), (usize, usize))> {
        if self.finished() {
            return None;
        }
        match &self.refine {
            Some(r) => Some((r.size(), r.progress())),
            None => Some((LEVELS[0], (self.first.1.len(), self.first.0.len()))),
        }
    }

    /// The starts and fates of the last complete level, row by row (what an
    /// export writes), with the grid's size.
    #[must_use]
    pub fn outcomes_done(&self) -> Option<(usize, usize, Vec<Outcome>)> {
        let (done, body) = (self.done.as_ref()?, self.body?);
        let g = &done.grid;
        Some((g.rows, g.cols, grid_outcomes(&body, self.h, g)))
    }

    /// One line per certified neighbourhood, with the share of its basin on
    /// the last complete level (`cloud::certified::describe`; the shares are
    /// computed once per level, not per frame).
    #[must_use]
    pub fn certified_lines(&self) -> Vec<String> {
        let (Some(c), Some(_)) = (&self.certified, &self.done) else {
            return Vec::new();
        };
        c.1.iter()
            .zip(&self.basins)
            .map(|(n, basin)| crate::cloud::certified::describe(n, Some(*basin)))
            .collect()
    }

    /// The certified neighbourhoods for the page's state: `[{ fate,
    /// casimir_bound, lyapunov_bound, through, fraction, basin }]`, `basin`
    /// the share of the last complete level's area with that fate.
    #[must_use]
    pub fn certified_state(&self) -> serde_json::Value {
        let (Some(c), Some(_)) = (&self.certified, &self.done) else {
            return serde_json::json!([]);
        };
        c.1.iter()
            .zip(&self.basins)
            .map(|(n, basin)| {
                serde_json::json!({
                    "fate": n.fate.label(), "casimir_bound": n.casimir_bound,
                    "lyapunov_bound": n.lyapunov_bound, "through": n.through,
                    "fraction": n.fraction, "basin": basin,
                })
            })
            .collect()
    }

    /// Whether every level is done (or the job stopped).
    #[must_use]
    pub fn finished(&self) -> bool {
        self.level >= LEVELS.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_texture_holds_codes_and_shades_row_by_row() {
        let cell = |fate, t_settle| casimir_core::fate_grid::GridCell {
            fate,
            t_settle,
            inherited: false,
        };
        let plus = Fate::AxisEnd { axis: 2, sign: 1 };
        let g = FateGrid {
            rows: 1,
            cols: 3,
            cells: vec![
                cell(plus, 0.0),
                cell(plus, 100.0),
                cell(Fate::Unsettled, -1.0),
            ],
        };
        let t = texture_of(&g);
        assert_eq!((t.rows, t.cols), (1, 3));
        assert_eq!(t.texels[0], [5, 255, 0, 0]);
        assert_eq!(t.texels[1], [5, 166, 0, 0], "the latest is 35 % darker");
        assert_eq!(t.texels[2], [0, 255, 0, 0]);
        let px = equirect_pixels(&g);
        assert_eq!(px[0], [107, 158, 242, 255]);
        assert_eq!(px[2], [140, 143, 153, 255]);
    }

    #[test]
    fn the_job_shows_each_level_and_refines_near_the_boundaries() {
        let setting = Setting::paper();
        let mut job = FateMapJob::default();
        let mut shown = Vec::new();
        for _ in 0..10_000_000 {
            job.step(&setting, 1.0);
            if let Some(d) = &job.done
                && shown.last() != Some(&(d.grid.rows, d.id))
            {
                shown.push((d.grid.rows, d.id));
            }
            if job.finished() || shown.len() >= 3 {
                break;
            }
        }
        assert_eq!(
            shown.iter().map(|s| s.0).collect::<Vec<_>>(),
            vec![32, 64, 128],
            "each level shown once, coarse first"
        );
        let map = job.done.as_ref().expect("a map");
        assert_eq!((map.fates.rows, map.fates.cols), (128, 256));
        let share = map.grid.classified_share();
        assert!(share > 0.01 && share < 0.8, "classified {share}");
        // Case I: every start ends at one of the minor axis's ends.
        let summary = job.summary.as_ref().expect("summary");
        let labels: Vec<&str> = summary.counts.iter().map(|(l, _)| l.as_str()).collect();
        assert_eq!(labels, ["+3", "-3"], "{summary:?}");
        // Theorem 3.4 certifies a cap about each end, up to the middle axis.
        let lines = job.certified_lines();
        assert_eq!(lines.len(), 2, "{lines:?}");
        assert!(
            lines[0].starts_with("+3") && lines[0].contains("the value at"),
            "{lines:?}"
        );
        let state = job.certified_state();
        let c = state[0]["casimir_bound"].as_f64().unwrap();
        let hh = setting.body().unwrap().energy(&setting.x0);
        assert!((c - setting.inertia[1] * hh).abs() < 1e-12, "{c}");
        let (basin, share) = (
            state[0]["basin"].as_f64().unwrap(),
            state[0]["fraction"].as_f64().unwrap(),
        );
        assert!(
            share < basin && (basin - 0.5).abs() < 0.01,
            "{share} {basin}"
        );
        // The export's rows are the grid's starts, on the level.
        let (rows, cols, outcomes) = job.outcomes_done().expect("outcomes");
        assert_eq!(outcomes.len(), rows * cols);
        let body = setting.body().expect("body");
        let h = body.energy(&setting.x0);
        assert!(
            outcomes
                .iter()
                .all(|o| ((body.energy(&o.start) - h) / h).abs() < 1e-12)
        );
    }

    /// Case III at M₀ = 0.6 (the basins spiral about the ends of the minor
    /// axis, the grid's poles, in bands narrower than the coarse cells):
    /// the refined 128 × 256 map is the uniform grid's, cell for cell, with
    /// a third of the cells classified. (Without following the boundaries
    /// the refinement finds, 612 cells near the poles kept a coarse fate.)
    #[test]
    fn the_refined_map_is_the_whole_grid_s_where_the_basins_spiral() {
        let mut setting = Setting::paper();
        setting.case = casimir_core::Case::III { m0: 0.6 };
        let body = setting.body().unwrap();
        let h = body.energy(&setting.x0);
        let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let refined = refined_grid(&body, h, T_MAX, 3, threads);
        assert_eq!((refined.rows, refined.cols), (128, 256));
        let whole = fate::map(&body, &grid(&body, h, 128, 256), T_MAX, threads);
        let differ: Vec<usize> = (0..whole.len())
            .filter(|&n| whole[n].fate != refined.cells[n].fate)
            .collect();
        assert!(
            differ.is_empty(),
            "{} cells differ: {:?}…",
            differ.len(),
            &differ[..differ.len().min(8)]
        );
        let share = refined.classified_share();
        assert!(share < 0.5, "{share}");
    }
}
