//! Basin stability across a parameter: the fate of every start on the level
//! of `x₀`, for each value of one parameter, as fractions per attractor.
//!
//! A [`Sweep`] is a base [`Setting`] (the rigid body), one [`Parameter`]
//! (`m0`, an inertia `I1`/`I2`/`I3`, or the gain `k`) over an evenly spaced
//! [`Range`], and the starts: the `(θ, φ)` grid of the energy ellipsoid
//! ([`crate::ensembles::fate_grid::grid`], its chart) or a Fibonacci lattice
//! of `n` points. Each value gives one [`Row`] per fate seen: its count and
//! fraction (every value's fractions add up to 1, `none` included), the share
//! of the level that Theorem 3.4's certified neighbourhood of that attractor
//! covers, and the median settle time. A value whose setting is refused
//! (equal inertias, say) is a row with fate `error` that says why; the sweep
//! goes on.
//!
//! **Matching.** The rigid body's attractors are axis ends `±√(2Iⱼh)eⱼ` and
//! the critical orbit, each named by where it is (`+3`, `cycle`): a label
//! names the same attractor from one value to the next as long as its point
//! moves continuously, which it does as the inertias and `M₀` move.
//! [`transitions`] reports an attractor that appears or vanishes between two
//! values, never relabels one.
//!
//! **Shards.** [`Sweep::shard_indices`] gives shard `i` of `n` the values
//! `i, i + n, i + 2n, …`: deterministic from the arguments, so shards run
//! anywhere (a Slurm job array, a Kubernetes Indexed Job) and merge back to
//! the unsharded rows. [`Sweep::key`] names the sweep (a hash of everything
//! that decides its rows), so a merge can refuse parts of different sweeps.

use crate::base::error::number;
use crate::ensembles::fate::{self, Fate, Outcome};
use crate::ensembles::fate_grid;
use crate::runs::simulation::Setting;
use crate::systems::case::Case;
use crate::systems::rigid_body::RigidBody;
use crate::verify::neighbourhood::rigid_body_neighbourhoods;

/// The most values a sweep takes.
pub const MAX_VALUES: usize = 4096;

/// The parameter a sweep moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    /// The Casimir parameter `M₀` (Case III, the Remark).
    M0,
    /// The inertia `I₁`, `I₂` or `I₃` (0-based index).
    Inertia(usize),
    /// The dissipation gain `k`.
    Gain,
}

impl Parameter {
    /// Its name, as `--param` takes it and the output's column is called.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::M0 => "m0",
            Self::Inertia(0) => "I1",
            Self::Inertia(1) => "I2",
            Self::Inertia(_) => "I3",
            Self::Gain => "k",
        }
    }

    /// The parameter of a name.
    ///
    /// # Errors
    /// A name the rigid body has no parameter of, with the ones it has.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name.trim() {
            "m0" | "M0" => Ok(Self::M0),
            "I1" => Ok(Self::Inertia(0)),
            "I2" => Ok(Self::Inertia(1)),
            "I3" => Ok(Self::Inertia(2)),
            "k" | "gain" => Ok(Self::Gain),
            other => Err(format!(
                "'{other}' is not a parameter of the rigid body; it has m0, I1, I2, I3 and k (the gain)"
            )),
        }
    }

    /// `base` with this parameter set to `value`.
    #[must_use]
    pub fn apply(self, base: &Setting, value: f64) -> Setting {
        let mut s = *base;
        match self {
            Self::M0 => {
                s.case = match s.case {
                    Case::IC1 { .. } => Case::IC1 { m0: value },
                    _ => Case::III { m0: value },
                };
            }
            Self::Inertia(i) => s.inertia[i] = value,
            Self::Gain => s.gain = value,
        }
        s
    }
}

/// `count ≥ 2` evenly spaced values from `start` to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The first value.
    pub start: f64,
    /// The last value.
    pub end: f64,
    /// How many.
    pub count: usize,
}

impl Range {
    /// The `i`-th value, rounded to 12 significant digits (so that
    /// `0.1:0.9:5` gives 0.3, not 0.30000000000000004).
    #[must_use]
    pub fn value(&self, i: usize) -> f64 {
        if i + 1 == self.count {
            return self.end;
        }
        let v = self.start + (self.end - self.start) * i as f64 / (self.count - 1) as f64;
        format!("{v:.11e}").parse().unwrap_or(v)
    }
}

/// `NAME=START:END:COUNT`, as `--param` takes it.
///
/// # Errors
/// A malformed text, a parameter the rigid body does not have, a range that
/// is not finite, or fewer than 2 or more than [`MAX_VALUES`] values.
pub fn parse_param(text: &str) -> Result<(Parameter, Range), String> {
    let (name, range) = parse_named(text)?;
    Ok((Parameter::parse(&name)?, range))
}

/// `NAME=START:END:COUNT` for a parameter of any name (a formula's, say):
/// the name as written and the range.
///
/// # Errors
/// A malformed text, a range that is not finite, or fewer than 2 or more
/// than [`MAX_VALUES`] values.
pub fn parse_named(text: &str) -> Result<(String, Range), String> {
    let (name, range) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=START:END:COUNT (m0=0.1:0.9:17), got '{text}'"))?;
    let parts: Vec<&str> = range.split(':').collect();
    let [start, end, count] = parts[..] else {
        return Err(format!(
            "expected NAME=START:END:COUNT (m0=0.1:0.9:17), got '{text}'"
        ));
    };
    let number = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("'{s}' is not a finite number"))
    };
    let (start, end) = (number(start)?, number(end)?);
    let count: usize = count
        .trim()
        .parse()
        .map_err(|_| format!("'{count}' is not a whole number of values"))?;
    if count < 2 {
        return Err(format!(
            "{count} value{}: a sweep needs at least 2",
            if count == 1 { "" } else { "s" }
        ));
    }
    if count > MAX_VALUES {
        return Err(format!(
            "{count} values is more than the limit of {MAX_VALUES}"
        ));
    }
    Ok((name.trim().to_owned(), Range { start, end, count }))
}

/// The starts of each value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Starts {
    /// The `rows × cols` `(θ, φ)` grid of the energy ellipsoid.
    Grid(usize, usize),
    /// A Fibonacci lattice of `n` points on it.
    Lattice(usize),
}

impl Starts {
    /// How many starts.
    #[must_use]
    pub fn count(self) -> usize {
        match self {
            Self::Grid(r, c) => r * c,
            Self::Lattice(n) => n,
        }
    }

    fn describe(self) -> String {
        match self {
            Self::Grid(r, c) => format!("grid {r}x{c}"),
            Self::Lattice(n) => format!("n {n}"),
        }
    }
}

/// A sweep (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The setting the parameter moves in (its `x₀` fixes the level).
    pub base: Setting,
    /// The parameter.
    pub parameter: Parameter,
    /// Its values.
    pub range: Range,
    /// The starts of each value.
    pub starts: Starts,
    /// How long a start may take to settle.
    pub t_max: f64,
}

/// One fate at one value.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The value's index in the range.
    pub index: usize,
    /// The parameter's value.
    pub value: f64,
    /// The fate's label (`+3`, `-1`, `cycle`, `none`; `error` for a value
    /// whose setting was refused).
    pub fate: String,
    /// How many starts end there.
    pub count: usize,
    /// `count` over the value's starts.
    pub fraction: f64,
    /// The share of the level inside Theorem 3.4's certified neighbourhood
    /// of this attractor (0 where none is certified).
    pub certified: f64,
    /// The median settle time of the starts that end there (`None` for
    /// `none` and `error`).
    pub median_t_settle: Option<f64>,
    /// Why the value failed, for fate `error`.
    pub error: Option<String>,
}

/// One value of a sweep, ready to classify ([`Sweep::value_at`]): the app
/// classifies its starts a few per frame, the command line all at once.
#[derive(Clone, Debug)]
pub struct Value {
    /// Its index in the range.
    pub index: usize,
    /// The parameter's value.
    pub value: f64,
    /// Its rigid body.
    pub body: RigidBody,
    /// The level `H(x₀)`.
    pub h: f64,
    /// The starts on it.
    pub starts: Vec<crate::base::vector::Vector<3>>,
}

impl Value {
    /// The rows of its `outcomes` (one per start, in order).
    #[must_use]
    pub fn rows(&self, outcomes: &[Outcome]) -> Vec<Row> {
        rows_of(self.index, self.value, &self.body, self.h, outcomes)
    }
}

/// How many grid cells the certified neighbourhoods are computed on.
const CERTIFIED_GRID: (usize, usize) = (64, 128);

impl Sweep {
    /// A key for everything that decides the rows (a hash of the setting,
    /// the parameter, the range, the starts and `t_max`): parts of one
    /// sweep share it.
    #[must_use]
    pub fn key(&self) -> String {
        let text = format!(
            "{:?}|{}|{}:{}:{}|{}|{}",
            self.base,
            self.parameter.name(),
            self.range.start,
            self.range.end,
            self.range.count,
            self.starts.describe(),
            self.t_max
        );
        key_of(&text)
    }

    /// The indices of shard `i` of `n`: `i, i + n, …` below the count.
    ///
    /// # Errors
    /// `n = 0` or `i ≥ n`.
    pub fn shard_indices(&self, shard: (usize, usize)) -> Result<Vec<usize>, String> {
        shard_indices(self.range.count, shard)
    }

    /// The value with index `index`, ready to classify: its body, level and
    /// starts, or the `error` row of a value whose setting is refused.
    ///
    /// # Errors
    /// The row that says why the value cannot run.
    pub fn value_at(&self, index: usize) -> Result<Value, Row> {
        let value = self.range.value(index);
        let setting = self.parameter.apply(&self.base, value);
        let error_row = |message: String| Row {
            index,
            value,
            fate: "error".to_owned(),
            count: 0,
            fraction: 1.0,
            certified: 0.0,
            median_t_settle: None,
            error: Some(message),
        };
        let body = setting.body().map_err(|e| {
            error_row(format!(
                "{} = {}: {e}",
                self.parameter.name(),
                number(value)
            ))
        })?;
        let h = body.energy(&setting.x0);
        if !(h > 0.0 && h.is_finite()) {
            return Err(error_row(format!(
                "H(x0) = {} has no level to map",
                number(h)
            )));
        }
        let starts = match self.starts {
            Starts::Grid(rows, cols) => fate_grid::grid(&body, h, rows, cols),
            Starts::Lattice(n) => fate::lattice(&body, h, n),
        };
        Ok(Value {
            index,
            value,
            body,
            h,
            starts,
        })
    }

    /// The rows of the value with index `index`, classified on `threads`.
    #[must_use]
    pub fn rows_at(&self, index: usize, threads: usize) -> Vec<Row> {
        match self.value_at(index) {
            Ok(v) => {
                let outcomes = fate::map(&v.body, &v.starts, self.t_max, threads);
                v.rows(&outcomes)
            }
            Err(row) => vec![row],
        }
    }

    /// Every row of the indices, in order.
    #[must_use]
    pub fn rows(&self, indices: &[usize], threads: usize) -> Vec<Row> {
        indices
            .iter()
            .flat_map(|&i| self.rows_at(i, threads))
            .collect()
    }
}

/// A sweep's key from the text of everything that decides its rows: FNV-1a,
/// 64 bits, deterministic on every machine.
#[must_use]
pub fn key_of(text: &str) -> String {
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// The indices of shard `i` of `n` of `count` values: `i, i + n, …`.
///
/// # Errors
/// `n = 0` or `i ≥ n`.
pub fn shard_indices(count: usize, (i, n): (usize, usize)) -> Result<Vec<usize>, String> {
    if n == 0 || i >= n {
        return Err(format!(
            "shard {i}/{n}: the shard is I/N with 0 ≤ I < N (0-based, as Slurm's SLURM_ARRAY_TASK_ID)"
        ));
    }
    Ok((i..count).step_by(n).collect())
}

/// The rows of one value's outcomes: one per fate seen, in label order.
fn rows_of(index: usize, value: f64, body: &RigidBody, h: f64, outcomes: &[Outcome]) -> Vec<Row> {
    let (rows, cols) = CERTIFIED_GRID;
    let hoods = rigid_body_neighbourhoods(body, h, rows, cols);
    let mut fates: Vec<Fate> = Vec::new();
    for o in outcomes {
        if !fates.contains(&o.fate) {
            fates.push(o.fate);
        }
    }
    let mut out: Vec<Row> = fates
        .into_iter()
        .map(|f| {
            let mut times: Vec<f64> = outcomes
                .iter()
                .filter(|o| o.fate == f && f != Fate::Unsettled)
                .map(|o| o.t_settle)
                .collect();
            times.sort_by(f64::total_cmp);
            let count = outcomes.iter().filter(|o| o.fate == f).count();
            Row {
                index,
                value,
                fate: f.label(),
                count,
                fraction: count as f64 / outcomes.len().max(1) as f64,
                certified: hoods
                    .iter()
                    .filter(|n| n.fate == f)
                    .fold(0.0, |s, n| s + n.fraction),
                median_t_settle: fate::median(&times),
                error: None,
            }
        })
        .collect();
    out.sort_by(|a, b| a.fate.cmp(&b.fate));
    out
}

/// What changes between consecutive values: `"+1 appears at m0 = 0.35"`,
/// `"cycle vanishes after m0 = 0.3"`, in the order of the values.
#[must_use]
pub fn transitions(name: &str, rows: &[Row]) -> Vec<String> {
    let mut indices: Vec<usize> = rows.iter().map(|r| r.index).collect();
    indices.dedup();
    let fates_at = |i: usize| -> Vec<&str> {
        rows.iter()
            .filter(|r| r.index == i && r.fate != "none" && r.fate != "error" && r.count > 0)
            .map(|r| r.fate.as_str())
            .collect()
    };
    let value_at = |i: usize| rows.iter().find(|r| r.index == i).map_or(0.0, |r| r.value);
    let mut out = Vec::new();
    for pair in indices.windows(2) {
        let (before, after) = (fates_at(pair[0]), fates_at(pair[1]));
        for f in &after {
            if !before.contains(f) {
                out.push(format!(
                    "{f} appears at {name} = {}",
                    number(value_at(pair[1]))
                ));
            }
        }
        for f in &before {
            if !after.contains(f) {
                out.push(format!(
                    "{f} vanishes after {name} = {}",
                    number(value_at(pair[0]))
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case_iii_sweep(count: usize) -> Sweep {
        let mut base = Setting::paper();
        base.case = Case::III { m0: 0.6 };
        base.x0 = [0.5, 0.1, -0.08];
        Sweep {
            base,
            parameter: Parameter::M0,
            range: Range {
                start: 0.1,
                end: 0.9,
                count,
            },
            starts: Starts::Grid(8, 16),
            t_max: 1500.0,
        }
    }

    #[test]
    fn the_range_and_the_shards_cover_every_value_once() {
        let s = case_iii_sweep(17);
        assert_eq!(s.range.value(0), 0.1);
        assert_eq!(s.range.value(16), 0.9);
        assert_eq!(s.range.value(8), 0.5);
        assert_eq!(s.range.value(4), 0.3);
        let mut all: Vec<usize> = (0..4)
            .flat_map(|i| s.shard_indices((i, 4)).unwrap())
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..17).collect::<Vec<_>>());
        assert!(s.shard_indices((3, 2)).is_err());
        assert!(s.shard_indices((0, 0)).is_err());
    }

    #[test]
    fn bad_ranges_and_parameters_are_refused() {
        assert!(
            parse_param("m0=0.1:0.9:1")
                .unwrap_err()
                .contains("at least 2")
        );
        assert!(
            parse_param("zz=0:1:3")
                .unwrap_err()
                .contains("not a parameter")
        );
        assert!(parse_param("m0=0.1:0.9").is_err());
        assert!(parse_param("m0=0.1:nan:3").is_err());
        assert_eq!(parse_param("I2=1.2:3:5").unwrap().0, Parameter::Inertia(1));
    }

    #[test]
    fn each_value_s_fractions_add_up_to_one_and_a_refused_value_is_a_row() {
        let s = case_iii_sweep(3);
        let rows = s.rows(&[0, 1, 2], 2);
        for i in 0..3 {
            let total: f64 = rows
                .iter()
                .filter(|r| r.index == i)
                .map(|r| r.fraction)
                .sum();
            assert!((total - 1.0).abs() < 1e-12, "value {i}: {total}");
        }
        // I2 = −1 is refused, and the sweep goes on.
        let mut degenerate = case_iii_sweep(2);
        degenerate.parameter = Parameter::Inertia(1);
        degenerate.range = Range {
            start: -1.0,
            end: 2.0,
            count: 2,
        };
        let rows = degenerate.rows(&[0, 1], 2);
        assert_eq!(rows[0].fate, "error", "{rows:?}");
        assert!(
            rows[0].error.as_deref().is_some_and(|e| e.contains("I2")),
            "{rows:?}"
        );
        assert!(rows[1..].iter().all(|r| r.fate != "error"));
    }

    #[test]
    fn the_key_tells_sweeps_apart() {
        let a = case_iii_sweep(17);
        let mut b = a.clone();
        assert_eq!(a.key(), b.key());
        b.t_max = 1000.0;
        assert_ne!(a.key(), b.key());
    }

    #[test]
    fn transitions_say_what_appears_and_vanishes() {
        let row = |index: usize, fate: &str| Row {
            index,
            value: index as f64,
            fate: fate.to_owned(),
            count: 1,
            fraction: 0.5,
            certified: 0.0,
            median_t_settle: None,
            error: None,
        };
        let rows = [row(0, "+1"), row(0, "cycle"), row(1, "+1"), row(1, "-1")];
        assert_eq!(
            transitions("m0", &rows),
            vec!["-1 appears at m0 = 1", "cycle vanishes after m0 = 0"]
        );
    }
}
