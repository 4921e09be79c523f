//! Theorem 3.4's neighbourhood, computed: the part of an energy level that the
//! Lyapunov argument *proves* to flow to a stable equilibrium.
//!
//! On the level `H = h` the Lyapunov function is an increasing function of
//! the Casimir `C` (§4: each case's `ψ` restricted to the level), and `Ċ ≤ 0`.
//! So for any `b`, the connected component `V_b` of `{C < b}` that holds the
//! equilibrium `x_e` is positively invariant, and by LaSalle every start in it
//! tends to the equilibria in it (the points where `∇C ∥ ∇H`). Where `x_e` is
//! the only one, all of `V_b` lies in its basin. The largest such `b` is the
//! first critical value the growing component meets: a pass (saddle) into
//! another descent, a maximum, or a whole critical curve (Case III's cycle).
//!
//! [`LevelGrid`] holds `C` at the cells of a `(θ, φ)` grid of the level
//! (rows from the `+x₃` pole, neighbours the 8 around, wrapping in φ, and the
//! cell across the pole in the polar rows) with each cell's area. [`flood`]
//! grows the component from `x_e`'s cell in order of `C` (a priority flood)
//! and stops at the first cell lower than the level reached (the flood went
//! over a pass) or at a local maximum: that level is the grid's estimate of
//! `b`. [`certified`] then
//! 1. snaps the estimate to the nearest exactly known critical value (the
//!    axis ends, the critical sphere) within the grid's resolution,
//! 2. lowers it to the value of any known critical point the component still
//!    holds (a pass where the component meets itself, which the flood does
//!    not see), and
//! 3. marks the component's cells and sums their areas.
//!
//! For Case I this gives `b = I₂h`, the cap `C₀ < I₂h` about each end of the
//! minor axis (the separatrix through the middle axis bounds it).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::base::vector::Vector;
use crate::ensembles::fate::{Fate, critical_casimir, critical_curves};
use crate::systems::rigid_body::RigidBody;

/// A function on the cells of a `(θ, φ)` grid of a closed level surface.
#[derive(Clone, Debug)]
pub struct LevelGrid {
    /// Rows (θ, from the `+x₃` pole).
    pub rows: usize,
    /// Columns (φ).
    pub cols: usize,
    /// The function at each cell's centre, row by row.
    pub values: Vec<f64>,
    /// Each cell's area.
    pub areas: Vec<f64>,
    /// Each cell's neighbours, where the cells are not a `(θ, φ)` grid (a
    /// mesh of a typed system's level: [`crate::verify::typed_neighbourhood`]).
    pub links: Option<Vec<Vec<u32>>>,
    /// Cells where the piece of the level ends (a mesh's cells at the faces
    /// of its box): a flood that reaches one stops there. Empty for none.
    pub edge: Vec<bool>,
}

/// Where a flood from a minimum stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct Pass {
    /// The highest value the flood reached: the grid's estimate of the bound.
    pub level: f64,
    /// The cell where it reached that value.
    pub cell: usize,
    /// The cells the flood took before it stopped.
    pub reached: Vec<bool>,
}

impl LevelGrid {
    /// The grid of `f` on the level whose cell `(i, j)` is `at(i, j)`; areas
    /// from the cross product of central differences of `at` in `(θ, φ)`.
    pub fn sample(
        rows: usize,
        cols: usize,
        at: impl Fn(f64, f64) -> Vector<3>,
        f: impl Fn(&Vector<3>) -> f64,
    ) -> Self {
        let (dt, dp) = (
            std::f64::consts::PI / rows as f64,
            std::f64::consts::TAU / cols as f64,
        );
        let mut values = Vec::with_capacity(rows * cols);
        let mut areas = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                let (theta, phi) = ((i as f64 + 0.5) * dt, (j as f64 + 0.5) * dp);
                values.push(f(&at(theta, phi)));
                let e = 1e-5;
                let d = |a: Vector<3>, b: Vector<3>| {
                    std::array::from_fn::<f64, 3, _>(|k| (a[k] - b[k]) / (2.0 * e))
                };
                let xt = d(at(theta + e, phi), at(theta - e, phi));
                let xp = d(at(theta, phi + e), at(theta, phi - e));
                let n = crate::base::vector::cross(&xt, &xp);
                areas.push(crate::base::vector::norm(&n) * dt * dp);
            }
        }
        Self {
            rows,
            cols,
            values,
            areas,
            links: None,
            edge: Vec::new(),
        }
    }

    /// Whether cell `n` is where the piece of the level ends.
    #[must_use]
    pub fn is_edge(&self, n: usize) -> bool {
        self.edge.get(n).copied().unwrap_or(false)
    }

    /// The cell at row `i` (clamped) and column `j` (wrapped).
    fn index(&self, i: isize, j: isize) -> usize {
        let i = i.clamp(0, self.rows as isize - 1) as usize;
        i * self.cols + j.rem_euclid(self.cols as isize) as usize
    }

    /// The neighbours of cell `n`: the eight around it, and in a polar row
    /// the cell across the pole.
    #[must_use]
    pub fn neighbours(&self, n: usize) -> Vec<usize> {
        if let Some(links) = &self.links {
            return links[n].iter().map(|&m| m as usize).collect();
        }
        let (i, j) = ((n / self.cols) as isize, (n % self.cols) as isize);
        let mut out = Vec::with_capacity(9);
        for di in -1..=1 {
            for dj in -1..=1 {
                let ii = i + di;
                if (di, dj) != (0, 0) && (0..self.rows as isize).contains(&ii) {
                    out.push(self.index(ii, j + dj));
                }
            }
        }
        if i == 0 || i == self.rows as isize - 1 {
            out.push(self.index(i, j + self.cols as isize / 2));
        }
        out.sort_unstable();
        out.dedup();
        out.retain(|&m| m != n);
        out
    }

    /// From cell `n`, steepest descent to a cell with no lower neighbour.
    #[must_use]
    pub fn descend(&self, mut n: usize) -> usize {
        loop {
            let lowest = self
                .neighbours(n)
                .into_iter()
                .min_by(|&a, &b| self.values[a].total_cmp(&self.values[b]));
            match lowest {
                Some(m) if self.values[m] < self.values[n] => n = m,
                _ => return n,
            }
        }
    }

    /// The cells of the component of `{value < bound}` holding `seed`,
    /// among the `allowed` cells (empty if the seed's own value is not below
    /// the bound). A flood's reach is the allowed set: on a grid, two cells
    /// diagonally across a pass can both lie below the pass's value.
    #[must_use]
    pub fn component(&self, seed: usize, bound: f64, allowed: &[bool]) -> Vec<bool> {
        let mut inside = vec![false; self.values.len()];
        if self.values[seed] >= bound {
            return inside;
        }
        inside[seed] = true;
        let mut stack = vec![seed];
        while let Some(n) = stack.pop() {
            for m in self.neighbours(n) {
                if !inside[m] && allowed[m] && self.values[m] < bound {
                    inside[m] = true;
                    stack.push(m);
                }
            }
        }
        inside
    }

    /// The total area of the marked cells.
    #[must_use]
    pub fn area_of(&self, marked: &[bool]) -> f64 {
        self.areas
            .iter()
            .zip(marked)
            .filter(|(_, m)| **m)
            .map(|(a, _)| a)
            .sum()
    }
}

/// Grows the component of `seed` (a minimum) in order of value until it goes
/// over a pass into another descent or reaches a local maximum (module
/// docs); `None` if it covers the grid without either.
#[must_use]
pub fn flood(grid: &LevelGrid, seed: usize) -> Option<Pass> {
    let key = |n: usize| (Reverse(OrderedF64(grid.values[n])), n);
    let mut queued = vec![false; grid.values.len()];
    let mut heap = BinaryHeap::from([key(seed)]);
    queued[seed] = true;
    let mut reached = vec![false; grid.values.len()];
    let (mut level, mut cell) = (grid.values[seed], seed);
    while let Some((Reverse(OrderedF64(value)), n)) = heap.pop() {
        if value < level {
            return Some(Pass {
                level,
                cell,
                reached,
            });
        }
        if grid.is_edge(n) {
            // The piece of the level ends here: no bound above this value is
            // known to close the component.
            return Some(Pass {
                level: value,
                cell: n,
                reached,
            });
        }
        let around = grid.neighbours(n);
        reached[n] = true;
        if n != seed && around.iter().all(|&m| grid.values[m] < value) {
            return Some(Pass {
                level: value,
                cell: n,
                reached,
            });
        }
        (level, cell) = (value, n);
        for m in around {
            if !queued[m] {
                queued[m] = true;
                heap.push(key(m));
            }
        }
    }
    None
}

/// An `f64` ordered by `total_cmp`, for the flood's heap.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OrderedF64(f64);
impl Eq for OrderedF64 {}
impl PartialOrd for OrderedF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrderedF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// A point or curve where `∇C ∥ ∇H` on the level, with its `C`.
#[derive(Clone, Debug)]
pub struct Critical {
    /// Its name, e.g. `+2` (an axis end) or `cycle`.
    pub label: String,
    /// Its points (one for an equilibrium).
    pub points: Vec<Vector<3>>,
    /// `C` there.
    pub value: f64,
}

/// The certified neighbourhood of one stable equilibrium.
#[derive(Clone, Debug)]
pub struct Neighbourhood {
    /// The equilibrium's name: its fate's label (`+3`), or `eq<k>` for a
    /// typed system.
    pub label: String,
    /// The equilibrium's fate (the rigid body's; `Unsettled` for a typed
    /// system).
    pub fate: Fate,
    /// The equilibrium.
    pub equilibrium: Vector<3>,
    /// The neighbourhood is the component of `{C < casimir_bound}` about it.
    pub casimir_bound: f64,
    /// The same bound for the paper's Lyapunov function: `L < lyapunov_bound`.
    pub lyapunov_bound: f64,
    /// The grid's estimate of the bound, before snapping.
    pub grid_estimate: f64,
    /// The grid's resolution in `C` at the pass: [`Self::cells`] and
    /// [`Self::contains`] keep to `C < casimir_bound − margin`.
    pub margin: f64,
    /// The critical point or curve on its boundary, if the bound was snapped
    /// to one, or `the view cube's faces` where a typed level's mesh ends
    /// first.
    pub through: Option<String>,
    /// Whether the flood stopped at the edge of the piece of level it ran
    /// on ([`LevelGrid::edge`]) rather than at a pass or a maximum.
    pub at_edge: bool,
    /// Its share of the level's area.
    pub fraction: f64,
    /// The component's cells on the grid it was computed on.
    pub cells: Vec<bool>,
}

/// The known critical points and curves of the rigid body's level: the six
/// axis ends and, where the case has one, the critical sphere's two curves.
#[must_use]
pub fn rigid_body_criticals(body: &RigidBody, h: f64) -> Vec<Critical> {
    let mut out: Vec<Critical> = body
        .equilibria(h)
        .iter()
        .map(|e| {
            let axis = e.point.iter().position(|v| *v != 0.0).unwrap_or(0);
            Critical {
                label: Fate::AxisEnd {
                    axis,
                    sign: if e.point[axis] < 0.0 { -1 } else { 1 },
                }
                .label(),
                points: vec![e.point],
                value: body.case_casimir(&e.point),
            }
        })
        .collect();
    if let Some(c) = critical_casimir(body, h) {
        out.push(Critical {
            label: "cycle".to_owned(),
            points: critical_curves(body, h, 64).concat(),
            value: body.case().phi(c, body.major_moment()),
        });
    }
    out
}

/// The rigid body's `C` on the `rows × cols` grid of the level `h`
/// (the fate grid's cells).
#[must_use]
pub fn rigid_body_grid(body: &RigidBody, h: f64, rows: usize, cols: usize) -> LevelGrid {
    LevelGrid::sample(
        rows,
        cols,
        |theta, phi| crate::ensembles::fate_grid::level_point(body, h, theta, phi),
        |x| body.case_casimir(x),
    )
}

/// The cell of `grid` (a rigid-body grid of the level `h`) whose start is
/// nearest the direction of `x`.
#[must_use]
pub fn rigid_body_cell(body: &RigidBody, grid: &LevelGrid, x: &Vector<3>) -> usize {
    let s = body.inertia().map(|i| (2.0_f64 * i).sqrt());
    let u: Vector<3> = std::array::from_fn(|k| x[k] / s[k]);
    let r = crate::base::vector::norm(&u).max(f64::MIN_POSITIVE);
    let theta = (u[2] / r).clamp(-1.0, 1.0).acos();
    let phi = u[1].atan2(u[0]).rem_euclid(std::f64::consts::TAU);
    let i = ((theta / std::f64::consts::PI * grid.rows as f64) as usize).min(grid.rows - 1);
    let j = ((phi / std::f64::consts::TAU * grid.cols as f64) as usize).min(grid.cols - 1);
    i * grid.cols + j
}

/// The certified neighbourhood of every equilibrium that the case's
/// dissipation makes asymptotically stable on the level `h` (an axis end
/// where `C` has a strict minimum on the level: the minor ends where
/// `φ′(I_min h) > 0`, the major ends where `φ′(I_max h) < 0`), on a
/// `rows × cols` grid (module docs).
#[must_use]
pub fn rigid_body_neighbourhoods(
    body: &RigidBody,
    h: f64,
    rows: usize,
    cols: usize,
) -> Vec<Neighbourhood> {
    if !body.case().is_dissipative() || h <= 0.0 || rows < 4 || cols < 4 {
        return Vec::new();
    }
    let grid = rigid_body_grid(body, h, rows, cols);
    let criticals = rigid_body_criticals(body, h);
    let inertia = body.inertia();
    let [minor, _, major] = body.axes_by_moment();
    let i1 = body.major_moment();
    let stable = |axis: usize| {
        (axis == minor && body.case().phi_prime(inertia[minor] * h, i1) > 0.0)
            || (axis == major && body.case().phi_prime(inertia[major] * h, i1) < 0.0)
    };
    body.equilibria(h)
        .iter()
        .filter_map(|e| {
            let axis = e.point.iter().position(|v| *v != 0.0)?;
            if !stable(axis) {
                return None;
            }
            let fate = Fate::AxisEnd {
                axis,
                sign: if e.point[axis] < 0.0 { -1 } else { 1 },
            };
            let seed = grid.descend(rigid_body_cell(body, &grid, &e.point));
            let mut n = certified(&grid, seed, &e.point, &criticals, |x| {
                Some(rigid_body_cell(body, &grid, x))
            })?;
            n.fate = fate;
            n.label = fate.label();
            n.lyapunov_bound = lyapunov_at_casimir(body, h, n.casimir_bound);
            Some(n)
        })
        .collect()
}

/// The paper's `L` on the level `h` where the case's Casimir is `c`: `L` is a
/// function of `C₀` there, and `C = φ(C₀)` is monotone between the axis
/// ends' values, so the `C₀` with `φ(C₀) = c` is found by bisection.
fn lyapunov_at_casimir(body: &RigidBody, h: f64, c: f64) -> f64 {
    let inertia = body.inertia();
    let (lo, hi) = (
        inertia.iter().copied().fold(f64::INFINITY, f64::min) * h,
        body.major_moment() * h,
    );
    let i1 = body.major_moment();
    let phi = |c0: f64| body.case().phi(c0, i1);
    let increasing = phi(hi) > phi(lo);
    let (mut a, mut b) = (lo, hi);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (phi(m) < c) == increasing {
            a = m;
        } else {
            b = m;
        }
    }
    let c0 = 0.5 * (a + b);
    // A point of the level with that C₀, on the plane of the minor and major axes.
    let [minor, _, major] = body.axes_by_moment();
    let (p, q) = (inertia[minor], inertia[major]);
    // x_p²/p + x_q²/q = 2h and x_p² + x_q² = 2c₀.
    let xq2 = ((2.0 * c0 - 2.0 * h * p) / (1.0 - p / q)).max(0.0);
    let mut x = [0.0; 3];
    x[major] = xq2.sqrt();
    x[minor] = (2.0 * c0 - xq2).max(0.0).sqrt();
    body.lyapunov(&x, h)
}

/// The certified neighbourhood of the minimum at `seed` (the equilibrium
/// `x_e`) given the known critical points and a map from a point to its cell
/// (module docs, steps 1–3; `cell_of` is `None` for a point off the grid);
/// `None` if the flood never stops (a grid with one extremum).
pub fn certified(
    grid: &LevelGrid,
    seed: usize,
    equilibrium: &Vector<3>,
    criticals: &[Critical],
    cell_of: impl Fn(&Vector<3>) -> Option<usize>,
) -> Option<Neighbourhood> {
    let pass = flood(grid, seed)?;
    // The grid's resolution in C around the pass.
    let tol = grid
        .neighbours(pass.cell)
        .iter()
        .map(|&m| (grid.values[m] - grid.values[pass.cell]).abs())
        .fold(0.0, f64::max)
        * 2.0;
    let own = |c: &Critical| {
        c.points.len() == 1
            && crate::base::vector::norm(&crate::base::vector::sub(&c.points[0], equilibrium))
                < 1e-9
    };
    let snapped = criticals
        .iter()
        .filter(|c| !own(c) && (c.value - pass.level).abs() <= tol)
        .min_by(|a, b| {
            (a.value - pass.level)
                .abs()
                .total_cmp(&(b.value - pass.level).abs())
        });
    let (mut bound, mut through) = match snapped {
        Some(c) => (c.value, Some(c.label.clone())),
        None => (pass.level, None),
    };
    // The cells strictly inside by the grid's resolution: within one or two
    // cells of the pass, cells on its far side can lie below its value too.
    let inner = |bound: f64| grid.component(seed, bound - tol, &pass.reached);
    let mut cells = inner(bound);
    // A known critical point inside the component lowers the bound to it.
    loop {
        let inside = criticals.iter().filter(|c| !own(c)).find(|c| {
            c.value < bound
                && c.points
                    .iter()
                    .any(|p| cell_of(p).is_some_and(|k| cells[k]))
        });
        match inside {
            Some(c) => {
                bound = c.value;
                through = Some(c.label.clone());
                cells = inner(bound);
            }
            None => break,
        }
    }
    let total: f64 = grid.areas.iter().sum();
    Some(Neighbourhood {
        label: String::new(),
        fate: Fate::Unsettled,
        equilibrium: *equilibrium,
        casimir_bound: bound,
        lyapunov_bound: f64::NAN,
        grid_estimate: pass.level,
        margin: tol,
        through,
        at_edge: grid.is_edge(pass.cell),
        fraction: grid.area_of(&cells) / total,
        cells,
    })
}

impl Neighbourhood {
    /// Whether a point of the level whose cell is `cell` and whose `C` is
    /// `casimir` lies in the neighbourhood, as the grid resolves it: `C`
    /// below the bound less the margin, and the cell or one of its
    /// neighbours in the component.
    #[must_use]
    pub fn contains(&self, grid: &LevelGrid, cell: usize, casimir: f64) -> bool {
        casimir < self.casimir_bound - self.margin
            && (self.cells[cell] || grid.neighbours(cell).iter().any(|&m| self.cells[m]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    fn body(case: Case) -> RigidBody {
        RigidBody::new([2.0, 1.5, 1.0], case, 1.0).unwrap()
    }

    #[test]
    fn case_i_is_certified_up_to_the_separatrix_c0_equal_i2_h() {
        let b = body(Case::I);
        let h = 0.7;
        let n = rigid_body_neighbourhoods(&b, h, 128, 256);
        assert_eq!(n.len(), 2, "both ends of the minor axis");
        for v in &n {
            assert!(
                (v.casimir_bound - 1.5 * h).abs() < 1e-12,
                "{}",
                v.casimir_bound
            );
            assert_eq!(v.through.as_deref().map(|t| t.ends_with('2')), Some(true));
            assert!(v.fraction > 0.05 && v.fraction < 0.5, "{}", v.fraction);
            assert!((v.grid_estimate - 1.5 * h).abs() < 0.02 * h);
        }
        // The two caps are mirror images and do not touch.
        assert!((n[0].fraction - n[1].fraction).abs() < 1e-3);
        assert!(!n[0].cells.iter().zip(&n[1].cells).any(|(a, b)| *a && *b));
    }

    #[test]
    fn case_ii_is_certified_up_to_the_separatrix_about_the_major_axis() {
        let b = body(Case::II);
        let n = rigid_body_neighbourhoods(&b, 0.7, 128, 256);
        assert_eq!(n.len(), 2);
        for v in &n {
            assert!(
                (v.casimir_bound + 1.5 * 0.7).abs() < 1e-12,
                "{}",
                v.casimir_bound
            );
            assert_eq!(v.equilibrium[0].abs(), (2.0 * 2.0 * 0.7_f64).sqrt());
        }
    }

    /// Of 1500 lattice starts, how many lie inside one of `hoods` and how
    /// many of those end elsewhere than its equilibrium.
    fn inside_and_wrong(b: &RigidBody, h: f64, hoods: &[Neighbourhood]) -> (usize, usize) {
        use crate::ensembles::fate::{classify, lattice};
        let grid = rigid_body_grid(b, h, 128, 256);
        let (mut inside, mut wrong) = (0, 0);
        for x in &lattice(b, h, 1500) {
            let cell = rigid_body_cell(b, &grid, x);
            for n in hoods
                .iter()
                .filter(|n| n.contains(&grid, cell, b.case_casimir(x)))
            {
                inside += 1;
                wrong += usize::from(classify(b, x, 3000.0).fate != n.fate);
            }
        }
        (inside, wrong)
    }

    #[test]
    fn no_start_inside_a_certified_neighbourhood_ends_elsewhere() {
        for (case, h, least) in [
            (Case::I, 0.7, 300),
            (Case::II, 0.7, 300),
            (Case::IC1 { m0: 0.6 }, 0.7, 100),
            (Case::III { m0: 0.6 }, 0.2, 100),
        ] {
            let b = body(case);
            let hoods = rigid_body_neighbourhoods(&b, h, 128, 256);
            let (inside, wrong) = inside_and_wrong(&b, h, &hoods);
            assert!(inside >= least, "{case:?}: {inside} starts inside");
            assert_eq!(
                wrong, 0,
                "{case:?}: {wrong} of {inside} starts end elsewhere"
            );
        }
    }

    #[test]
    fn the_check_fails_on_a_neighbourhood_past_the_pass() {
        // Case I's cap about +3 grown 10 % past the separatrix (every cell
        // below the raised bound, as a flood that never stops would take):
        // starts beyond the middle axis in it end at −3.
        let b = body(Case::I);
        let mut hoods = rigid_body_neighbourhoods(&b, 0.7, 128, 256);
        hoods.truncate(1);
        let grid = rigid_body_grid(&b, 0.7, 128, 256);
        let n = &mut hoods[0];
        n.casimir_bound = 1.1 * 1.5 * 0.7;
        n.cells = grid.values.iter().map(|v| *v < n.casimir_bound).collect();
        let (inside, wrong) = inside_and_wrong(&b, 0.7, &hoods);
        assert!(wrong > inside / 4, "{wrong} of {inside}");
    }

    #[test]
    fn the_remark_case_iii_between_the_axes_certifies_nothing() {
        // At h = 0.3 the critical sphere C₀ = 0.43 cuts the level: no axis
        // end is stable and the starts end on the cycle.
        let b = body(Case::III { m0: 0.6 });
        assert!(rigid_body_neighbourhoods(&b, 0.3, 64, 128).is_empty());
    }

    #[test]
    fn a_flood_stops_at_the_pass_between_two_minima() {
        // C = x² + ... on a sphere with two minima at ±z, a pass at the equator.
        let g = LevelGrid::sample(
            64,
            128,
            |t, p| [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()],
            |x| -x[2] * x[2] + 0.5 * x[0] * x[0],
        );
        let seed = g.descend(0);
        let pass = flood(&g, seed).unwrap();
        assert!(pass.level.abs() < 0.01, "{pass:?}");
        let cells = g.component(seed, pass.level, &pass.reached);
        let share = g.area_of(&cells) / g.areas.iter().sum::<f64>();
        assert!(share > 0.3 && share < 0.5, "{share}");
        // The areas sum to the sphere's.
        let total: f64 = g.areas.iter().sum();
        assert!((total - 4.0 * std::f64::consts::PI).abs() < 1e-2, "{total}");
    }
}
