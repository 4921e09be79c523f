//! A typed system's kernel for the GPU cloud: the compute shader put
//! together from `shaders/jets.wgsl`, the system's formulas compiled to WGSL
//! ([`super::formula_wgsl`]) and `shaders/typed_advance.wgsl`, with the
//! parameters of one level ([`TypedParams`]).
//!
//! [`TypedKernel::new`] takes the targets a particle may settle on with
//! their tolerances (the core's
//! [`casimir_core::custom_cloud::settle_tolerance`]) and the steps per sample
//! ([`casimir_core::custom_cloud::steps_per_sample`]), so the GPU runs the
//! CPU path's schedule and settle test in f32. Two uses:
//!
//! - the app's cloud: the level's asymptotically stable equilibria, fate
//!   codes 1…7, no cycle test (as the CPU's `CustomCloud`);
//! - `casimir fate --device gpu`: every equilibrium of the level in the order
//!   `casimir check` lists them (codes 1…6) and the cycle test (code 7), as
//!   the CPU's `custom_fate::classify`.
//!
//! A system whose formulas have no WGSL form, or a level with more
//! equilibria than the codes tell apart, is refused with the reason; the
//! caller keeps the CPU path. The parameters begin with the same five
//! `vec4`s as the rigid body's (time and sample count at the same offsets),
//! so [`crate::render::cloud::GpuCloud`] drives both alike.

use casimir_core::custom::CustomSystem;
use casimir_core::fate::SAMPLE_DT;

use super::AdvanceKernel;
pub use super::KernelBase;
use super::formula_wgsl::{gradient_fn, second_fn};

/// The jets the generated code calls.
pub const JETS: &str = include_str!("../../../shaders/jets.wgsl");
/// The advance, after the generated functions.
pub const TYPED_ADVANCE: &str = include_str!("../../../shaders/typed_advance.wgsl");
/// Target slots in [`TypedParams`].
pub const TARGET_SLOTS: usize = 8;
/// The fate code of a cycle.
pub const CYCLE_CODE: u32 = 7;

/// The Rust mirror of `Params` in `shaders/typed_advance.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TypedParams {
    /// The five vec4s.
    pub base: KernelBase,
    /// Each target's position and tolerance.
    pub targets: [[f32; 4]; TARGET_SLOTS],
}

/// The WGSL of `system`'s kernel (module docs).
///
/// # Errors
/// A formula with no WGSL form, and why.
pub fn shader_source(system: &CustomSystem) -> Result<String, String> {
    let (h, k, phi) = system.formulas();
    let h = gradient_fn("h_jet", h).map_err(|e| format!("H: {e}"))?;
    let k = gradient_fn("k_jet", k).map_err(|e| format!("K: {e}"))?;
    let phi = second_fn("phi_jet", phi).map_err(|e| format!("φ: {e}"))?;
    Ok(format!("{JETS}\n{h}\n{k}\n{phi}\n{TYPED_ADVANCE}"))
}

/// What a kernel runs: the level, the targets and the schedule.
#[derive(Clone, Copy, Debug)]
pub struct KernelLevel<'a> {
    /// The energy level.
    pub h: f64,
    /// Where a particle may settle, and how close it must come.
    pub targets: &'a [([f64; 3], f64)],
    /// The half side of the view cube.
    pub view: f64,
    /// The samples in a row the cycle test needs (0: no cycle test).
    pub cycle_samples: u32,
    /// RK4 steps per sample.
    pub steps_per_sample: u32,
    /// Put the particles back on the level after every step.
    pub rescale: bool,
}

/// A typed system's compute shader and its parameters.
#[derive(Clone, Debug)]
pub struct TypedKernel {
    /// The whole shader.
    pub source: String,
    /// The parameters but the dispatch's time, sample count and particles.
    pub params: TypedParams,
}

impl TypedKernel {
    /// The kernel of `system` on `level`.
    ///
    /// # Errors
    /// Formulas with no WGSL form, or more targets than the fate codes tell
    /// apart (6 with the cycle test, 7 without).
    pub fn new(system: &CustomSystem, level: &KernelLevel<'_>) -> Result<Self, String> {
        let slots = if level.cycle_samples > 0 {
            CYCLE_CODE as usize - 1
        } else {
            CYCLE_CODE as usize
        };
        if level.targets.len() > slots {
            return Err(format!(
                "the level has {} equilibria; the GPU kernel tells at most {slots} apart",
                level.targets.len()
            ));
        }
        let source = shader_source(system)?;
        let mut targets = [[0.0f32; 4]; TARGET_SLOTS];
        for (slot, (x, tol)) in targets.iter_mut().zip(level.targets) {
            *slot = [x[0] as f32, x[1] as f32, x[2] as f32, *tol as f32];
        }
        let dt = SAMPLE_DT / f64::from(level.steps_per_sample.max(1));
        let base = KernelBase {
            step: [0.0, 0.0, 0.0, dt as f32],
            gain: [
                system.gain as f32,
                0.0,
                level.h as f32,
                if level.rescale { 1.0 } else { 0.0 },
            ],
            level: [
                level.view as f32,
                (1e6 * level.view) as f32,
                0.0,
                level.cycle_samples as f32,
            ],
            time: [
                0.0,
                SAMPLE_DT as f32,
                0.0,
                if system.gain == 0.0 { 0.0 } else { 1.0 },
            ],
            counts: [
                0,
                level.steps_per_sample.max(1),
                0,
                level.targets.len() as u32,
            ],
        };
        Ok(Self {
            source,
            params: TypedParams { base, targets },
        })
    }
}

impl AdvanceKernel for TypedKernel {
    fn source(&self) -> &str {
        &self.source
    }

    fn base(&self) -> KernelBase {
        self.params.base
    }

    fn tail(&self) -> Vec<u8> {
        bytemuck::bytes_of(&self.params.targets).to_vec()
    }
}
