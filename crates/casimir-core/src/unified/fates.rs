//! The fates of many starts of any [`System`] in one table: every start, the
//! label of where it ends (`+3`/`-1` an axis end of the rigid body, `eq<k>`
//! a listed critical point, `cycle`, `none` unsettled by `t_max`, `off` a
//! grid cell whose ray misses the level), the time it settled, and the
//! critical points the labels number.
//!
//! The starts and the settle loops are each kind's own (the rigid body's
//! Fibonacci lattice or (θ, φ) grid on its ellipsoid, a typed level's starts
//! around `x0` or its grid seen from the origin, starts around `x0` moved
//! onto the level on ℝⁿ, or the cells of a 2-D slice of that level through
//! `x0`), as `casimir fate` takes them, so the table is the CLI's.

use crate::base::linalg;
use crate::base::vector::Vector;
use crate::ensembles::custom_fate::CustomSettler;
use crate::ensembles::{custom_fate, fate, fate_grid, poisson_fate};
use crate::systems::custom::{CustomSystem, view_radius};
use crate::systems::poisson::{PoissonSystem, equilibria};
use crate::systems::rigid_body::RigidBody;
use crate::unified::system::{Critical, System, three};
use crate::verify::{neighbourhood, typed_neighbourhood};

/// Which starts: `n` of them, or a `rows × cols` grid on the level's chart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Starts {
    /// `n` starts (the rigid body's lattice on its level, or around `x0`).
    Count(usize),
    /// A grid of cells, row by row.
    Grid(usize, usize),
}

/// Where every start ends.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FateTable {
    /// The variables' names.
    pub names: Vec<String>,
    /// The starts, `len × names.len()`, row-major (NaN for an `off` cell).
    pub starts: Vec<f64>,
    /// Where each ends, as a label.
    pub labels: Vec<String>,
    /// The first time each was within the tolerance of its end (NaN where
    /// it did not settle).
    pub t_settle: Vec<f64>,
    /// The grid's size, for grid starts.
    pub grid: Option<(usize, usize)>,
    /// The critical points `eq<k>` names (1-based), or the rigid body's six
    /// axis ends.
    pub criticals: Vec<Critical>,
    /// Starts that could not be brought onto the level and were left out
    /// (grid cells off the level are in the table as `off`).
    pub missed: usize,
    /// Theorem 3.4's certified neighbourhood of each attracting critical
    /// point (the rigid body's on its 256 × 512 grid, a typed level's on
    /// its Surface Nets mesh, as `casimir fate` reports them; none yet on
    /// ℝⁿ).
    pub certified: Vec<Certified>,
    /// The slice of the level a grid on ℝⁿ was laid on.
    pub slice: Option<poisson_fate::Slice>,
}

/// One certified neighbourhood: the component about an attracting critical
/// point of `{C < casimir_bound}` on the level, every start in which ends
/// there (Theorem 3.4).
#[derive(Clone, Debug, PartialEq)]
pub struct Certified {
    /// The fate label of its critical point (`+3`, `eq2`).
    pub label: String,
    /// The bound on `C`.
    pub casimir_bound: f64,
    /// The same bound for the Lyapunov function `L` (the rigid body's).
    pub lyapunov_bound: f64,
    /// Its share of the level's area.
    pub share: f64,
    /// The critical point or curve on its boundary that fixed the bound.
    pub through: Option<String>,
    /// Whether each start lies inside it (in the table's order).
    pub inside: Vec<bool>,
}

impl Certified {
    /// How many of the starts inside end elsewhere (0 unless the theorem,
    /// or the numbers, fail).
    #[must_use]
    pub fn ending_elsewhere(&self, table: &FateTable) -> usize {
        self.inside
            .iter()
            .zip(&table.labels)
            .filter(|(inside, label)| **inside && **label != self.label)
            .count()
    }
}

impl FateTable {
    /// The number of starts.
    #[must_use]
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Each label and its share of the starts, in label order (the shares
    /// add up to 1, `off` and `none` included).
    #[must_use]
    pub fn fractions(&self) -> Vec<(String, f64)> {
        let mut counts: Vec<(String, usize)> = Vec::new();
        for l in &self.labels {
            match counts.iter_mut().find(|c| &c.0 == l) {
                Some(c) => c.1 += 1,
                None => counts.push((l.clone(), 1)),
            }
        }
        counts.sort();
        let total = self.len().max(1) as f64;
        counts
            .into_iter()
            .map(|(l, c)| (l, c as f64 / total))
            .collect()
    }

    fn push(&mut self, x: &[f64], label: String, t_settle: f64) {
        self.starts.extend_from_slice(x);
        self.labels.push(label);
        self.t_settle.push(t_settle);
    }
}

/// The most starts one call follows.
pub const MAX_STARTS: usize = 4_000_000;

/// Follows the starts of `system` on the level of `x0` up to `t_max` on
/// `threads` threads; `radius` (relative to `|x0|`) places the starts around
/// `x0` of a typed system and on ℝⁿ.
///
/// # Errors
/// Too many starts, a level with nothing to map, no start on it, or a grid
/// on ℝⁿ (whose level has no chart yet), each naming the argument.
pub fn fates(
    system: &System,
    x0: &[f64],
    starts: Starts,
    radius: f64,
    t_max: f64,
    threads: usize,
) -> Result<FateTable, String> {
    fates_sliced(system, x0, starts, radius, (0, 1), t_max, threads)
}

/// [`fates`], with the coordinates `axes` (0-based) that span the slice of a
/// level on ℝⁿ for grid starts (the other kinds have their own charts and
/// ignore it).
///
/// # Errors
/// As [`fates`], and two coordinates that do not span a plane of the level.
pub fn fates_sliced(
    system: &System,
    x0: &[f64],
    starts: Starts,
    radius: f64,
    axes: (usize, usize),
    t_max: f64,
    threads: usize,
) -> Result<FateTable, String> {
    fates_followed(system, x0, starts, radius, axes, t_max, threads, None)
}

/// Another engine that follows the starts on ℝⁿ in place of
/// [`poisson_fate::poisson_fates`] on the CPU's threads (the GPU's kernel):
/// given the system, `x0`, the starts on its level, the level's critical
/// points (which it may extend with points found at rest, numbered after
/// them) and `t_max`, each start's fate as an index into that list.
pub type RnFollower<'a> = &'a dyn Fn(
    &PoissonSystem,
    &[f64],
    &[Vec<f64>],
    &mut Vec<equilibria::Critical>,
    f64,
) -> Result<Vec<poisson_fate::PoissonFate>, String>;

/// [`fates_sliced`], the starts on ℝⁿ followed by `follow` where given
/// (`casimir fate --device gpu`); the other kinds ignore it.
///
/// # Errors
/// As [`fates_sliced`], and the follower's error.
#[allow(clippy::too_many_arguments, reason = "fates_sliced's, and the engine")]
pub fn fates_followed(
    system: &System,
    x0: &[f64],
    starts: Starts,
    radius: f64,
    axes: (usize, usize),
    t_max: f64,
    threads: usize,
    follow: Option<RnFollower<'_>>,
) -> Result<FateTable, String> {
    let x0 = system.point(x0).map_err(|e| format!("x0: {e}"))?;
    let count = match starts {
        Starts::Count(n) => n,
        Starts::Grid(rows, cols) => rows.saturating_mul(cols),
    };
    if count == 0 || count > MAX_STARTS {
        return Err(format!(
            "{}: {count} starts; give 1 to {MAX_STARTS}",
            if matches!(starts, Starts::Count(_)) {
                "n"
            } else {
                "grid"
            }
        ));
    }
    if !(t_max > 0.0 && t_max.is_finite()) {
        return Err(format!("t_max: {t_max} must be a positive number"));
    }
    let mut table = FateTable {
        names: system.names(),
        grid: match starts {
            Starts::Grid(r, c) => Some((r, c)),
            Starts::Count(_) => None,
        },
        ..FateTable::default()
    };
    let threads = threads.max(1);
    match system {
        System::RigidBody(body) => {
            let h = body.energy(&three(&x0));
            if h <= 0.0 {
                return Err(
                    "x0: the energy level H(x0) is 0 (x0 = 0): there is no ellipsoid to map"
                        .to_owned(),
                );
            }
            let points = match starts {
                Starts::Count(n) => fate::lattice(body, h, n),
                Starts::Grid(rows, cols) => fate_grid::grid(body, h, rows, cols),
            };
            table.criticals = system.criticals(&x0);
            let outcomes = fate::map(body, &points, t_max, threads);
            for o in &outcomes {
                table.push(&o.start, o.fate.label(), settled(o.t_settle));
            }
            table.certified = rigid_body_certified(body, h, &points);
        }
        System::Typed(s, _) => {
            typed(s, &three(&x0), starts, radius, t_max, threads, &mut table)?;
            table.criticals = system.criticals(&x0);
        }
        System::Poisson(s, _) => {
            let chart = Chart {
                starts,
                radius,
                axes,
            };
            poisson(s, &x0, chart, t_max, threads, follow, &mut table)?;
        }
    }
    Ok(table)
}

/// A typed system's starts (around `x0`, or its grid seen from the origin)
/// and their fates.
fn typed(
    s: &CustomSystem,
    x0: &Vector<3>,
    starts: Starts,
    radius: f64,
    t_max: f64,
    threads: usize,
    table: &mut FateTable,
) -> Result<(), String> {
    let h = s.energy(x0);
    if !h.is_finite() {
        return Err(format!("x0: H(x0) = {h} is not finite"));
    }
    let view = view_radius(x0);
    let equilibria = s.equilibria(h, view);
    let settler = CustomSettler::new(&equilibria, view);
    let cells: Vec<Option<[f64; 3]>> = match starts {
        Starts::Grid(rows, cols) => custom_fate::grid_starts(s, h, view, rows, cols),
        Starts::Count(n) => {
            let (points, missed) = custom_fate::starts(s, x0, radius, n);
            table.missed = missed;
            points.into_iter().map(Some).collect()
        }
    };
    let points: Vec<[f64; 3]> = cells.iter().flatten().copied().collect();
    if points.is_empty() {
        return Err(format!(
            "x0: no start could be brought onto the level H = {h}; try a smaller radius"
        ));
    }
    let mut outcomes = custom_fate::map(s, &settler, &points, t_max, threads).into_iter();
    let mut placed = Vec::with_capacity(cells.len());
    for cell in &cells {
        match cell.and_then(|_| outcomes.next()) {
            Some(o) => {
                table.push(&o.start, o.fate.label(), settled(o.t_settle));
                placed.push(Some(o.start));
            }
            None => {
                table.push(&[f64::NAN; 3], "off".to_owned(), f64::NAN);
                placed.push(None);
            }
        }
    }
    if let Some((level, hoods)) = typed_neighbourhood::typed_neighbourhoods(s, h, view, &equilibria)
    {
        table.certified = hoods
            .iter()
            .map(|(k, n)| Certified {
                label: format!("eq{}", k + 1),
                casimir_bound: n.casimir_bound,
                lyapunov_bound: n.lyapunov_bound,
                share: n.fraction,
                through: n.through.clone(),
                inside: placed
                    .iter()
                    .map(|x| x.is_some_and(|x| level.contains(n, s, &x)))
                    .collect(),
            })
            .collect();
    }
    Ok(())
}

/// The grid the rigid body's certified neighbourhoods are computed on (the
/// CLI's and the app's numbers grid).
pub const CERTIFIED_GRID: (usize, usize) = (256, 512);

/// The rigid body's certified neighbourhoods on the level `h`, and which of
/// `points` each holds.
fn rigid_body_certified(body: &RigidBody, h: f64, points: &[Vector<3>]) -> Vec<Certified> {
    let (rows, cols) = CERTIFIED_GRID;
    let level = neighbourhood::rigid_body_grid(body, h, rows, cols);
    neighbourhood::rigid_body_neighbourhoods(body, h, rows, cols)
        .into_iter()
        .map(|n| Certified {
            inside: points
                .iter()
                .map(|x| {
                    let cell = neighbourhood::rigid_body_cell(body, &level, x);
                    n.contains(&level, cell, body.case_casimir(x))
                })
                .collect(),
            label: n.label,
            casimir_bound: n.casimir_bound,
            lyapunov_bound: n.lyapunov_bound,
            share: n.fraction,
            through: n.through,
        })
        .collect()
}

/// Which starts on ℝⁿ, and the slice's half-width and coordinates.
#[derive(Clone, Copy, Debug)]
struct Chart {
    starts: Starts,
    radius: f64,
    axes: (usize, usize),
}

/// Starts around `x0` on ℝⁿ, or the cells of a slice of its level
/// ([`poisson_fate::Slice`]: through `x0` along the coordinates `axes`, of
/// half-width `radius·|x0|`), and the critical points they come to rest at.
fn poisson(
    s: &PoissonSystem,
    x0: &[f64],
    Chart {
        starts,
        radius,
        axes,
    }: Chart,
    t_max: f64,
    threads: usize,
    follow: Option<RnFollower<'_>>,
    table: &mut FateTable,
) -> Result<(), String> {
    let mut critical = crate::unified::system::poisson_level(s, x0);
    let cells: Vec<Option<Vec<f64>>> = match starts {
        Starts::Count(count) => {
            let points = poisson_fate::poisson_starts(s, x0, count, radius);
            table.missed = count - points.len();
            points.into_iter().map(Some).collect()
        }
        Starts::Grid(rows, cols) => {
            let reach = radius * linalg::dot(x0, x0).sqrt().max(1e-3);
            let names = s.names();
            let slice = poisson_fate::Slice::along(s, x0, axes, reach).ok_or_else(|| {
                format!(
                    "slice: {} and {} do not span a plane of the level's tangent space at x0; choose two other variables",
                    names.get(axes.0).map_or("?", String::as_str),
                    names.get(axes.1).map_or("?", String::as_str)
                )
            })?;
            let cells = slice.starts(s, rows, cols);
            table.slice = Some(slice);
            cells
        }
    };
    let points: Vec<Vec<f64>> = cells.iter().flatten().cloned().collect();
    if points.is_empty() {
        return Err(format!(
            "radius: no start within {radius}·|x0| of x0 could be moved onto its level; try a smaller radius"
        ));
    }
    let fates = match follow {
        Some(follow) => follow(s, x0, &points, &mut critical, t_max)?,
        None => poisson_fate::poisson_fates(s, x0, &points, &mut critical, t_max, threads),
    };
    let mut fates = fates.iter();
    let n = x0.len();
    for cell in &cells {
        match cell.as_ref().and_then(|_| fates.next()) {
            Some(f) => {
                let label = f.fate.map_or("none".to_owned(), |k| format!("eq{}", k + 1));
                table.push(&f.start, label, f.t_settle.unwrap_or(f64::NAN));
            }
            None => table.push(&vec![f64::NAN; n], "off".to_owned(), f64::NAN),
        }
    }
    table.criticals = critical.iter().map(Critical::from).collect();
    Ok(())
}

fn settled(t: f64) -> f64 {
    if t < 0.0 { f64::NAN } else { t }
}
