//! The body's orientation, integrated together with its angular momentum.
//!
//! The attitude is a unit quaternion `q = (w, v)` (scalar first) rotating body
//! vectors into the space frame. The kinematics `Ṙ = R ω̂`, `ω = I⁻¹x`, read
//! `q̇ = ½ q ⊗ (0, ω)`. [`WithAttitude`] stacks `(x, q)` into one state of ℝ⁷:
//! the `x` block does not depend on `q`, so any Runge–Kutta method produces the
//! same momentum as it would alone, and `|q|² = 1` is a quadratic first integral
//! that the Gauss methods keep exactly; [`VectorField::project`] renormalises it
//! after every accepted step of every method (a change at round-off level for
//! the Gauss methods, a correction of the truncation error for the others).
//! For the free body the exact flow ([`VectorField::exact_flow_from`]) takes `x`
//! from the Jacobi solution and `q` from DOP853 at rtol 1e-13 on
//! `q̇ = ½ q ⊗ (0, ω(t))` with that exact `ω(t)`.
//!
//! The spatial angular momentum `m = R x` obeys `ṁ = R u`: constant for the free
//! body and turned by the dissipative torque.

use glam::{DQuat, DVec3};

use crate::base::vector::{Vector, cross, dot};
use crate::dissipation::system::{PaperParts, VectorField};
use crate::systems::rigid_body::RigidBody;

/// The rigid body's momentum and attitude as one vector field on ℝ⁷.
#[derive(Clone, Copy, Debug)]
pub struct WithAttitude<'a>(pub &'a RigidBody);

/// Splits a 7-state into momentum and quaternion `(w, x, y, z)`.
#[must_use]
pub fn split(state: &Vector<7>) -> (Vector<3>, [f64; 4]) {
    (
        [state[0], state[1], state[2]],
        [state[3], state[4], state[5], state[6]],
    )
}

/// Joins momentum and quaternion `(w, x, y, z)` into a 7-state.
#[must_use]
pub fn join(x: &Vector<3>, q: &[f64; 4]) -> Vector<7> {
    [x[0], x[1], x[2], q[0], q[1], q[2], q[3]]
}

/// The quaternion `(w, x, y, z)` as a glam rotation.
#[must_use]
pub fn to_quat(q: &[f64; 4]) -> DQuat {
    DQuat::from_xyzw(q[1], q[2], q[3], q[0])
}

/// The spatial angular momentum `R x` of a 7-state.
#[must_use]
pub fn spatial_momentum(state: &Vector<7>) -> DVec3 {
    let (x, q) = split(state);
    to_quat(&q).normalize() * DVec3::from_array(x)
}

impl VectorField<7> for WithAttitude<'_> {
    fn eval(&self, state: &Vector<7>) -> Vector<7> {
        let (x, q) = split(state);
        let dx = self.0.eval(&x);
        let omega = self.0.angular_velocity(&x);
        let w = q[0];
        let v = [q[1], q[2], q[3]];
        // q ⊗ (0, ω) = (−v·ω, wω + v×ω).
        let vxw = cross(&v, &omega);
        [
            dx[0],
            dx[1],
            dx[2],
            -0.5 * dot(&v, &omega),
            0.5 * (w * omega[0] + vxw[0]),
            0.5 * (w * omega[1] + vxw[1]),
            0.5 * (w * omega[2] + vxw[2]),
        ]
    }

    fn exact_flow_from(
        &self,
        anchor: &Vector<7>,
        elapsed: f64,
        state: &Vector<7>,
        h: f64,
    ) -> Option<Vector<7>> {
        if self.0.effective_gain() != 0.0 {
            return None;
        }
        let flow = crate::systems::exact::FreeBody::new(self.0.inertia(), &split(anchor).0).ok()?;
        let kinematics = Kinematics {
            body: self.0,
            flow: &flow,
        };
        // (q, s) from s = elapsed to s = elapsed + h, ω(s) from the closed form.
        let q = split(state).1;
        let start = [q[0], q[1], q[2], q[3], elapsed];
        let mut end = start;
        crate::integrators::trajectory::sample(
            &kinematics,
            &mut crate::integrators::Dop853::new(1e-13, 1e-15),
            &start,
            &[h],
            |_, s| end = *s,
        )
        .ok()?;
        let mut out = join(&flow.at(elapsed + h), &[end[0], end[1], end[2], end[3]]);
        self.project(&mut out);
        Some(out)
    }

    fn paper_parts(&self) -> Option<&dyn PaperParts<7>> {
        Some(self)
    }

    fn project(&self, state: &mut Vector<7>) {
        let n =
            (state[3] * state[3] + state[4] * state[4] + state[5] * state[5] + state[6] * state[6])
                .sqrt();
        if n > 0.0 && n.is_finite() {
            for s in &mut state[3..] {
                *s /= n;
            }
        }
    }
}

/// A system on ℝ³ in the 7-state of a run: its pieces on the momentum block,
/// `carried` of the four attitude components moving (4 for the rigid body's
/// attitude, 0 for a typed system's frozen one).
pub trait InSevenState {
    /// The system on ℝ³.
    fn inner(&self) -> &dyn PaperParts<3>;
    /// How many attitude components move.
    fn carried_attitude(&self) -> usize;
}

impl InSevenState for WithAttitude<'_> {
    fn inner(&self) -> &dyn PaperParts<3> {
        self.0
    }
    fn carried_attitude(&self) -> usize {
        4
    }
}

fn lift(v: Vector<3>) -> Vector<7> {
    join(&v, &[0.0; 4])
}

impl<T: InSevenState> PaperParts<7> for T {
    fn variables(&self) -> usize {
        3
    }
    fn carried(&self) -> usize {
        self.carried_attitude()
    }
    fn dissipation_gain(&self) -> f64 {
        self.inner().dissipation_gain()
    }
    fn h_value(&self, x: &Vector<7>) -> f64 {
        self.inner().h_value(&split(x).0)
    }
    fn h_gradient(&self, x: &Vector<7>) -> Vector<7> {
        lift(self.inner().h_gradient(&split(x).0))
    }
    fn c_value(&self, x: &Vector<7>) -> f64 {
        self.inner().c_value(&split(x).0)
    }
    fn c_gradient(&self, x: &Vector<7>) -> Vector<7> {
        lift(self.inner().c_gradient(&split(x).0))
    }
    fn k0_value(&self, x: &Vector<7>) -> Option<f64> {
        self.inner().k0_value(&split(x).0)
    }
    fn k0_gradient(&self, x: &Vector<7>) -> Vector<7> {
        lift(self.inner().k0_gradient(&split(x).0))
    }
    fn phi_value(&self, k: f64) -> f64 {
        self.inner().phi_value(k)
    }
    fn phi_derivative(&self, k: f64) -> f64 {
        self.inner().phi_derivative(k)
    }
    fn poisson_apply(&self, x: &Vector<7>, v: &Vector<7>) -> Vector<7> {
        lift(self.inner().poisson_apply(&split(x).0, &split(v).0))
    }
}

/// `q̇ = ½ q ⊗ (0, ω(s))`, `ṡ = 1`, with `ω(s)` from the exact free-body
/// solution: the attitude half of [`WithAttitude`]'s exact flow.
struct Kinematics<'a> {
    body: &'a RigidBody,
    flow: &'a crate::systems::exact::FreeBody,
}

impl VectorField<5> for Kinematics<'_> {
    fn eval(&self, s: &Vector<5>) -> Vector<5> {
        let omega = self.body.angular_velocity(&self.flow.at(s[4]));
        let (w, v) = (s[0], [s[1], s[2], s[3]]);
        let vxw = cross(&v, &omega);
        [
            -0.5 * dot(&v, &omega),
            0.5 * (w * omega[0] + vxw[0]),
            0.5 * (w * omega[1] + vxw[1]),
            0.5 * (w * omega[2] + vxw[2]),
            1.0,
        ]
    }
}
