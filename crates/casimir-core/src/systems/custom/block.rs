//! A typed system's field over a block of [`FIELD_LANES`] points at once, for the
//! paths that integrate many starts together (the typed cloud's RK4
//! ensemble, [`crate::ensembles::custom_cloud`]).
//!
//! Where `H` and `K` both have a polynomial fast path the block is the
//! scalar field point by point (those paths cost a few multiply-adds and
//! gain nothing from blocking). Otherwise each formula without a fast path
//! runs on the block stack machine ([`Formula::gradient_block`]: its
//! instructions decoded once per block), the other point by point, and the
//! field `∇K × ∇H + k·φ′(K)·(∇H·∇K ∇H − ‖∇H‖² ∇K)` is put together lane by
//! lane with the scalar field's operations in the scalar field's order: a
//! lane is what [`VectorField::eval`] returns at its point, bit for bit up
//! to the sign of a zero.

use super::CustomSystem;
use crate::base::expr::{BlockScratch, Formula, LANES, Lanes};
use crate::base::vector::cross;
use crate::dissipation::system::VectorField;

const ZERO: Lanes = [0.0; LANES];

/// The value and gradient of `f` at the block's points: the block machine
/// where `f` has no fast path, the fast path point by point where it has.
#[inline(always)]
fn gradient_lanes(
    f: &Formula,
    x: &[Lanes; 3],
    scratch: &mut BlockScratch,
    value: &mut Lanes,
    gradient: &mut [Lanes; 3],
) {
    if f.quadratic_gradient_block(x, value, gradient) {
        return;
    }
    if f.has_fast_gradient() {
        for l in 0..LANES {
            let d = f.gradient(&[x[0][l], x[1][l], x[2][l]]);
            value[l] = d.v;
            for i in 0..3 {
                gradient[i][l] = d.g[i];
            }
        }
    } else {
        f.gradient_block(x, scratch, value, gradient);
    }
}

/// The field where `H` and `K` are quadratic and `C = K`, from their
/// gradients: `f + d·(f × ∇H)` with `f = ∇K × ∇H` (`Π∇H`), since
/// `G∇K = (∇H·∇K)∇H − ‖∇H‖²∇K = ∇H × (∇H × ∇K) = f × ∇H`: two cross
/// products where the dot products of
/// [`crate::dissipation::system::dissipation_matrix_apply`] took more, in
/// the order of the built-in rigid body's field, so that the rigid body
/// typed rounds as the built-in one. The scalar field and the block both
/// call it, so a lane rounds as its point.
#[inline(always)]
pub(super) fn quadratic_field(gh: &[f64; 3], gk: &[f64; 3], d: f64) -> [f64; 3] {
    let f = cross(gk, gh);
    let turn = cross(&f, gh);
    std::array::from_fn(|i| f[i] + d * turn[i])
}

/// [`quadratic_field`] over a block where `∇H = sh∘x` and `∇K = sk∘x`
/// (`sk = 1` when `UNIT_K`, so that `∇K = x` with no product; `d = 1` when
/// `UNIT_D`, the paper's gain, so that the torque is added unscaled).
#[inline(always)]
fn scaled_field<const UNIT_K: bool, const UNIT_D: bool>(
    x: &[FieldLanes; 3],
    sh: [f64; 3],
    sk: [f64; 3],
    d: f64,
    out: &mut [FieldLanes; 3],
) {
    for l in 0..FIELD_LANES {
        let p = [x[0][l], x[1][l], x[2][l]];
        let gh = std::array::from_fn(|i| sh[i] * p[i]);
        let gk = if UNIT_K {
            p
        } else {
            std::array::from_fn(|i| sk[i] * p[i])
        };
        let f = cross(&gk, &gh);
        let turn = cross(&f, &gh);
        for i in 0..3 {
            // `1·v` is `v`: the paper's gain skips its products.
            out[i][l] = f[i] + if UNIT_D { turn[i] } else { d * turn[i] };
        }
    }
}

/// Points in a block of the field: two blocks of the stack machine, so that
/// the polynomial paths have eight independent vectors in flight (the
/// dependent chain of one RK4 stage is long; sixteen lanes left the cores
/// waiting on it: 0.48× the built-in body, 0.52× with 32).
pub const FIELD_LANES: usize = 2 * LANES;

/// One number for each point of a field block.
pub type FieldLanes = [f64; FIELD_LANES];

impl CustomSystem {
    /// Whether a block of points costs less than as many single points:
    /// where `H` or `K` runs on the stack machine. A polynomial `H` and `K`
    /// already take a fast path at one point, and [`CustomSystem::eval_block`]
    /// goes point by point for them.
    #[must_use]
    pub fn blocks_pay(&self) -> bool {
        !(self.h.has_fast_gradient() && self.k.has_fast_gradient())
    }

    /// `ẋ` at the [`FIELD_LANES`] points of `x` (coordinate `i` of point
    /// `l` is `x[i][l]`) into `out`, each lane exactly [`VectorField::eval`]
    /// at its point (module docs).
    #[inline(always)]
    pub fn eval_block(
        &self,
        x: &[FieldLanes; 3],
        scratch: &mut BlockScratch,
        out: &mut [FieldLanes; 3],
    ) {
        if self.phi.is_none()
            && self.gain != 0.0
            && let (Some(slope_h), Some(slope_k)) =
                (self.h.quadratic_slope_fn(), self.k.quadratic_slope_fn())
        {
            // The scalar field's fast path, point by point in one loop the
            // compiler vectorises across the lanes; where both forms are
            // scalings (the rigid body's), with their scales held in
            // registers.
            let d = self.gain;
            if let (Some(sh), Some(sk)) = (self.h.quadratic_scales(), self.k.quadratic_scales()) {
                // `1·xᵢ` is `xᵢ`: `K = ½|x|²`, the usual Casimir, skips
                // its products.
                match (sk == [1.0; 3], d == 1.0) {
                    (true, true) => scaled_field::<true, true>(x, sh, sk, d, out),
                    (true, false) => scaled_field::<true, false>(x, sh, sk, d, out),
                    (false, true) => scaled_field::<false, true>(x, sh, sk, d, out),
                    (false, false) => scaled_field::<false, false>(x, sh, sk, d, out),
                }
                return;
            }
            for l in 0..FIELD_LANES {
                let p = [x[0][l], x[1][l], x[2][l]];
                let f = quadratic_field(&slope_h(&p), &slope_k(&p), d);
                for i in 0..3 {
                    out[i][l] = f[i];
                }
            }
            return;
        }
        if !self.blocks_pay() {
            for l in 0..FIELD_LANES {
                let f = self.eval(&[x[0][l], x[1][l], x[2][l]]);
                for i in 0..3 {
                    out[i][l] = f[i];
                }
            }
            return;
        }
        for half in 0..2 {
            let lanes = half * LANES..(half + 1) * LANES;
            let xh: [Lanes; 3] =
                std::array::from_fn(|i| std::array::from_fn(|l| x[i][lanes.start + l]));
            let mut oh = [ZERO; 3];
            self.eval_machine_block(&xh, scratch, &mut oh);
            for i in 0..3 {
                out[i][lanes.clone()].copy_from_slice(&oh[i]);
            }
        }
    }

    /// [`CustomSystem::eval_block`] on one block of the stack machine, where
    /// `H` or `K` has no polynomial fast path.
    #[inline(always)]
    fn eval_machine_block(&self, x: &[Lanes; 3], scratch: &mut BlockScratch, out: &mut [Lanes; 3]) {
        let (mut gh, mut gk) = ([ZERO; 3], [ZERO; 3]);
        let (mut hv, mut kv) = (ZERO, ZERO);
        gradient_lanes(&self.h, x, scratch, &mut hv, &mut gh);
        gradient_lanes(&self.k, x, scratch, &mut kv, &mut gk);
        if self.gain == 0.0 {
            self.combine(&gh, &gk, &ZERO, out);
            return;
        }
        // k·φ′(K): φ′ = 1 where C = K.
        let mut d = [self.gain; LANES];
        if let Some(phi) = &self.phi {
            let mut slope = [ZERO];
            let mut value = ZERO;
            phi.gradient_block(&[kv], scratch, &mut value, &mut slope);
            for l in 0..LANES {
                d[l] = self.gain * slope[0][l];
            }
        }
        self.combine(&gh, &gk, &d, out);
    }

    /// `∇K × ∇H + d·(∇H·∇K ∇H − ‖∇H‖² ∇K)` lane by lane (no torque where
    /// the gain is 0, as the scalar field skips it).
    #[inline(always)]
    fn combine(&self, gh: &[Lanes; 3], gk: &[Lanes; 3], d: &Lanes, out: &mut [Lanes; 3]) {
        for l in 0..LANES {
            out[0][l] = gk[1][l] * gh[2][l] - gk[2][l] * gh[1][l];
            out[1][l] = gk[2][l] * gh[0][l] - gk[0][l] * gh[2][l];
            out[2][l] = gk[0][l] * gh[1][l] - gk[1][l] * gh[0][l];
        }
        if self.gain == 0.0 {
            return;
        }
        for l in 0..LANES {
            let along = gh[0][l] * gk[0][l] + gh[1][l] * gk[1][l] + gh[2][l] * gk[2][l];
            let norm2 = gh[0][l] * gh[0][l] + gh[1][l] * gh[1][l] + gh[2][l] * gh[2][l];
            for i in 0..3 {
                let torque = gh[i][l] * along - norm2 * gk[i][l];
                out[i][l] += d[l] * torque;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::custom::{PRESETS, SystemSpec};

    fn check(system: &CustomSystem, name: &str) {
        let mut scratch = BlockScratch::default();
        let x: [FieldLanes; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|l| {
                let t = l as f64;
                0.2 + 0.3 * i as f64 + 0.07 * t - 0.5 * (1.7 * t + i as f64).sin()
            })
        });
        let mut out = [[0.0; FIELD_LANES]; 3];
        system.eval_block(&x, &mut scratch, &mut out);
        for l in 0..FIELD_LANES {
            let want = system.eval(&[x[0][l], x[1][l], x[2][l]]);
            for i in 0..3 {
                assert!(
                    out[i][l].to_bits() == want[i].to_bits()
                        || (out[i][l].is_nan() && want[i].is_nan()),
                    "{name}: lane {l}, component {i}: block {}, scalar {}",
                    out[i][l],
                    want[i]
                );
            }
        }
    }

    /// The rigid body typed as formulas rounds as the built-in body: the
    /// same operations in the same order (the coefficients `2·(1/8)`,
    /// `2·fl(1/3)`, `2·(1/2)` are the built-in's `1/Iᵢ` exactly), so the
    /// field agrees to the bit, in the scalar field and in every lane of a
    /// block.
    #[test]
    fn the_rigid_body_typed_is_the_built_in_body_to_the_bit() {
        use crate::systems::case::Case;
        use crate::systems::rigid_body::RigidBody;
        let typed = SystemSpec {
            hamiltonian: "x^2/8 + y^2/3 + z^2/2".into(),
            casimir: "(x^2 + y^2 + z^2)/2".into(),
            phi: "c".into(),
            parameters: vec![],
        }
        .compile(1.0)
        .expect("compiles");
        let body = RigidBody::new([4.0, 1.5, 1.0], Case::I, 1.0).expect("a body");
        let x: [FieldLanes; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|l| ((l * 7 + i * 3) % 11) as f64 / 5.5 - 1.0 + 0.013 * l as f64)
        });
        let mut out = [[0.0; FIELD_LANES]; 3];
        typed.eval_block(&x, &mut BlockScratch::default(), &mut out);
        for l in 0..FIELD_LANES {
            let p = [x[0][l], x[1][l], x[2][l]];
            let want = body.eval(&p).map(f64::to_bits);
            assert_eq!(typed.eval(&p).map(f64::to_bits), want, "at {p:?}");
            assert_eq!(
                [out[0][l], out[1][l], out[2][l]].map(f64::to_bits),
                want,
                "lane {l}"
            );
        }
    }

    #[test]
    fn every_preset_s_block_field_is_its_scalar_field() {
        for p in PRESETS {
            // 0: no torque; 1: the paper's gain (its own path where the
            // forms are scalings); 0.37: any other.
            for gain in [0.0, 1.0, 0.37] {
                check(&p.spec().compile(gain).expect("compiles"), p.key);
            }
        }
        // Scalings with `K ≠ ½|x|²`: the path that multiplies `∇K` out.
        let spec = SystemSpec {
            hamiltonian: "x^2/8 + y^2/3 + z^2/2".into(),
            casimir: "(2*x^2 + y^2 + 3*z^2)/2".into(),
            phi: "c".into(),
            parameters: vec![],
        };
        for gain in [1.0, 0.37] {
            check(&spec.compile(gain).expect("compiles"), "scalings");
        }
        // Functions in H, K and φ: the block machine on all three.
        let spec = SystemSpec {
            hamiltonian: "x^2/8 + sin(y)^2/3 + abs(z)^3/2 + exp(-x*z)".into(),
            casimir: "sqrt(1 + x^2 + y^2 + z^2) + tanh(x*y)".into(),
            phi: "c^2/2 + ln(1 + c^2)".into(),
            parameters: vec![],
        };
        check(&spec.compile(0.7).expect("compiles"), "functions");
    }
}
