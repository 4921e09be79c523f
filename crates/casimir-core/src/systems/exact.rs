//! The free rigid body solved exactly with Jacobi's elliptic functions.
//!
//! Without torque, `ẋ = x × ω` keeps `H = ½Σxᵢ²/Iᵢ` and `|x|² = 2C₀`, and `x`
//! moves on their intersection. Name the axes by moment: `r` is the axis the
//! motion circulates about (the minor axis when `C₀ < I₂h`, the major one when
//! `C₀ > I₂h`), `q` the middle axis and `p` the remaining one. Then
//!
//! ```text
//! x_p = A_p cn(u, m),  x_q = A_q sn(u, m),  x_r = A_r dn(u, m),  u = u₀ + λt,
//! A_p² = (2C₀/I_r − 2h)/(1/I_r − 1/I_p),  A_q² = (2C₀/I_r − 2h)/(1/I_r − 1/I_q),
//! A_r² = 2C₀ − A_p²,  λ = c_q A_r A_p / A_q,  m = −c_r A_q² / (c_q A_r²),
//! ```
//!
//! where `ẋᵢ = cᵢ xⱼ xₖ` (`c₁ = 1/I₃ − 1/I₂` and cyclically), the sign of `A_r`
//! is that of `x_r(0)`, and `u₀ = F(φ₀, m)` with `φ₀ = atan2(x_q/A_q, x_p/A_p)`.
//! On the separatrix (`m = 1`) `sn = tanh`, `cn = dn = sech`. The period of `x`
//! is `4K(m)/|λ|`.
//!
//! The special functions are evaluated in f64 by stable methods: `sn, cn, dn`
//! by the descending Landen (AGM) transformation, `K` by the AGM, and the
//! incomplete integral `F(φ, m) = sin φ · R_F(cos²φ, 1 − m sin²φ, 1)` by
//! Carlson's duplication algorithm, so `H` and `C₀` hold to round-off by
//! construction at any `t`.

use crate::base::error::ParameterError;
use crate::base::vector::{Vector, norm_squared};
pub use crate::systems::period::elliptic_k;

/// Carlson's symmetric integral `R_F(x, y, z)` (duplication, DLMF 19.36.1).
#[must_use]
pub fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    let (mut x, mut y, mut z) = (x, y, z);
    for _ in 0..100 {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lambda = sx * sy + sy * sz + sz * sx;
        x = 0.25 * (x + lambda);
        y = 0.25 * (y + lambda);
        z = 0.25 * (z + lambda);
        let mu = (x + y + z) / 3.0;
        let (dx, dy, dz) = (1.0 - x / mu, 1.0 - y / mu, 1.0 - z / mu);
        if dx.abs().max(dy.abs()).max(dz.abs()) < 1e-4 {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0)
                / mu.sqrt();
        }
    }
    f64::NAN
}

/// The incomplete elliptic integral of the first kind `F(φ, m)` for any real `φ`
/// (`F(φ + nπ) = F(φ) + 2nK`).
#[must_use]
pub fn elliptic_f(phi: f64, m: f64) -> f64 {
    let n = (phi / std::f64::consts::PI).round();
    let r = phi - n * std::f64::consts::PI;
    let s = r.sin();
    let c = r.cos();
    let reduced = s * carlson_rf(c * c, 1.0 - m * s * s, 1.0);
    if n == 0.0 {
        reduced
    } else {
        reduced + 2.0 * n * elliptic_k(m)
    }
}

/// Jacobi's `(sn, cn, dn)(u | m)` for `0 ≤ m ≤ 1`, by the descending Landen
/// transformation (the AGM scheme of Numerical Recipes' `sncndn`).
#[must_use]
pub fn jacobi_sn_cn_dn(u: f64, m: f64) -> (f64, f64, f64) {
    let mc = 1.0 - m;
    if mc <= 0.0 {
        let c = 1.0 / u.cosh();
        return (u.tanh(), c, c);
    }
    if m <= 0.0 {
        return (u.sin(), u.cos(), 1.0);
    }
    // Reduce u modulo the real period 4K, so sin/cos of a large argument do
    // not lose digits.
    let k = elliptic_k(m);
    let u = u - 4.0 * k * (u / (4.0 * k)).round();
    let mut em = [0.0_f64; 16];
    let mut en = [0.0_f64; 16];
    let (mut a, mut emc) = (1.0_f64, mc);
    let mut c = 1.0;
    let mut levels = 0;
    for i in 0..16 {
        levels = i + 1;
        em[i] = a;
        emc = emc.sqrt();
        en[i] = emc;
        c = 0.5 * (a + emc);
        if (a - emc).abs() <= 1e-9 * a {
            break;
        }
        emc *= a;
        a = c;
    }
    let v = u * c;
    let (mut sn, mut cn) = v.sin_cos();
    let mut dn = 1.0;
    if sn != 0.0 {
        let mut a = cn / sn;
        c *= a;
        for i in (0..levels).rev() {
            let b = em[i];
            a *= c;
            c *= dn;
            dn = (en[i] + a) / (b + a);
            a = c / b;
        }
        let a = 1.0 / (c * c + 1.0).sqrt();
        sn = if sn >= 0.0 { a } else { -a };
        cn = c * sn;
    }
    (sn, cn, dn)
}

/// The exact motion of the free rigid body from one initial state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeBody {
    /// `(p, q, r)`: the cn, sn and dn axes.
    axes: [usize; 3],
    /// `(A_p, A_q, A_r)`.
    amplitude: [f64; 3],
    lambda: f64,
    m: f64,
    u0: f64,
    /// Set when `x₀` is an equilibrium (on an axis, or at rest).
    fixed: Option<Vector<3>>,
}

impl FreeBody {
    /// The solution through `x0` for a body with distinct inertias.
    ///
    /// # Errors
    /// Inertias that are not positive and finite, two equal inertias, or a
    /// non-finite state.
    pub fn new(inertia: [f64; 3], x0: &Vector<3>) -> Result<Self, ParameterError> {
        for (i, &v) in inertia.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParameterError::Inertia {
                    index: i + 1,
                    value: v,
                });
            }
        }
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(ParameterError::State(x0.to_vec()));
        }
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| inertia[a].total_cmp(&inertia[b]));
        let [minor, middle, major] = order;
        if inertia[minor] == inertia[middle] || inertia[middle] == inertia[major] {
            return Err(ParameterError::Inertia {
                index: middle + 1,
                value: inertia[middle],
            });
        }
        let inv = inertia.map(|i| 1.0 / i);
        let c = [inv[2] - inv[1], inv[0] - inv[2], inv[1] - inv[0]];
        let m2 = norm_squared(x0);
        let h2 = x0[0] * x0[0] * inv[0] + x0[1] * x0[1] * inv[1] + x0[2] * x0[2] * inv[2];
        let fixed = Self {
            axes: order,
            amplitude: [0.0; 3],
            lambda: 0.0,
            m: 0.0,
            u0: 0.0,
            fixed: Some(*x0),
        };
        // An equilibrium: at rest, or on one axis.
        if x0.iter().filter(|v| **v != 0.0).count() <= 1 {
            return Ok(fixed);
        }
        // C₀ < I₂h: circulates about the minor axis; else about the major one.
        let (p, q, r) = if m2 < h2 * inertia[middle] {
            (major, middle, minor)
        } else {
            (minor, middle, major)
        };
        let excess = m2 * inv[r] - h2;
        let ap = (excess / (inv[r] - inv[p])).max(0.0).sqrt();
        let aq = (excess / (inv[r] - inv[q])).max(0.0).sqrt();
        let ar = (m2 - ap * ap).max(0.0).sqrt().copysign(x0[r]);
        if aq == 0.0 || ap == 0.0 {
            return Ok(fixed);
        }
        let lambda = c[q] * ar * ap / aq;
        let m = (-c[r] * aq * aq / (c[q] * ar * ar)).clamp(0.0, 1.0);
        let phi0 = (x0[q] / aq)
            .clamp(-1.0, 1.0)
            .atan2((x0[p] / ap).clamp(-1.0, 1.0));
        Ok(Self {
            axes: [p, q, r],
            amplitude: [ap, aq, ar],
            lambda,
            m,
            u0: elliptic_f(phi0, m),
            fixed: None,
        })
    }

    /// The state at time `t`.
    #[must_use]
    pub fn at(&self, t: f64) -> Vector<3> {
        if let Some(x) = self.fixed {
            return x;
        }
        let (sn, cn, dn) = jacobi_sn_cn_dn(self.u0 + self.lambda * t, self.m);
        let [p, q, r] = self.axes;
        let mut x = [0.0; 3];
        x[p] = self.amplitude[0] * cn;
        x[q] = self.amplitude[1] * sn;
        x[r] = self.amplitude[2] * dn;
        x
    }

    /// The parameter `m = k²` of the elliptic functions (1 on the separatrix).
    #[must_use]
    pub fn parameter(&self) -> f64 {
        self.m
    }

    /// The period of `x(t)`, `4K(m)/|λ|` (infinite on the separatrix and at
    /// an equilibrium).
    #[must_use]
    pub fn period(&self) -> f64 {
        if self.fixed.is_some() || self.lambda == 0.0 {
            return f64::INFINITY;
        }
        4.0 * elliptic_k(self.m) / self.lambda.abs()
    }

    /// The axis the motion circulates about (0-based), `None` at an equilibrium.
    #[must_use]
    pub fn circulation_axis(&self) -> Option<usize> {
        self.fixed.is_none().then_some(self.axes[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_values() {
        // K(0) = π/2, K(1/2) = 1.854074677301372 (DLMF 19.3 / tables).
        assert!((elliptic_k(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((elliptic_k(0.5) - 1.854_074_677_301_372).abs() < 1e-14);
        // F(π/2, m) = K(m).
        assert!((elliptic_f(std::f64::consts::FRAC_PI_2, 0.7) - elliptic_k(0.7)).abs() < 1e-14);
        // sn(K) = 1, cn(K) = 0, dn(K) = √(1 − m).
        let m = 0.3;
        let (sn, cn, dn) = jacobi_sn_cn_dn(elliptic_k(m), m);
        assert!(
            (sn - 1.0).abs() < 1e-14 && cn.abs() < 1e-8 && (dn - (1.0 - m).sqrt()).abs() < 1e-14
        );
        // sn(F(φ)) = sin φ for φ across several half-turns.
        for phi in [-4.0, -1.2, 0.3, 1.5, 2.9, 7.0] {
            let (sn, cn, _) = jacobi_sn_cn_dn(elliptic_f(phi, m), m);
            assert!((sn - f64::sin(phi)).abs() < 1e-13, "{phi}");
            assert!((cn - f64::cos(phi)).abs() < 1e-13, "{phi}");
        }
        // The identities sn² + cn² = 1, dn² + m sn² = 1 at large u.
        let (sn, cn, dn) = jacobi_sn_cn_dn(1234.5, 0.9);
        assert!((sn * sn + cn * cn - 1.0).abs() < 1e-14);
        assert!((dn * dn + 0.9 * sn * sn - 1.0).abs() < 1e-14);
    }
}
