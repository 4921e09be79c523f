//! Where every start around `x₀` on a typed system's energy level ends: the
//! fate map of a system typed as formulas ([`crate::systems::custom`]).
//!
//! [`starts`] takes `N` Fibonacci directions `uᵢ` on the unit sphere and
//! moves each point `x₀ + R·|x₀|·uᵢ` onto the level `H = H(x₀)` by Newton's
//! method along `∇H` ([`onto_custom_level`], to 10⁻¹³ relative); a point that
//! Newton cannot bring there (a critical point of `H` on the way) is left
//! out, and the count says so. [`classify`] follows each start with DP5(4)
//! at rtol 10⁻⁹ (the rigid body's [`crate::fate::follow`]) and looks every
//! [`SAMPLE_DT`]:
//!
//! - **`eq<k>`**: within `10⁻³·max(|x_k|, R_view/10)` of the `k`-th
//!   equilibrium of the level, in the order `casimir check` lists them
//!   ([`CustomSystem::equilibria`] in the view cube `|xᵢ| ≤ R_view`);
//! - **`cycle`**: for [`CYCLE_TIME`], at least `R_view/20` from every
//!   equilibrium, with `K` within `10⁻³·|K|` of a critical value of `φ`
//!   (by the Newton step `|φ′/φ″|`): `∇C = φ′(K)∇K` vanishes there, and so
//!   the torque `G∇C`, on a free orbit that is not a point (Case III's
//!   critical sphere; `C = φ(K)` is the only form a typed `C` takes);
//! - **`none`**: neither by `t_max`, or the state left `|xᵢ| ≤ 10⁶·R_view`.

use crate::base::vector::{Vector, norm, sub};
use crate::ensembles::custom_cloud::{onto_custom_level, settle_tolerance};
use crate::ensembles::fate::{SAMPLE_DT, follow, on_threads};
use crate::ensembles::fate_grid::{cell_angles, unit};
use crate::ensembles::lockstep;
use crate::systems::custom::{CustomSystem, Equilibrium};

/// How long `∇C ∥ ∇H` must hold, away from the equilibria, for a cycle.
pub const CYCLE_TIME: f64 = 10.0;

/// Where a start of a typed system ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CustomFate {
    /// The equilibrium with this 0-based index in the level's list.
    Equilibrium(usize),
    /// A free orbit on which `∇C = 0` (the torque vanishes), not a point.
    Cycle,
    /// Neither by `t_max`.
    Unsettled,
}

impl CustomFate {
    /// The CSV label: `eq<k>` (1-based), `cycle`, `none`.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            Self::Equilibrium(k) => format!("eq{}", k + 1),
            Self::Cycle => "cycle".to_owned(),
            Self::Unsettled => "none".to_owned(),
        }
    }
}

/// One start and where it ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CustomOutcome {
    /// The start, on the level.
    pub start: Vector<3>,
    /// Where it ends.
    pub fate: CustomFate,
    /// The first sample time of the verdict (`-1` unsettled).
    pub t_settle: f64,
}

/// `n` starts around `x0` on its level (module docs) and how many Newton
/// could not bring onto it.
#[must_use]
pub fn starts(
    system: &CustomSystem,
    x0: &Vector<3>,
    radius: f64,
    n: usize,
) -> (Vec<Vector<3>>, usize) {
    let h = system.energy(x0);
    let r = radius * norm(x0);
    let golden = 0.5 * (1.0 + 5f64.sqrt());
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f64::consts::TAU * (i as f64 / golden).fract();
        let p = [
            x0[0] + r * s * phi.cos(),
            x0[1] + r * s * phi.sin(),
            x0[2] + r * z,
        ];
        if let Some(x) = onto_custom_level(system, &p, h) {
            out.push(x);
        }
    }
    let missed = n - out.len();
    (out, missed)
}

/// Samples along a ray before the first crossing of the level is refined.
pub const RAY_SAMPLES: usize = 128;

/// The start of cell `(i, j)` of a `rows × cols` grid of the level `H = h`,
/// seen from the origin (the centre of the view cube `|xₖ| ≤ view`): the first
/// point where the ray from 0 in the direction
/// `u = (sin θ cos φ, sin θ sin φ, cos θ)`, `θᵢ = π(i + ½)/rows`,
/// `φⱼ = 2π(j + ½)/cols`, meets the level inside the cube, found by
/// [`RAY_SAMPLES`] samples of `H − h` along it and bisection of the first sign
/// change; `None` where the ray leaves the cube without meeting it (an open
/// level seen from outside, a cylinder along its axis). A level that every
/// ray from the origin meets once (an ellipsoid, `xyz = h` in its octant)
/// is parametrised exactly; the rigid body typed as formulas is its energy
/// ellipsoid with rows from the `+x₃` pole, as the built-in grid.
#[must_use]
pub fn grid_start(
    system: &CustomSystem,
    h: f64,
    view: f64,
    (rows, cols): (usize, usize),
    (i, j): (usize, usize),
) -> Option<Vector<3>> {
    let (theta, phi) = cell_angles((rows, cols), (i, j));
    let u = unit(theta, phi);
    let miss = |s: f64| system.energy(&u.map(|v| s * v)) - h;
    let (mut lo, mut hi) = first_sign_change(&miss, 0.0, ray_reach(&u, view), RAY_SAMPLES)?;
    for _ in 0..80 {
        let mid = 0.5 * (lo.0 + hi.0);
        if mid <= lo.0 || mid >= hi.0 {
            break;
        }
        let m = (mid, miss(mid));
        if (m.1 <= 0.0) == (lo.1 <= 0.0) {
            lo = m;
        } else {
            hi = m;
        }
    }
    let best = if lo.1.abs() <= hi.1.abs() { lo } else { hi };
    Some(u.map(|v| best.0 * v))
}

/// How far the ray from 0 along the unit vector `u` runs inside the cube
/// `|xₖ| ≤ view`.
fn ray_reach(u: &Vector<3>, view: f64) -> f64 {
    view / u.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The first pair of `samples` samples `(s, miss(s))`, from `from` (itself
/// sampled first) to `reach` in even steps, between which `miss` changes
/// sign (both finite).
fn first_sign_change(
    miss: &impl Fn(f64) -> f64,
    from: f64,
    reach: f64,
    samples: usize,
) -> Option<((f64, f64), (f64, f64))> {
    let mut before = (from, miss(from));
    for n in 1..=samples {
        let s = from + (reach - from) * n as f64 / samples as f64;
        let now = (s, miss(s));
        if before.1.is_finite() && now.1.is_finite() && (before.1 <= 0.0) != (now.1 <= 0.0) {
            return Some((before, now));
        }
        before = now;
    }
    None
}

/// Whether the ray from 0 through `x` (on the level `h`) meets the level
/// again further out inside the cube `|xₖ| ≤ view` (64 samples of `H − h`
/// from just beyond `x`): where it does, a grid cell's one start
/// ([`grid_start`], the first crossing) cannot speak for both points.
#[must_use]
pub fn meets_level_again(system: &CustomSystem, x: &Vector<3>, h: f64, view: f64) -> bool {
    let r = crate::base::vector::norm(x);
    if r == 0.0 {
        return false;
    }
    let u = x.map(|v| v / r);
    let miss = |s: f64| system.energy(&u.map(|v| s * v)) - h;
    first_sign_change(&miss, r * (1.0 + 1e-6), ray_reach(&u, view), 64).is_some()
}

/// Every start of a `rows × cols` grid ([`grid_start`]), row by row.
#[must_use]
pub fn grid_starts(
    system: &CustomSystem,
    h: f64,
    view: f64,
    rows: usize,
    cols: usize,
) -> Vec<Option<Vector<3>>> {
    (0..rows * cols)
        .map(|n| grid_start(system, h, view, (rows, cols), (n / cols, n % cols)))
        .collect()
}

/// The settle test of one level: its equilibria and the size of its view.
#[derive(Clone, Debug)]
pub struct CustomSettler {
    equilibria: Vec<Vector<3>>,
    tolerance: Vec<f64>,
    view: f64,
}

impl CustomSettler {
    /// The test for the equilibria `list` of a level shown in the cube
    /// `|xᵢ| ≤ view`.
    #[must_use]
    pub fn new(list: &[Equilibrium], view: f64) -> Self {
        Self {
            equilibria: list.iter().map(|e| e.x).collect(),
            tolerance: list.iter().map(|e| settle_tolerance(&e.x, view)).collect(),
            view,
        }
    }

    /// Each equilibrium with its tolerance, in the level's order.
    pub fn targets(&self) -> impl Iterator<Item = (Vector<3>, f64)> + '_ {
        self.equilibria
            .iter()
            .copied()
            .zip(self.tolerance.iter().copied())
    }

    /// Samples in a row the cycle test must hold for ([`CYCLE_TIME`]).
    #[must_use]
    pub fn cycle_samples() -> u32 {
        (CYCLE_TIME / SAMPLE_DT).ceil() as u32
    }

    /// The half side of the view cube.
    #[must_use]
    pub fn view(&self) -> f64 {
        self.view
    }

    /// The bound on `|xᵢ|` past which a state is `none`.
    #[must_use]
    pub fn bound(&self) -> f64 {
        1e6 * self.view
    }

    /// The equilibrium `x` is within the tolerance of, if any.
    #[must_use]
    pub fn equilibrium_at(&self, x: &Vector<3>) -> Option<usize> {
        (0..self.equilibria.len())
            .find(|&k| norm(&sub(x, &self.equilibria[k])) <= self.tolerance[k])
    }

    /// Whether `x` is at least `view/20` from every equilibrium.
    fn far(&self, x: &Vector<3>) -> bool {
        self.equilibria
            .iter()
            .all(|e| norm(&sub(x, e)) >= 0.05 * self.view)
    }
}

/// Whether `x` lies on a critical level of `φ`: `K` within `10⁻³·|K|` of
/// a zero of `φ′`, by the Newton step `|φ′/φ″|` towards it (there
/// `∇C = φ′(K)∇K` vanishes).
fn on_a_critical_level(system: &CustomSystem, x: &Vector<3>) -> bool {
    let [k, d1, d2] = system.phi_jet(x);
    d2 != 0.0 && (d1 / d2).abs() <= 1e-3 * k.abs().max(f64::MIN_POSITIVE)
}

/// Where `x0` ends (module docs), following it to `t_max` at most.
#[must_use]
pub fn classify(
    system: &CustomSystem,
    settler: &CustomSettler,
    x0: &Vector<3>,
    t_max: f64,
) -> CustomOutcome {
    if let Some(known) = at_once(system, settler, x0) {
        return known;
    }
    let mut look = settle_test(system, settler);
    let mut watch = CycleWatch::default();
    let verdict = follow(system, x0, t_max, RTOL, |x| look(&mut watch, x));
    outcome(x0, verdict)
}

/// The relative tolerance every start is followed at.
pub const RTOL: f64 = 1e-9;

/// The outcome of a start that needs no run: at an equilibrium already, or
/// a system without dissipation (where nothing settles).
pub fn at_once(
    system: &CustomSystem,
    settler: &CustomSettler,
    x0: &Vector<3>,
) -> Option<CustomOutcome> {
    let fate = match settler.equilibrium_at(x0) {
        Some(k) => CustomFate::Equilibrium(k),
        None if system.gain == 0.0 => CustomFate::Unsettled,
        None => return None,
    };
    let t_settle = if fate == CustomFate::Unsettled {
        -1.0
    } else {
        0.0
    };
    Some(CustomOutcome {
        start: *x0,
        fate,
        t_settle,
    })
}

/// What the settle test remembers between samples: the time so far and
/// the run of samples that looked like a cycle.
#[derive(Clone, Copy, Debug, Default)]
pub struct CycleWatch {
    t: f64,
    aligned: u32,
    since: f64,
}

/// The look at every sample (module docs): a verdict with the time it
/// holds from, or `None` to go on.
pub fn settle_test<'a>(
    system: &'a CustomSystem,
    settler: &'a CustomSettler,
) -> impl FnMut(&mut CycleWatch, &Vector<3>) -> Option<(CustomFate, f64)> + 'a {
    let needed = CustomSettler::cycle_samples();
    let bound = settler.bound();
    move |w, x| {
        w.t += SAMPLE_DT;
        if x.iter().any(|v| !v.is_finite() || v.abs() > bound) {
            return Some((CustomFate::Unsettled, -1.0));
        }
        if let Some(k) = settler.equilibrium_at(x) {
            return Some((CustomFate::Equilibrium(k), w.t));
        }
        if settler.far(x) && on_a_critical_level(system, x) {
            if w.aligned == 0 {
                w.since = w.t;
            }
            w.aligned += 1;
            if w.aligned >= needed {
                return Some((CustomFate::Cycle, w.since));
            }
        } else {
            w.aligned = 0;
        }
        None
    }
}

/// A run's verdict as an outcome.
pub fn outcome(x0: &Vector<3>, verdict: Option<((CustomFate, f64), f64)>) -> CustomOutcome {
    let (fate, t_settle) = verdict.map_or((CustomFate::Unsettled, -1.0), |(v, _)| v);
    CustomOutcome {
        start: *x0,
        fate,
        t_settle,
    }
}

/// The fate of every start, on `threads` threads (1 in wasm): each thread
/// follows its share of the starts in lock step over blocks (the field a
/// block of starts at a time, [`crate::lockstep`]) where blocks pay
/// ([`CustomSystem::blocks_pay`]: `H` or `K` on the stack machine), else
/// one by one; either way each start's run and fate are exactly
/// [`classify`]'s.
#[must_use]
pub fn map(
    system: &CustomSystem,
    settler: &CustomSettler,
    starts: &[Vector<3>],
    t_max: f64,
    threads: usize,
) -> Vec<CustomOutcome> {
    let threads = threads.clamp(1, starts.len().max(1));
    let chunk = starts.len().div_ceil(threads).max(1);
    if !system.blocks_pay() {
        return on_threads(starts, threads, |x| classify(system, settler, x, t_max));
    }
    let parts: Vec<&[Vector<3>]> = starts.chunks(chunk).collect();
    on_threads(&parts, threads, |part| {
        in_blocks(system, settler, part, t_max)
    })
    .into_iter()
    .flatten()
    .collect()
}

/// [`classify`] of every start, in lock step over blocks.
fn in_blocks(
    system: &CustomSystem,
    settler: &CustomSettler,
    starts: &[Vector<3>],
    t_max: f64,
) -> Vec<CustomOutcome> {
    let known: Vec<Option<CustomOutcome>> =
        starts.iter().map(|x| at_once(system, settler, x)).collect();
    let runs: Vec<Vector<3>> = starts
        .iter()
        .zip(&known)
        .filter(|(_, k)| k.is_none())
        .map(|(x, _)| *x)
        .collect();
    let mut look = settle_test(system, settler);
    let mut verdicts = lockstep::follow_all(
        system,
        &runs,
        t_max,
        RTOL,
        |_| CycleWatch::default(),
        &mut look,
    )
    .into_iter();
    starts
        .iter()
        .zip(known)
        .map(|(x, k)| k.unwrap_or_else(|| outcome(x, verdicts.next().flatten())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::custom::{Preset, view_radius};

    fn preset(key: &str) -> (CustomSystem, Vector<3>) {
        let p = Preset::named(key).expect("preset");
        (p.spec().compile(1.0).expect("compiles"), p.x0)
    }

    #[test]
    fn a_grid_start_is_where_its_ray_meets_the_level() {
        // The rigid body typed as formulas: every ray from 0 meets its
        // ellipsoid once, at s = √(2h / Σ uₖ²/Iₖ).
        let (system, x0) = preset("rigid-body");
        let h = system.energy(&x0);
        let view = view_radius(&x0);
        let (rows, cols) = (12, 24);
        let starts = grid_starts(&system, h, view, rows, cols);
        assert!(starts.iter().all(Option::is_some));
        for (n, x) in starts.iter().flatten().enumerate() {
            let (i, j) = (n / cols, n % cols);
            let theta = std::f64::consts::PI * (i as f64 + 0.5) / rows as f64;
            let phi = std::f64::consts::TAU * (j as f64 + 0.5) / cols as f64;
            let u = [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ];
            let s = (2.0 * h / (u[0] * u[0] / 4.0 + u[1] * u[1] / 1.5 + u[2] * u[2])).sqrt();
            for k in 0..3 {
                assert!((x[k] - s * u[k]).abs() <= 1e-12, "cell {i},{j}: {x:?}");
            }
            assert!((system.energy(x) - h).abs() <= 1e-13 * h);
        }
        // Row 0 is next to the +x₃ pole, as the built-in grid's.
        assert!(starts[0].expect("on the level")[2] > 0.9 * (2.0 * h).sqrt());
        // Maxwell–Bloch's level z = h − x²/2 (h < 0) lies below the origin:
        // the rays that climb never meet it.
        let (mb, x0) = preset("maxwell-bloch");
        let h = mb.energy(&x0);
        let starts = grid_starts(&mb, h, view_radius(&x0), 8, 16);
        let met = starts.iter().flatten().count();
        assert!(met > 16 && met < 8 * 16, "{met} of 128 met");
        for x in starts.iter().flatten() {
            assert!(x[2] < 0.0 && (mb.energy(x) - h).abs() <= 1e-13 * h.abs());
        }
        assert!(starts[0].is_none(), "straight up misses it");
    }

    #[test]
    fn the_starts_lie_on_the_level_around_x0() {
        let (system, x0) = preset("maxwell-bloch");
        let h = system.energy(&x0);
        let (s, missed) = starts(&system, &x0, 0.3, 400);
        assert_eq!(s.len() + missed, 400);
        assert!(s.len() > 300, "{missed} missed");
        for x in &s {
            assert!(((system.energy(x) - h) / h).abs() <= 1e-12, "{x:?}");
            assert!(norm(&sub(x, &x0)) < 1.0 * norm(&x0), "{x:?}");
        }
    }

    #[test]
    fn the_rigid_body_as_formulas_ends_where_the_built_in_body_does() {
        use crate::ensembles::fate::{Fate, classify as rigid_classify};
        let (system, x0) = preset("rigid-body");
        let h = system.energy(&x0);
        let view = view_radius(&x0);
        let list = system.equilibria(h, view);
        let settler = CustomSettler::new(&list, view);
        let body = crate::RigidBody::new([4.0, 1.5, 1.0], crate::Case::I, 1.0).unwrap();
        let (s, _) = starts(&system, &x0, 0.5, 60);
        let mut agree = 0;
        for x in &s {
            let typed = classify(&system, &settler, x, 3000.0);
            let built = rigid_classify(&body, x, 3000.0);
            let same = match (typed.fate, built.fate) {
                (CustomFate::Equilibrium(k), Fate::AxisEnd { axis, sign }) => {
                    let e = list[k].x;
                    e[axis].signum() == f64::from(sign) && norm(&e) - e[axis].abs() < 1e-9
                }
                (CustomFate::Unsettled, Fate::Unsettled) => true,
                _ => false,
            };
            agree += usize::from(same);
        }
        assert_eq!(agree, s.len(), "the typed body's fates are the built-in's");
    }

    #[test]
    fn case_iii_typed_as_formulas_ends_on_the_cycle() {
        // The Remark's C₃ = (C₀ − M₀²/2)² − C₀/I₁ with M₀ = 0.6, I = (2, 1.5, 1):
        // on a level between the axes' C₀ values its critical sphere
        // C₀ = 0.43 is where every start ends (the built-in fate says cycle).
        let spec = crate::systems::custom::SystemSpec {
            hamiltonian: "x^2/4 + y^2/3 + z^2/2".to_owned(),
            casimir: "(x^2 + y^2 + z^2)/2".to_owned(),
            phi: "(c - m^2/2)^2 - c/2".to_owned(),
            parameters: vec![("m".to_owned(), 0.6)],
        };
        let system = spec.compile(1.0).expect("compiles");
        let x0 = [0.6, 0.5, 0.45];
        let h = system.energy(&x0);
        let view = view_radius(&x0);
        let list = system.equilibria(h, view);
        let settler = CustomSettler::new(&list, view);
        let body =
            crate::RigidBody::new([2.0, 1.5, 1.0], crate::Case::III { m0: 0.6 }, 1.0).unwrap();
        let (s, _) = starts(&system, &x0, 0.3, 24);
        for x in &s {
            assert_eq!(
                crate::fate::classify(&body, x, 3000.0).fate,
                crate::fate::Fate::Cycle
            );
            let typed = classify(&system, &settler, x, 3000.0);
            assert_eq!(typed.fate, CustomFate::Cycle, "{x:?}");
            assert!(typed.t_settle > 0.0);
        }
    }

    /// Every preset, a system with functions in `H`, and one whose starts
    /// blow up: the outcomes in blocks (whether or not `map` takes blocks
    /// for the system) are the scalar `classify`'s, to the bit, and so are
    /// `map`'s on one thread and on three.
    #[test]
    fn the_block_map_is_every_start_s_own_classify() {
        use crate::systems::custom::{PRESETS, SystemSpec};
        let mut systems: Vec<(String, SystemSpec, Vector<3>)> = PRESETS
            .iter()
            .map(|p| (p.key.to_owned(), p.spec(), p.x0))
            .collect();
        let functions = SystemSpec {
            hamiltonian: "x^2/8 + sin(y)^2/3 + abs(z)^3/2 + exp(-x^2)/10".into(),
            casimir: "(x^2 + y^2 + z^2)/2".into(),
            phi: "c + c^2/4".into(),
            parameters: vec![],
        };
        systems.push(("functions".into(), functions, [0.4, -0.3, 0.6]));
        for (name, spec, x0) in systems {
            let system = spec.compile(1.0).expect("compiles");
            let h = system.energy(&x0);
            let view = view_radius(&x0);
            let settler = CustomSettler::new(&system.equilibria(h, view), view);
            // 70 starts: two full blocks, a short one, and a tail run
            // point by point.
            let (s, _) = starts(&system, &x0, 0.4, 70);
            let want: Vec<CustomOutcome> = s
                .iter()
                .map(|x| classify(&system, &settler, x, 400.0))
                .collect();
            let blocks = in_blocks(&system, &settler, &s, 400.0);
            for got in [
                blocks,
                map(&system, &settler, &s, 400.0, 1),
                map(&system, &settler, &s, 400.0, 3),
            ] {
                assert_eq!(got.len(), want.len());
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(g.fate, w.fate, "{name}: {g:?} vs {w:?}");
                    assert_eq!(
                        g.t_settle.to_bits(),
                        w.t_settle.to_bits(),
                        "{name}: {g:?} vs {w:?}"
                    );
                }
            }
        }
    }

    /// Every sample a lane looks at is the one the scalar `follow` looks
    /// at, to the bit, over a run that never settles (so all 2 000 samples
    /// of each of 40 starts are compared).
    #[test]
    fn a_lane_samples_the_scalar_run_bit_for_bit() {
        let (system, x0) = preset("maxwell-bloch");
        let (s, _) = starts(&system, &x0, 0.4, 40);
        let mut record = |seen: &mut Vec<Vector<3>>, x: &Vector<3>| {
            seen.push(*x);
            (seen.len() == 2000).then(|| seen.clone())
        };
        let got = lockstep::follow_all(&system, &s, 1000.0, RTOL, |_| Vec::new(), &mut record);
        for (x, g) in s.iter().zip(got) {
            let mut seen = Vec::new();
            let want = follow(&system, x, 1000.0, RTOL, |x| record(&mut seen, x));
            let (g, w) = (g.expect("2000 samples"), want.expect("2000 samples"));
            assert_eq!(g.1.to_bits(), w.1.to_bits());
            for (a, b) in g.0.iter().zip(&w.0) {
                assert!(
                    a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits()),
                    "{a:?} vs {b:?}"
                );
            }
        }
    }
}
