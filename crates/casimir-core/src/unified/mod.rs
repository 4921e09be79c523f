//! One system type for every kind casimir takes, and the doors written once
//! over it: a run sampled at given times ([`run`]), the fates of many
//! starts ([`mod@fates`]) and the work–precision diagram ([`precision`]).
//!
//! The rigid body (so(3) with a quadratic `H`), a typed system on ℝ³
//! (`Π = [∇K]×`) and a Poisson system on ℝⁿ nest; [`System`] is an enum over
//! the three so that each keeps its exact pieces and fast paths (the rigid
//! body's predicted limits and axis fates, a typed system's equilibria on a
//! level seen from the origin, the critical points of `C` on ℝⁿ) behind one
//! interface. docs/design.md argues the choice.

pub mod fates;
pub mod precision;
pub mod run;
pub mod system;

pub use fates::{FateTable, RnFollower, fates, fates_followed, fates_sliced};
pub use run::{Trajectory, simulate};
pub use system::{Critical, Kind, System};
