//! Each check fed one broken ingredient must say FAIL (or, for the printed
//! Case III Hessian, flip its report).

use super::*;
use crate::base::vector::cross;
use crate::dissipation::system::{HamiltonPoisson, dissipation_matrix_apply};

/// The rigid body with one ingredient replaced.
struct Broken {
    body: RigidBody,
    /// `G = ∇H⊗∇H − ½‖∇H‖²I` in the field and in the operator.
    half_g: bool,
    /// `∇C` of `C = C₀ + 0.3·x₁`, which is not a Casimir.
    not_casimir: bool,
}

impl Broken {
    fn g(&self, gh: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        let factor = if self.half_g { 0.5 } else { 1.0 };
        let along = dot(gh, v);
        let n2 = norm_squared(gh);
        std::array::from_fn(|i| gh[i] * along - factor * n2 * v[i])
    }
}

impl Subject for Broken {
    fn grad_h(&self, x: &Vector<3>) -> Vector<3> {
        self.body.hamiltonian_gradient(x)
    }
    fn grad_c(&self, x: &Vector<3>) -> Vector<3> {
        let mut g = self.body.casimir_gradient(x);
        if self.not_casimir {
            g[0] += 0.3;
        }
        g
    }
    fn poisson(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        cross(x, v)
    }
    fn gain(&self) -> f64 {
        self.body.effective_gain()
    }
    fn field(&self, x: &Vector<3>) -> Vector<3> {
        let gh = self.grad_h(x);
        let torque = self.g(&gh, &self.grad_c(x));
        let free = self.poisson(x, &gh);
        std::array::from_fn(|i| free[i] + self.gain() * torque[i])
    }
    fn apply_g(&self, gh: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        self.g(gh, v)
    }
}

fn broken(half_g: bool, not_casimir: bool) -> Vec<Broken> {
    bodies()
        .into_iter()
        .map(|body| Broken {
            body,
            half_g,
            not_casimir,
        })
        .collect()
}

fn as_subjects(b: &[Broken]) -> Vec<&dyn Subject> {
    b.iter().map(|b| b as &dyn Subject).collect()
}

#[test]
fn the_real_ingredients_pass_and_a_faithful_copy_too() {
    for c in paper_checks() {
        assert_ne!(c.status, Status::Fail, "{}: {}", c.claim, c.figure);
    }
    // The test double with nothing broken is the real system.
    let same = broken(false, false);
    let subjects = as_subjects(&same);
    assert_eq!(lemma_2_1_i(&subjects).status, Status::Pass);
    assert_eq!(lemma_2_1_ii(&subjects).status, Status::Pass);
    assert_eq!(lemma_2_2(&subjects).status, Status::Pass);
    assert_eq!(proposition_2_3(&subjects).status, Status::Pass);
}

#[test]
fn a_wrong_g_fails_lemma_2_1_and_prop_2_3() {
    let b = broken(true, false);
    let subjects = as_subjects(&b);
    assert_eq!(lemma_2_1_i(&subjects).status, Status::Fail);
    assert_eq!(lemma_2_1_ii(&subjects).status, Status::Fail);
    assert_eq!(
        lemma_2_2(&subjects).status,
        Status::Fail,
        "H is no longer conserved"
    );
    assert_eq!(
        proposition_2_3(&subjects).status,
        Status::Fail,
        "the axes stop being equilibria"
    );
}

#[test]
fn a_field_whose_torque_is_not_g_grad_c_fails_lemma_2_1_i() {
    struct Doubled(RigidBody);
    impl Subject for Doubled {
        fn grad_h(&self, x: &Vector<3>) -> Vector<3> {
            self.0.grad_h(x)
        }
        fn grad_c(&self, x: &Vector<3>) -> Vector<3> {
            self.0.grad_c(x)
        }
        fn poisson(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
            Subject::poisson(&self.0, x, v)
        }
        fn gain(&self) -> f64 {
            self.0.effective_gain()
        }
        fn field(&self, x: &Vector<3>) -> Vector<3> {
            let t = self.0.torque(x);
            let f = self.0.eval(x);
            std::array::from_fn(|i| f[i] + t[i])
        }
        fn apply_g(&self, gh: &Vector<3>, v: &Vector<3>) -> Vector<3> {
            dissipation_matrix_apply(gh, v)
        }
    }
    let d: Vec<Doubled> = bodies().into_iter().map(Doubled).collect();
    let subjects: Vec<&dyn Subject> = d.iter().map(|b| b as &dyn Subject).collect();
    assert_eq!(lemma_2_1_i(&subjects).status, Status::Fail);
}

#[test]
fn a_c_that_is_not_a_casimir_fails_lemma_2_2() {
    let b = broken(false, true);
    assert_eq!(lemma_2_2(&as_subjects(&b)).status, Status::Fail);
}

#[test]
fn a_non_conserving_integrator_fails_the_trajectory_check() {
    let rb = body(Case::I);
    let check = lemma_2_2_trajectory(&rb, &mut crate::Rk4::new(0.05), "rk4");
    assert_eq!(check.status, Status::Fail, "{}", check.figure);
}

#[test]
fn a_critical_sphere_fails_the_c_star_check() {
    let iii = body(Case::III { m0: 0.6 });
    assert_eq!(critical_set_is_origin(&[&iii]).status, Status::Fail);
    let c1 = body(Case::IC1 { m0: 0.25 });
    assert_eq!(
        critical_set_is_origin(&[&c1]).status,
        Status::Pass,
        "C₁'s φ′ > 0"
    );
}

#[test]
fn a_hessian_off_by_a_factor_fails() {
    let doubled = |rb: &RigidBody, x: &Vector<3>, h: f64| 2.0 * rb.lyapunov(x, h);
    assert_eq!(hessian_case_i(&doubled).status, Status::Fail);
    assert_eq!(hessian_case_iii(&doubled)[1].status, Status::Fail);
    // A Lyapunov function that is not stationary at x_e fails too.
    let tilted = |rb: &RigidBody, x: &Vector<3>, h: f64| rb.lyapunov(x, h) + 1e-3 * x[1];
    assert_eq!(hessian_case_i(&tilted).status, Status::Fail);
}

#[test]
fn the_printed_case_iii_report_measures_the_entry() {
    // Add 3M₀²(x₁ − M₀)² to L₃: its (1,1) entry becomes 2M₀² + 6M₀² = 8M₀²,
    // the printed value, and the report flips from ERRATUM to PASS.
    let as_printed = |rb: &RigidBody, x: &Vector<3>, h: f64| {
        let m0 = rb.case().m0().unwrap_or(0.0);
        rb.lyapunov(x, h) + 3.0 * m0 * m0 * (x[0] - m0).powi(2)
    };
    let real = |rb: &RigidBody, x: &Vector<3>, h: f64| rb.lyapunov(x, h);
    assert_eq!(hessian_case_iii(&real)[0].status, Status::Erratum);
    let [printed, corrected] = hessian_case_iii(&as_printed);
    assert_eq!(printed.status, Status::Pass, "{}", printed.figure);
    assert_eq!(corrected.status, Status::Fail);
}

#[test]
fn a_psi_with_the_wrong_slope_fails() {
    let steep = |rb: &RigidBody, h: f64, c0: f64, c_ref: f64| {
        rb.psi(h, c0, c_ref) + 0.5 * rb.case().phi(c0, rb.major_moment())
    };
    assert_eq!(dpsi_dc(&steep).status, Status::Fail);
}

#[test]
fn a_wrong_prediction_fails_the_limit_check() {
    let start = &limit_starts()[0];
    let rb = body(start.case);
    let point = rb.predicted_limit(&start.x0).point().map(|p| p.map(|v| -v));
    assert_eq!(
        limit(start, &rb, point, "the wrong end").status,
        Status::Fail
    );
    assert_eq!(limit(start, &rb, None, "nothing").status, Status::Fail);
}

#[test]
fn wrong_kinematics_fail_the_attitude_check() {
    // q̇ = ½ q⊗(0, x): the angular momentum used as the angular velocity.
    let momentum_as_velocity = |rb: &RigidBody, s: &Vector<7>| {
        let i = rb.inertia();
        let scaled = [
            s[0] * i[0],
            s[1] * i[1],
            s[2] * i[2],
            s[3],
            s[4],
            s[5],
            s[6],
        ];
        let mut f = WithAttitude(rb).eval(&scaled);
        f[..3].copy_from_slice(&WithAttitude(rb).eval(s)[..3]);
        f
    };
    assert_eq!(attitude(&momentum_as_velocity).status, Status::Fail);
}
