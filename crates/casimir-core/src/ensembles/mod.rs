//! Many trajectories at once: the vectorised ensemble kernel, the particle
//! cloud and the fate map, for the rigid body and typed systems. Imports
//! the layers below.

pub mod cloud;
pub mod custom_cloud;
pub mod custom_fate;
pub mod ensemble;
pub mod fate;
pub mod fate_grid;
pub mod lockstep;
pub mod poisson_fate;
pub mod rn_ensemble;
pub mod rn_lockstep;
mod wide;
