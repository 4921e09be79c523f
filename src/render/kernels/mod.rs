//! Compute shaders that advance a cloud in place of the rigid body's
//! (`shaders/cloud_advance.wgsl`): a system's formulas compiled to WGSL
//! ([`formula_wgsl`]) between a file of jets and a file with the advance's
//! entry point, and the parameters of one level ([`typed_kernel`]: a typed
//! system on ℝ³).

pub mod formula_wgsl;
pub mod typed_kernel;
