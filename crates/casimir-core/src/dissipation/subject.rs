//! [`Subject`]: what the paper's §2 checks measure on a system in ℝ³, so
//! that one set of checks serves the rigid body and every typed system (each
//! implements it where it is defined, in [`crate::systems`]).

use crate::base::vector::Vector;

/// What the §2 checks measure on a system in ℝ³: its pieces, the vector field
/// the integrators call, and the dissipation operator that field applies.
pub trait Subject {
    /// `∇H(x)`.
    fn grad_h(&self, x: &Vector<3>) -> Vector<3>;
    /// `∇C(x)` of the Casimir the dissipation is built from.
    fn grad_c(&self, x: &Vector<3>) -> Vector<3>;
    /// `Π(x)v`.
    fn poisson(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3>;
    /// The gain `k` of the dissipation.
    fn gain(&self) -> f64;
    /// The right-hand side the integrators call.
    fn field(&self, x: &Vector<3>) -> Vector<3>;
    /// `G v` as the simulation applies it, given `∇H`.
    fn apply_g(&self, grad_h: &Vector<3>, v: &Vector<3>) -> Vector<3>;
}
