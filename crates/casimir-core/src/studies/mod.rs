//! Studies over many settings at once, above every other layer: the sweep of
//! one parameter ([`sweep`]), its values sharded for a cluster engine.

pub mod formula_sweep;
pub mod sweep;
