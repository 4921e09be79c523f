//! The fate map on a (θ, φ) grid of the energy level, computed outright or
//! refined where its basins meet.
//!
//! The start of row `i`, column `j` of a `rows × cols` grid on `H = h` is
//! `xᵢⱼ = √(2Iₖh)·uₖ(θᵢ, φⱼ)` with `u = (sin θ cos φ, sin θ sin φ, cos θ)`,
//! `θᵢ = π(i + ½)/rows`, `φⱼ = 2π(j + ½)/cols`: the unit sphere's point
//! scaled by the semi-axes, on the level exactly, each cell's centre (no
//! start at a pole, none twice on the seam). Rows run from the `+x₃` pole,
//! columns eastwards from `φ = 0`: an equirectangular image of the level.
//!
//! [`Refinement`] doubles a grid's resolution in both directions. Each coarse
//! cell holds four fine cells; they are classified anew where the coarse
//! cell or one of its eight neighbours (wrapping in φ, clamped at the poles)
//! has another fate, and take the coarse cell's fate elsewhere (marked
//! [`GridCell::inherited`]). A basin island smaller than two coarse cells can
//! be missed that way; `casimir fate --grid` classifies every start.

use crate::base::vector::Vector;
use crate::ensembles::fate::{Fate, Outcome};
use crate::systems::rigid_body::RigidBody;

/// The start of cell `(i, j)` of a `rows × cols` grid on the level `h`
/// (module docs).
#[must_use]
pub fn grid_start(
    body: &RigidBody,
    h: f64,
    rows: usize,
    cols: usize,
    i: usize,
    j: usize,
) -> Vector<3> {
    let (theta, phi) = cell_angles((rows, cols), (i, j));
    level_point(body, h, theta, phi)
}

/// The centre `(θᵢ, φⱼ)` of cell `(i, j)` of a `rows × cols` grid:
/// `θᵢ = π(i + ½)/rows`, `φⱼ = 2π(j + ½)/cols` (module docs).
#[must_use]
pub fn cell_angles((rows, cols): (usize, usize), (i, j): (usize, usize)) -> (f64, f64) {
    (
        std::f64::consts::PI * (i as f64 + 0.5) / rows as f64,
        std::f64::consts::TAU * (j as f64 + 0.5) / cols as f64,
    )
}

/// The unit vector `u(θ, φ) = (sin θ cos φ, sin θ sin φ, cos θ)`.
#[must_use]
pub fn unit(theta: f64, phi: f64) -> Vector<3> {
    [
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    ]
}

/// The point of the level `h` at `(θ, φ)`: `√(2Iₖh)·uₖ(θ, φ)` (module docs).
#[must_use]
pub fn level_point(body: &RigidBody, h: f64, theta: f64, phi: f64) -> Vector<3> {
    let u = unit(theta, phi);
    let inertia = body.inertia();
    std::array::from_fn(|k| (2.0 * inertia[k] * h).sqrt() * u[k])
}

/// Every start of a `rows × cols` grid, row by row.
#[must_use]
pub fn grid(body: &RigidBody, h: f64, rows: usize, cols: usize) -> Vec<Vector<3>> {
    (0..rows * cols)
        .map(|n| grid_start(body, h, rows, cols, n / cols, n % cols))
        .collect()
}

/// One cell of a fate grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridCell {
    /// Its fate.
    pub fate: Fate,
    /// Its settling time (`-1` unsettled).
    pub t_settle: f64,
    /// Whether the fate was taken from the coarser level rather than
    /// classified from this cell's own start.
    pub inherited: bool,
}

impl GridCell {
    /// The cell of a classified start.
    #[must_use]
    pub fn of(outcome: &Outcome) -> Self {
        Self {
            fate: outcome.fate,
            t_settle: outcome.t_settle,
            inherited: false,
        }
    }
}

/// A complete fate grid, row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct FateGrid {
    /// Rows (θ).
    pub rows: usize,
    /// Columns (φ).
    pub cols: usize,
    /// `rows · cols` cells.
    pub cells: Vec<GridCell>,
}

impl FateGrid {
    /// The grid of classified outcomes, row by row.
    ///
    /// # Panics
    /// If `outcomes` is not `rows · cols` long.
    #[must_use]
    pub fn from_outcomes(rows: usize, cols: usize, outcomes: &[Outcome]) -> Self {
        assert_eq!(outcomes.len(), rows * cols, "one outcome per cell");
        Self {
            rows,
            cols,
            cells: outcomes.iter().map(GridCell::of).collect(),
        }
    }

    /// The cell at row `i` (clamped) and column `j` (wrapped).
    #[must_use]
    pub fn at(&self, i: isize, j: isize) -> &GridCell {
        let i = i.clamp(0, self.rows as isize - 1) as usize;
        let j = j.rem_euclid(self.cols as isize) as usize;
        &self.cells[i * self.cols + j]
    }

    /// Whether the cell or one of its eight neighbours has another fate.
    #[must_use]
    pub fn near_a_boundary(&self, i: usize, j: usize) -> bool {
        let fate = self.cells[i * self.cols + j].fate;
        (-1..=1).any(|di| (-1..=1).any(|dj| self.at(i as isize + di, j as isize + dj).fate != fate))
    }

    /// The share of cells whose fate was classified from their own start.
    #[must_use]
    pub fn classified_share(&self) -> f64 {
        let own = self.cells.iter().filter(|c| !c.inherited).count();
        own as f64 / self.cells.len().max(1) as f64
    }
}

/// A grid twice as fine as `coarse`, being filled: the cells to classify
/// (near a boundary of the coarse grid) and the rest taken from it.
///
/// The cells to classify grow as the boundaries are found: once every cell
/// on the list is classified, each inherited cell next to a classified one
/// of another fate is classified too (it may lie on a boundary the coarse
/// grid did not see, a band narrower than its cells), and so on until every
/// classified cell agrees with its inherited neighbours. Each cell is
/// classified at most once, so this ends; at worst it classifies the whole
/// grid.
#[derive(Clone, Debug)]
pub struct Refinement {
    grid: FateGrid,
    todo: Vec<usize>,
    next: usize,
    /// Whether a cell is on `todo` (classified or still to be).
    queued: Vec<bool>,
    /// Where in `todo` the cells not yet looked at by [`Refinement::grow`]
    /// begin.
    grown: usize,
}

impl Refinement {
    /// The refinement of `coarse`, with nothing classified yet.
    #[must_use]
    pub fn of(coarse: &FateGrid) -> Self {
        let (rows, cols) = (coarse.rows * 2, coarse.cols * 2);
        let mut cells = Vec::with_capacity(rows * cols);
        let mut todo = Vec::new();
        for i in 0..rows {
            for j in 0..cols {
                let (ci, cj) = (i / 2, j / 2);
                let parent = coarse.cells[ci * coarse.cols + cj];
                if coarse.near_a_boundary(ci, cj) {
                    todo.push(i * cols + j);
                }
                cells.push(GridCell {
                    inherited: true,
                    ..parent
                });
            }
        }
        let mut queued = vec![false; rows * cols];
        for &n in &todo {
            queued[n] = true;
        }
        Self {
            grid: FateGrid { rows, cols, cells },
            todo,
            next: 0,
            queued,
            grown: 0,
        }
    }

    /// Once every cell on the list is classified: puts on it each inherited
    /// cell next to a classified cell (of those not looked at before) of
    /// another fate.
    fn grow(&mut self) {
        if self.next < self.todo.len() {
            return;
        }
        let (rows, cols) = (self.grid.rows as isize, self.grid.cols as isize);
        let end = self.todo.len();
        for k in self.grown..end {
            let n = self.todo[k];
            let fate = self.grid.cells[n].fate;
            let (i, j) = ((n / self.grid.cols) as isize, (n % self.grid.cols) as isize);
            for di in -1..=1 {
                for dj in -1..=1 {
                    let ni = i + di;
                    if ni < 0 || ni >= rows {
                        continue;
                    }
                    let m = (ni * cols + (j + dj).rem_euclid(cols)) as usize;
                    if !self.queued[m] && self.grid.cells[m].fate != fate {
                        self.queued[m] = true;
                        self.todo.push(m);
                    }
                }
            }
        }
        self.grown = end;
    }

    /// The fine grid's size.
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.grid.rows, self.grid.cols)
    }

    /// `(classified, to classify)`.
    #[must_use]
    pub fn progress(&self) -> (usize, usize) {
        (self.next, self.todo.len())
    }

    /// The next cell to classify and its start, if any is left.
    #[must_use]
    pub fn next_start(&self, body: &RigidBody, h: f64) -> Option<(usize, Vector<3>)> {
        let &n = self.todo.get(self.next)?;
        let (rows, cols) = self.size();
        Some((n, grid_start(body, h, rows, cols, n / cols, n % cols)))
    }

    /// Records the outcome of the cell [`Refinement::next_start`] gave; after
    /// the last on the list, the list grows along the boundaries found.
    pub fn record(&mut self, outcome: &Outcome) {
        if let Some(&n) = self.todo.get(self.next) {
            self.grid.cells[n] = GridCell::of(outcome);
            self.next += 1;
            self.grow();
        }
    }

    /// The starts of every cell still to classify, in the order
    /// [`Refinement::record`] takes their outcomes.
    #[must_use]
    pub fn remaining(&self, body: &RigidBody, h: f64) -> Vec<Vector<3>> {
        let (rows, cols) = self.size();
        self.todo[self.next.min(self.todo.len())..]
            .iter()
            .map(|&n| grid_start(body, h, rows, cols, n / cols, n % cols))
            .collect()
    }

    /// Whether every cell to classify is classified.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.next >= self.todo.len()
    }

    /// The grid (complete once [`Refinement::finished`]).
    #[must_use]
    pub fn grid(&self) -> &FateGrid {
        &self.grid
    }

    /// The grid, taken.
    #[must_use]
    pub fn into_grid(self) -> FateGrid {
        self.grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensembles::fate::classify;

    fn paper_level() -> (RigidBody, f64) {
        let body = RigidBody::paper();
        let h = body.energy(&[-0.1, 0.2, 0.175]);
        (body, h)
    }

    #[test]
    fn the_grid_is_on_the_level_cell_centred_and_row_major() {
        let (body, h) = paper_level();
        let starts = grid(&body, h, 8, 16);
        assert_eq!(starts.len(), 128);
        for x in &starts {
            assert!(((body.energy(x) - h) / h).abs() < 1e-13, "{x:?}");
        }
        // Row 0 is next to the +x₃ pole, the last row next to −x₃.
        assert!(starts[0][2] > 0.0 && starts[127][2] < 0.0);
        // No start at a pole; the top row's starts all share one θ.
        let semi3 = (2.0 * body.inertia()[2] * h).sqrt();
        let z0 = semi3 * (std::f64::consts::PI / 16.0).cos();
        assert!(starts[..16].iter().all(|x| (x[2] - z0).abs() < 1e-14));
        // Column j has φ = 2π(j + ½)/cols on the unit sphere.
        let semi = body.inertia().map(|i| (2.0 * i * h).sqrt());
        let phi = (starts[3][1] / semi[1]).atan2(starts[3][0] / semi[0]);
        assert!(
            (phi - std::f64::consts::TAU * 3.5 / 16.0).abs() < 1e-12,
            "{phi}"
        );
    }

    #[test]
    fn neighbours_wrap_in_phi_and_clamp_at_the_poles() {
        let cell = |fate| GridCell {
            fate,
            t_settle: 1.0,
            inherited: false,
        };
        let a = Fate::AxisEnd { axis: 2, sign: 1 };
        let b = Fate::AxisEnd { axis: 2, sign: -1 };
        let mut g = FateGrid {
            rows: 4,
            cols: 6,
            cells: vec![cell(a); 24],
        };
        assert!(!g.near_a_boundary(0, 0));
        // The last column is the first's neighbour across the seam.
        g.cells[2 * 6 + 5] = cell(b);
        assert!(g.near_a_boundary(1, 0) && g.near_a_boundary(3, 0));
        assert!(!g.near_a_boundary(0, 0) && !g.near_a_boundary(2, 2));
        assert_eq!(g.at(-1, 7), &g.cells[1]);
        assert_eq!(g.at(9, -1), &g.cells[3 * 6 + 5]);
    }

    #[test]
    fn a_refinement_classifies_near_boundaries_and_matches_the_full_grid() {
        // Case I at a level where both minor-axis basins are interleaved.
        let (body, h) = paper_level();
        let t_max = 3000.0;
        let full = |rows: usize, cols: usize| {
            let outcomes: Vec<Outcome> = grid(&body, h, rows, cols)
                .iter()
                .map(|x| classify(&body, x, t_max))
                .collect();
            FateGrid::from_outcomes(rows, cols, &outcomes)
        };
        let coarse = full(12, 24);
        let mut refine = Refinement::of(&coarse);
        let (_, todo) = refine.progress();
        assert!(todo > 0 && todo < 24 * 48, "{todo} of {}", 24 * 48);
        while let Some((n, x)) = refine.next_start(&body, h) {
            let (rows, cols) = refine.size();
            assert_eq!(x, grid_start(&body, h, rows, cols, n / cols, n % cols));
            refine.record(&classify(&body, &x, t_max));
        }
        assert!(refine.finished());
        let fine = refine.into_grid();
        let exact = full(24, 48);
        let agree = fine
            .cells
            .iter()
            .zip(&exact.cells)
            .filter(|(a, b)| a.fate == b.fate)
            .count();
        assert!(
            agree as f64 >= 0.99 * exact.cells.len() as f64,
            "{agree} of {} agree",
            exact.cells.len()
        );
        // The classified cells are exactly the full grid's.
        for (a, b) in fine.cells.iter().zip(&exact.cells) {
            if !a.inherited {
                assert_eq!(a, b);
            }
        }
        let share = fine.classified_share();
        assert!(share > 0.0 && share < 1.0, "{share}");
    }

    #[test]
    fn a_refinement_follows_a_band_the_coarse_grid_did_not_see() {
        // The truth on a 16 × 32 grid: fate b on row 5 from column 2 to 27
        // (a band one fine cell high), a elsewhere. The 8 × 16 coarse grid
        // sees b in one cell only (its row 2 samples fine row 5 at coarse
        // column 3): at first the refinement lists the fine cells about
        // that one coarse cell, then it follows the band to both ends.
        let (a, b) = (
            Fate::AxisEnd { axis: 2, sign: 1 },
            Fate::AxisEnd { axis: 2, sign: -1 },
        );
        let (rows, cols) = (16, 32);
        let truth = |n: usize| {
            let (i, j) = (n / cols, n % cols);
            if i == 5 && (2..28).contains(&j) { b } else { a }
        };
        let cell = |fate| GridCell {
            fate,
            t_settle: 1.0,
            inherited: false,
        };
        let mut coarse = FateGrid {
            rows: 8,
            cols: 16,
            cells: vec![cell(a); 128],
        };
        coarse.cells[2 * 16 + 3] = cell(b);
        let mut refine = Refinement::of(&coarse);
        let (_, first) = refine.progress();
        assert_eq!(first, 9 * 4, "the fine cells of 3 × 3 coarse cells");
        let (body, h) = paper_level();
        while let Some((n, x)) = refine.next_start(&body, h) {
            refine.record(&Outcome {
                start: x,
                fate: truth(n),
                t_settle: 1.0,
            });
        }
        assert!(refine.finished());
        let (classified, listed) = refine.progress();
        assert_eq!(classified, listed);
        assert!(listed > first && listed < rows * cols, "{listed}");
        let fine = refine.into_grid();
        for (n, c) in fine.cells.iter().enumerate() {
            assert_eq!(c.fate, truth(n), "cell ({}, {})", n / cols, n % cols);
        }
    }
}
