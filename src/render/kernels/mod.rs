//! Compute shaders that advance a cloud in place of the rigid body's
//! (`shaders/cloud_advance.wgsl`): a system's formulas compiled to WGSL
//! ([`formula_wgsl`]) between a file of jets and a file with the advance's
//! entry point, and the parameters of one level.
//!
//! - [`typed_kernel`]: a typed system on ℝ³, `ẋ = ∇K × ∇H + k·φ′(K)·G∇K`,
//!   particles as `vec4(x, code)`;
//! - [`rn_kernel`]: a system on ℝⁿ (`n ≤ 9`), `ẋ = Π∇H + k·G∇C` with the kept
//!   Casimirs, each particle's state a `mat3x3` (three `vec4`s) after the
//!   particles' `vec4`s, which hold the three coordinates drawn.
//!
//! [`crate::render::cloud::GpuCloud`] drives any [`AdvanceKernel`] with the
//! same buffers, passes and statistics: every kernel's parameters begin with
//! the five `vec4`s of [`KernelBase`], at the offsets the rigid body's have.

pub mod formula_wgsl;
pub mod rn_kernel;
pub mod typed_kernel;

/// The five `vec4`s every advance's parameters begin with, as a kernel
/// reads them (the rigid body's `AdvanceParams` has the same layout, and
/// [`crate::render::cloud::GpuCloud`] patches the time and the sample count
/// at the same offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct KernelBase {
    /// Unused ×3, dt.
    pub step: [f32; 4],
    /// k, unused, h, rescale.
    pub gain: [f32; 4],
    /// The view's half side, the bound on |xᵢ|, the kernel's own (typed:
    /// unused; ℝⁿ: the rest tolerance), samples in a row the cycle or rest
    /// test needs.
    pub level: [f32; 4],
    /// t at the start, SAMPLE_DT, unused, dissipative.
    pub time: [f32; 4],
    /// Samples, steps per sample, particles, targets.
    pub counts: [u32; 4],
}

/// A compute shader that advances a cloud (entry point `cs_advance`,
/// bindings 0–3 the parameters, particles, settling times and statistics of
/// `shaders/cloud_advance.wgsl`; where it has states, they follow the
/// particles' `vec4`s in the particles' buffer).
pub trait AdvanceKernel: std::fmt::Debug + Send + Sync {
    /// The whole WGSL.
    fn source(&self) -> &str;
    /// The parameters' first five `vec4`s (the dispatch's time, sample count
    /// and particle count are patched in).
    fn base(&self) -> KernelBase;
    /// The parameters' bytes after them.
    fn tail(&self) -> Vec<u8>;
    /// Each particle's whole state (a whole number of `vec4`s each, put after
    /// the particles' `vec4`s), where those hold only what is drawn; `None`
    /// where they hold it all.
    fn states(&self) -> Option<&[f32]> {
        None
    }
    /// A fate code that is not final (the ℝⁿ kernel's "at rest away from
    /// every target", which may still reach one): a cloud whose particles
    /// all hold final codes or this one has not settled.
    fn provisional_code(&self) -> Option<u32> {
        None
    }
}
