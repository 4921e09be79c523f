//! The fate map of a system on ℝⁿ: the basins on a 2-D slice of the level
//! through x0 ([`casimir_core::poisson_fate::Slice`], the chart
//! `casimir fate --grid` lays its cells on), computed in the background of
//! the app's frames and drawn as an image in its own window.
//!
//! [`RnFateMap`] computes the square grids [`LEVELS`] one after the other,
//! a time budget per frame (it works in the single-threaded page too), and
//! shows each when it is complete. A level first takes every cell's point
//! of the plane onto the level `{H = h, Kⱼ = kⱼ}` (a cell whose point does
//! not reach it is `off`); on the first level every other cell is followed
//! to rest (DOP853 at rtol 1e-10 as the CLI follows it, the cells in lock
//! step over blocks of the field: [`casimir_core::rn_lockstep::Flock`],
//! kept from frame to frame). Each next level doubles the resolution
//! and follows only the cells whose coarse cell or one of its eight
//! neighbours has another fate; the rest take their coarse cell's fate, and
//! a followed cell whose fate differs from a neighbour that took its fate
//! so has that neighbour followed too, until they agree. The work follows
//! the boundaries between basins, not their area (as the rigid body's map
//! refines, [`crate::cloud::fate_map`]).
//!
//! The finished level is a [`FateTable`], the CLI's: the fates CSV export
//! and `casimir fate --grid` on ℝⁿ write it with [`write_csv`], and its
//! image is [`pixels`] (`--equirect`).

use std::collections::VecDeque;
use std::io::Write;
use std::sync::Arc;

use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::poisson_fate::{Slice, name_fates, onto_level};
use casimir_core::rn_lockstep::{Added, Flock, Outcome};
use casimir_core::unified::fates::FateTable;

/// The grids' sides, coarse to fine; each twice the one before.
pub const LEVELS: [usize; 4] = [16, 32, 64, 128];
/// The longest a start is followed (`casimir fate`'s default `--t-max`).
pub const T_MAX: f64 = 3000.0;
/// The slice's half-width relative to `|x0|` (`casimir fate --half-width`'s
/// default).
pub const HALF_WIDTH: f64 = 1.0;
/// The wall time the map may take per frame.
pub const FRAME_BUDGET_S: f64 = 0.006;

/// What the map is of: the system (by identity), the start and the two
/// variables the slice runs along.
#[derive(Clone, Debug, PartialEq)]
struct Key {
    system: usize,
    x0: Vec<f64>,
    axes: (usize, usize),
}

/// A level in the making.
struct Work {
    side: usize,
    table: FateTable,
    /// Cells whose point has been taken onto the level so far.
    prepared: usize,
    /// Each cell's start on the level (`None`: off it).
    starts: Vec<Option<Vec<f64>>>,
    /// Whether a cell's label is its coarse cell's, not followed.
    inherited: Vec<bool>,
    queued: Vec<bool>,
    queue: VecDeque<usize>,
    /// Cells followed to rest on this level.
    followed: usize,
    /// The cells being followed, in lock step.
    flock: Flock,
}

/// The ℝⁿ fate map job (module docs).
#[derive(Default)]
pub struct RnFateMap {
    key: Option<Key>,
    slice: Option<Slice>,
    h: f64,
    k: Vec<f64>,
    critical: Vec<Critical>,
    level: usize,
    work: Option<Work>,
    /// The finest level finished, and how many of its cells were followed.
    pub done: Option<(FateTable, usize)>,
    /// Why there is no map (the slice's two variables span no plane).
    pub error: Option<String>,
    /// Bumped whenever `done` changes, for the window's texture.
    pub generation: u64,
}

impl RnFateMap {
    /// Whether the map is of this system, start and slice.
    fn is_of(&self, system: &Arc<PoissonSystem>, x0: &[f64], axes: (usize, usize)) -> bool {
        self.key.as_ref().is_some_and(|k| {
            k.system == Arc::as_ptr(system) as usize && k.x0 == x0 && k.axes == axes
        })
    }

    /// Whether a step has anything to do for this system.
    #[must_use]
    pub fn needs_work(
        &self,
        system: &Arc<PoissonSystem>,
        x0: &[f64],
        axes: (usize, usize),
    ) -> bool {
        !self.is_of(system, x0, axes) || self.work.is_some()
    }

    /// The two variables the slice runs along (`(0, 1)` before any map).
    #[must_use]
    pub fn axes(&self) -> (usize, usize) {
        self.key.as_ref().map_or((0, 1), |k| k.axes)
    }

    /// Works on the map for about `budget_s` seconds, starting afresh when
    /// the system, start or slice changed.
    pub fn step(
        &mut self,
        system: &Arc<PoissonSystem>,
        x0: &[f64],
        axes: (usize, usize),
        budget_s: f64,
    ) {
        if !self.is_of(system, x0, axes) {
            self.restart(system, x0, axes);
        }
        let clock = web_time::Instant::now();
        while let Some(work) = &mut self.work {
            if clock.elapsed().as_secs_f64() >= budget_s {
                return;
            }
            let n = work.side * work.side;
            if work.prepared < n {
                self.prepare_one(system);
                continue;
            }
            // Free lanes take the next cells; a start with no run (none
            // here: every start is on the level) is done at once.
            let mut finished = Vec::new();
            while work.flock.has_room() {
                let Some(cell) = work.queue.pop_front() else {
                    break;
                };
                let Some(start) = &work.starts[cell] else {
                    continue;
                };
                if let Added::Finished(outcome) = work.flock.add(system, cell, start) {
                    finished.push((cell, outcome));
                }
            }
            if finished.is_empty() && work.flock.is_empty() && work.queue.is_empty() {
                self.finish();
                continue;
            }
            work.flock
                .round(system, &mut |cell, outcome| finished.push((cell, outcome)));
            for (cell, outcome) in finished {
                self.record(system, x0, cell, outcome);
            }
        }
    }

    /// A fresh map: the critical points as `casimir fate --grid` finds them
    /// ([`casimir_core::unified::system::poisson_level`]), so that its
    /// `eq<k>` are the CLI's.
    fn restart(&mut self, system: &Arc<PoissonSystem>, x0: &[f64], axes: (usize, usize)) {
        let generation = self.generation + 1;
        *self = Self {
            key: Some(Key {
                system: Arc::as_ptr(system) as usize,
                x0: x0.to_vec(),
                axes,
            }),
            critical: casimir_core::unified::system::poisson_level(system, x0),
            h: system.energy(x0),
            k: system.kept_values(x0),
            generation,
            ..Self::default()
        };
        let reach = HALF_WIDTH * casimir_core::base::linalg::dot(x0, x0).sqrt().max(1e-3);
        self.slice = Slice::along(system, x0, axes, reach);
        if self.slice.is_none() {
            let names = system.names();
            self.error = Some(format!(
                "{} and {} do not span a plane of the level's tangent space at x0; choose two other variables",
                names[axes.0], names[axes.1]
            ));
            return;
        }
        self.work = Some(self.new_work(system.names().to_vec(), LEVELS[0]));
    }

    fn new_work(&self, names: Vec<String>, side: usize) -> Work {
        let n = side * side;
        let dim = names.len();
        Work {
            side,
            table: FateTable {
                names,
                grid: Some((side, side)),
                slice: self.slice.clone(),
                labels: vec![String::new(); n],
                t_settle: vec![f64::NAN; n],
                ..FateTable::default()
            },
            prepared: 0,
            starts: Vec::with_capacity(n),
            inherited: vec![false; n],
            queued: vec![false; n],
            queue: VecDeque::new(),
            followed: 0,
            flock: Flock::new(dim, T_MAX),
        }
    }

    /// Takes the next cell's point onto the level; after the last, decides
    /// which cells to follow.
    fn prepare_one(&mut self, system: &PoissonSystem) {
        let (Some(work), Some(slice)) = (&mut self.work, &self.slice) else {
            return;
        };
        let side = work.side;
        let c = work.prepared;
        let point = slice.point((side, side), (c / side, c % side));
        work.starts
            .push(onto_level(system, &point, self.h, &self.k));
        work.prepared += 1;
        if work.prepared < side * side {
            return;
        }
        let coarse = self.done.as_ref().map(|(t, _)| t);
        for c in 0..side * side {
            if work.starts[c].is_none() {
                work.table.labels[c] = "off".to_owned();
                continue;
            }
            match coarse.and_then(|t| uniform_parent(t, side, c)) {
                Some((label, t)) => {
                    work.table.labels[c] = label;
                    work.table.t_settle[c] = t;
                    work.inherited[c] = true;
                }
                None => {
                    work.queued[c] = true;
                    work.queue.push_back(c);
                }
            }
        }
    }

    /// Names the fate of a cell followed to rest and has its inherited
    /// neighbours of another fate followed too.
    fn record(&mut self, system: &PoissonSystem, x0: &[f64], cell: usize, outcome: Outcome) {
        let Some(work) = &mut self.work else { return };
        let Some(start) = &work.starts[cell] else {
            return;
        };
        let fate = name_fates(
            system,
            x0,
            std::slice::from_ref(start),
            vec![outcome],
            &mut self.critical,
        );
        let (label, t) = fate.first().map_or(("none".to_owned(), f64::NAN), |f| {
            (
                f.fate.map_or("none".to_owned(), |k| format!("eq{}", k + 1)),
                f.t_settle.unwrap_or(f64::NAN),
            )
        });
        work.followed += 1;
        work.inherited[cell] = false;
        let side = work.side;
        let (i, j) = (cell / side, cell % side);
        for (di, dj) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            let (ni, nj) = (i as isize + di, j as isize + dj);
            if ni < 0 || nj < 0 || ni >= side as isize || nj >= side as isize {
                continue;
            }
            let m = ni as usize * side + nj as usize;
            if work.inherited[m] && !work.queued[m] && work.table.labels[m] != label {
                work.queued[m] = true;
                work.inherited[m] = false;
                work.queue.push_back(m);
            }
        }
        work.table.labels[cell] = label;
        work.table.t_settle[cell] = t;
    }

    /// Shows the level just finished and starts the next.
    fn finish(&mut self) {
        let Some(mut work) = self.work.take() else {
            return;
        };
        let n = work.table.names.len();
        work.table.starts = work
            .starts
            .iter()
            .flat_map(|s| s.clone().unwrap_or_else(|| vec![f64::NAN; n]))
            .collect();
        work.table.criticals = self
            .critical
            .iter()
            .map(casimir_core::unified::Critical::from)
            .collect();
        self.done = Some((work.table, work.followed));
        self.generation += 1;
        self.level += 1;
        if let (Some(&side), Some((done, _))) = (LEVELS.get(self.level), &self.done) {
            self.work = Some(self.new_work(done.names.clone(), side));
        }
    }

    /// Whether every level is done (or there is nothing to do).
    #[must_use]
    pub fn finished(&self) -> bool {
        self.work.is_none()
    }

    /// The level in the making: its side and the share of its cells done
    /// (points taken onto the level, then cells followed).
    #[must_use]
    pub fn progress(&self) -> Option<(usize, f64)> {
        self.work.as_ref().map(|w| {
            let n = (w.side * w.side) as f64;
            let left = w.queue.len() as f64;
            let share = if w.prepared < w.side * w.side {
                0.5 * w.prepared as f64 / n
            } else {
                0.5 + 0.5 * (1.0 - left / (left + w.followed as f64).max(1.0))
            };
            (w.side, share)
        })
    }

    /// The map's lines for the window and the page: the level shown, the
    /// share of each fate, the level in the making.
    #[must_use]
    pub fn status(&self) -> Vec<String> {
        let mut lines = Vec::new();
        if let Some(e) = &self.error {
            lines.push(format!("no slice: {e}"));
        }
        if let Some((table, followed)) = &self.done {
            let (side, _) = table.grid.unwrap_or_default();
            let shares: Vec<String> = table
                .fractions()
                .iter()
                .map(|(l, f)| format!("{l} {:.1} %", 100.0 * f))
                .collect();
            lines.push(format!(
                "{side}×{side} cells ({followed} followed): {}",
                shares.join(", ")
            ));
        }
        if let Some((side, share)) = self.progress() {
            lines.push(format!("computing {side}×{side}: {:.0} %", 100.0 * share));
        }
        lines
    }

    /// The page's `state().fate_map` on ℝⁿ: `{ kind: "slice", axes, done:
    /// [rows, cols] | null, followed, fractions: {label: share}, computing:
    /// {grid, share} | null, error }`.
    #[must_use]
    pub fn state(&self) -> serde_json::Value {
        let done = self.done.as_ref();
        serde_json::json!({
            "kind": "slice",
            "axes": self.key.as_ref().map(|k| [k.axes.0, k.axes.1]),
            "done": done.and_then(|(t, _)| t.grid).map(|(r, c)| [r, c]),
            "followed": done.map(|(_, f)| f),
            "fractions": done.map(|(t, _)| t.fractions().into_iter().collect::<std::collections::BTreeMap<_, _>>()),
            "computing": self.progress().map(|(side, share)| serde_json::json!({"grid": [side, side], "share": share})),
            "error": self.error,
        })
    }
}

/// The label and settling time of the coarse cell over fine cell `c` of a
/// `side × side` grid, where that cell and its eight neighbours (those in
/// the grid) all have it and it is a fate, not `off`.
fn uniform_parent(coarse: &FateTable, side: usize, c: usize) -> Option<(String, f64)> {
    let (rows, cols) = coarse.grid?;
    let (pi, pj) = ((c / side) / 2, (c % side) / 2);
    let label = &coarse.labels[pi * cols + pj];
    if label == "off" {
        return None;
    }
    for di in -1..=1_isize {
        for dj in -1..=1_isize {
            let (i, j) = (pi as isize + di, pj as isize + dj);
            if i < 0 || j < 0 || i >= rows as isize || j >= cols as isize {
                continue;
            }
            if &coarse.labels[i as usize * cols + j as usize] != label {
                return None;
            }
        }
    }
    Some((label.clone(), coarse.t_settle[pi * cols + pj]))
}

/// The label's number `k` of `eq<k>` (1-based), if it is one.
fn eq_number(label: &str) -> Option<usize> {
    label.strip_prefix("eq").and_then(|k| k.parse().ok())
}

/// A slice's grid as RGBA, row 0 at the top (`+b`), a pixel a cell in its
/// fate's colour (eq1…eq6 as on a typed level, `none` and later points
/// grey), darker the later it settled, a cell off the level transparent.
#[must_use]
pub fn pixels(table: &FateTable) -> Vec<[u8; 4]> {
    let longest = table
        .t_settle
        .iter()
        .copied()
        .filter(|t| t.is_finite())
        .fold(1e-9, f64::max);
    table
        .labels
        .iter()
        .zip(&table.t_settle)
        .map(|(label, &t)| {
            if label == "off" {
                return [0; 4];
            }
            let code = eq_number(label).filter(|&k| k <= 6).unwrap_or(0);
            let [r, g, b] = crate::cloud::fate_map::FATE_COLORS[code];
            let k = if t.is_finite() {
                crate::cloud::fate_map::settle_shade(t, longest)
            } else {
                1.0
            };
            let byte = |v: f32| (v.clamp(0.0, 1.0) * k * 255.0).round() as u8;
            [byte(r), byte(g), byte(b), 255]
        })
        .collect()
}

/// A slice's grid as CSV `i,j,<vars>,fate,t_settle,<e_vars>`, row by row (a
/// cell off the level: `off`, no coordinates), as `casimir fate --grid`
/// writes it on ℝⁿ.
///
/// # Errors
/// The writer's.
pub fn write_csv(out: &mut dyn Write, table: &FateTable) -> std::io::Result<()> {
    let cols = table.grid.map_or(1, |(_, c)| c.max(1));
    let names = &table.names;
    let ends: Vec<String> = names.iter().map(|v| format!("e_{v}")).collect();
    writeln!(
        out,
        "i,j,{},fate,t_settle,{}",
        names.join(","),
        ends.join(",")
    )?;
    let n = names.len();
    let blank = vec![String::new(); n];
    for (c, label) in table.labels.iter().enumerate() {
        let x: Vec<String> = if label == "off" {
            blank.clone()
        } else {
            table.starts[c * n..(c + 1) * n]
                .iter()
                .map(f64::to_string)
                .collect()
        };
        let e: Vec<String> = match eq_number(label) {
            Some(k) => table.criticals[k - 1]
                .x
                .iter()
                .map(f64::to_string)
                .collect(),
            None => blank.clone(),
        };
        let t = table.t_settle[c];
        let t = if t.is_nan() {
            String::new()
        } else {
            t.to_string()
        };
        writeln!(
            out,
            "{},{},{},{label},{t},{}",
            c / cols,
            c % cols,
            x.join(","),
            e.join(",")
        )?;
    }
    Ok(())
}
