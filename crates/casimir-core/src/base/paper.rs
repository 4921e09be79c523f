//! The paper's setting (Birtea & Comănescu, §4, Figure 1): the one place it
//! is written. [`crate::simulation::Setting::paper`], [`crate::RigidBody::paper`],
//! the checks, the presets and the front doors' defaults all read it from here.

use super::vector::Vector;

/// The paper's inertias: `I = (4, 1.5, 1)`.
pub const PAPER_INERTIA: [f64; 3] = [4.0, 1.5, 1.0];
/// The paper's initial state.
pub const PAPER_X0: Vector<3> = [-0.1, 0.2, 0.175];
