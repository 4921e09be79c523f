//! The paper's claims, checked numerically, one line each.
//!
//! [`paper_checks`] evaluates every lemma, proposition, Hessian and limit of the
//! paper that can be measured, on the paper's setting (`I = (4, 1.5, 1)`,
//! `x₀ = (−0.1, 0.2, 0.175)`) and on starts of our own for Cases II, III and the
//! Remark. Each [`Check`] carries the measured figure and a [`Status`]. A claim the
//! paper states incorrectly is reported as [`Status::Erratum`], with the measured
//! value and the corrected form checked on a line of its own.
//!
//! Every check is a function of its ingredients — the field the integrators call
//! and the dissipation operator `G` it applies ([`Subject`]), the Lyapunov
//! function, `ψ`, the integrator, the predicted limit, the attitude kinematics —
//! and compares them against the paper's definitions written out independently
//! (`G` formed as a matrix, the paper's constants, a closed form). The unit
//! tests below feed each check one deliberately broken ingredient and assert that
//! it reports FAIL, so no check passes whatever the code does.

use crate::base::vector::{Vector, dot, norm, norm_squared, sub, wedge_norm_squared};
use crate::dissipation::system::VectorField;
use crate::integrators::trajectory::sample;
use crate::integrators::{Dp54, Gauss, Integrator};
use crate::runs::attitude::WithAttitude;
use crate::systems::case::Case;
use crate::systems::rigid_body::RigidBody;
use crate::verify::analysis::{fit_exponential_rate, hessian, linear_rate, positive_definite};

/// The outcome of one check.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The claim holds to the stated tolerance.
    Pass,
    /// The claim fails.
    Fail,
    /// The paper's formula is wrong as printed; the corrected form is checked separately.
    Erratum,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Pass => "PASS",
            Self::Fail => "FAIL",
            Self::Erratum => "ERRATUM",
        })
    }
}

/// One claim of the paper and what was measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// Where in the paper, and what it claims.
    pub claim: String,
    /// The measured figure(s).
    pub figure: String,
    /// The verdict.
    pub status: Status,
}

impl Check {
    pub(crate) fn new(claim: impl Into<String>, ok: bool, figure: impl Into<String>) -> Self {
        Self {
            claim: claim.into(),
            figure: figure.into(),
            status: if ok { Status::Pass } else { Status::Fail },
        }
    }
}

pub use crate::dissipation::subject::Subject;

pub use crate::base::paper::{PAPER_INERTIA, PAPER_X0};

/// A small deterministic generator (xorshift64*), so the checks are reproducible.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        bits as f64 / (1u64 << 53) as f64
    }
    /// A state in the unit cube, scaled by a factor between 10⁻² and 10.
    pub(crate) fn state(&mut self) -> Vector<3> {
        let scale = 10f64.powf(3.0 * self.uniform() - 2.0);
        std::array::from_fn(|_| scale * (2.0 * self.uniform() - 1.0))
    }
}

/// The four dissipative cases of [`Case::PAPER`].
fn all_cases() -> [Case; 4] {
    let [_, i, ic1, ii, iii] = Case::PAPER;
    [i, ic1, ii, iii]
}

/// The paper's body with another case: the paper's inertias and `k = 1` are
/// valid whatever the (finite-parameter) case, so this cannot fail.
fn body(case: Case) -> RigidBody {
    RigidBody::new(PAPER_INERTIA, case, 1.0).unwrap_or_else(|_| RigidBody::paper())
}

fn bodies() -> Vec<RigidBody> {
    all_cases().into_iter().map(body).collect()
}

/// Runs every check. The result is deterministic.
#[must_use]
pub fn paper_checks() -> Vec<Check> {
    let bodies = bodies();
    let subjects: Vec<&dyn Subject> = bodies.iter().map(|b| b as &dyn Subject).collect();
    let mut checks = vec![
        lemma_2_1_i(&subjects),
        lemma_2_1_ii(&subjects),
        lemma_2_2(&subjects),
        lemma_2_2_trajectory(
            &body(Case::I),
            &mut Gauss::gauss4(0.05),
            "gauss4, dt = 0.05",
        ),
        proposition_2_3(&subjects),
        critical_set_is_origin(&[&body(Case::I), &body(Case::II)]),
    ];
    let lyapunov = |rb: &RigidBody, x: &Vector<3>, h: f64| rb.lyapunov(x, h);
    checks.push(hessian_case_i(&lyapunov));
    checks.extend(hessian_case_iii(&lyapunov));
    checks.push(dpsi_dc(&|rb: &RigidBody, h, c0, c_ref| {
        rb.psi(h, c0, c_ref)
    }));
    for start in limit_starts() {
        let rb = body(start.case);
        let prediction = rb.predicted_limit(&start.x0);
        checks.push(limit(
            &start,
            &rb,
            prediction.point(),
            &prediction.describe(),
        ));
    }
    checks.push(attitude(&|rb, s| WithAttitude(rb).eval(s)));
    checks
}

/// `G = ∇H⊗∇H − ‖∇H‖² I` formed as a matrix, from the paper's definition (§2).
fn explicit_g(grad_h: &Vector<3>) -> [[f64; 3]; 3] {
    let n2 = norm_squared(grad_h);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| grad_h[i] * grad_h[j] - if i == j { n2 } else { 0.0 })
    })
}

fn mat_vec(m: &[[f64; 3]; 3], v: &Vector<3>) -> Vector<3> {
    std::array::from_fn(|i| dot(&m[i], v))
}

/// Lemma 2.1 (i): the operator the simulation applies annihilates `∇H`, and the
/// torque in the field the integrators call is `k·G∇C` with `G` as defined.
pub fn lemma_2_1_i(subjects: &[&dyn Subject]) -> Check {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let mut worst_ghh = 0.0_f64;
    let mut worst_torque = 0.0_f64;
    for s in subjects {
        for _ in 0..2000 {
            let x = rng.state();
            let gh = s.grad_h(&x);
            let gc = s.grad_c(&x);
            worst_ghh = worst_ghh.max(norm(&s.apply_g(&gh, &gh)) / (norm_squared(&gh) * norm(&gh)));
            let used = sub(&s.field(&x), &s.poisson(&x, &gh));
            let defined = mat_vec(&explicit_g(&gh), &gc).map(|v| s.gain() * v);
            // The torque is recovered as field − Π∇H, which rounds at ε|ẋ|.
            let scale = s.gain() * norm_squared(&gh) * norm(&gc)
                + norm(&used)
                + norm(&s.field(&x))
                + 1e-300;
            worst_torque = worst_torque.max(norm(&sub(&used, &defined)) / scale);
        }
    }
    Check::new(
        "Lemma 2.1 (i): G∇H = 0, and the integrated field's torque is k·G∇C with G = ∇H⊗∇H − ‖∇H‖²I",
        worst_ghh <= 1e-15 && worst_torque <= 1e-13,
        format!(
            "max |G∇H|/|∇H|³ = {worst_ghh:.2e}; max |torque − k·G∇C|/(k|∇H|²|∇C|) = {worst_torque:.2e} against G formed from its definition; {} random states",
            2000 * subjects.len()
        ),
    )
}

/// Lemma 2.1 (ii): `∇C·G∇C` through the simulation's `G` equals the closed form
/// `(∇C·∇H)² − ‖∇C‖²‖∇H‖²`, is `≤ 0`, and vanishes exactly where the gradients
/// are dependent (on the axes).
pub fn lemma_2_1_ii(subjects: &[&dyn Subject]) -> Check {
    let mut rng = Rng(0x0dd_ba11_cafe_0001);
    let mut worst_closed = 0.0_f64;
    let mut worst_positive = f64::NEG_INFINITY;
    let mut smallest_generic = f64::INFINITY;
    let mut axis_max = 0.0_f64;
    for s in subjects {
        let quadratic = |x: &Vector<3>| {
            let (gh, gc) = (s.grad_h(x), s.grad_c(x));
            let q = dot(&gc, &s.apply_g(&gh, &gc));
            let closed = dot(&gc, &gh).powi(2) - norm_squared(&gc) * norm_squared(&gh);
            (q, closed, norm_squared(&gc) * norm_squared(&gh))
        };
        for _ in 0..2000 {
            let (q, closed, scale) = quadratic(&rng.state());
            worst_closed = worst_closed.max((q - closed).abs() / scale);
            worst_positive = worst_positive.max(q / scale);
            smallest_generic = smallest_generic.min(-q / scale);
        }
        for axis in 0..3 {
            let mut x = [0.0; 3];
            x[axis] = 0.7;
            let (q, _, scale) = quadratic(&x);
            axis_max = axis_max.max(q.abs() / scale);
        }
    }
    Check::new(
        "Lemma 2.1 (ii): ∇C·G∇C = (∇C·∇H)² − ‖∇C‖²‖∇H‖² ≤ 0, = 0 iff ∇C, ∇H dependent",
        worst_closed <= 1e-14
            && worst_positive <= 1e-15
            && axis_max == 0.0
            && smallest_generic > 1e-12,
        format!(
            "through the simulation's G: max |∇C·G∇C − closed form|/(|∇C|²|∇H|²) = {worst_closed:.1e}, max ∇C·G∇C/(|∇C|²|∇H|²) = {worst_positive:.1e}, smallest |∇C·G∇C|/(|∇C|²|∇H|²) off the axes = {smallest_generic:.1e}, on the axes = {axis_max:.0e}"
        ),
    )
}

/// Lemma 2.2, pointwise: `∇H·ẋ = 0` and `∇C·ẋ ≤ 0` for the integrated field.
pub fn lemma_2_2(subjects: &[&dyn Subject]) -> Check {
    let mut rng = Rng(0x0bad_cafe_f00d_1234);
    let mut worst_rate = 0.0_f64;
    let mut worst_c_rate = f64::NEG_INFINITY;
    for s in subjects {
        for _ in 0..2000 {
            let x = rng.state();
            let f = s.field(&x);
            let (gh, gc) = (s.grad_h(&x), s.grad_c(&x));
            worst_rate = worst_rate.max(dot(&gh, &f).abs() / (norm(&gh) * norm(&f)).max(1e-300));
            worst_c_rate = worst_c_rate.max(dot(&gc, &f) / (norm(&gc) * norm(&f)).max(1e-300));
        }
    }
    Check::new(
        "Lemma 2.2: dH/dt = 0 (to 1e-14 of the terms that cancel, ≈ 45 ulp) and dC/dt ≤ 0 pointwise",
        worst_rate <= 1e-14 && worst_c_rate <= 1e-15,
        format!("max |∇H·ẋ|/(|∇H||ẋ|) = {worst_rate:.2e}, max ∇C·ẋ/(|∇C||ẋ|) = {worst_c_rate:.2e}"),
    )
}

/// Lemma 2.2 along the paper's Case I trajectory, integrated by `integrator`.
pub fn lemma_2_2_trajectory(
    rb: &RigidBody,
    integrator: &mut impl Integrator<3>,
    label: &str,
) -> Check {
    let times: Vec<f64> = (0..=2000).map(|i| 0.1 * f64::from(i)).collect();
    let h0 = rb.energy(&PAPER_X0);
    let mut drift = 0.0_f64;
    let mut c_prev = RigidBody::standard_casimir(&PAPER_X0);
    let mut c_rise = 0.0_f64;
    let mut c_last = c_prev;
    let result = sample(rb, integrator, &PAPER_X0, &times, |_, x| {
        drift = drift.max((rb.energy(x) - h0).abs() / h0);
        let c = RigidBody::standard_casimir(x);
        c_rise = c_rise.max(c - c_prev);
        c_prev = c;
        c_last = c;
    });
    Check::new(
        format!("Lemma 2.2 along the paper's Case I trajectory ({label}, t ≤ 200)"),
        result.is_ok() && drift <= 1e-13 && c_rise <= 1e-15,
        format!(
            "max |H−H₀|/H₀ = {drift:.2e}, largest rise of C₀ between samples = {c_rise:.1e}, C₀: {:.6} → {c_last:.6}",
            RigidBody::standard_casimir(&PAPER_X0)
        ),
    )
}

/// Prop. 2.3 where it can fail: on the axes (equilibria of `ξ` and of `ξ_Π`,
/// gradients dependent) and on states perturbed from them by 10⁻⁹…10⁻³, where
/// neither holds and `|ẋ|` vanishes at the rate of the angle between the
/// gradients (so "equilibrium ⇔ dependent" is not a tolerance accident).
pub fn proposition_2_3(subjects: &[&dyn Subject]) -> Check {
    let mut axes_ok = true;
    let mut near_ok = true;
    let (mut ratio_min, mut ratio_max) = (f64::INFINITY, 0.0_f64);
    let offsets: [Vector<3>; 3] = [[0.3, -0.5, 0.8], [-0.7, 0.2, 0.4], [0.6, 0.6, -0.5]];
    for s in subjects {
        for axis in 0..3 {
            for value in [-1.3_f64, -0.2, 0.4, 2.0] {
                let mut x = [0.0; 3];
                x[axis] = value;
                let gh = s.grad_h(&x);
                // |ẋ| on an axis is round-off in a sum of cubic terms: ≤ 8ε|x|³.
                let tol = 8.0 * f64::EPSILON * (1.0 + value.abs().powi(3));
                let dependent = wedge_norm_squared(&gh, &s.grad_c(&x)) == 0.0;
                axes_ok &=
                    norm(&s.field(&x)) <= tol && norm(&s.poisson(&x, &gh)) <= tol && dependent;
                for eps in [1e-9, 1e-7, 1e-5, 1e-3] {
                    let u = offsets[axis];
                    let mut y = x;
                    for k in 0..3 {
                        if k != axis {
                            y[k] += eps * value.abs() * u[k];
                        }
                    }
                    let (gh, gc) = (s.grad_h(&y), s.grad_c(&y));
                    let sine = (wedge_norm_squared(&gh, &gc)
                        / (norm_squared(&gh) * norm_squared(&gc)))
                    .sqrt();
                    let speed = norm(&s.field(&y)) / (norm(&y) * norm(&gh));
                    near_ok &= sine > 1e-12 && speed > 1e-12 * sine;
                    let ratio = speed / sine;
                    ratio_min = ratio_min.min(ratio);
                    ratio_max = ratio_max.max(ratio);
                }
            }
        }
    }
    let ratio_ok = ratio_min >= 1e-3 && ratio_max <= 1e3;
    Check::new(
        "Prop. 2.3: E_ξ ⊂ E_ξΠ; ∇C ≠ 0 ⇒ (x ∈ E_ξ ⇔ ∇H ∥ ∇C); the axes are equilibria",
        axes_ok && near_ok && ratio_ok,
        format!(
            "axes: ẋ = 0, Π∇H = 0 and ∇H ∥ ∇C = {axes_ok}; 10⁻⁹…10⁻³ off the axes: neither = {near_ok}, |ẋ|/(|x||∇H|·sin∠(∇H, ∇C)) ∈ [{ratio_min:.2}, {ratio_max:.2}]"
        ),
    )
}

/// `C_* = {∇C = 0} = {0}` (§4, Cases I and II): `|∇C(x)|/|x|` stays away from
/// zero along rays through the origin, over four decades of radius.
pub fn critical_set_is_origin(subjects: &[&dyn Subject]) -> Check {
    let directions: [Vector<3>; 4] = [
        [1.0, 0.0, 0.0],
        [0.0, 0.6, 0.8],
        [0.48, -0.6, 0.64],
        [-0.36, 0.48, -0.8],
    ];
    let mut at_origin = true;
    let mut smallest = f64::INFINITY;
    for s in subjects {
        at_origin &= norm(&s.grad_c(&[0.0; 3])) == 0.0;
        for d in &directions {
            for i in 0..=4000 {
                let r = 10f64.powf(-3.0 + 4.0 * f64::from(i) / 4000.0);
                let x = d.map(|v| r * v);
                smallest = smallest.min(norm(&s.grad_c(&x)) / r);
            }
        }
    }
    Check::new(
        "§4 Cases I, II: C_* = {∇C = 0} = {0}",
        at_origin && smallest >= 0.1,
        format!(
            "∇C(0) = 0: {at_origin}; min |∇C(x)|/|x| = {smallest:.3} on 4 rays, |x| from 10⁻³ to 10 (a critical sphere would drive it to ≈ 0)"
        ),
    )
}

fn matrix_error(m: &[[f64; 3]; 3], diag: [f64; 3]) -> f64 {
    let mut worst = 0.0_f64;
    for i in 0..3 {
        for j in 0..3 {
            let expected = if i == j { diag[i] } else { 0.0 };
            worst = worst.max((m[i][j] - expected).abs());
        }
    }
    worst
}

fn gradient_norm(g: impl Fn(&Vector<3>) -> f64, x: &Vector<3>) -> f64 {
    let grad: Vector<3> = std::array::from_fn(|i| {
        let h = 1e-5;
        let mut p = *x;
        p[i] += h;
        let mut m = *x;
        m[i] -= h;
        (g(&p) - g(&m)) / (2.0 * h)
    });
    norm(&grad)
}

/// A Lyapunov function `L(body, x, h_ref)` as the checks receive it.
pub type LyapunovFn<'a> = &'a dyn Fn(&RigidBody, &Vector<3>, f64) -> f64;

/// §4 Case I: the Hessian of `L` at `x_e = (0, 0, M₀)` is the paper's diagonal.
pub fn hessian_case_i(lyapunov: LyapunovFn<'_>) -> Check {
    let [i1, i2, i3] = PAPER_INERTIA;
    let m0 = 0.3_f64;
    let rb = body(Case::I);
    let xe = [0.0, 0.0, m0];
    let h_e = rb.energy(&xe);
    let l = |x: &Vector<3>| lyapunov(&rb, x, h_e);
    let hess = hessian(l, &xe);
    let paper = [1.0 - i3 / i1, 1.0 - i3 / i2, 2.0 * m0 * m0];
    let err = matrix_error(&hess, paper);
    let grad = gradient_norm(l, &xe);
    Check::new(
        "§4 Case I: δL(x_e) = 0, δ²L(x_e) = diag(1−I₃/I₁, 1−I₃/I₂, 2M₀²), positive definite",
        err <= 1e-8 && grad <= 1e-9 && positive_definite(&hess),
        format!(
            "M₀ = {m0}: numerical diag = ({:.10}, {:.10}, {:.10}), max |error| = {err:.1e}, |δL| = {grad:.1e}",
            hess[0][0], hess[1][1], hess[2][2]
        ),
    )
}

/// The Case III Hessian of the Lyapunov function at `x_e = (M₀, 0, 0)`, side
/// by side: the diagonal the paper prints, the Hessian measured by central
/// differences, and the corrected diagonal (the first entry `2M₀²`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseIiiHessian {
    /// `M₀`.
    pub m0: f64,
    /// `diag(8M₀², 1/I₂−1/I₁, 1/I₃−1/I₁)`, as printed in §4.
    pub printed: [f64; 3],
    /// The numerical Hessian.
    pub measured: [[f64; 3]; 3],
    /// `diag(2M₀², 1/I₂−1/I₁, 1/I₃−1/I₁)`.
    pub corrected: [f64; 3],
    /// `|δL₃(x_e)|`, numerically.
    pub gradient: f64,
}

impl CaseIiiHessian {
    /// The largest entry-wise distance of the measured Hessian from `diag`.
    #[must_use]
    pub fn error(&self, diag: [f64; 3]) -> f64 {
        matrix_error(&self.measured, diag)
    }

    /// Whether the measured Hessian is positive definite.
    #[must_use]
    pub fn positive_definite(&self) -> bool {
        positive_definite(&self.measured)
    }
}

/// [`CaseIiiHessian`] for `inertia` and `m0`, with the Lyapunov function
/// `lyapunov` (the checks pass the body's own). `None` where the body cannot
/// be made (inertias not ordered, `M₀` not positive).
pub fn case_iii_hessian(
    lyapunov: LyapunovFn<'_>,
    inertia: [f64; 3],
    m0: f64,
) -> Option<CaseIiiHessian> {
    let [i1, i2, i3] = inertia;
    let rb = RigidBody::new(inertia, Case::III { m0 }, 1.0).ok()?;
    let xe = [m0, 0.0, 0.0];
    let h_e = rb.energy(&xe);
    let l = |x: &Vector<3>| lyapunov(&rb, x, h_e);
    let printed = [8.0 * m0 * m0, 1.0 / i2 - 1.0 / i1, 1.0 / i3 - 1.0 / i1];
    Some(CaseIiiHessian {
        m0,
        printed,
        measured: hessian(l, &xe),
        corrected: [2.0 * m0 * m0, printed[1], printed[2]],
        gradient: gradient_norm(l, &xe),
    })
}

/// §4 Case III at `x_e = (M₀, 0, 0)`: the Hessian as printed (a report: PASS if
/// the printed `8M₀²` holds, ERRATUM if it does not — it never says FAIL), and
/// the corrected form (a check).
pub fn hessian_case_iii(lyapunov: LyapunovFn<'_>) -> [Check; 2] {
    let m0 = 0.6_f64;
    let Some(table) = case_iii_hessian(lyapunov, PAPER_INERTIA, m0) else {
        let fail = || {
            Check::new(
                "§4 Case III Hessian",
                false,
                "the paper's body could not be made".to_owned(),
            )
        };
        return [fail(), fail()];
    };
    let hess = table.measured;
    let err_printed = table.error(table.printed);
    let err_corrected = table.error(table.corrected);
    let grad = table.gradient;
    [
        Check {
            claim: "§4 Case III as printed: δ²L₃(x_e) = diag(8M₀², 1/I₂−1/I₁, 1/I₃−1/I₁) (a report: PASS or ERRATUM)".into(),
            figure: format!(
                "M₀ = {m0}: numerical (1,1) entry = {:.10}, printed 8M₀² = {:.4}, max |error| against the printed diagonal = {err_printed:.1e}: the measured entry is 2M₀², a quarter of the printed one",
                hess[0][0], table.printed[0]
            ),
            status: if err_printed <= 1e-8 {
                Status::Pass
            } else {
                Status::Erratum
            },
        },
        Check::new(
            "§4 Case III corrected: δL₃(x_e) = 0, δ²L₃(x_e) = diag(2M₀², 1/I₂−1/I₁, 1/I₃−1/I₁), positive definite",
            err_corrected <= 1e-8 && grad <= 1e-9 && table.positive_definite(),
            format!(
                "numerical diag = ({:.10}, {:.10}, {:.10}), max |error| = {err_corrected:.1e}, |δL₃| = {grad:.1e}",
                hess[0][0], hess[1][1], hess[2][2]
            ),
        ),
    ]
}

/// `ψ(body, H, C₀, c_ref)` as the checks receive it.
pub type PsiFn<'a> = &'a dyn Fn(&RigidBody, f64, f64, f64) -> f64;

/// `C₀` with `φ(C₀) = c` near `c0_e`, by bisection on a bracket where `φ` is
/// monotone (it is near every target: `φ′(c0_e) ≠ 0` there).
fn phi_inverse(case: Case, i1: f64, c: f64, c0_e: f64) -> f64 {
    let phi = |c0: f64| case.phi(c0, i1);
    let (mut lo, mut hi) = (c0_e * 0.9, c0_e * 1.1);
    let increasing = phi(hi) > phi(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (phi(mid) < c) == increasing {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// §4: `∂ψ/∂C(x_e)` at each case's target, measured by differencing `ψ` in `C`
/// itself (`C₀ = φ⁻¹(C)` found by bisection), against the paper's values: 1 for
/// Case I and the Remark, `1/I₁` for Case II, 1 for Case III.
pub fn dpsi_dc(psi: PsiFn<'_>) -> Check {
    let i1 = PAPER_INERTIA[0];
    let targets: [(&str, Case, f64, usize, f64); 4] = [
        ("I", Case::I, 0.3, 2, 1.0),
        ("I-C1", Case::IC1 { m0: 0.25 }, 0.25, 2, 1.0),
        ("II", Case::II, 0.6, 0, 1.0 / i1),
        ("III", Case::III { m0: 0.6 }, 0.6, 0, 1.0),
    ];
    let mut worst = 0.0_f64;
    let mut figures = Vec::new();
    for (name, case, m0, axis, paper) in targets {
        let rb = body(case);
        let mut xe = [0.0; 3];
        xe[axis] = m0;
        let (h_e, c0_e) = (rb.energy(&xe), RigidBody::standard_casimir(&xe));
        let c_e = case.phi(c0_e, i1);
        let delta = 1e-5 * c_e.abs().max(1e-3);
        let at = |c: f64| psi(&rb, h_e, phi_inverse(case, i1, c, c0_e), c0_e);
        let slope = (at(c_e + delta) - at(c_e - delta)) / (2.0 * delta);
        worst = worst.max((slope - paper).abs() / paper);
        figures.push(format!("{name}: {slope:.6} (paper {paper:.6})"));
    }
    Check::new(
        "§4: ∂ψ/∂C(x_e) > 0 at the paper's values: 1 for Case I and the Remark, 1/I₁ for Case II, 1 for Case III",
        worst <= 1e-6,
        format!("{}; max relative error {worst:.1e}", figures.join(", ")),
    )
}

/// One start of the §4 limit checks.
pub struct LimitStart {
    /// What the paper claims there.
    pub label: &'static str,
    /// The case.
    pub case: Case,
    /// The initial state.
    pub x0: Vector<3>,
    /// How long to integrate.
    pub t_end: f64,
}

/// The starts of the §4 limit checks: Thm 4.2, the Remark, Thm 4.4, Case III.
#[must_use]
pub fn limit_starts() -> [LimitStart; 4] {
    [
        LimitStart {
            label: "Thm 4.2 (Case I), paper's x₀",
            case: Case::I,
            x0: PAPER_X0,
            t_end: 1500.0,
        },
        LimitStart {
            label: "Remark (Case I with C₁, M₀ = 0.25)",
            case: Case::IC1 { m0: 0.25 },
            x0: PAPER_X0,
            t_end: 1500.0,
        },
        LimitStart {
            label: "Thm 4.4 (Case II), x₀ = (0.5, 0.1, −0.08)",
            case: Case::II,
            x0: [0.5, 0.1, -0.08],
            t_end: 1500.0,
        },
        LimitStart {
            label: "Case III (M₀ = 0.6), x₀ = (0.5, 0.1, −0.08)",
            case: Case::III { m0: 0.6 },
            x0: [0.5, 0.1, -0.08],
            t_end: 2000.0,
        },
    ]
}

/// Integrates to `t_end` with DP5(4) at rtol 1e-12 and returns the final state
/// and the `(t, distance)` samples in the linear regime (for the rate fit).
fn run_to(
    rb: &RigidBody,
    x0: &Vector<3>,
    target: &Vector<3>,
    t_end: f64,
) -> Option<(Vector<3>, Vec<(f64, f64)>)> {
    let times: Vec<f64> = (0..=400).map(|i| t_end * f64::from(i) / 400.0).collect();
    let mut integrator = Dp54::new(1e-12, 1e-15);
    let mut last = *x0;
    let mut tail = Vec::new();
    let ok = sample(rb, &mut integrator, x0, &times, |t, x| {
        last = *x;
        // Fit the exponential where it is clean: well inside the linear regime
        // and well above the round-off floor.
        let distance = norm(&sub(x, target));
        if (1e-10..=1e-3 * norm(target)).contains(&distance) {
            tail.push((t, distance));
        }
    });
    ok.ok().map(|()| (last, tail))
}

/// A §4 limit: the run from `start` ends at `predicted` (to 1e-6) and decays
/// there at the linearised rate (to 5 %).
pub fn limit(
    start: &LimitStart,
    rb: &RigidBody,
    predicted: Option<Vector<3>>,
    description: &str,
) -> Check {
    let label = format!("{} → {description}", start.label);
    let Some(target) = predicted else {
        return Check::new(label, false, "no point prediction");
    };
    let Some((end, tail)) = run_to(rb, &start.x0, &target, start.t_end) else {
        return Check::new(label, false, "the integration failed");
    };
    let distance = norm(&sub(&end, &target));
    let fitted = fit_exponential_rate(tail.iter().copied());
    let linear = linear_rate(rb, &target).map(|r| r.sigma);
    let rate_ok = match (fitted, linear) {
        (Some(f), Some(p)) => ((f - p) / p).abs() < 0.05,
        _ => false,
    };
    Check::new(
        label,
        distance <= 1e-6 && rate_ok,
        format!(
            "|x(t={}) − x_h| = {distance:.2e}; decay rate fitted {:.5}, linearised {:.5}",
            start.t_end,
            fitted.unwrap_or(f64::NAN),
            linear.unwrap_or(f64::NAN)
        ),
    )
}

/// The `(x, q)` field of a body as the attitude check receives it.
pub type KinematicsFn<'a> = &'a dyn Fn(&RigidBody, &Vector<7>) -> Vector<7>;

struct Kinematics<'a> {
    body: RigidBody,
    field: KinematicsFn<'a>,
}

impl VectorField<7> for Kinematics<'_> {
    fn eval(&self, s: &Vector<7>) -> Vector<7> {
        (self.field)(&self.body, s)
    }
}

/// The attitude: with the kinematics `field`, the spatial momentum `R·x` stays
/// constant for the free body and is turned by the torque.
pub fn attitude(field: KinematicsFn<'_>) -> Check {
    let spatial = |body: RigidBody| {
        let field = Kinematics { body, field };
        let mut integrator = Gauss::gauss4(0.01);
        let mut state = crate::runs::attitude::join(&PAPER_X0, &[1.0, 0.0, 0.0, 0.0]);
        let m0 = crate::runs::attitude::spatial_momentum(&state);
        let mut t = 0.0;
        let ok = crate::integrators::trajectory::advance(
            &field,
            &mut integrator,
            &mut t,
            &mut state,
            100.0,
        );
        let m1 = crate::runs::attitude::spatial_momentum(&state);
        (ok.is_ok(), (m1 - m0).length() / m0.length())
    };
    let (ok_free, change_free) = spatial(body(Case::Free));
    let (ok_turned, change_turned) = spatial(body(Case::I));
    Check::new(
        "Attitude: spatial momentum R·x constant for the free body, changed by the torque",
        ok_free && ok_turned && change_free <= 1e-12 && change_turned >= 1e-2,
        format!("relative change over t = 100: free {change_free:.1e}, Case I {change_turned:.3}"),
    )
}

#[cfg(test)]
mod tests;
