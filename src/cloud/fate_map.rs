//! The fate map drawn on the energy ellipsoid: the start at every vertex of a
//! UV-sphere mesh scaled onto the ellipsoid is classified by the core's
//! [`casimir_core::fate::classify`], and the vertex gets its fate's colour,
//! darker the longer it takes to settle (as Attractors.jl shades its basins).
//!
//! The vertex at polar angle θ and longitude φ of the unit sphere, scaled by
//! the semi-axes `√(2Iᵢh)`, is the start `xᵢ = √(2Iᵢh)·uᵢ`, which lies on
//! `H = h` exactly. Only distinct vertices are classified (one per pole, the
//! seam's copy taken from its twin). [`FateMapJob`] computes the map in the
//! background of the app's frames — a slice of the starts per frame, within a
//! time budget, so it works in the single-threaded page too — first on a
//! coarse mesh and then on a finer one, showing each as soon as it is
//! complete. `casimir fate --out` computes the finest level at once on
//! threads ([`colors_for`] and [`grid_starts`] are shared).

use std::sync::Arc;

use casimir_core::fate::{self, Fate, Outcome};
use casimir_core::{RigidBody, Setting};
use glam::DVec3;

/// The meshes, coarse to fine: `(rings, segments)`.
pub const LEVELS: [(u32, u32); 2] = [(24, 48), (48, 96)];
/// The longest a start is followed on the map.
pub const T_MAX: f64 = 3000.0;
/// The wall time the job may take per frame.
pub const FRAME_BUDGET_S: f64 = 0.006;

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

/// The distinct starts of a `rings × segments` mesh on the level `h`, and for
/// every mesh vertex the index of its start.
#[must_use]
pub fn grid_starts(
    body: &RigidBody,
    h: f64,
    rings: u32,
    segments: u32,
) -> (Vec<[f64; 3]>, Vec<usize>) {
    let semi = DVec3::from_array(body.inertia().map(|i| (2.0 * i * h).sqrt()));
    let mut starts = Vec::new();
    let mut index = Vec::with_capacity(((rings + 1) * (segments + 1)) as usize);
    for r in 0..=rings {
        let theta = std::f64::consts::PI * f64::from(r) / f64::from(rings);
        let pole = r == 0 || r == rings;
        let row_start = starts.len();
        for s in 0..=segments {
            if (pole && s > 0) || s == segments {
                // A pole's copies and the seam's repeat share their row's first start.
                index.push(row_start);
                continue;
            }
            let phi = std::f64::consts::TAU * f64::from(s) / f64::from(segments);
            let u = DVec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            index.push(starts.len());
            starts.push((semi * u).to_array());
        }
    }
    (starts, index)
}

/// The colour of every vertex: its start's fate, darkened by up to 35 %
/// as `√(t_settle / t_longest)` grows.
#[must_use]
pub fn colors_for(outcomes: &[Outcome], index: &[usize]) -> Vec<[f32; 4]> {
    let longest = outcomes
        .iter()
        .map(|o| o.t_settle)
        .fold(0.0, f64::max)
        .max(1e-9);
    index
        .iter()
        .map(|&i| {
            let o = &outcomes[i];
            let [r, g, b] = FATE_COLORS[o.fate.code() as usize];
            let dark = if o.fate == Fate::Unsettled {
                1.0
            } else {
                1.0 - 0.35 * (o.t_settle / longest).sqrt() as f32
            };
            [r * dark, g * dark, b * dark, 1.0]
        })
        .collect()
}

/// A complete level of the map.
#[derive(Clone, Debug)]
pub struct FinishedMap {
    /// Its mesh, `(rings, segments)`.
    pub level: (u32, u32),
    /// One colour per mesh vertex.
    pub colors: Arc<Vec<[f32; 4]>>,
    /// Identifies it (the renderer re-uploads a new one).
    pub id: u64,
}

/// The fate map computed a slice per frame.
#[derive(Default)]
pub struct FateMapJob {
    setting: Option<Setting>,
    body: Option<RigidBody>,
    level: usize,
    starts: Vec<[f64; 3]>,
    index: Vec<usize>,
    outcomes: Vec<Outcome>,
    /// The last complete level.
    pub done: Option<FinishedMap>,
    /// Counts per fate label of the last complete level.
    pub summary: Option<fate::Summary>,
    /// The starts and fates of the last complete level (what an export writes).
    pub outcomes_done: Option<Arc<Vec<Outcome>>>,
    /// Distinct starts per level.
    sizes: Vec<usize>,
}

impl FateMapJob {
    /// Works on the map of `setting` for about `budget_s` seconds (restarting
    /// if the setting changed).
    pub fn step(&mut self, setting: &Setting, budget_s: f64) {
        if self.setting.as_ref() != Some(setting) {
            *self = Self::default();
            let Ok(body) = setting.body() else { return };
            self.setting = Some(*setting);
            self.body = Some(body);
            let h = body.energy(&setting.x0);
            self.sizes = LEVELS
                .iter()
                .map(|&(r, s)| grid_starts(&body, h, r, s).0.len())
                .collect();
            self.start_level(0);
        }
        let Some(body) = self.body else { return };
        if self.level >= LEVELS.len() {
            return;
        }
        let start = web_time::Instant::now();
        while self.outcomes.len() < self.starts.len() {
            let x = self.starts[self.outcomes.len()];
            self.outcomes.push(fate::classify(&body, &x, T_MAX));
            if start.elapsed().as_secs_f64() > budget_s {
                return;
            }
        }
        let colors = colors_for(&self.outcomes, &self.index);
        let id = self.done.as_ref().map_or(1, |d| d.id + 1);
        self.done = Some(FinishedMap {
            level: LEVELS[self.level],
            colors: Arc::new(colors),
            id,
        });
        self.summary = Some(fate::summary(&self.outcomes));
        self.outcomes_done = Some(Arc::new(self.outcomes.clone()));
        self.start_level(self.level + 1);
    }

    fn start_level(&mut self, level: usize) {
        self.level = level;
        self.outcomes.clear();
        let (Some(body), Some(setting)) = (self.body, self.setting) else {
            return;
        };
        if let Some(&(rings, segments)) = LEVELS.get(level) {
            let h = body.energy(&setting.x0);
            (self.starts, self.index) = grid_starts(&body, h, rings, segments);
        }
    }

    /// `(starts classified, starts in all levels)`.
    #[must_use]
    pub fn progress(&self) -> (usize, usize) {
        let level = self.level.min(self.sizes.len());
        let current = if self.level < LEVELS.len() {
            self.outcomes.len()
        } else {
            0
        };
        (
            self.sizes[..level].iter().sum::<usize>() + current,
            self.sizes.iter().sum(),
        )
    }

    /// Whether every level is done.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.level >= LEVELS.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_lies_on_the_level_and_indexes_every_vertex() {
        let body = RigidBody::paper();
        let h = body.energy(&[-0.1, 0.2, 0.175]);
        let (rings, segments) = LEVELS[0];
        let (starts, index) = grid_starts(&body, h, rings, segments);
        assert_eq!(index.len(), ((rings + 1) * (segments + 1)) as usize);
        // Two poles, and each inner ring once without its seam copy.
        assert_eq!(starts.len(), 2 + ((rings - 1) * segments) as usize);
        assert!(index.iter().all(|&i| i < starts.len()));
        for x in &starts {
            assert!(((body.energy(x) - h) / h).abs() < 1e-13, "{x:?}");
        }
        // The seam vertex of a ring is its first vertex's start.
        let row = (segments + 1) as usize;
        assert_eq!(index[row * 3 + segments as usize], index[row * 3]);
    }

    #[test]
    fn the_job_finishes_every_level_and_colours_by_fate() {
        let setting = Setting::paper();
        let mut job = FateMapJob::default();
        for _ in 0..100_000 {
            job.step(&setting, 1.0);
            if job.finished() {
                break;
            }
        }
        assert!(job.finished());
        let (done, total) = job.progress();
        assert_eq!(done, total);
        let map = job.done.as_ref().unwrap();
        assert_eq!(map.level, LEVELS[LEVELS.len() - 1]);
        let colors = &map.colors;
        // Case I: every start ends at one of the minor axis's ends (blue),
        // but for the mesh vertices that are themselves the other four
        // equilibria (fixed points: they stay where they are).
        let summary = job.summary.as_ref().unwrap();
        let elsewhere: usize = summary
            .counts
            .iter()
            .filter(|(l, _)| l != "+3" && l != "-3")
            .map(|(_, n)| n)
            .sum();
        assert!(elsewhere <= 4, "{summary:?}");
        let blue = colors.iter().filter(|c| c[2] > c[0]).count();
        assert!(blue + 4 * 97 >= colors.len(), "{blue} of {}", colors.len());
    }
}
