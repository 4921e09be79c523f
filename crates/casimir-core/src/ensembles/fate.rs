//! Where every start on an energy level ends: the fate map.
//!
//! By LaSalle every trajectory of the dissipated rigid body tends to the
//! equilibria or to `C_* = {∇C = 0}` on its own energy level. [`lattice`] puts
//! `N` starts on the level `H = h` (a Fibonacci lattice on the unit sphere,
//! pushed radially onto the ellipsoid exactly: `x = u·√(2h / Σ uₖ²/Iₖ)`), and
//! [`classify`] integrates each with DP5(4) until it settles:
//!
//! - at an axis end `±√(2Iⱼh)·eⱼ` when `|x − x_lim| ≤ 10⁻³·|x_lim|`;
//! - on the critical sphere `φ′(C₀) = c*` (Case III, the Remark) when
//!   `|C₀ − c*| ≤ 10⁻³·c*` — the torque vanishes there, so the motion ends on
//!   a free-body orbit, not a point;
//! - or not by `t_max` ([`Fate::Unsettled`]).
//!
//! `t_settle` is the first sample time (every [`SAMPLE_DT`], from DP5(4)'s
//! dense output at rtol 1e-9, so looking shortens no step) inside the
//! tolerance; a run stops as soon as it settles. [`map`] runs a whole lattice
//! on threads (one in wasm).

use crate::base::vector::{Vector, norm, sub};
use crate::integrators::trajectory::Guard;
use crate::integrators::{Dp54, Integrator as _};
use crate::systems::case::Case;
use crate::systems::rigid_body::RigidBody;

/// How often a trajectory is looked at while it settles.
pub const SAMPLE_DT: f64 = 0.25;
/// The relative tolerance of "settled".
pub const SETTLE_TOL: f64 = 1e-3;

/// Where a start ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    /// The end `sign·√(2I_axis h)·e_axis` (axis 0-based).
    AxisEnd {
        /// The axis (0, 1, 2 in the order the inertias were given).
        axis: usize,
        /// `+1` or `−1`.
        sign: i8,
    },
    /// The critical sphere `φ′(C₀) = 0`: a periodic free-body orbit.
    Cycle,
    /// Neither by `t_max`.
    Unsettled,
}

impl Fate {
    /// The CSV label: `+j` / `-j` (1-based axis), `cycle`, `none`.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            Self::AxisEnd { axis, sign } => {
                format!("{}{}", if *sign > 0 { '+' } else { '-' }, axis + 1)
            }
            Self::Cycle => "cycle".to_owned(),
            Self::Unsettled => "none".to_owned(),
        }
    }

    /// A small integer for GPU buffers: 0 unsettled, `1 + 2·axis + (sign < 0)`
    /// for an axis end (1…6), 7 for the cycle.
    #[must_use]
    pub fn code(&self) -> u32 {
        match *self {
            Self::Unsettled => 0,
            Self::AxisEnd { axis, sign } => 1 + 2 * axis as u32 + u32::from(sign < 0),
            Self::Cycle => 7,
        }
    }

    /// The fate with this [`Fate::code`] (`Unsettled` for an unknown code).
    #[must_use]
    pub fn from_code(code: u32) -> Self {
        match code {
            1..=6 => Self::AxisEnd {
                axis: ((code - 1) / 2) as usize,
                sign: if (code - 1).is_multiple_of(2) { 1 } else { -1 },
            },
            7 => Self::Cycle,
            _ => Self::Unsettled,
        }
    }

    /// The fate of the start `R·x` for `R` the rotation by π about `axis`,
    /// given this is the fate of `x` (the flow commutes with `R`).
    #[must_use]
    pub fn rotated_about(&self, axis: usize) -> Self {
        match *self {
            Self::AxisEnd { axis: a, sign } if a != axis => Self::AxisEnd {
                axis: a,
                sign: -sign,
            },
            other => other,
        }
    }
}

/// One start and where it ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The start.
    pub start: Vector<3>,
    /// Where it ends.
    pub fate: Fate,
    /// The first time it is within the tolerance of its end (`-1` unsettled).
    pub t_settle: f64,
}

/// `n` starts on the level `H = h` of `body` (module docs).
#[must_use]
pub fn lattice(body: &RigidBody, h: f64, n: usize) -> Vec<Vector<3>> {
    let golden = 0.5 * (1.0 + 5f64.sqrt());
    let inertia = body.inertia();
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let theta = std::f64::consts::TAU * (i as f64 / golden).fract();
            let u = [r * theta.cos(), r * theta.sin(), z];
            let q: f64 = (0..3).map(|k| u[k] * u[k] / inertia[k]).sum();
            let s = (2.0 * h / q).sqrt();
            u.map(|v| v * s)
        })
        .collect()
}

/// The critical value `c*` with `φ′(c*) = 0` on the level `h`, if the case has
/// one and the level reaches it (`I_min h ≤ c* ≤ I_max h`).
#[must_use]
pub fn critical_casimir(body: &RigidBody, h: f64) -> Option<f64> {
    let (a, b) = body.case().phi_prime_coefficients(body.major_moment());
    if b == 0.0 || !body.case().is_dissipative() {
        return None;
    }
    let c = -a / b;
    let inertia = body.inertia();
    let lo = inertia.iter().copied().fold(f64::INFINITY, f64::min) * h;
    let hi = body.major_moment() * h;
    (lo..=hi).contains(&c).then_some(c)
}

/// Where the start `x0` ends, integrating to `t_max` at most (DP5(4) at
/// rtol 1e-9, atol 1e-12).
#[must_use]
pub fn classify(body: &RigidBody, x0: &Vector<3>, t_max: f64) -> Outcome {
    classify_with(body, x0, t_max, 1e-9)
}

/// The curves where the critical sphere `|x|² = 2c*` cuts the level `H = h`
/// (empty without one): two closed free-body orbits, mirror images through
/// the plane of the axis they circle, `n` points each (the first repeated at
/// the end).
///
/// With `a` the axis they circle (the minor one if `c* < I₂h`, else the
/// major) and `b`, `c` the others, eliminating `x_a²` from the two equations
/// leaves the ellipse `α x_b² + β x_c² = γ`, `α = 1/I_a − 1/I_b`,
/// `β = 1/I_a − 1/I_c`, `γ = 2c*/I_a − 2h`; then `x_a = ±√(2c* − x_b² − x_c²)`.
#[must_use]
pub fn critical_curves(body: &RigidBody, h: f64, n: usize) -> Vec<Vec<Vector<3>>> {
    let Some(c) = critical_casimir(body, h) else {
        return Vec::new();
    };
    let inertia = body.inertia();
    let [minor, middle, major] = body.axes_by_moment();
    let a = if c < inertia[middle] * h {
        minor
    } else {
        major
    };
    let (b, cc) = if a == minor {
        (middle, major)
    } else {
        (middle, minor)
    };
    let alpha = 1.0 / inertia[a] - 1.0 / inertia[b];
    let beta = 1.0 / inertia[a] - 1.0 / inertia[cc];
    let gamma = 2.0 * c / inertia[a] - 2.0 * h;
    if !(gamma / alpha >= 0.0 && gamma / beta >= 0.0) {
        return Vec::new();
    }
    let (rb, rc) = ((gamma / alpha).sqrt(), (gamma / beta).sqrt());
    [1.0, -1.0]
        .iter()
        .map(|sign| {
            (0..=n)
                .map(|i| {
                    let psi = std::f64::consts::TAU * i as f64 / n.max(1) as f64;
                    let mut x = [0.0; 3];
                    x[b] = rb * psi.cos();
                    x[cc] = rc * psi.sin();
                    x[a] = sign * (2.0 * c - x[b] * x[b] - x[cc] * x[cc]).max(0.0).sqrt();
                    x
                })
                .collect()
        })
        .collect()
}

/// The settle test of one energy level: which end (if any) a state is within
/// [`SETTLE_TOL`] of. The cloud (CPU and GPU) and the fate map share it.
#[derive(Clone, Debug)]
pub struct Settler {
    ends: Vec<(Vector<3>, Fate)>,
    critical: Option<f64>,
}

impl Settler {
    /// The test for the level `H = h` of `body`: its six axis ends and, if the
    /// case has one on this level, the critical sphere.
    #[must_use]
    pub fn new(body: &RigidBody, h: f64) -> Self {
        let ends = body
            .equilibria(h)
            .iter()
            .map(|e| {
                let axis = (0..3).max_by(|&i, &j| e.point[i].abs().total_cmp(&e.point[j].abs()));
                let axis = axis.unwrap_or(0);
                let sign = if e.point[axis] >= 0.0 { 1 } else { -1 };
                (e.point, Fate::AxisEnd { axis, sign })
            })
            .collect();
        Self {
            ends,
            critical: critical_casimir(body, h),
        }
    }

    /// Where `x` has settled: the critical sphere first, then an axis end.
    #[must_use]
    pub fn fate_of(&self, x: &Vector<3>) -> Option<Fate> {
        if let Some(c) = self.critical
            && (RigidBody::standard_casimir(x) - c).abs() <= SETTLE_TOL * c
        {
            return Some(Fate::Cycle);
        }
        self.ends
            .iter()
            .find(|(p, _)| norm(&sub(x, p)) <= SETTLE_TOL * norm(p))
            .map(|(_, f)| *f)
    }
}

/// [`classify`] at another relative tolerance (`atol = rtol/1000`).
#[must_use]
pub fn classify_with(body: &RigidBody, x0: &Vector<3>, t_max: f64, rtol: f64) -> Outcome {
    let h = body.energy(x0);
    let settler = Settler::new(body, h);
    let settled = |x: &Vector<3>| settler.fate_of(x);
    let unsettled = Outcome {
        start: *x0,
        fate: Fate::Unsettled,
        t_settle: -1.0,
    };
    if body.case() == Case::Free {
        return unsettled;
    }
    if let Some(fate) = settled(x0) {
        return Outcome {
            start: *x0,
            fate,
            t_settle: 0.0,
        };
    }
    match follow(body, x0, t_max, rtol, |x| settled(x)) {
        Some((fate, t_settle)) => Outcome {
            start: *x0,
            fate,
            t_settle,
        },
        None => unsettled,
    }
}

/// Follows `x0` under `field` with DP5(4) (`atol = rtol/1000`) and looks at
/// it every [`SAMPLE_DT`] through the dense output (so looking shortens no
/// step) until `settled` says where it is, or to `t_max`: the verdict and
/// the sample time, `None` if none came (or a step failed, or the guard
/// stopped a stalled run).
pub fn follow<F: crate::dissipation::system::VectorField<3>, T>(
    field: &F,
    x0: &Vector<3>,
    t_max: f64,
    rtol: f64,
    mut settled: impl FnMut(&Vector<3>) -> Option<T>,
) -> Option<(T, f64)> {
    let mut integrator = Dp54::<3>::new(rtol, rtol * 1e-3);
    // t_max bounds the run; the guard still stops a stalled one.
    let mut guard = Guard::<3>::unlimited();
    let (mut t, mut x) = (0.0, *x0);
    let mut next = SAMPLE_DT;
    while t < t_max {
        let step = integrator.step(field, t, &x, t_max - t).ok()?;
        let t_new = if step.h >= t_max - t {
            t_max
        } else {
            t + step.h
        };
        guard.check(t, step.h, t_new, &step.x, t_max).ok()?;
        while next <= t_new {
            let at = integrator.dense((next - t) / step.h).unwrap_or(step.x);
            if let Some(v) = settled(&at) {
                return Some((v, next));
            }
            next += SAMPLE_DT;
        }
        (t, x) = (t_new, step.x);
    }
    None
}

/// The fate of every start, on `threads` threads (1 in wasm).
#[must_use]
pub fn map(body: &RigidBody, starts: &[Vector<3>], t_max: f64, threads: usize) -> Vec<Outcome> {
    on_threads(starts, threads, |x| classify(body, x, t_max))
}

/// `f` of every start, in order, the starts split into `threads` runs of
/// consecutive ones (one thread: in place, as in wasm).
pub fn on_threads<S: Sync, T: Send>(
    starts: &[S],
    threads: usize,
    f: impl Fn(&S) -> T + Sync,
) -> Vec<T> {
    let threads = threads.clamp(1, starts.len().max(1));
    if threads == 1 {
        return starts.iter().map(&f).collect();
    }
    let chunk = starts.len().div_ceil(threads);
    let f = &f;
    std::thread::scope(|scope| {
        let handles: Vec<_> = starts
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(f).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    })
}

/// What a fate map adds up to: the count per fate (in label order) and the
/// median settling time of the starts that settled.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// `(label, count)`, sorted by label.
    pub counts: Vec<(String, usize)>,
    /// The fraction of starts that settled.
    pub settled: f64,
    /// The median `t_settle` over the settled starts (`None` if none did).
    pub median_t_settle: Option<f64>,
}

/// The [`Summary`] of `outcomes`.
#[must_use]
pub fn summary(outcomes: &[Outcome]) -> Summary {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for o in outcomes {
        let label = o.fate.label();
        match counts.iter_mut().find(|(l, _)| *l == label) {
            Some((_, n)) => *n += 1,
            None => counts.push((label, 1)),
        }
    }
    counts.sort();
    let mut times: Vec<f64> = outcomes
        .iter()
        .filter(|o| o.fate != Fate::Unsettled)
        .map(|o| o.t_settle)
        .collect();
    times.sort_by(f64::total_cmp);
    let median_t_settle = median(&times);
    Summary {
        counts,
        settled: times.len() as f64 / outcomes.len().max(1) as f64,
        median_t_settle,
    }
}

/// The median of sorted values.
#[must_use]
pub fn median(sorted: &[f64]) -> Option<f64> {
    match sorted.len() {
        0 => None,
        n if n % 2 == 1 => Some(sorted[n / 2]),
        n => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}
