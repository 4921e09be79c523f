//! A system on ℝⁿ's field over a block of [`LANES`] points at once, for the
//! paths that integrate many starts together
//! ([`crate::ensembles::rn_ensemble`]).
//!
//! The scalar field ([`PoissonSystem::field`]) runs every formula on
//! nine-component dual numbers and builds the projector `P` from vectors on
//! the heap at each point. Here `∇H`, `∇C` and every kept `∇Kⱼ` come from
//! their quadratic form where they have one
//! ([`QuadraticN`], kept by the system: the heavy top's and so(4)'s all
//! do) and otherwise from the block stack machine
//! ([`Formula::gradient_block`], `n` gradient rows), the
//! formulas of `Π` from the same machine with no gradient rows (constant
//! entries cost nothing, `±xᵥ` entries a product), and `Π∇H − k‖∇H‖²P∇C` is put together lane by lane
//! with the scalar field's modified Gram–Schmidt, in its order. A vector the
//! scalar code leaves out of the basis (zero, not finite, or in the span
//! already) is a zero row in that lane, which subtracts nothing. The result
//! is the scalar field to rounding (the powers `xᵏ`, `k ≥ 3`, round once
//! differently: a test holds every preset to 1e-14).

use super::{Entry, PoissonSystem};
use crate::base::expr::{BlockScratch, Formula, LANES, Lanes, Op, QuadraticN};

const ZERO: Lanes = [0.0; LANES];

/// The buffers a block of the field is computed in, kept between calls.
#[derive(Clone, Debug, Default)]
pub struct FieldScratch {
    stack: BlockScratch,
    /// `∇H`, `∇C`, then each `∇Kⱼ`: `(2 + m)·n` rows.
    gradients: Vec<Lanes>,
    /// The orthonormal basis, `(1 + m)·n` rows (zero rows where a lane has
    /// fewer vectors).
    basis: Vec<Lanes>,
    remainder: Vec<Lanes>,
}

/// `Σᵢ a[i]·b[i]` lane by lane, summed in order (as `linalg::dot`).
#[inline(always)]
fn dot(a: &[Lanes], b: &[Lanes]) -> Lanes {
    let mut s = [-0.0; LANES];
    for (p, q) in a.iter().zip(b) {
        for l in 0..LANES {
            s[l] += p[l] * q[l];
        }
    }
    s
}

/// `r −= (q·r) q` lane by lane.
#[inline(always)]
fn subtract_along(q: &[Lanes], r: &mut [Lanes]) {
    let along = dot(q, r);
    for (ri, qi) in r.iter_mut().zip(q) {
        for l in 0..LANES {
            ri[l] -= along[l] * qi[l];
        }
    }
}

/// `(v, c)` where the formula is the variable `v` times `c` (`xᵥ`, `−xᵥ`,
/// `c·xᵥ` as compiled), whose value `xᵥ·c` rounds as the machine's (a
/// negation and a product by ±1 are exact).
#[inline(always)]
fn scaled_variable(f: &Formula) -> Option<(usize, f64)> {
    match *f.tape() {
        [Op::Var(v)] => Some((usize::from(v), 1.0)),
        [Op::Var(v), Op::Neg] => Some((usize::from(v), -1.0)),
        [Op::Var(v), Op::Scale(c)] => Some((usize::from(v), c)),
        _ => None,
    }
}

/// One nonzero entry `Π[i][j]` of the block field's plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Term {
    /// A constant `c`.
    Constant { i: usize, j: usize, c: f64 },
    /// `c·x_v` (a negation or a product by 1 exact).
    Scaled {
        i: usize,
        j: usize,
        v: usize,
        c: f64,
    },
    /// Any other formula, on the block machine.
    Formula { i: usize, j: usize },
}

/// The plan of `Π` (`n × n` entries, row-major): its nonzero entries in
/// order, each with the cheapest way the block field can take it.
pub(super) fn plan(entries: &[Entry], n: usize) -> Vec<Term> {
    entries
        .iter()
        .enumerate()
        .filter_map(|(e, entry)| {
            let (i, j) = (e / n, e % n);
            match entry {
                Entry::Constant(c) if *c == 0.0 => None,
                Entry::Constant(c) => Some(Term::Constant { i, j, c: *c }),
                Entry::Formula(f) => Some(match scaled_variable(f) {
                    Some((v, c)) if v < n => Term::Scaled { i, j, v, c },
                    _ => Term::Formula { i, j },
                }),
            }
        })
        .collect()
}

impl PoissonSystem {
    /// `ẋ` at the [`LANES`] points of `x` (`x[i][l]` is coordinate `i` of
    /// point `l`, `n` rows) into `out` (`n` rows), each lane the scalar
    /// field at its point to rounding (module docs).
    #[inline(always)]
    pub fn field_block(&self, x: &[Lanes], scratch: &mut FieldScratch, out: &mut [Lanes]) {
        let n = self.dim();
        let m = self.keep.len();
        let FieldScratch {
            stack,
            gradients,
            basis,
            remainder,
        } = scratch;
        gradients.resize((2 + m) * n, ZERO);
        basis.resize((1 + m) * n, ZERO);
        remainder.resize(n, ZERO);
        let mut value = ZERO;
        let (gh, rest) = gradients.split_at_mut(n);
        let (gc, gk) = rest.split_at_mut(n);
        // A formula of degree ≤ 2 as the sum of its terms, any other on the
        // block machine.
        let mut gradient = |f: &Formula, q: Option<&QuadraticN>, rows: &mut [Lanes]| match q {
            Some(q) => q.gradient_block(x, &mut value, rows),
            None => f.gradient_block(x, stack, &mut value, rows),
        };
        let q = &self.quadratics;
        gradient(&self.h, q[0].as_ref(), gh);
        gradient(&self.c, q[1].as_ref(), gc);
        for (j, k) in self.keep.iter().enumerate() {
            gradient(k, q[2 + j].as_ref(), &mut gk[j * n..(j + 1) * n]);
        }
        // Π∇H, row by row in the order of j; a zero entry adds nothing.
        for row in out.iter_mut().take(n) {
            *row = [-0.0; LANES];
        }
        for term in &self.plan {
            match *term {
                Term::Constant { i, j, c } => {
                    let (row, g) = (&mut out[i], &gh[j]);
                    for l in 0..LANES {
                        row[l] += c * g[l];
                    }
                }
                Term::Scaled { i, j, v, c } => {
                    // `±xᵥ` or `c·xᵥ` (most of a Lie–Poisson Π): the value
                    // without the machine, rounded alike.
                    let (row, g, xv) = (&mut out[i], &gh[j], &x[v]);
                    for l in 0..LANES {
                        row[l] += (xv[l] * c) * g[l];
                    }
                }
                Term::Formula { i, j } => {
                    if let Entry::Formula(f) = &self.entries[i * n + j] {
                        f.gradient_block(x, stack, &mut value, &mut []);
                    }
                    let (row, g) = (&mut out[i], &gh[j]);
                    for l in 0..LANES {
                        row[l] += value[l] * g[l];
                    }
                }
            }
        }
        if self.gain == 0.0 {
            return;
        }
        // The basis of span{∇H, ∇Kⱼ} (modified Gram–Schmidt, twice).
        // `‖∇H‖²` is the first vector's `v·v`, summed in the same order as
        // the scalar code's second `dot(∇H, ∇H)`: computed once. So is the
        // first vector's remainder, which is the vector itself.
        let norm2 = dot(gh, gh);
        let mut count = 0;
        for v in std::iter::once(&*gh).chain(gk.chunks(n)) {
            let vv = if count == 0 { norm2 } else { dot(v, v) };
            let length = vv.map(f64::sqrt);
            let r = &mut remainder[..];
            r.copy_from_slice(v);
            for _ in 0..2 {
                for b in 0..count {
                    subtract_along(&basis[b * n..(b + 1) * n], r);
                }
            }
            let rest = if count == 0 {
                length
            } else {
                dot(r, r).map(f64::sqrt)
            };
            // One division a lane, then products the compiler vectorises
            // (not n divisions a lane); a vector left out is a zero row.
            let scale: Lanes = std::array::from_fn(|l| {
                let kept = length[l].is_finite() && length[l] > 0.0 && rest[l] > 1e-10 * length[l];
                if kept { 1.0 / rest[l] } else { 0.0 }
            });
            let q = &mut basis[count * n..(count + 1) * n];
            for (qi, ri) in q.iter_mut().zip(r.iter()) {
                for l in 0..LANES {
                    qi[l] = ri[l] * scale[l];
                }
            }
            count += 1;
        }
        // −‖∇H‖²·P∇C.
        remainder.copy_from_slice(gc);
        for b in 0..count {
            subtract_along(&basis[b * n..(b + 1) * n], remainder);
        }
        for (row, p) in out.iter_mut().zip(remainder.iter()) {
            for l in 0..LANES {
                row[l] += self.gain * (-norm2[l] * p[l]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::poisson::presets::POISSON_PRESETS;

    #[test]
    fn every_preset_s_block_field_is_its_scalar_field() {
        for p in &POISSON_PRESETS {
            for gain in [0.0, 1.0] {
                let system = p.spec().compile(gain).expect("compiles");
                let n = system.dim();
                let x: Vec<Lanes> = (0..n)
                    .map(|i| {
                        std::array::from_fn(|l| {
                            p.x0[i] + 0.3 * ((1.3 * l as f64 + 0.7 * i as f64).sin())
                        })
                    })
                    .collect();
                let mut out = vec![ZERO; n];
                let mut scratch = FieldScratch::default();
                system.field_block(&x, &mut scratch, &mut out);
                for l in 0..LANES {
                    let point: Vec<f64> = x.iter().map(|r| r[l]).collect();
                    let want = system.field(&point);
                    let scale = want.iter().fold(1.0_f64, |a, w| a.max(w.abs()));
                    for i in 0..n {
                        assert!(
                            (out[i][l] - want[i]).abs() <= 1e-14 * scale,
                            "{} (gain {gain}), lane {l}, component {i}: block {}, scalar {}",
                            p.key,
                            out[i][l],
                            want[i]
                        );
                    }
                }
            }
        }
    }
}
