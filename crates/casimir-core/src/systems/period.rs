//! The period of the free rigid body from the complete elliptic integral.
//!
//! For moments `a < b < c`, energy `h` and `M² = |x|² = 2C₀`, Euler's equations
//! are solved by Jacobi elliptic functions (Landau & Lifshitz, *Mechanics* §37),
//! and `x(t)` has period `T = 4K(k)·√(abc) / √Δ` with
//!
//! ```text
//! M² < 2hb (around the minor axis a):  Δ = (b − a)(2hc − M²),  k² = (c − b)(M² − 2ha) / Δ
//! M² > 2hb (around the major axis c):  Δ = (c − b)(M² − 2ha),  k² = (b − a)(2hc − M²) / Δ
//! ```
//!
//! `K(k) = π / (2·AGM(1, √(1 − k²)))` by the arithmetic–geometric mean.

use crate::base::vector::{Vector, norm_squared};

/// The complete elliptic integral of the first kind `K(k)`, for `0 ≤ k² < 1`
/// (`∞` from `k² = 1` on). [`crate::systems::exact`] uses it too.
#[must_use]
pub fn elliptic_k(k2: f64) -> f64 {
    if k2 >= 1.0 {
        return f64::INFINITY;
    }
    let (mut a, mut g) = (1.0_f64, (1.0 - k2).sqrt());
    for _ in 0..64 {
        if (a - g).abs() <= f64::EPSILON * a {
            break;
        }
        let next = 0.5 * (a + g);
        g = (a * g).sqrt();
        a = next;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// The period of `x(t)` for the free body with these inertias through `x0`.
/// `None` on the separatrix, at an equilibrium, or for equal inertias.
#[must_use]
pub fn free_body_period(inertia: [f64; 3], x0: &Vector<3>) -> Option<f64> {
    let mut moments = inertia;
    moments.sort_by(f64::total_cmp);
    let [a, b, c] = moments;
    if !(a < b && b < c) {
        return None;
    }
    let h = 0.5 * (0..3).map(|i| x0[i] * x0[i] / inertia[i]).sum::<f64>();
    let m2 = norm_squared(x0);
    let (delta, k2) = if m2 < 2.0 * h * b {
        let delta = (b - a) * (2.0 * h * c - m2);
        (delta, (c - b) * (m2 - 2.0 * h * a) / delta)
    } else if m2 > 2.0 * h * b {
        let delta = (c - b) * (m2 - 2.0 * h * a);
        (delta, (b - a) * (2.0 * h * c - m2) / delta)
    } else {
        return None;
    };
    if !(delta > 0.0 && k2 > 0.0 && k2 < 1.0) {
        return None;
    }
    Some(4.0 * elliptic_k(k2) * (a * b * c).sqrt() / delta.sqrt())
}
