//! Theorem 3.4's certified neighbourhood for a system on ℝⁿ, on a 2-D slice
//! of its level through the equilibrium.
//!
//! On the level `{H = h, Kⱼ = kⱼ}` the Lyapunov function is `C − C(x_e)` and
//! `Ċ ≤ 0`, so the connected component `V_b` of `{C < b}` holding the
//! asymptotically stable point `x_e` is positively invariant; where the level
//! is bounded and `x_e` is the only critical point in `V_b`, every start in
//! it tends to `x_e` (LaSalle). The largest such `b` is the first critical
//! value above `C(x_e)`: a component of `{C < b}` that held a second
//! critical point would, by the mountain-pass lemma, hold one with a value
//! between. Here `b` is read off the level's list of critical points (the one
//! `casimir check` prints, the copies the fates found appended): the least
//! `C` above `C(x_e)` of a point other than `x_e`, or none.
//!
//! A level of dimension `n − 1 − m` is not drawn whole, so the neighbourhood
//! is shown and counted on a slice ([`Slice::along`] **through `x_e`**: two
//! directions of its tangent space, a square of half-width `r`, each cell's
//! point taken onto the level): the cells connected to `x_e`'s cell through
//! cells with `C < b` (4-neighbours on the level whose points lie within
//! three cell widths of each other, so that Newton's step did not jump to
//! another part of the level). Each such cell's point lies in `V_b`: a
//! subset of the neighbourhood, to the grid's resolution. A component that
//! reaches the square's side or a cell off the level is cut off by the
//! slice, not by the dynamics; `cut` says so.

use crate::base::linalg::distance;
use crate::ensembles::poisson_fate::Slice;
use crate::systems::poisson::PoissonSystem;
use crate::systems::poisson::equilibria::Critical;

/// One certified neighbourhood on its slice.
#[derive(Clone, Debug)]
pub struct RnNeighbourhood {
    /// `eq<k>`, `k` the point's 1-based place in the list.
    pub label: String,
    /// Its place in the list.
    pub index: usize,
    /// `C(x_e)`.
    pub casimir_at: f64,
    /// `b`: the neighbourhood is `C < b` (infinite where no critical value
    /// lies above).
    pub casimir_bound: f64,
    /// The label of the critical point whose `C` is `b`, if any.
    pub through: Option<String>,
    /// The slice through `x_e`.
    pub slice: Slice,
    /// The slice's grid, `(rows, cols)`.
    pub grid: (usize, usize),
    /// Each cell's point on the level (`None`: off the level), row by row.
    pub points: Vec<Option<Vec<f64>>>,
    /// The cell of `x_e`: the one whose point is nearest it (`None`: no
    /// cell reaches the level).
    pub seed: Option<usize>,
    /// The certified cells.
    pub cells: Vec<bool>,
    /// Whether the component reaches the square's side or a cell off the
    /// level (bounded there by the slice, not by the dynamics).
    pub cut: bool,
}

impl RnNeighbourhood {
    /// Certified cells.
    #[must_use]
    pub fn count(&self) -> usize {
        self.cells.iter().filter(|c| **c).count()
    }

    /// Cells on the level.
    #[must_use]
    pub fn on_level(&self) -> usize {
        self.points.iter().filter(|p| p.is_some()).count()
    }

    /// The certified cells' points on the level.
    #[must_use]
    pub fn certified_points(&self) -> Vec<Vec<f64>> {
        self.points
            .iter()
            .zip(&self.cells)
            .filter_map(|(p, c)| p.as_ref().filter(|_| *c).cloned())
            .collect()
    }
}

/// The first critical value above `C(x_e)` for the point `k` of `critical`,
/// and the label of the point that has it (module docs).
#[must_use]
pub fn first_value_above(critical: &[Critical], k: usize) -> (f64, Option<String>) {
    let own = &critical[k];
    let scale = 1.0 + own.x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let margin = 1e-12 * (1.0 + own.casimir.abs());
    critical
        .iter()
        .enumerate()
        .filter(|(i, c)| {
            *i != k && distance(&c.x, &own.x) > 1e-9 * scale && c.casimir > own.casimir + margin
        })
        .min_by(|a, b| a.1.casimir.total_cmp(&b.1.casimir))
        .map_or((f64::INFINITY, None), |(i, c)| {
            (c.casimir, Some(format!("eq{}", i + 1)))
        })
}

/// The certified neighbourhood of every asymptotically stable critical
/// point at rest in `critical`, each on the slice through it along the
/// coordinates `axes` over a `rows × cols` grid of half-width `half_width`
/// (module docs); a point whose slice does not exist (a coordinate normal
/// to the level) is left out.
#[must_use]
pub fn rn_neighbourhoods(
    system: &PoissonSystem,
    critical: &[Critical],
    axes: (usize, usize),
    half_width: f64,
    (rows, cols): (usize, usize),
) -> Vec<RnNeighbourhood> {
    (0..critical.len())
        .filter(|&k| critical[k].is_attractor())
        .filter_map(|k| {
            let slice = Slice::along(system, &critical[k].x, axes, half_width)?;
            Some(on_slice(system, critical, k, slice, (rows, cols)))
        })
        .collect()
}

/// The neighbourhood of point `k` on `slice` (module docs).
fn on_slice(
    system: &PoissonSystem,
    critical: &[Critical],
    k: usize,
    slice: Slice,
    (rows, cols): (usize, usize),
) -> RnNeighbourhood {
    let (bound, through) = first_value_above(critical, k);
    let points = slice.starts(system, rows, cols);
    let values: Vec<f64> = points
        .iter()
        .map(|p| p.as_ref().map_or(f64::INFINITY, |x| system.casimir(x)))
        .collect();
    let width = 2.0 * slice.half_width / rows.min(cols).max(1) as f64;
    let linked = |a: usize, b: usize| match (&points[a], &points[b]) {
        (Some(p), Some(q)) => distance(p, q) <= 3.0 * width,
        _ => false,
    };
    // The seed: the cell whose point is nearest x_e.
    let seed = (0..points.len())
        .filter(|&c| points[c].is_some())
        .min_by(|&a, &b| {
            let d = |c: usize| {
                points[c]
                    .as_ref()
                    .map_or(f64::INFINITY, |p| distance(p, &critical[k].x))
            };
            d(a).total_cmp(&d(b))
        });
    let mut cells = vec![false; points.len()];
    let mut cut = false;
    if let Some(seed) = seed.filter(|&s| values[s] < bound) {
        let mut stack = vec![seed];
        cells[seed] = true;
        while let Some(c) = stack.pop() {
            let (i, j) = (c / cols, c % cols);
            let around = [
                (i > 0).then(|| c - cols),
                (i + 1 < rows).then(|| c + cols),
                (j > 0).then(|| c - 1),
                (j + 1 < cols).then(|| c + 1),
            ];
            if around.iter().any(|m| m.is_none_or(|m| points[m].is_none())) {
                cut = true;
            }
            for m in around.into_iter().flatten() {
                if !cells[m] && values[m] < bound && linked(c, m) {
                    cells[m] = true;
                    stack.push(m);
                }
            }
        }
    }
    RnNeighbourhood {
        label: format!("eq{}", k + 1),
        index: k,
        casimir_at: critical[k].casimir,
        casimir_bound: bound,
        through,
        slice,
        grid: (rows, cols),
        points,
        seed,
        cells,
        cut,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensembles::poisson_fate::poisson_fates;
    use crate::systems::custom::Stability;
    use crate::systems::poisson::presets::PoissonPreset;

    /// The heavy top: each Staude rotation's neighbourhood is bounded by the
    /// saddles' `C` (the first value above), holds cells on its slice, and
    /// every certified cell's start ends at that rotation (DOP853), as the
    /// theorem says.
    #[test]
    fn every_certified_cell_of_the_heavy_top_ends_at_its_rotation() {
        let p = PoissonPreset::named("heavy-top").expect("preset");
        let system = p.spec().compile(1.0).expect("compiles");
        // Seeded as `check` seeds it: from where the run from x0 ends.
        let method = crate::integrators::Method::Dop853 {
            rtol: 1e-11,
            atol: 1e-13,
        };
        let run = crate::runs::poisson_run::sample_poisson(
            &system,
            p.x0,
            method,
            &[0.0, 400.0],
            50_000_000,
        );
        let end: Vec<Vec<f64>> = run.rows.last().map(|r| r.x.clone()).into_iter().collect();
        let mut critical = system.critical_points(p.x0, &end);
        let hoods = rn_neighbourhoods(&system, &critical, (0, 1), 3.0, (16, 16));
        assert_eq!(hoods.len(), 2, "the two Staude rotations");
        for hood in &hoods {
            let saddle = critical
                .iter()
                .filter(|c| c.stability == Stability::Saddle)
                .map(|c| c.casimir)
                .fold(f64::INFINITY, f64::min);
            assert!(
                (hood.casimir_bound - saddle).abs() < 1e-9,
                "{}: b = {} vs the lowest saddle's {saddle}",
                hood.label,
                hood.casimir_bound
            );
            let inside = hood.certified_points();
            eprintln!(
                "{}: C < {:.6} ({:?}), {} of {} cells on the level, cut {}",
                hood.label,
                hood.casimir_bound,
                hood.through,
                inside.len(),
                hood.on_level(),
                hood.cut
            );
            assert!(
                inside.len() >= 4 && inside.len() < hood.on_level(),
                "{}: {} of {} cells",
                hood.label,
                inside.len(),
                hood.on_level()
            );
            for x in &inside {
                assert!(system.casimir(x) < hood.casimir_bound);
            }
            let fates = poisson_fates(&system, p.x0, &inside, &mut critical, 600.0, 2);
            for f in &fates {
                assert_eq!(f.fate, Some(hood.index), "{}: {:?}", hood.label, f.start);
            }
        }
    }
}
