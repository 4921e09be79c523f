//! The numbers the formula interpreter runs on ([`Jet`]): plain `f64`,
//! [`Dual`] (value and gradient) and [`Hyper`] (value, gradient, Hessian),
//! each propagating exact derivatives through the grammar's operations.

use super::*;

/// A number the interpreter can run on: a value and whatever derivatives it carries.
pub trait Jet: Copy {
    /// A constant.
    fn constant(c: f64) -> Self;
    /// The variable with index `i` at value `x`.
    fn variable(i: usize, x: f64) -> Self;
    /// The value.
    fn value(&self) -> f64;
    /// `a + b`.
    #[must_use]
    fn add(self, b: Self) -> Self;
    /// `a − b`.
    #[must_use]
    fn sub(self, b: Self) -> Self;
    /// `a · b`.
    #[must_use]
    fn mul(self, b: Self) -> Self;
    /// `a / b`.
    #[must_use]
    fn div(self, b: Self) -> Self;
    /// `−a`.
    #[must_use]
    fn neg(self) -> Self;
    /// `a · c` for a constant `c`.
    #[must_use]
    fn scale(self, c: f64) -> Self;
    /// `a / c` for a constant `c` with `inverse = 1/c`: the value divided,
    /// the derivatives scaled.
    #[must_use]
    fn div_const(self, c: f64, inverse: f64) -> Self;
    /// `f(a)` given `f(a), f'(a), f''(a)` (the chain rule).
    #[must_use]
    fn chain(self, f: (f64, f64, f64)) -> Self;
    /// `aⁿ`.
    #[must_use]
    fn powi(self, n: i32) -> Self {
        // a⁰ = 1 and a¹ = a, also at a = 0 (where n·a^(n−1) would be 0·∞).
        match n {
            0 => return Self::constant(1.0),
            1 => return self,
            _ => {}
        }
        let a = self.value();
        let n_f = f64::from(n);
        let f = (
            a.powi(n),
            n_f * a.powi(n - 1),
            n_f * (n_f - 1.0) * a.powi(n - 2),
        );
        self.chain(f)
    }
    /// `a^p` for a constant, non-integer `p`.
    #[must_use]
    fn powf(self, p: f64) -> Self {
        let a = self.value();
        self.chain((
            a.powf(p),
            p * a.powf(p - 1.0),
            p * (p - 1.0) * a.powf(p - 2.0),
        ))
    }
    /// `a^b = exp(b ln a)`.
    #[must_use]
    fn pow(self, b: Self) -> Self {
        let ln_a = self.chain(Func::Ln.with_derivatives(self.value()));
        let v = self.value().powf(b.value());
        b.mul(ln_a).chain((v, v, v))
    }
    /// `f(a)` for one of the grammar's functions.
    #[must_use]
    fn apply(self, f: Func) -> Self {
        self.chain(f.with_derivatives(self.value()))
    }
}

impl Jet for f64 {
    fn constant(c: f64) -> Self {
        c
    }
    fn variable(_: usize, x: f64) -> Self {
        x
    }
    fn value(&self) -> f64 {
        *self
    }
    fn add(self, b: Self) -> Self {
        self + b
    }
    fn sub(self, b: Self) -> Self {
        self - b
    }
    fn mul(self, b: Self) -> Self {
        self * b
    }
    fn div(self, b: Self) -> Self {
        self / b
    }
    fn neg(self) -> Self {
        -self
    }
    fn scale(self, c: f64) -> Self {
        self * c
    }
    fn div_const(self, c: f64, _: f64) -> Self {
        self / c
    }
    fn chain(self, f: (f64, f64, f64)) -> Self {
        f.0
    }
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    fn powf(self, p: f64) -> Self {
        f64::powf(self, p)
    }
    fn pow(self, b: Self) -> Self {
        f64::powf(self, b)
    }
    fn apply(self, f: Func) -> Self {
        f.value(self)
    }
}

/// A value with its gradient in ℝ³ (first-order forward mode).
///
/// Every operation works on all four lanes `(v, ∂₁, ∂₂, ∂₃)` at once and the
/// type is 32-byte aligned, so the interpreter's accumulator is stored and
/// loaded whole (a lane-by-lane store followed by a whole load stalls the
/// store-to-load forwarding of x86 cores, which cost 3× here).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Dual {
    /// The value.
    pub v: f64,
    /// The gradient.
    pub g: [f64; 3],
}

impl Dual {
    #[inline]
    fn lanes(self) -> [f64; 4] {
        [self.v, self.g[0], self.g[1], self.g[2]]
    }
    #[inline]
    fn from_lanes(l: [f64; 4]) -> Self {
        Self {
            v: l[0],
            g: [l[1], l[2], l[3]],
        }
    }
    #[inline]
    fn zip(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.lanes(), b.lanes());
        Self::from_lanes(std::array::from_fn(|i| f(a[i], b[i])))
    }
    #[inline]
    fn times(self, m: [f64; 4]) -> Self {
        let a = self.lanes();
        Self::from_lanes(std::array::from_fn(|i| a[i] * m[i]))
    }
}

impl Jet for Dual {
    fn constant(c: f64) -> Self {
        Self { v: c, g: [0.0; 3] }
    }
    fn variable(i: usize, x: f64) -> Self {
        // Built without an indexed store, which would go through memory.
        let g = [0, 1, 2].map(|j| if i == j { 1.0 } else { 0.0 });
        Self { v: x, g }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn add(self, b: Self) -> Self {
        self.zip(b, |a, b| a + b)
    }
    fn sub(self, b: Self) -> Self {
        self.zip(b, |a, b| a - b)
    }
    fn mul(self, b: Self) -> Self {
        // (a b)' = a' b + a b': lanes of a times b.v, plus a.v times lanes of b
        // (lane 0 corrected to the plain product).
        let (a, bl) = (self.lanes(), b.lanes());
        let mut l: [f64; 4] = std::array::from_fn(|i| a[i] * b.v + self.v * bl[i]);
        l[0] = self.v * b.v;
        Self::from_lanes(l)
    }
    fn div(self, b: Self) -> Self {
        let v = self.v / b.v;
        let inv = 1.0 / b.v;
        let (a, bl) = (self.lanes(), b.lanes());
        let mut l: [f64; 4] = std::array::from_fn(|i| (a[i] - v * bl[i]) * inv);
        l[0] = v;
        Self::from_lanes(l)
    }
    fn neg(self) -> Self {
        self.times([-1.0; 4])
    }
    fn scale(self, c: f64) -> Self {
        self.times([c; 4])
    }
    fn div_const(self, c: f64, inverse: f64) -> Self {
        let mut d = self.times([inverse; 4]);
        d.v = self.v / c;
        d
    }
    fn chain(self, f: (f64, f64, f64)) -> Self {
        let mut d = self.times([f.1; 4]);
        d.v = f.0;
        d
    }
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Self::constant(1.0);
        }
        if n == 2 {
            let mut d = self.times([2.0 * self.v; 4]);
            d.v = self.v * self.v;
            return d;
        }
        let p = self.v.powi(n - 1);
        let mut d = self.times([f64::from(n) * p; 4]);
        d.v = p * self.v;
        d
    }
}

/// A value with its gradient and Hessian in ℝ³ (second-order forward mode).
pub type Hyper = HyperOf<3>;

/// A value with its gradient and Hessian in `N` variables (second-order
/// forward mode): [`Hyper`] on ℝ³, and the Newton steps and stability tests
/// of the systems on ℝⁿ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HyperOf<const N: usize> {
    /// The value.
    pub v: f64,
    /// The gradient.
    pub g: [f64; N],
    /// The Hessian (symmetric).
    pub h: [[f64; N]; N],
}

impl<const N: usize> Jet for HyperOf<N> {
    fn constant(c: f64) -> Self {
        Self {
            v: c,
            g: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
    fn variable(i: usize, x: f64) -> Self {
        let mut g = [0.0; N];
        if let Some(slot) = g.get_mut(i) {
            *slot = 1.0;
        }
        Self {
            v: x,
            g,
            h: [[0.0; N]; N],
        }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn add(self, b: Self) -> Self {
        Self {
            v: self.v + b.v,
            g: std::array::from_fn(|i| self.g[i] + b.g[i]),
            h: std::array::from_fn(|i| std::array::from_fn(|j| self.h[i][j] + b.h[i][j])),
        }
    }
    fn sub(self, b: Self) -> Self {
        self.add(b.neg())
    }
    fn mul(self, b: Self) -> Self {
        Self {
            v: self.v * b.v,
            g: std::array::from_fn(|i| self.g[i] * b.v + self.v * b.g[i]),
            h: std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    self.h[i][j] * b.v
                        + self.v * b.h[i][j]
                        + self.g[i] * b.g[j]
                        + self.g[j] * b.g[i]
                })
            }),
        }
    }
    fn div(self, b: Self) -> Self {
        let r = b.chain((1.0 / b.v, -1.0 / (b.v * b.v), 2.0 / (b.v * b.v * b.v)));
        let mut q = self.mul(r);
        q.v = self.v / b.v;
        q
    }
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
    fn scale(self, c: f64) -> Self {
        Self {
            v: self.v * c,
            g: self.g.map(|g| g * c),
            h: self.h.map(|row| row.map(|h| h * c)),
        }
    }
    fn div_const(self, c: f64, inverse: f64) -> Self {
        let mut q = self.scale(inverse);
        q.v = self.v / c;
        q
    }
    fn chain(self, f: (f64, f64, f64)) -> Self {
        Self {
            v: f.0,
            g: self.g.map(|g| g * f.1),
            h: std::array::from_fn(|i| {
                std::array::from_fn(|j| f.1 * self.h[i][j] + f.2 * self.g[i] * self.g[j])
            }),
        }
    }
}

/// A value with its gradient in `N` variables (first-order forward mode),
/// for the formulas of the systems on ℝⁿ. Plainer than [`Dual`], which is
/// laid out for the ℝ³ field's hot path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualOf<const N: usize> {
    /// The value.
    pub v: f64,
    /// The gradient.
    pub g: [f64; N],
}

impl<const N: usize> Jet for DualOf<N> {
    fn constant(c: f64) -> Self {
        Self { v: c, g: [0.0; N] }
    }
    fn variable(i: usize, x: f64) -> Self {
        Self {
            v: x,
            g: std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }),
        }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn add(self, b: Self) -> Self {
        Self {
            v: self.v + b.v,
            g: std::array::from_fn(|i| self.g[i] + b.g[i]),
        }
    }
    fn sub(self, b: Self) -> Self {
        Self {
            v: self.v - b.v,
            g: std::array::from_fn(|i| self.g[i] - b.g[i]),
        }
    }
    fn mul(self, b: Self) -> Self {
        Self {
            v: self.v * b.v,
            g: std::array::from_fn(|i| self.g[i] * b.v + self.v * b.g[i]),
        }
    }
    fn div(self, b: Self) -> Self {
        let v = self.v / b.v;
        let inv = 1.0 / b.v;
        Self {
            v,
            g: std::array::from_fn(|i| (self.g[i] - v * b.g[i]) * inv),
        }
    }
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
    fn scale(self, c: f64) -> Self {
        Self {
            v: self.v * c,
            g: self.g.map(|g| g * c),
        }
    }
    fn div_const(self, c: f64, inverse: f64) -> Self {
        Self {
            v: self.v / c,
            g: self.g.map(|g| g * inverse),
        }
    }
    fn chain(self, f: (f64, f64, f64)) -> Self {
        Self {
            v: f.0,
            g: self.g.map(|g| g * f.1),
        }
    }
}
