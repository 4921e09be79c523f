//! Formulas on the GPU: a system's formulas compiled to WGSL
//! (`casimir::render::kernels`) against the core's f64 evaluation, and the
//! kernels' fates against the CPU's, for typed systems on ℝ³ ([`typed`]) and
//! systems on ℝⁿ ([`rn`]).
//!
//! They need an adapter that computes; `scripts/check.sh` runs them on Mesa's
//! lavapipe (and again on llvmpipe's GL), hence `#[ignore]` for a plain
//! `cargo test`.

mod rn;
mod typed;
