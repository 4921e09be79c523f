//! The systems: the free rigid body with the paper's Casimir cases, systems
//! typed as formulas, and the free body's exact solution. Imports only the
//! layers below ([`crate::base`], [`crate::dissipation`]).

pub mod case;
pub mod custom;
pub mod exact;
pub mod period;
pub mod poisson;
pub mod rigid_body;
