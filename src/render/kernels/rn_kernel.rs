//! A system on ℝⁿ's kernel for the GPU cloud and `casimir fate --device
//! gpu`: the compute shader put together from `shaders/jets.wgsl`,
//! `shaders/rn_jets.wgsl`, the system's formulas and field compiled to WGSL
//! here, and `shaders/rn_advance.wgsl`, with the parameters of one level
//! ([`RnParams`]).
//!
//! The generated code, all straight-line (no loop: lavapipe ends an
//! advance's loops early when a loop runs inside the field, `jets.wgsl`):
//!
//! - `h_r`, `c_r`, `k0_r`, … and one function per formula entry of `Π`
//!   ([`super::formula_wgsl::rn_fn`]): value and gradient at a state, the
//!   state's `n ≤ 9` coordinates the columns of a `mat3x3` in order;
//! - `field(k, x)`: `Π∇H − k‖∇H‖²P∇C`, `P` the projector off span{∇H, ∇Kⱼ}
//!   by modified Gram–Schmidt twice over (the core's
//!   [`casimir_core::linalg::orthonormal`], a vector dropped where what is
//!   left of it is below 10⁻⁵ of its length: f32's 10⁻¹⁰);
//! - `onto_level(x, h, kept)`: one Newton minimum-norm step `Δ = −Jᵀ(JJᵀ)⁻¹F`
//!   back onto `{H = h, Kⱼ = kⱼ}` (`J` the rows `∇H, ∇Kⱼ`), through the
//!   rows' Gram–Schmidt factors `J = LQ`: `L y = −F` by forward substitution,
//!   `Δ = Qᵀy`. The advance takes it after every RK4 step.
//!
//! [`RnKernel::new`] takes the schedule and the targets of a CPU cloud
//! ([`casimir_core::rn_ensemble::RnCloud`]: its starts, its steps per sample,
//! the level's asymptotically stable points at rest and their tolerances),
//! so the GPU runs the CPU cloud's rule in f32, with one addition: a
//! particle that moved less than [`REST_TOL`]`·(1 + |x|)` in each of
//! [`REST_SAMPLES`] samples in a row away from every target gets the code
//! [`AT_REST`], and the CPU hands it to Newton's method afterwards
//! ([`RnCloud::adopt`]). The code is provisional: such a particle is still
//! tested and takes a target's code if it reaches one, and a cloud is
//! settled only when every particle holds a target's code. A system with more
//! than [`MAX_KEPT`] kept Casimirs, more targets than [`TARGET_SLOTS`], or a
//! formula with no WGSL form is refused with the reason.

use casimir_core::expr::Formula;
use casimir_core::fate::SAMPLE_DT;
use casimir_core::poisson::{EntryForm, PoissonSystem};
use casimir_core::rn_ensemble::{AT_REST, RnCloud};

use super::formula_wgsl::{literal, rn_fn};
use super::typed_kernel::JETS;
use super::{AdvanceKernel, KernelBase};

/// The jets on ℝⁿ.
pub const RN_JETS: &str = include_str!("../../../shaders/rn_jets.wgsl");
/// The advance, after the generated functions.
pub const RN_ADVANCE: &str = include_str!("../../../shaders/rn_advance.wgsl");
/// Target slots in [`RnParams`] (codes 1…6; 7 is [`AT_REST`]).
pub const TARGET_SLOTS: usize = AT_REST as usize - 1;
/// The most kept Casimirs the kernel takes.
pub const MAX_KEPT: usize = 4;
/// The most coordinates a state holds (a `mat3x3`).
pub const MAX_DIM: usize = 9;
/// Samples in a row a particle must be at rest to be handed back as
/// [`AT_REST`] (5 time units).
pub const REST_SAMPLES: u32 = 20;
/// At rest: moved less than this times `1 + |x|` in a sample (f32 resolves
/// 10⁻⁷; the CPU cloud's 10⁻⁷ is below the f32 steps' rounding).
pub const REST_TOL: f64 = 1e-5;
/// The numbers a state takes in the states buffer (a `mat3x3<f32>` in
/// storage: three columns of a `vec3` padded to 16 bytes).
pub const STATE_FLOATS: usize = 12;

/// The Rust mirror of `Params` in `shaders/rn_advance.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RnParams {
    /// The five vec4s.
    pub base: KernelBase,
    /// The kept Casimirs' values on the level, `k₁ … k₄`.
    pub kept: [f32; 4],
    /// The three coordinates (0-based; [`NO_AXIS`]: 0) a particle's `vec4`
    /// shows, unused.
    pub shown: [u32; 4],
    /// Each target: its state (three columns) and its tolerance (`.x` of
    /// the fourth).
    pub targets: [[[f32; 4]; 4]; TARGET_SLOTS],
}

/// A state of ℝⁿ as the shader's `mat3x3<f32>` in storage.
#[must_use]
pub fn pack(x: &[f64]) -> [f32; STATE_FLOATS] {
    let mut m = [0.0f32; STATE_FLOATS];
    for (i, v) in x.iter().take(MAX_DIM).enumerate() {
        m[4 * (i / 3) + i % 3] = *v as f32;
    }
    m
}

/// The first `n` coordinates of a state packed by [`pack`].
#[must_use]
pub fn unpack(m: &[f32], n: usize) -> Vec<f64> {
    (0..n.min(MAX_DIM))
        .map(|i| f64::from(m.get(4 * (i / 3) + i % 3).copied().unwrap_or(f32::NAN)))
        .collect()
}

/// A shown coordinate as the shader takes it: its index, or [`NO_AXIS`]
/// (drawn as 0).
fn axis(i: Option<usize>, n: usize) -> u32 {
    i.filter(|&i| i < n).map_or(NO_AXIS, |i| i as u32)
}

/// A shown axis that is no coordinate (the shader draws it as 0).
pub const NO_AXIS: u32 = u32::MAX;

/// `x[col][row]` of coordinate `i`.
fn at(name: &str, i: usize) -> String {
    format!("{name}[{}][{}]", i / 3, i % 3)
}

/// `fn field(k: f32, x: mat3x3<f32>) -> mat3x3<f32>` (module docs).
fn field_fn(system: &PoissonSystem) -> Result<String, String> {
    let n = system.dim();
    let m = system.kept();
    let mut out = String::from("fn field(k: f32, x: mat3x3<f32>) -> mat3x3<f32> {\n");
    out.push_str("    let gh = h_r(x).g;\n    let gc = c_r(x).g;\n");
    for j in 0..m {
        out.push_str(&format!("    let g{j} = k{j}_r(x).g;\n"));
    }
    out.push_str("    var f = mat3x3<f32>();\n");
    for i in 0..n {
        for j in 0..n {
            let p = match system.entry_form(i, j) {
                EntryForm::Constant(0.0) => continue,
                EntryForm::Constant(c) => literal(c)?,
                EntryForm::Formula(_) => format!("p{i}_{j}(x).v"),
            };
            out.push_str(&format!(
                "    {} = {} + {p} * {};\n",
                at("f", i),
                at("f", i),
                at("gh", j)
            ));
        }
    }
    // The orthonormal basis of span{∇H, ∇Kⱼ}, then P∇C.
    let spanning: Vec<String> = std::iter::once("gh".to_owned())
        .chain((0..m).map(|j| format!("g{j}")))
        .collect();
    for (q, v) in spanning.iter().enumerate() {
        out.push_str(&format!("    var r{q} = {v};\n"));
        for _ in 0..2 {
            for b in 0..q {
                out.push_str(&format!("    r{q} = m_off(r{q}, q{b});\n"));
            }
        }
        out.push_str(&format!(
            "    let q{q} = m_unit(r{q}, sqrt(m_dot({v}, {v})));\n"
        ));
    }
    out.push_str("    var pc = gc;\n");
    for q in 0..spanning.len() {
        out.push_str(&format!("    pc = m_off(pc, q{q});\n"));
    }
    out.push_str("    return f - pc * (k * m_dot(gh, gh));\n}\n");
    Ok(out)
}

/// `fn onto_level(x: mat3x3<f32>, h: f32, kept: vec4<f32>) -> mat3x3<f32>`
/// (module docs).
fn onto_level_fn(system: &PoissonSystem) -> String {
    let m = system.kept();
    let lanes = ["x", "y", "z", "w"];
    let mut out =
        String::from("fn onto_level(x: mat3x3<f32>, h: f32, kept: vec4<f32>) -> mat3x3<f32> {\n");
    out.push_str("    let eh = h_r(x);\n");
    let mut rows = vec![("eh.g".to_owned(), "eh.v - h".to_owned())];
    for (j, lane) in lanes.iter().enumerate().take(m) {
        out.push_str(&format!("    let e{j} = k{j}_r(x);\n"));
        rows.push((format!("e{j}.g"), format!("e{j}.v - kept.{lane}")));
    }
    out.push_str("    var step = mat3x3<f32>();\n");
    for (q, (a, f)) in rows.iter().enumerate() {
        // L[q][b] = a_q·q_b; r = a_q less its parts along q_b; L[q][q] = |r|.
        out.push_str(&format!("    var r{q} = {a};\n    var y{q} = -({f});\n"));
        for b in 0..q {
            out.push_str(&format!(
                "    let l{q}_{b} = m_dot({a}, q{b});\n    r{q} = r{q} - q{b} * l{q}_{b};\n    y{q} = y{q} - l{q}_{b} * y{b};\n"
            ));
        }
        out.push_str(&format!(
            "    let d{q} = sqrt(m_dot(r{q}, r{q}));\n    let q{q} = m_unit(r{q}, sqrt(m_dot({a}, {a})));\n    y{q} = select(0.0, y{q} / d{q}, m_dot(q{q}, q{q}) > 0.0);\n    step = step + q{q} * y{q};\n"
        ));
    }
    out.push_str("    return x + step;\n}\n");
    out
}

/// The WGSL of `system`'s kernel (module docs).
///
/// # Errors
/// A system the kernel does not take, or a formula with no WGSL form, and
/// why.
pub fn shader_source(system: &PoissonSystem) -> Result<String, String> {
    Ok(format!("{}\n{RN_ADVANCE}", functions(system)?))
}

/// The shader without its advance: the jets, `h_r`, `c_r`, `kj_r`, the
/// entries of `Π`, `field` and `onto_level` (what a test evaluates alone).
///
/// # Errors
/// As [`shader_source`].
pub fn functions(system: &PoissonSystem) -> Result<String, String> {
    let n = system.dim();
    if n > MAX_DIM {
        return Err(format!(
            "the system has {n} variables; the GPU kernel takes at most {MAX_DIM}"
        ));
    }
    if system.kept() > MAX_KEPT {
        return Err(format!(
            "the system keeps {} Casimirs; the GPU kernel takes at most {MAX_KEPT}",
            system.kept()
        ));
    }
    let (h, c, keep) = system.formulas();
    let named =
        |name: &str, label: &str, f: &Formula| rn_fn(name, f).map_err(|e| format!("{label}: {e}"));
    let mut parts = vec![
        JETS.to_owned(),
        RN_JETS.to_owned(),
        named("h_r", "H", h)?,
        named("c_r", "C", c)?,
    ];
    for (j, k) in keep.iter().enumerate() {
        parts.push(named(&format!("k{j}_r"), &format!("K{}", j + 1), k)?);
    }
    for i in 0..n {
        for j in 0..n {
            if let EntryForm::Formula(f) = system.entry_form(i, j) {
                parts.push(named(
                    &format!("p{i}_{j}"),
                    &format!("Π[{}][{}]", i + 1, j + 1),
                    f,
                )?);
            }
        }
    }
    parts.push(field_fn(system)?);
    parts.push(onto_level_fn(system));
    Ok(parts.join("\n"))
}

/// A system on ℝⁿ's compute shader, its parameters and its particles'
/// states.
#[derive(Clone, Debug)]
pub struct RnKernel {
    /// The whole shader.
    pub source: String,
    /// The parameters but the dispatch's time, sample count and particles.
    pub params: RnParams,
    /// Every particle's state, [`STATE_FLOATS`] numbers each ([`pack`]).
    pub states: Vec<f32>,
}

impl RnKernel {
    /// The kernel of `system` on the level of `x0`, running `cloud`'s
    /// particles, schedule and targets; each particle's `vec4` shows the
    /// coordinates `shown` (0-based; `None`, or one the system lacks: that
    /// axis is 0, as the CPU cloud draws it).
    ///
    /// # Errors
    /// A system or formula the kernel does not take, or more targets than
    /// [`TARGET_SLOTS`].
    pub fn new(
        system: &PoissonSystem,
        x0: &[f64],
        cloud: &RnCloud,
        shown: [Option<usize>; 3],
    ) -> Result<Self, String> {
        let source = shader_source(system)?;
        let n = system.dim();
        if cloud.targets().len() > TARGET_SLOTS {
            return Err(format!(
                "the level has {} stable points at rest; the GPU kernel tells at most {TARGET_SLOTS} apart",
                cloud.targets().len()
            ));
        }
        let mut targets = [[[0.0f32; 4]; 4]; TARGET_SLOTS];
        for (slot, (x, tol)) in targets
            .iter_mut()
            .zip(cloud.targets().iter().zip(cloud.tolerances()))
        {
            let m = pack(x);
            for c in 0..3 {
                slot[c].copy_from_slice(&m[4 * c..4 * c + 4]);
            }
            slot[3][0] = *tol as f32;
        }
        let mut kept = [0.0f32; 4];
        for (k, v) in kept.iter_mut().zip(system.kept_values(x0)) {
            *k = v as f32;
        }
        let view = casimir_core::linalg::dot(x0, x0).sqrt().max(1e-3);
        let steps = cloud.steps_per_sample().max(1);
        let dt = SAMPLE_DT / f64::from(steps);
        let base = KernelBase {
            step: [0.0, 0.0, 0.0, dt as f32],
            gain: [system.gain as f32, 0.0, system.energy(x0) as f32, 1.0],
            level: [
                view as f32,
                (1e6 * view) as f32,
                REST_TOL as f32,
                REST_SAMPLES as f32,
            ],
            time: [
                0.0,
                SAMPLE_DT as f32,
                0.0,
                if system.gain == 0.0 { 0.0 } else { 1.0 },
            ],
            counts: [0, steps, 0, cloud.targets().len() as u32],
        };
        let states = (0..cloud.len())
            .flat_map(|i| pack(cloud.particle(i)))
            .collect();
        Ok(Self {
            source,
            params: RnParams {
                base,
                kept,
                shown: [axis(shown[0], n), axis(shown[1], n), axis(shown[2], n), 0],
                targets,
            },
            states,
        })
    }
}

impl AdvanceKernel for RnKernel {
    fn source(&self) -> &str {
        &self.source
    }

    fn base(&self) -> KernelBase {
        self.params.base
    }

    fn tail(&self) -> Vec<u8> {
        let p = &self.params;
        let mut tail = bytemuck::bytes_of(&p.kept).to_vec();
        tail.extend_from_slice(bytemuck::bytes_of(&p.shown));
        tail.extend_from_slice(bytemuck::bytes_of(&p.targets));
        tail
    }

    fn states(&self) -> Option<&[f32]> {
        Some(&self.states)
    }

    fn provisional_code(&self) -> Option<u32> {
        Some(AT_REST)
    }
}
