//! The sweep of one parameter of a typed system or a system on ℝⁿ (a
//! formula's parameter such as the rotor's `k`, or the gain `gain`): each
//! value's system compiled from the text with the parameter set, its starts
//! classified by [`crate::unified::fates()`], one [`Row`] per fate as the rigid
//! body's sweep writes them.
//!
//! **Matching.** A typed or ℝⁿ fate is "the `k`-th critical point of this
//! value's list", and the lists of two values need not agree in order. Each
//! attracting critical point (Theorem 3.4: asymptotically stable) is
//! followed from value to value instead: the attractors of value `i` are
//! matched to those of value `i − 1` by distance (the nearest within
//! [`MATCH_DISTANCE`] of the level's size, each used once, nearest pairs
//! first), a matched one keeps its name `A1`, `A2`, …, an unmatched one
//! gets the next new name, and one that finds no successor vanishes there
//! ([`super::sweep::transitions`] says so). The chain of critical points is
//! computed from the first value on by every shard (it is cheap: no starts
//! are followed), so a shard names its values' attractors as the whole
//! sweep does. A start that comes to rest at a critical point the chain
//! lacks is `other`; `none` and `off` are as in `fate`.

use crate::studies::sweep::{Range, Row, Sweep, key_of, shard_indices};
use crate::systems::custom::SystemSpec;
use crate::systems::poisson::PoissonSpec;
use crate::unified::fates::{FateTable, RnFollower, Starts, fates_followed};
use crate::unified::system::System;

/// Two critical points of consecutive values are the same attractor when
/// they are within this share of the level's size (`|x0|`) of each other.
pub const MATCH_DISTANCE: f64 = 0.25;

/// The text a swept system is compiled from.
#[derive(Clone, Debug, PartialEq)]
pub enum Text {
    /// A typed system on ℝ³.
    Typed(SystemSpec),
    /// A system on ℝⁿ.
    Poisson(PoissonSpec),
}

impl Text {
    /// The text of a typed or ℝⁿ system (`None` for the rigid body, whose
    /// sweep is [`Sweep`]).
    #[must_use]
    pub fn of(system: &System) -> Option<Self> {
        match system {
            System::Typed(_, spec) => Some(Self::Typed(spec.clone())),
            System::Poisson(_, spec) => Some(Self::Poisson(spec.clone())),
            System::RigidBody(_) => None,
        }
    }
}

/// A sweep of a formula parameter or the gain (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct FormulaSweep {
    /// The system's text at the base setting.
    pub text: Text,
    /// The gain at the base setting.
    pub gain: f64,
    /// The start: its level is the one mapped.
    pub x0: Vec<f64>,
    /// The parameter: a formula parameter's name, or `gain`.
    pub parameter: String,
    /// Its values.
    pub range: Range,
    /// The starts of each value.
    pub starts: Starts,
    /// Where the starts lie around `x0` (`fate --radius`; on ℝⁿ with a
    /// grid, the slice's half-width).
    pub radius: f64,
    /// The coordinates spanning the slice of a grid on ℝⁿ.
    pub axes: (usize, usize),
    /// How long a start may take to settle.
    pub t_max: f64,
}

impl FormulaSweep {
    /// Checks that the system has the parameter (`gain` always).
    ///
    /// # Errors
    /// A parameter the formulas do not have, naming the ones they do.
    pub fn check(&self) -> Result<(), String> {
        let names: Vec<&str> = self.parameters().iter().map(|p| p.0.as_str()).collect();
        if self.parameter == "gain" || names.contains(&self.parameter.as_str()) {
            return Ok(());
        }
        Err(format!(
            "{:?} is not a parameter of this system: its parameters are {}",
            self.parameter,
            names
                .iter()
                .copied()
                .chain(["gain"])
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }

    /// The formula parameters and their base values (`gain` aside).
    #[must_use]
    pub fn parameters(&self) -> &[(String, f64)] {
        match &self.text {
            Text::Typed(s) => &s.parameters,
            Text::Poisson(s) => &s.parameters,
        }
    }

    /// The key of everything that decides the rows (as the rigid body's).
    #[must_use]
    pub fn key(&self) -> String {
        let text = format!(
            "{:?}|{}|{:?}|{}|{}:{}:{}|{:?}|{}|{:?}|{}",
            self.text,
            self.gain,
            self.x0,
            self.parameter,
            self.range.start,
            self.range.end,
            self.range.count,
            self.starts,
            self.radius,
            self.axes,
            self.t_max
        );
        key_of(&text)
    }

    /// The system at value `index`.
    ///
    /// # Errors
    /// The value's system does not compile or fails the structure tests.
    pub fn system_at(&self, index: usize) -> Result<System, String> {
        let value = self.range.value(index);
        let set = |params: &[(String, f64)]| -> Vec<(String, f64)> {
            params
                .iter()
                .map(|(n, v)| (n.clone(), if *n == self.parameter { value } else { *v }))
                .collect()
        };
        let gain = if self.parameter == "gain" {
            value
        } else {
            self.gain
        };
        match &self.text {
            Text::Typed(s) => System::typed(
                SystemSpec {
                    parameters: set(&s.parameters),
                    ..s.clone()
                },
                gain,
            ),
            Text::Poisson(s) => System::poisson(
                PoissonSpec {
                    parameters: set(&s.parameters),
                    ..s.clone()
                },
                gain,
            ),
        }
    }

    /// The attracting critical points of every value up to `index`, each
    /// with its attractor's name (module docs); an entry of a value whose
    /// system fails is empty.
    #[must_use]
    pub fn chain(&self, index: usize) -> Vec<Vec<(String, Vec<f64>)>> {
        let reach = MATCH_DISTANCE
            * crate::base::linalg::dot(&self.x0, &self.x0)
                .sqrt()
                .max(1e-9);
        let mut named = 0;
        let mut out: Vec<Vec<(String, Vec<f64>)>> = Vec::new();
        for i in 0..=index.min(self.range.count.saturating_sub(1)) {
            let attractors: Vec<Vec<f64>> = match self.system_at(i) {
                Ok(s) => s
                    .criticals(&self.x0)
                    .into_iter()
                    .filter(|c| c.stability == "asymptotically stable")
                    .map(|c| c.x)
                    .collect(),
                Err(_) => Vec::new(),
            };
            let before = out.last().cloned().unwrap_or_default();
            let entry = match_names(&before, attractors, reach, &mut named);
            out.push(entry);
        }
        out
    }

    /// The fate table of value `index`.
    ///
    /// # Errors
    /// Why the value cannot run.
    pub fn table_at(&self, index: usize, threads: usize) -> Result<FateTable, String> {
        self.table_followed(index, threads, None)
    }

    /// [`FormulaSweep::table_at`], a system on ℝⁿ's starts followed by
    /// `follow` where given (`sweep --device gpu`).
    ///
    /// # Errors
    /// Why the value cannot run, or the follower's error.
    pub fn table_followed(
        &self,
        index: usize,
        threads: usize,
        follow: Option<RnFollower<'_>>,
    ) -> Result<FateTable, String> {
        let system = self.system_at(index)?;
        fates_followed(
            &system,
            &self.x0,
            self.starts,
            self.radius,
            self.axes,
            self.t_max,
            threads,
            follow,
        )
    }

    /// Whether the swept system lives on ℝⁿ (whose starts a GPU follower
    /// takes).
    #[must_use]
    pub fn is_rn(&self) -> bool {
        matches!(self.text, Text::Poisson(_))
    }

    /// The rows of the value `index`: one per fate, the attractors named by
    /// the chain; a value that fails is one `error` row saying why.
    #[must_use]
    pub fn rows_at(&self, index: usize, threads: usize) -> Vec<Row> {
        let chain = self.chain(index);
        self.rows_named(index, chain.last().map_or(&[][..], Vec::as_slice), threads)
    }

    /// The rows of the value `index`, its attractors named by `here` (its
    /// entry of [`FormulaSweep::chain`]): [`FormulaSweep::rows`] of one
    /// index, for a caller that computes the chain once and the values one
    /// at a time (the viewer's window).
    #[must_use]
    pub fn rows_named(
        &self,
        index: usize,
        here: &[(String, Vec<f64>)],
        threads: usize,
    ) -> Vec<Row> {
        self.rows_named_followed(index, here, threads, None)
    }

    /// [`FormulaSweep::rows_named`], the starts on ℝⁿ followed by `follow`
    /// where given.
    #[must_use]
    pub fn rows_named_followed(
        &self,
        index: usize,
        here: &[(String, Vec<f64>)],
        threads: usize,
        follow: Option<RnFollower<'_>>,
    ) -> Vec<Row> {
        let value = self.range.value(index);
        let table = match self.table_followed(index, threads, follow) {
            Ok(t) => t,
            Err(e) => {
                return vec![Row {
                    index,
                    value,
                    fate: "error".to_owned(),
                    count: 0,
                    fraction: 0.0,
                    certified: 0.0,
                    median_t_settle: None,
                    error: Some(e),
                }];
            }
        };
        let reach = MATCH_DISTANCE
            * crate::base::linalg::dot(&self.x0, &self.x0)
                .sqrt()
                .max(1e-9);
        let name_of = |label: &str| -> String {
            let Some(k) = label
                .strip_prefix("eq")
                .and_then(|k| k.parse::<usize>().ok())
            else {
                return label.to_owned();
            };
            let x = &table.criticals[k - 1].x;
            here.iter()
                .map(|(n, y)| (distance(x, y), n))
                .filter(|(d, _)| *d <= 1e-6 * reach.max(1.0))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map_or_else(|| "other".to_owned(), |(_, n)| n.clone())
        };
        let names: Vec<String> = table.labels.iter().map(|l| name_of(l)).collect();
        let mut fates: Vec<String> = names.clone();
        fates.sort();
        fates.dedup();
        let total = names.len().max(1) as f64;
        fates
            .into_iter()
            .map(|fate| {
                let mut times: Vec<f64> = names
                    .iter()
                    .zip(&table.t_settle)
                    .filter(|(n, t)| **n == fate && t.is_finite())
                    .map(|(_, t)| *t)
                    .collect();
                times.sort_by(f64::total_cmp);
                let count = names.iter().filter(|n| **n == fate).count();
                let certified = table
                    .certified
                    .iter()
                    .filter(|c| name_of(&c.label) == fate)
                    .fold(0.0, |sum, c| sum + c.share);
                Row {
                    index,
                    value,
                    median_t_settle: if fate == "none" || fate == "off" {
                        None
                    } else {
                        crate::ensembles::fate::median(&times)
                    },
                    fate,
                    count,
                    fraction: count as f64 / total,
                    certified,
                    error: None,
                }
            })
            .collect()
    }

    /// Every row of the indices, in order.
    #[must_use]
    pub fn rows(&self, indices: &[usize], threads: usize) -> Vec<Row> {
        self.rows_followed(indices, threads, None)
    }

    /// [`FormulaSweep::rows`], the starts on ℝⁿ followed by `follow` where
    /// given (`sweep --device gpu`).
    #[must_use]
    pub fn rows_followed(
        &self,
        indices: &[usize],
        threads: usize,
        follow: Option<RnFollower<'_>>,
    ) -> Vec<Row> {
        // One chain up to the last index names every value's attractors.
        let chain = self.chain(indices.iter().copied().max().unwrap_or(0));
        indices
            .iter()
            .flat_map(|&i| {
                let here = chain.get(i).map_or(&[][..], Vec::as_slice);
                self.rows_named_followed(i, here, threads, follow)
            })
            .collect()
    }

    /// The indices of shard `i` of `n`, as the rigid body's sweep shards.
    ///
    /// # Errors
    /// `n = 0` or `i ≥ n`.
    pub fn shard_indices(&self, shard: (usize, usize)) -> Result<Vec<usize>, String> {
        shard_indices(self.range.count, shard)
    }
}

/// A sweep of any system (what the CLI and the Python package run): the rigid body's own (`m0`, `I1`–`I3`, `k`) or a
/// typed or ℝⁿ system's formula parameter (or `gain`).
pub enum AnySweep {
    /// The rigid body's.
    RigidBody(Sweep),
    /// A typed or ℝⁿ system's.
    Formula(FormulaSweep),
}

impl AnySweep {
    /// The sweep's key (parts of one sweep share it).
    #[must_use]
    pub fn key(&self) -> String {
        match self {
            Self::RigidBody(s) => s.key(),
            Self::Formula(s) => s.key(),
        }
    }
    /// The parameter's name.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Self::RigidBody(s) => s.parameter.name().to_owned(),
            Self::Formula(s) => s.parameter.clone(),
        }
    }
    /// How many values.
    #[must_use]
    pub fn count(&self) -> usize {
        match self {
            Self::RigidBody(s) => s.range.count,
            Self::Formula(s) => s.range.count,
        }
    }

    /// How many starts each value has.
    #[must_use]
    pub fn starts(&self) -> usize {
        match self {
            Self::RigidBody(s) => s.starts.count(),
            Self::Formula(s) => match s.starts {
                Starts::Count(n) => n,
                Starts::Grid(r, c) => r * c,
            },
        }
    }

    /// The indices of shard `(i, n)`, or every index.
    ///
    /// # Errors
    /// A shard that is not `0 ≤ i < n`.
    pub fn indices(&self, shard: Option<(usize, usize)>) -> Result<Vec<usize>, String> {
        let (count, shard) = match self {
            Self::RigidBody(s) => (s.range.count, shard.map(|x| s.shard_indices(x))),
            Self::Formula(s) => (s.range.count, shard.map(|x| s.shard_indices(x))),
        };
        shard.unwrap_or_else(|| Ok((0..count).collect()))
    }
    /// Every row of the indices, in order.
    #[must_use]
    pub fn rows(&self, indices: &[usize], threads: usize) -> Vec<Row> {
        match self {
            Self::RigidBody(s) => s.rows(indices, threads),
            Self::Formula(s) => s.rows(indices, threads),
        }
    }
}

/// Names `attractors` after the nearest of `before` within `reach` (nearest
/// pairs first, each of `before` used once); an unmatched one takes the
/// next new name `A<named + 1>`.
#[must_use]
pub fn match_names(
    before: &[(String, Vec<f64>)],
    attractors: Vec<Vec<f64>>,
    reach: f64,
    named: &mut usize,
) -> Vec<(String, Vec<f64>)> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (a, x) in attractors.iter().enumerate() {
        for (b, (_, y)) in before.iter().enumerate() {
            let d = distance(x, y);
            if d <= reach {
                pairs.push((d, a, b));
            }
        }
    }
    pairs.sort_by(|p, q| p.0.total_cmp(&q.0));
    let mut names: Vec<Option<String>> = vec![None; attractors.len()];
    let mut used = vec![false; before.len()];
    for (_, a, b) in pairs {
        if names[a].is_none() && !used[b] {
            names[a] = Some(before[b].0.clone());
            used[b] = true;
        }
    }
    attractors
        .into_iter()
        .zip(names)
        .map(|(x, name)| {
            let name = name.unwrap_or_else(|| {
                *named += 1;
                format!("A{named}")
            });
            (name, x)
        })
        .collect()
}

use crate::base::linalg::distance;
