//! The fate map of a system on ℝⁿ: starts on the level of `x0` around it,
//! each followed until it settles, named by the critical point it reaches.
//!
//! Starts: `x0 + R·|x0|·u` for `count` fixed pseudo-random unit directions
//! `u`, each moved onto the level `{H = h, Kⱼ = kⱼ}` by Newton's minimum-norm
//! step `Δ = −Jᵀ(JJᵀ)⁻¹F` (`J` the rows `∇H, ∇Kⱼ`) until `|F|` is 1e-13 of
//! the level's size; a start that does not reach it is dropped. Each start
//! is run with DOP853 (rtol 1e-10) in windows of 20 time units, sampled
//! every unit, up to `t_max`; it has settled when its speed `|ẋ|` is below
//! 1e-6 of the start's. The starts run in lock step, a block of the field
//! at a time ([`crate::rn_lockstep`]); [`poisson_fates_one_by_one`] runs
//! them one by one through the scalar field, for reference. Its fate is the critical point it then lies within
//! 1e-3 (relative) of, or whose `C` it has where that point is one of a
//! family (an undecided point, a symmetry's orbit); a point the caller's list
//! lacks is found by Newton's method from there and appended.

use crate::base::linalg;
use crate::ensembles::rn_lockstep::{self, AT_REST, Outcome, WINDOW};
use crate::integrators::Method;
use crate::runs::poisson_run::sample_poisson;
use crate::systems::custom::Stability;
use crate::systems::poisson::PoissonSystem;
use crate::systems::poisson::equilibria::Critical;
use crate::systems::poisson::structure::points_in_cube;

/// Where one start ends.
#[derive(Clone, Debug, PartialEq)]
pub struct PoissonFate {
    /// The start, on the level.
    pub start: Vec<f64>,
    /// Where it was when it settled, or at `t_max`.
    pub end: Vec<f64>,
    /// The index of the critical point it settles at (in the caller's list),
    /// or `None` where it has not settled by `t_max`.
    pub fate: Option<usize>,
    /// When it settled.
    pub t_settle: Option<f64>,
}

fn norm(v: &[f64]) -> f64 {
    linalg::dot(v, v).sqrt()
}

/// `x` moved onto the level `{H = h, Kⱼ = kⱼ}`, or `None`.
#[must_use]
pub fn onto_level(system: &PoissonSystem, x: &[f64], h: f64, k: &[f64]) -> Option<Vec<f64>> {
    let scale = 1.0 + h.abs() + k.iter().map(|v| v.abs()).sum::<f64>();
    let mut x = x.to_vec();
    for _ in 0..50 {
        let p = system.pieces(&x);
        let f: Vec<f64> = std::iter::once(system.energy(&x) - h)
            .chain(system.kept_values(&x).iter().zip(k).map(|(a, b)| a - b))
            .collect();
        if !f.iter().all(|v| v.is_finite()) {
            return None;
        }
        if norm(&f) <= 1e-13 * scale {
            return Some(x);
        }
        let rows: Vec<Vec<f64>> = std::iter::once(p.grad_h).chain(p.grad_k).collect();
        let gram: Vec<Vec<f64>> = rows
            .iter()
            .map(|a| rows.iter().map(|b| linalg::dot(a, b)).collect())
            .collect();
        let y = linalg::solve(gram, f.iter().map(|v| -v).collect())?;
        for (row, yi) in rows.iter().zip(&y) {
            for (xi, r) in x.iter_mut().zip(row) {
                *xi += yi * r;
            }
        }
    }
    None
}

/// `count` starts on the level of `x0` within `radius·|x0|` of it (see the
/// module docs).
#[must_use]
pub fn poisson_starts(
    system: &PoissonSystem,
    x0: &[f64],
    count: usize,
    radius: f64,
) -> Vec<Vec<f64>> {
    let h = system.energy(x0);
    let k = system.kept_values(x0);
    let reach = radius * norm(x0).max(1e-3);
    points_in_cube(x0.len(), count, 0x00fa_7e0f_5eed)
        .into_iter()
        .filter_map(|u| {
            let length = norm(&u);
            let x: Vec<f64> = x0
                .iter()
                .zip(&u)
                .map(|(c, ui)| c + reach * ui / length)
                .collect();
            onto_level(system, &x, h, &k)
        })
        .collect()
}

/// The critical point `x` has settled at, if any (see the module docs).
pub(crate) fn settled_at(critical: &[Critical], x: &[f64], c: f64) -> Option<usize> {
    let scale = 1.0 + x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let near = critical.iter().position(|p| {
        p.x.iter()
            .zip(x)
            .all(|(a, b)| (a - b).abs() <= 1e-3 * scale)
    });
    near.or_else(|| {
        critical.iter().position(|p| {
            p.stability == Stability::Undecided && (p.casimir - c).abs() <= 1e-6 * (1.0 + c.abs())
        })
    })
}

/// A chart of the level of `x0` on ℝⁿ: the plane through `x0` spanned by
/// two orthonormal directions of the level's tangent space there, over a
/// square of half-width `half_width`; each grid point is taken onto the
/// level `{H = h, Kⱼ = kⱼ}` along the gradients ([`onto_level`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// The point the plane goes through.
    pub origin: Vec<f64>,
    /// The first direction (the grid's columns, left to right).
    pub a: Vec<f64>,
    /// The second direction (the grid's rows, bottom to top).
    pub b: Vec<f64>,
    /// Half the side of the square.
    pub half_width: f64,
}

impl Slice {
    /// The slice through `x0` along the coordinates `axes` (0-based)
    /// projected onto the tangent space of the level at `x0` (off `∇H` and
    /// every `∇Kⱼ`), orthonormalised; `None` where the two projections are
    /// not independent (a coordinate normal to the level, say).
    #[must_use]
    pub fn along(
        system: &PoissonSystem,
        x0: &[f64],
        axes: (usize, usize),
        half_width: f64,
    ) -> Option<Self> {
        let n = x0.len();
        if axes.0 >= n || axes.1 >= n || axes.0 == axes.1 {
            return None;
        }
        let p = system.pieces(x0);
        let normals = linalg::orthonormal(
            &std::iter::once(p.grad_h)
                .chain(p.grad_k)
                .collect::<Vec<_>>(),
        );
        let unit = |k: usize| -> Vec<f64> { (0..n).map(|i| f64::from(u8::from(i == k))).collect() };
        let a = linalg::project_out(&normals, &unit(axes.0));
        let b = linalg::project_out(&normals, &unit(axes.1));
        let plane = linalg::orthonormal(&[a, b]);
        if plane.len() < 2 || plane.iter().any(|v| v.iter().any(|c| !c.is_finite())) {
            return None;
        }
        Some(Self {
            origin: x0.to_vec(),
            a: plane[0].clone(),
            b: plane[1].clone(),
            half_width,
        })
    }

    /// The plane's point at the centre of cell `(i, j)` of a `rows × cols`
    /// grid (row 0 at the top, `+b`; column 0 at the left, `−a`).
    #[must_use]
    pub fn point(&self, (rows, cols): (usize, usize), (i, j): (usize, usize)) -> Vec<f64> {
        let u = self.half_width * (-1.0 + (2 * j + 1) as f64 / cols as f64);
        let v = self.half_width * (1.0 - (2 * i + 1) as f64 / rows as f64);
        self.origin
            .iter()
            .zip(self.a.iter().zip(&self.b))
            .map(|(o, (a, b))| o + u * a + v * b)
            .collect()
    }

    /// Every cell's start on the level, row by row (`None`: the cell's point
    /// does not reach the level).
    #[must_use]
    pub fn starts(
        &self,
        system: &PoissonSystem,
        rows: usize,
        cols: usize,
    ) -> Vec<Option<Vec<f64>>> {
        let h = system.energy(&self.origin);
        let k = system.kept_values(&self.origin);
        (0..rows * cols)
            .map(|c| {
                onto_level(
                    system,
                    &self.point((rows, cols), (c / cols, c % cols)),
                    h,
                    &k,
                )
            })
            .collect()
    }
}

/// Follows every start (on `threads` threads) up to `t_max` and names the
/// critical point each comes to rest at. A start at rest at a point `critical`
/// lacks (a symmetric copy of a listed one, say) adds it, found by Newton's
/// method from there, at the end of the list. The starts run in lock step
/// over blocks of the field ([`rn_lockstep`]).
#[must_use]
pub fn poisson_fates(
    system: &PoissonSystem,
    x0: &[f64],
    starts: &[Vec<f64>],
    critical: &mut Vec<Critical>,
    t_max: f64,
    threads: usize,
) -> Vec<PoissonFate> {
    let chunk = starts.len().div_ceil(threads.max(1)).max(1);
    let parts: Vec<&[Vec<f64>]> = starts.chunks(chunk).collect();
    let runs: Vec<Outcome> = crate::ensembles::fate::on_threads(&parts, threads, |part| {
        rn_lockstep::follow_all(system, part, t_max)
    })
    .into_iter()
    .flatten()
    .collect();
    name_fates(system, x0, starts, runs, critical)
}

/// [`poisson_fates`] with each start followed alone, by DOP853 through the
/// scalar field ([`PoissonSystem::field`]): the same runs, rounded as a
/// single trajectory is. The reference the lock step is tested and
/// benchmarked against (`bench_fates`).
#[must_use]
pub fn poisson_fates_one_by_one(
    system: &PoissonSystem,
    x0: &[f64],
    starts: &[Vec<f64>],
    critical: &mut Vec<Critical>,
    t_max: f64,
    threads: usize,
) -> Vec<PoissonFate> {
    let method = Method::Dop853 {
        rtol: rn_lockstep::RTOL,
        atol: rn_lockstep::ATOL,
    };
    let times: Vec<f64> = (0..=WINDOW).map(|i| i as f64).collect();
    let runs = crate::ensembles::fate::on_threads(starts, threads, |start| {
        let speed0 = norm(&system.field(start)).max(1e-300);
        let mut x = start.clone();
        let mut t0 = 0.0;
        let mut rest = None;
        while rest.is_none() && t0 < t_max {
            let run = sample_poisson(system, &x, method, &times, 50_000_000);
            rest = run
                .rows
                .iter()
                .filter(|r| t0 + r.t <= t_max)
                .find(|r| norm(&system.field(&r.x)) <= AT_REST * speed0)
                .map(|r| (r.x.clone(), t0 + r.t));
            match (run.error, run.rows.last()) {
                (None, Some(last)) => x.clone_from(&last.x),
                _ => break,
            }
            t0 += WINDOW as f64;
        }
        Outcome {
            last: rest.as_ref().map_or(x, |(x, _)| x.clone()),
            rest,
        }
    });
    name_fates(system, x0, starts, runs, critical)
}

/// Each run's fate (`runs[i]` of `starts[i]`, on the level of `x0`): the
/// critical point it came to rest at, the points `critical` lacks appended
/// first (found by Newton's method from where the runs rest).
#[must_use]
pub fn name_fates(
    system: &PoissonSystem,
    x0: &[f64],
    starts: &[Vec<f64>],
    runs: Vec<Outcome>,
    critical: &mut Vec<Critical>,
) -> Vec<PoissonFate> {
    let unlisted: Vec<Vec<f64>> = runs
        .iter()
        .filter_map(|o| o.rest.as_ref())
        .filter(|(x, _)| settled_at(critical, x, system.casimir(x)).is_none())
        .map(|(x, _)| x.clone())
        .collect();
    system.extend_critical(critical, x0, &unlisted);
    runs.into_iter()
        .zip(starts)
        .map(|(Outcome { rest, last }, start)| {
            let fate = rest
                .as_ref()
                .and_then(|(x, _)| settled_at(critical, x, system.casimir(x)));
            let t_settle = fate.and(rest.as_ref().map(|(_, t)| *t));
            PoissonFate {
                start: start.clone(),
                end: rest.map_or(last, |(x, _)| x),
                fate,
                t_settle,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::poisson::presets::{POISSON_PRESETS, PoissonPreset};

    #[test]
    fn starts_are_on_the_level_and_the_rotor_s_all_reach_the_middle_axis() {
        let p = PoissonPreset::named("rotor").expect("preset");
        let s = p.spec().compile(1.0).expect("compiles");
        let starts = poisson_starts(&s, p.x0, 24, 0.2);
        assert_eq!(starts.len(), 24);
        let h = s.energy(p.x0);
        for x in &starts {
            assert!((s.energy(x) - h).abs() <= 1e-13 * (1.0 + h), "{x:?}");
        }
        let mut critical = s.critical_points(p.x0, &[]);
        let fates = poisson_fates(&s, p.x0, &starts, &mut critical, 200.0, 2);
        for f in &fates {
            let i = f.fate.expect("settles");
            assert_eq!(critical[i].stability, Stability::Asymptotic, "{f:?}");
            assert!(
                critical[i].x[1].abs() > 1.0,
                "the middle axis: {:?}",
                critical[i].x
            );
        }
        // A run too short to settle is no fate, not a wrong one.
        let early = poisson_fates(&s, p.x0, &starts[..2], &mut critical, 1.0, 1);
        assert!(early.iter().all(|f| f.fate.is_none()), "{early:?}");
    }

    #[test]
    fn a_symmetric_copy_of_a_listed_point_is_found_and_appended() {
        // so(4): the list from x0 holds a = (0, 0, 0.498), b = (0, 0, 0.616);
        // starts farther out also reach its copy with a and b reversed.
        let p = PoissonPreset::named("so4").expect("preset");
        let s = p.spec().compile(1.0).expect("compiles");
        let mut critical = s.critical_points(p.x0, &[]);
        let listed = critical.len();
        let starts = poisson_starts(&s, p.x0, 60, 1.0);
        let fates = poisson_fates(&s, p.x0, &starts, &mut critical, 3000.0, 2);
        assert!(
            fates.iter().all(|f| f.fate.is_some()),
            "every start settles"
        );
        let appended: Vec<usize> = fates
            .iter()
            .filter_map(|f| f.fate)
            .filter(|&i| i >= listed)
            .collect();
        assert!(!appended.is_empty(), "no start reached an unlisted point");
        for i in appended {
            assert_eq!(critical[i].stability, Stability::Asymptotic);
            assert!(
                (critical[i].x[2] + 0.4976).abs() < 1e-3
                    && (critical[i].x[5] + 0.6164).abs() < 1e-3,
                "{:?}",
                critical[i].x
            );
        }
    }

    #[test]
    fn the_lock_step_gives_every_preset_s_fates_one_by_one_gives() {
        // The two round the field differently (block against dual numbers),
        // so the runs agree to rounding, not to the bit: the same starts
        // settle, at the same sample, at the same critical point; the ends
        // agree to 1e-8. On a family of rest points (the Lagrange top's
        // circles) Newton's method from two ends a rounding apart may find
        // two members, so there a fate is the family: its stability and `C`.
        for p in &POISSON_PRESETS {
            let system = p.spec().compile(1.0).expect("compiles");
            let starts = poisson_starts(&system, p.x0, 12, 0.5);
            let listed = system.critical_points(p.x0, &[]);
            let (mut ca, mut cb) = (listed.clone(), listed);
            let a = poisson_fates_one_by_one(&system, p.x0, &starts, &mut ca, 250.0, 2);
            let b = poisson_fates(&system, p.x0, &starts, &mut cb, 250.0, 2);
            assert!(a.iter().all(|f| f.fate.is_some()), "{}: {a:?}", p.key);
            for (i, (u, v)) in a.iter().zip(&b).enumerate() {
                assert_eq!(u.t_settle, v.t_settle, "{} start {i}", p.key);
                let (pu, pv) = (&ca[u.fate.expect("settles")], &cb[v.fate.expect("settles")]);
                assert_eq!(pu.stability, pv.stability, "{} start {i}", p.key);
                if pu.stability == Stability::Undecided {
                    assert!(
                        (pu.casimir - pv.casimir).abs() < 1e-6,
                        "{} start {i}",
                        p.key
                    );
                } else {
                    assert_eq!(u.fate, v.fate, "{} start {i}", p.key);
                }
                let scale = u.end.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
                for (x, y) in u.end.iter().zip(&v.end) {
                    assert!(
                        (x - y).abs() <= 1e-8 * scale,
                        "{} start {i}: {x} {y}",
                        p.key
                    );
                }
            }
        }
    }

    #[test]
    fn onto_level_keeps_every_kept_casimir() {
        let p = PoissonPreset::named("heavy-top").expect("preset");
        let s = p.spec().compile(1.0).expect("compiles");
        let starts = poisson_starts(&s, p.x0, 8, 0.3);
        for x in &starts {
            let g2: f64 = x[3..].iter().map(|g| g * g).sum();
            assert!((g2 - 1.0).abs() < 1e-12, "|Γ|² = {g2}");
        }
    }
}
