//! The paper's claims, checked numerically, one line each.
//!
//! [`paper_checks`] evaluates every lemma, proposition, Hessian and limit of the
//! paper that can be measured, on the paper's setting (`I = (4, 1.5, 1)`,
//! `x₀ = (−0.1, 0.2, 0.175)`) and on starts of our own for Cases II, III and the
//! Remark. Each [`Check`] carries the measured figure and a [`Status`]. A claim the
//! paper states incorrectly is reported as [`Status::Erratum`], with the measured
//! value and the corrected form checked on a line of its own.

use crate::analysis::{fit_exponential_rate, hessian, linear_rate, positive_definite};
use crate::attitude::WithAttitude;
use crate::case::Case;
use crate::integrators::{Dp54, Gauss};
use crate::rigid_body::RigidBody;
use crate::system::{Dissipated, HamiltonPoisson, VectorField};
use crate::trajectory::sample;
use crate::vector::{Vector, norm, norm_squared, sub};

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
    fn new(claim: impl Into<String>, ok: bool, figure: impl Into<String>) -> Self {
        Self {
            claim: claim.into(),
            figure: figure.into(),
            status: if ok { Status::Pass } else { Status::Fail },
        }
    }
}

/// The paper's inertias.
pub const PAPER_INERTIA: [f64; 3] = [4.0, 1.5, 1.0];
/// The paper's initial state.
pub const PAPER_X0: Vector<3> = [-0.1, 0.2, 0.175];

/// A small deterministic generator (xorshift64*), so the checks are reproducible.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        bits as f64 / (1u64 << 53) as f64
    }
    fn state(&mut self) -> Vector<3> {
        std::array::from_fn(|_| 2.0 * self.uniform() - 1.0)
    }
}

fn all_cases() -> [Case; 4] {
    [
        Case::I,
        Case::IC1 { m0: 0.25 },
        Case::II,
        Case::III { m0: 0.6 },
    ]
}

fn body(case: Case) -> RigidBody {
    RigidBody::new(PAPER_INERTIA, case, 1.0)
        .unwrap_or_else(|_| unreachable!("paper inertias are valid"))
}

/// Runs every check. The result is deterministic.
#[must_use]
pub fn paper_checks() -> Vec<Check> {
    let mut checks = Vec::new();
    lemma_2_1(&mut checks);
    lemma_2_2(&mut checks);
    proposition_2_3(&mut checks);
    hessians(&mut checks);
    limits(&mut checks);
    checks
}

fn lemma_2_1(checks: &mut Vec<Check>) {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let mut worst_ghh = 0.0_f64;
    let mut worst_positive = f64::NEG_INFINITY;
    let mut smallest_generic = f64::INFINITY;
    for case in all_cases() {
        let system = Dissipated::new(body(case), 1.0);
        for _ in 0..2000 {
            let x = rng.state();
            let grad_h = system.system.hamiltonian_gradient(&x);
            let scale = norm_squared(&grad_h) * norm(&grad_h);
            worst_ghh = worst_ghh.max(norm(&system.dissipation_of_hamiltonian(&x)) / scale);
            let grad_c = system.system.casimir_gradient(&x);
            let q = system.casimir_dissipation(&x);
            let scale2 = norm_squared(&grad_c) * norm_squared(&grad_h);
            worst_positive = worst_positive.max(q);
            smallest_generic = smallest_generic.min(-q / scale2);
        }
    }
    checks.push(Check::new(
        "Lemma 2.1 (i): G∇H = 0",
        worst_ghh <= 1e-15,
        format!("max |G∇H|/|∇H|³ = {worst_ghh:.2e} over 8000 random states, 4 cases"),
    ));
    // Equality exactly on the dependent set: the axes.
    let mut axis_max = 0.0_f64;
    for case in all_cases() {
        let system = Dissipated::new(body(case), 1.0);
        for axis in 0..3 {
            let mut x = [0.0; 3];
            x[axis] = 0.7;
            axis_max = axis_max.max(system.casimir_dissipation(&x).abs());
        }
    }
    checks.push(Check::new(
        "Lemma 2.1 (ii): ∇C·G∇C ≤ 0, = 0 iff ∇C, ∇H dependent",
        worst_positive <= 0.0 && axis_max == 0.0 && smallest_generic > 0.0,
        format!(
            "max ∇C·G∇C = {worst_positive:.2e} (random states), min |∇C·G∇C|/(|∇C|²|∇H|²) = {smallest_generic:.2e} off the axes, |∇C·G∇C| = {axis_max:.1e} on the axes"
        ),
    ));
}

fn lemma_2_2(checks: &mut Vec<Check>) {
    let mut rng = Rng(0x0bad_cafe_f00d_1234);
    let mut worst_rate = 0.0_f64;
    let mut worst_c_rate = f64::NEG_INFINITY;
    for case in all_cases() {
        let system = Dissipated::new(body(case), 1.0);
        for _ in 0..2000 {
            let x = rng.state();
            let grad_h = system.system.hamiltonian_gradient(&x);
            let f = system.eval(&x);
            worst_rate = worst_rate
                .max(system.hamiltonian_rate(&x).abs() / (norm(&grad_h) * norm(&f)).max(1e-300));
            worst_c_rate = worst_c_rate.max(system.casimir_rate(&x));
        }
    }
    checks.push(Check::new(
        "Lemma 2.2: dH/dt = 0 (to 1e-14 of the terms that cancel, ≈ 45 ulp) and dC/dt ≤ 0 pointwise",
        worst_rate <= 1e-14 && worst_c_rate <= 0.0,
        format!("max |∇H·ẋ| relative to its terms = {worst_rate:.2e}, max dC/dt = {worst_c_rate:.2e}"),
    ));
    // Along the paper's trajectory with the 2-stage Gauss method.
    let rb = body(Case::I);
    let times: Vec<f64> = (0..=2000).map(|i| 0.1 * f64::from(i)).collect();
    let mut integrator = Gauss::gauss4(0.05);
    let h0 = rb.energy(&PAPER_X0);
    let mut drift = 0.0_f64;
    let mut c_prev = RigidBody::standard_casimir(&PAPER_X0);
    let mut c_rise = 0.0_f64;
    let mut c_last = c_prev;
    let result = sample(&rb, &mut integrator, &PAPER_X0, &times, |_, x| {
        drift = drift.max((rb.energy(x) - h0).abs() / h0);
        let c = RigidBody::standard_casimir(x);
        c_rise = c_rise.max(c - c_prev);
        c_prev = c;
        c_last = c;
    });
    checks.push(Check::new(
        "Lemma 2.2 along the paper's Case I trajectory (gauss4, dt = 0.05, t ≤ 200)",
        result.is_ok() && drift <= 1e-13 && c_rise <= 1e-15,
        format!(
            "max |H−H₀|/H₀ = {drift:.2e}, largest rise of C₀ between samples = {c_rise:.1e}, C₀: {:.6} → {c_last:.6}",
            RigidBody::standard_casimir(&PAPER_X0)
        ),
    ));
}

fn proposition_2_3(checks: &mut Vec<Check>) {
    let mut all_axes_equilibria = true;
    let mut dependence_matches = true;
    let mut rng = Rng(0x5eed_5eed_5eed_5eed);
    let mut subset = true;
    for case in all_cases() {
        let system = Dissipated::new(body(case), 1.0);
        for axis in 0..3 {
            for value in [-1.3_f64, -0.2, 0.4, 2.0] {
                let mut x = [0.0; 3];
                x[axis] = value;
                // |ẋ| on an axis is round-off in a sum of cubic terms: ≤ 8ε|x|³.
                let tol = 8.0 * f64::EPSILON * (1.0 + value.abs().powi(3));
                all_axes_equilibria &= system.is_equilibrium(&x, tol)
                    && system.is_hamiltonian_equilibrium(&x, tol)
                    && system.gradients_dependent(&x, 1e-15);
            }
        }
        for _ in 0..2000 {
            let x = rng.state();
            let equilibrium = system.is_equilibrium(&x, 1e-12);
            let dependent = system.gradients_dependent(&x, 1e-12);
            dependence_matches &= equilibrium == dependent;
            subset &= !equilibrium || system.is_hamiltonian_equilibrium(&x, 1e-12);
        }
    }
    checks.push(Check::new(
        "Prop. 2.3: E_ξ ⊂ E_ξΠ; ∇C ≠ 0 ⇒ (x ∈ E_ξ ⇔ ∇H ∥ ∇C); the axes are equilibria",
        all_axes_equilibria && dependence_matches && subset,
        format!(
            "axes: equilibria of ξ and ξΠ = {all_axes_equilibria}; equilibrium ⇔ dependent on 8000 random states = {dependence_matches}"
        ),
    ));
    let mut critical_ok = true;
    let mut rng = Rng(42);
    for case in [Case::I, Case::II] {
        let system = Dissipated::new(body(case), 1.0);
        critical_ok &= system.in_critical_set(&[0.0; 3], 0.0);
        for _ in 0..1000 {
            critical_ok &= !system.in_critical_set(&rng.state(), 1e-12);
        }
    }
    checks.push(Check::new(
        "§4 Cases I, II: C_* = {∇C = 0} = {0}",
        critical_ok,
        "∇C(0) = 0 and ∇C ≠ 0 on 2000 random states",
    ));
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

fn hessians(checks: &mut Vec<Check>) {
    let [i1, i2, i3] = PAPER_INERTIA;
    // Case I at x_e = (0, 0, M₀).
    let m0 = 0.3_f64;
    let rb = body(Case::I);
    let xe = [0.0, 0.0, m0];
    let h_e = rb.energy(&xe);
    let lyapunov = |x: &Vector<3>| rb.lyapunov(x, h_e);
    let hess = hessian(lyapunov, &xe);
    let paper = [1.0 - i3 / i1, 1.0 - i3 / i2, 2.0 * m0 * m0];
    let err = matrix_error(&hess, paper);
    let grad = gradient_norm(lyapunov, &xe);
    checks.push(Check::new(
        "§4 Case I: δL(x_e) = 0, δ²L(x_e) = diag(1−I₃/I₁, 1−I₃/I₂, 2M₀²), positive definite",
        err <= 1e-8 && grad <= 1e-9 && positive_definite(&hess),
        format!(
            "M₀ = {m0}: numerical diag = ({:.10}, {:.10}, {:.10}), max |error| = {err:.1e}, |δL| = {grad:.1e}",
            hess[0][0], hess[1][1], hess[2][2]
        ),
    ));
    // Case III at x_e = (M₀, 0, 0).
    let m0 = 0.6_f64;
    let rb = body(Case::III { m0 });
    let xe = [m0, 0.0, 0.0];
    let h_e = rb.energy(&xe);
    let lyapunov = |x: &Vector<3>| rb.lyapunov(x, h_e);
    let hess = hessian(lyapunov, &xe);
    let printed = [8.0 * m0 * m0, 1.0 / i2 - 1.0 / i1, 1.0 / i3 - 1.0 / i1];
    let corrected = [2.0 * m0 * m0, printed[1], printed[2]];
    let err_printed = matrix_error(&hess, printed);
    let err_corrected = matrix_error(&hess, corrected);
    let grad = gradient_norm(lyapunov, &xe);
    checks.push(Check {
        claim: "§4 Case III as printed: δ²L₃(x_e) = diag(8M₀², 1/I₂−1/I₁, 1/I₃−1/I₁)".into(),
        figure: format!(
            "M₀ = {m0}: numerical (1,1) entry = {:.10} = 2M₀², printed 8M₀² = {:.4}; 8M₀² would hold for C₀ = |x|² instead of ½|x|²",
            hess[0][0], printed[0]
        ),
        status: if err_printed <= 1e-8 {
            Status::Pass
        } else {
            Status::Erratum
        },
    });
    checks.push(Check::new(
        "§4 Case III corrected: δL₃(x_e) = 0, δ²L₃(x_e) = diag(2M₀², 1/I₂−1/I₁, 1/I₃−1/I₁), positive definite",
        err_corrected <= 1e-8 && grad <= 1e-9 && positive_definite(&hess),
        format!(
            "numerical diag = ({:.10}, {:.10}, {:.10}), max |error| = {err_corrected:.1e}, |δL₃| = {grad:.1e}",
            hess[0][0], hess[1][1], hess[2][2]
        ),
    ));
    // ∂ψ/∂C > 0 at the target (the hypothesis of Thm 3.4 / Cor. 3.3), measured:
    // ψ is a function of (H, C₀) and C = φ(C₀), so ∂ψ/∂C = (∂ψ/∂C₀)/φ′(C₀), with
    // ∂ψ/∂C₀ by a central difference at (H(x_e), C₀(x_e)).
    let targets: [(&str, Case, f64, usize); 4] = [
        ("I", Case::I, 0.3, 2),
        ("I-C1", Case::IC1 { m0: 0.25 }, 0.25, 2),
        ("II", Case::II, 0.6, 0),
        ("III", Case::III { m0: 0.6 }, 0.6, 0),
    ];
    let mut all_positive = true;
    let mut figures = Vec::new();
    for (name, case, m0, axis) in targets {
        let rb = body(case);
        let mut xe = [0.0; 3];
        xe[axis] = m0;
        let (h_e, c_e) = (rb.energy(&xe), RigidBody::standard_casimir(&xe));
        let step = 1e-6 * c_e;
        let dpsi_dc0 = (rb.psi(h_e, c_e + step, c_e) - rb.psi(h_e, c_e - step, c_e)) / (2.0 * step);
        let slope = dpsi_dc0 / case.phi_prime(c_e, rb.major_moment());
        all_positive &= slope > 0.0;
        figures.push(format!("{name}: {slope:.6}"));
    }
    checks.push(Check::new(
        "§4: ∂ψ/∂C(x_e) > 0 (paper: 1 for Case I and the Remark, 1/I₁ for Case II, 1 for Case III)",
        all_positive,
        figures.join(", "),
    ));
}

/// Integrates to `t_end` with DP5(4) at rtol 1e-12 and returns the final state
/// and the `(t, distance)` samples in the linear regime (for the rate fit).
fn run_to(
    rb: &RigidBody,
    x0: &Vector<3>,
    target: &Vector<3>,
    t_end: f64,
) -> (Vector<3>, Vec<(f64, f64)>) {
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
    if ok.is_err() {
        last = [f64::NAN; 3];
    }
    (last, tail)
}

fn limits(checks: &mut Vec<Check>) {
    let starts: [(&str, Case, Vector<3>, f64); 4] = [
        ("Thm 4.2 (Case I), paper's x₀", Case::I, PAPER_X0, 1500.0),
        (
            "Remark (Case I with C₁, M₀ = 0.25)",
            Case::IC1 { m0: 0.25 },
            PAPER_X0,
            1500.0,
        ),
        (
            "Thm 4.4 (Case II), x₀ = (0.5, 0.1, −0.08)",
            Case::II,
            [0.5, 0.1, -0.08],
            1500.0,
        ),
        (
            "Case III (M₀ = 0.6), x₀ = (0.5, 0.1, −0.08)",
            Case::III { m0: 0.6 },
            [0.5, 0.1, -0.08],
            2000.0,
        ),
    ];
    for (label, case, x0, t_end) in starts {
        let rb = body(case);
        let prediction = rb.predicted_limit(&x0);
        let Some(target) = prediction.point() else {
            checks.push(Check::new(
                label,
                false,
                format!("no point prediction: {}", prediction.describe()),
            ));
            continue;
        };
        let (end, tail) = run_to(&rb, &x0, &target, t_end);
        let distance = norm(&sub(&end, &target));
        let fitted = fit_exponential_rate(tail.iter().copied());
        let predicted = linear_rate(&rb, &target).map(|r| r.sigma);
        let rate_ok = match (fitted, predicted) {
            (Some(f), Some(p)) => ((f - p) / p).abs() < 0.05,
            _ => false,
        };
        checks.push(Check::new(
            format!("{label} → {}", prediction.describe()),
            distance <= 1e-6 && rate_ok,
            format!(
                "|x(t={t_end}) − x_h| = {distance:.2e}; decay rate fitted {:.5}, linearised {:.5}",
                fitted.unwrap_or(f64::NAN),
                predicted.unwrap_or(f64::NAN)
            ),
        ));
    }
    // The attitude: spatial momentum conserved without torque, turned with it.
    let free = body(Case::Free);
    let turned = body(Case::I);
    let spatial = |rb: &RigidBody| {
        let field = WithAttitude(rb);
        let mut integrator = Gauss::gauss4(0.01);
        let mut state = crate::attitude::join(&PAPER_X0, &[1.0, 0.0, 0.0, 0.0]);
        let m0 = crate::attitude::spatial_momentum(&state);
        let mut t = 0.0;
        let ok = crate::trajectory::advance(&field, &mut integrator, &mut t, &mut state, 100.0);
        let m1 = crate::attitude::spatial_momentum(&state);
        (ok.is_ok(), (m1 - m0).length() / m0.length())
    };
    let (ok_free, change_free) = spatial(&free);
    let (ok_turned, change_turned) = spatial(&turned);
    checks.push(Check::new(
        "Attitude: spatial momentum R·x constant for the free body, changed by the torque",
        ok_free && ok_turned && change_free <= 1e-12 && change_turned >= 1e-2,
        format!("relative change over t = 100: free {change_free:.1e}, Case I {change_turned:.3}"),
    ));
}
