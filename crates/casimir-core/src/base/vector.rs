//! Small fixed-size vector helpers on `[f64; N]`.
//!
//! The general theory of the paper lives on ℝⁿ, so states are plain arrays whose
//! length is a const generic. These helpers keep the integrators readable without
//! pulling in a linear-algebra crate; they compile to straight-line loops.

/// A point of ℝⁿ (or a tangent vector there).
pub type Vector<const N: usize> = [f64; N];

/// Euclidean inner product `a · b`.
#[must_use]
#[inline]
pub fn dot<const N: usize>(a: &Vector<N>, b: &Vector<N>) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// Squared Euclidean norm `‖a‖²`.
#[must_use]
#[inline]
pub fn norm_squared<const N: usize>(a: &Vector<N>) -> f64 {
    dot(a, a)
}

/// Euclidean norm `‖a‖`.
#[must_use]
#[inline]
pub fn norm<const N: usize>(a: &Vector<N>) -> f64 {
    norm_squared(a).sqrt()
}

/// `a + s·b`.
#[must_use]
#[inline]
pub fn add_scaled<const N: usize>(a: &Vector<N>, s: f64, b: &Vector<N>) -> Vector<N> {
    std::array::from_fn(|i| a[i] + s * b[i])
}

/// `a − b`.
#[must_use]
#[inline]
pub fn sub<const N: usize>(a: &Vector<N>, b: &Vector<N>) -> Vector<N> {
    std::array::from_fn(|i| a[i] - b[i])
}

/// `s·a`.
#[must_use]
#[inline]
pub fn scale<const N: usize>(s: f64, a: &Vector<N>) -> Vector<N> {
    std::array::from_fn(|i| s * a[i])
}

/// Whether every component is finite.
#[must_use]
#[inline]
pub fn is_finite<const N: usize>(a: &Vector<N>) -> bool {
    a.iter().all(|v| v.is_finite())
}

/// `‖a ∧ b‖² = ‖a‖²‖b‖² − (a·b)²`, summed as squares of the 2×2 minors
/// (Lagrange's identity) so that it is never negative in floating point.
#[must_use]
pub fn wedge_norm_squared<const N: usize>(a: &Vector<N>, b: &Vector<N>) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        for j in (i + 1)..N {
            let minor = a[i] * b[j] - a[j] * b[i];
            sum += minor * minor;
        }
    }
    sum
}

/// Cross product in ℝ³.
#[must_use]
#[inline]
pub fn cross(a: &Vector<3>, b: &Vector<3>) -> Vector<3> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
