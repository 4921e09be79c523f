//! A run: a setting driven through time with its guards, and the body's
//! attitude integrated with it (a top's reconstructed from its samples).
//! Imports the layers below.

pub mod attitude;
pub mod poisson_run;
pub mod simulation;
pub mod top_attitude;
