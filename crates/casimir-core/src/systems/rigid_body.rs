//! The free rigid body with the paper's dissipation (§4).
//!
//! `x` is the body angular momentum, `H = ½Σxᵢ²/Iᵢ`, `Π₋v = x × v`, and every
//! Casimir is `C = φ(C₀)`, `C₀ = ½|x|²` ([`Case`]). With `ω = ∇H = I⁻¹x`,
//!
//! ```text
//! ẋ = x × ω + k·φ′(C₀)·ω × (ω × x)       (Euler's equations + torque u = k·G∇C)
//! ```
//!
//! [`RigidBody`] evaluates that directly (the fast path) and also implements
//! [`HamiltonPoisson`], so [`crate::Dissipated`] gives the same field through the
//! general machinery; a test checks that they agree and that the torque equals the
//! paper's written components `u⁰` and `u²`.
//!
//! Axes are classified by the size of their moment (minor = smallest), so a body
//! whose inertias are not in the paper's order `I₁ > I₂ > I₃` is still simulated
//! and analysed correctly; [`InertiaOrder`] says when the paper's statements apply.

use crate::base::error::ParameterError;
use crate::base::vector::{Vector, cross, dot, norm_squared};
use crate::dissipation::subject::Subject;
use crate::dissipation::system::{
    HamiltonPoisson, PaperParts, VectorField, dissipation_matrix_apply,
};
use crate::systems::case::{AxisKind, Case};

/// How the moments of inertia compare with the paper's assumption `I₁ > I₂ > I₃`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InertiaOrder {
    /// `I₁ > I₂ > I₃`, as the paper assumes.
    Paper,
    /// Distinct but in another order: simulated, but the paper's statements are
    /// about the axes relabelled by size.
    Unordered,
    /// Two or three moments equal: `H` is a function of `C₀` on a plane or on all
    /// of ℝ³, and whole circles (or everything) are equilibria.
    Degenerate,
}

impl InertiaOrder {
    /// A one-line warning for display, or `None` for the paper's order.
    #[must_use]
    pub fn warning(&self) -> Option<&'static str> {
        match self {
            Self::Paper => None,
            Self::Unordered => Some(
                "inertias are not in the paper's order I1 > I2 > I3: its stability statements assume that order (axes are classified by size here)",
            ),
            Self::Degenerate => Some(
                "equal inertias are degenerate: H is a function of C0 on a plane (or everywhere), so whole circles of states are equilibria",
            ),
        }
    }
}

/// The first inertia that is not positive, in the words every front door
/// uses (`I2 = -1 must be positive`); NaN is not positive either.
///
/// # Errors
/// That message.
pub fn check_positive_inertia(inertia: &[f64; 3]) -> Result<(), String> {
    match inertia.iter().position(|&v| v.is_nan() || v <= 0.0) {
        Some(i) => Err(format!("I{} = {} must be positive", i + 1, inertia[i])),
        None => Ok(()),
    }
}

/// Whether a solid body (a box of positive extent) has these principal
/// moments: each is less than the sum of the other two (the triangle
/// inequality of a mass distribution, strict for a body with volume). Other
/// positive inertias still define a valid Euler system, but no such body.
#[must_use]
pub fn inertias_are_physical(inertia: [f64; 3]) -> bool {
    let [a, b, c] = inertia;
    a < b + c && b < a + c && c < a + b
}

/// The rigid body with one dissipation case and gain.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RigidBody {
    inertia: [f64; 3],
    inverse: [f64; 3],
    case: Case,
    gain: f64,
    /// `k·a`, `k·b` with `φ′(C₀) = a + b·C₀` (0 for the free body), computed once
    /// so the right-hand side does no branching or sorting.
    torque_coefficients: (f64, f64),
}

/// The limit the paper predicts for a trajectory (Corollary 3.5 and §4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Prediction {
    /// The trajectory tends to this equilibrium on the axis of that kind.
    Equilibrium {
        /// The limit point.
        point: Vector<3>,
        /// Which axis it lies on.
        axis: AxisKind,
    },
    /// It tends to one end of this axis (`±magnitude`), but which end is only
    /// decided once `C₀` has crossed the separatrix level `I₂h`.
    EitherEnd {
        /// The axis.
        axis: AxisKind,
        /// `|x|` at the limit.
        magnitude: f64,
        /// The axis index (0, 1, 2) of that axis.
        index: usize,
    },
    /// `C₀` tends to the critical sphere `C₀ = c` of `C_* = {∇C = 0}` where the
    /// torque vanishes: the motion tends to a free-body orbit, not a point.
    CriticalSphere {
        /// The value of `C₀` on the sphere.
        c0: f64,
    },
    /// No dissipation: the motion is periodic and keeps its distance.
    NoDissipation,
    /// Equal inertias: every state on the relevant circle is an equilibrium.
    Degenerate,
    /// `x = 0`, the rest state.
    AtRest,
    /// A custom system ([`crate::systems::custom`]): the paper's §4 predictions are for
    /// the rigid body; see [`crate::systems::custom::CustomSystem::equilibria`] instead.
    NotRigidBody,
}

impl Prediction {
    /// The limit point, where the prediction is a single point.
    #[must_use]
    pub fn point(&self) -> Option<Vector<3>> {
        match self {
            Self::Equilibrium { point, .. } => Some(*point),
            Self::AtRest => Some([0.0; 3]),
            _ => None,
        }
    }

    /// A short description for display.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::Equilibrium { point, axis } => format!(
                "({:.6}, {:.6}, {:.6}) on the {} axis",
                point[0],
                point[1],
                point[2],
                axis_name(*axis)
            ),
            Self::EitherEnd {
                axis, magnitude, ..
            } => format!(
                "±{magnitude:.6} on the {} axis (the end is decided when C₀ crosses the separatrix)",
                axis_name(*axis)
            ),
            Self::CriticalSphere { c0 } => {
                format!("the critical sphere C₀ = {c0:.6} where ∇C = 0 (a free-body orbit)")
            }
            Self::NoDissipation => "none: the free body moves periodically".to_owned(),
            Self::NotRigidBody => {
                "none from §4 (a custom system): see its equilibria and their stability".to_owned()
            }
            Self::Degenerate => "none: equal inertias make circles of equilibria".to_owned(),
            Self::AtRest => "the rest state x = 0".to_owned(),
        }
    }
}

fn axis_name(axis: AxisKind) -> &'static str {
    match axis {
        AxisKind::Minor => "minor",
        AxisKind::Middle => "middle",
        AxisKind::Major => "major",
    }
}

/// An equilibrium of the free body on an energy level: `±√(2Iᵢh) eᵢ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisEquilibrium {
    /// The point.
    pub point: Vector<3>,
    /// Its axis kind (minor and major stable, middle unstable).
    pub axis: AxisKind,
}

impl RigidBody {
    /// Builds a rigid body, validating every parameter.
    ///
    /// # Errors
    /// A non-positive or non-finite inertia, a non-positive or non-finite gain, or a
    /// non-finite `M₀`.
    pub fn new(inertia: [f64; 3], case: Case, gain: f64) -> Result<Self, ParameterError> {
        for (i, &value) in inertia.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(ParameterError::Inertia {
                    index: i + 1,
                    value,
                });
            }
        }
        if !(gain.is_finite() && gain > 0.0) {
            return Err(ParameterError::Gain(gain));
        }
        if let Some(m0) = case.m0() {
            if !m0.is_finite() {
                return Err(ParameterError::M0(m0));
            }
            if !(m0 * m0).is_finite() {
                return Err(ParameterError::M0Range(m0));
            }
        }
        if let Some(index) = inertia.iter().position(|&i| !(1.0 / i).is_finite()) {
            return Err(ParameterError::InertiaRange {
                index: index + 1,
                value: inertia[index],
            });
        }
        Ok(Self::from_valid(inertia, case, gain))
    }

    /// The paper's body (§4): `I = (4, 1.5, 1)`, Case I, `k = 1`. Needs no
    /// validation, so it cannot fail.
    #[must_use]
    pub fn paper() -> Self {
        Self::from_valid(crate::base::paper::PAPER_INERTIA, Case::I, 1.0)
    }

    fn from_valid(inertia: [f64; 3], case: Case, gain: f64) -> Self {
        let major = inertia.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (a, b) = case.phi_prime_coefficients(major);
        let k = if case.is_dissipative() { gain } else { 0.0 };
        Self {
            inertia,
            inverse: inertia.map(|i| 1.0 / i),
            case,
            gain,
            torque_coefficients: (k * a, k * b),
        }
    }

    /// The moments of inertia `(I₁, I₂, I₃)`.
    #[must_use]
    pub fn inertia(&self) -> [f64; 3] {
        self.inertia
    }

    /// The dissipation case.
    #[must_use]
    pub fn case(&self) -> Case {
        self.case
    }

    /// The dissipation gain `k`.
    #[must_use]
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The effective gain: `k`, or 0 for [`Case::Free`].
    #[must_use]
    pub fn effective_gain(&self) -> f64 {
        if self.case.is_dissipative() {
            self.gain
        } else {
            0.0
        }
    }

    /// How the inertias compare with the paper's order.
    #[must_use]
    pub fn inertia_order(&self) -> InertiaOrder {
        let [a, b, c] = self.inertia;
        if a == b || b == c || a == c {
            InertiaOrder::Degenerate
        } else if a > b && b > c {
            InertiaOrder::Paper
        } else {
            InertiaOrder::Unordered
        }
    }

    /// Axis indices sorted by moment: `[minor, middle, major]`.
    #[must_use]
    pub fn axes_by_moment(&self) -> [usize; 3] {
        let mut idx = [0, 1, 2];
        idx.sort_by(|&p, &q| self.inertia[p].total_cmp(&self.inertia[q]));
        idx
    }

    /// The axis index of an axis kind.
    #[must_use]
    pub fn axis_index(&self, axis: AxisKind) -> usize {
        let [minor, middle, major] = self.axes_by_moment();
        match axis {
            AxisKind::Minor => minor,
            AxisKind::Middle => middle,
            AxisKind::Major => major,
        }
    }

    /// The largest moment (the paper's `I₁`), used by `C₃`.
    #[must_use]
    pub fn major_moment(&self) -> f64 {
        self.inertia[self.axis_index(AxisKind::Major)]
    }

    /// The angular velocity `ω = I⁻¹x = ∇H`.
    #[must_use]
    #[inline]
    pub fn angular_velocity(&self, x: &Vector<3>) -> Vector<3> {
        [
            x[0] * self.inverse[0],
            x[1] * self.inverse[1],
            x[2] * self.inverse[2],
        ]
    }

    /// The kinetic energy `H = ½Σxᵢ²/Iᵢ`.
    #[must_use]
    #[inline]
    pub fn energy(&self, x: &Vector<3>) -> f64 {
        0.5 * dot(x, &self.angular_velocity(x))
    }

    /// The standard Casimir `C₀ = ½|x|²`.
    #[must_use]
    #[inline]
    pub fn standard_casimir(x: &Vector<3>) -> f64 {
        0.5 * norm_squared(x)
    }

    /// The case's Casimir `C = φ(C₀)`.
    #[must_use]
    pub fn case_casimir(&self, x: &Vector<3>) -> f64 {
        self.case
            .phi(Self::standard_casimir(x), self.major_moment())
    }

    /// The applied torque `u = k·G∇C = k·φ′(C₀)·(ω(ω·x) − |ω|²x)`.
    #[must_use]
    #[inline]
    pub fn torque(&self, x: &Vector<3>) -> Vector<3> {
        let (ka, kb) = self.torque_coefficients;
        let omega = self.angular_velocity(x);
        let factor = ka + kb * Self::standard_casimir(x);
        dissipation_matrix_apply(&omega, x).map(|g| factor * g)
    }

    /// The paper's Lyapunov function `L = ψ(H, C) − ψ(H(x_h), C(x_h))` for this case,
    /// where `x_h` is the case's target equilibrium on the level `H = h_ref`
    /// (§4: Case I's `ψ`, the Remark's `ψ₁`, Case II's `ψ₂`, Case III's `L₃`; the
    /// free body uses Case I's function, which it conserves). Zero at `x_h`,
    /// positive near it on the level set, and non-increasing along solutions.
    #[must_use]
    pub fn lyapunov(&self, x: &Vector<3>, h_ref: f64) -> f64 {
        let target = self.case.target_axis().unwrap_or(AxisKind::Minor);
        let i_target = self.inertia[self.axis_index(target)];
        let c_ref = i_target * h_ref;
        self.psi(self.energy(x), Self::standard_casimir(x), c_ref) - self.psi(h_ref, c_ref, c_ref)
    }

    /// `ψ(H, C₀)` of the paper for this case (Case I's `ψ`, the Remark's `ψ₁`,
    /// Case II's `ψ₂`, Case III's `H + C₃`), written as a function of `H` and the
    /// standard Casimir; `c_ref = M₀²/2` at the target where the case has no
    /// parameter of its own.
    #[must_use]
    pub fn psi(&self, h: f64, c0: f64, c_ref: f64) -> f64 {
        let i_minor = self.inertia[self.axis_index(AxisKind::Minor)];
        let i_major = self.major_moment();
        match self.case {
            // ψ(H, C₀) = (C₀ − M₀²/2)² + C₀ − I₃H, M₀²/2 = I₃h.
            Case::Free | Case::I => (c0 - c_ref).powi(2) + c0 - i_minor * h,
            // ψ₁(H, C₁) = C₁ − I₃H.
            Case::IC1 { .. } => self.case.phi(c0, i_major) - i_minor * h,
            // ψ₂(H, C₂) = H + (C₂ + M₀²/2)² + C₂/I₁, M₀²/2 = I₁h.
            Case::II => {
                let c2 = -c0;
                h + (c2 + c_ref).powi(2) + c2 / i_major
            }
            // L₃ = H + C₃.
            Case::III { .. } => h + self.case.phi(c0, i_major),
        }
    }

    /// The six axis equilibria on the level `H = h`.
    #[must_use]
    pub fn equilibria(&self, h: f64) -> [AxisEquilibrium; 6] {
        let [minor, middle, major] = self.axes_by_moment();
        let kinds = [
            (minor, AxisKind::Minor),
            (middle, AxisKind::Middle),
            (major, AxisKind::Major),
        ];
        std::array::from_fn(|n| {
            let (index, axis) = kinds[n / 2];
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            let mut point = [0.0; 3];
            point[index] = sign * (2.0 * self.inertia[index] * h.max(0.0)).sqrt();
            AxisEquilibrium { point, axis }
        })
    }

    /// The limit predicted for the trajectory through `x` (Corollary 3.5, §4).
    ///
    /// On the level `H = h`, `C₀` ranges over `[I₃h, I₁h]` (minor to major axis)
    /// and moves monotonically: `dC₀/dt = k·φ′(C₀)·(x·Gx)` with `x·Gx ≤ 0`, so `C₀`
    /// decreases where `φ′ > 0` and increases where `φ′ < 0`, until it reaches an
    /// axis or a zero of `φ′` (the critical sphere of `C_*`). By LaSalle (Thm 3.4)
    /// the trajectory tends to the equilibria or `C_*` at that level.
    ///
    /// **Sign.** The plane `x₃ = 0` meets the level set where `C₀ ≥ I₂h` (the
    /// separatrix level). When `C₀ < I₂h` and `C₀` decreases (Cases I, I-C1),
    /// `C₀(t) < I₂h` for all later `t`, so the trajectory can never reach that
    /// plane: `x₃` keeps its sign and the limit is `(0, 0, sgn(x₃)·√(2I₃h))`.
    /// Symmetrically, the plane `x₁ = 0` lies where `C₀ ≤ I₂h`, so for `C₀ > I₂h`
    /// and increasing (Cases II, III) the limit is `(sgn(x₁)·√(2I₁h), 0, 0)`.
    /// A start on the other side of the separatrix crosses it first, and which end
    /// it reaches is decided only there ([`Prediction::EitherEnd`]).
    #[must_use]
    pub fn predicted_limit(&self, x: &Vector<3>) -> Prediction {
        if !self.case.is_dissipative() {
            return Prediction::NoDissipation;
        }
        if norm_squared(x) == 0.0 {
            return Prediction::AtRest;
        }
        if self.inertia_order() == InertiaOrder::Degenerate {
            return Prediction::Degenerate;
        }
        let h = self.energy(x);
        let c0 = Self::standard_casimir(x);
        let [minor, middle, major] = self.axes_by_moment();
        let (a, b) = self.case.phi_prime_coefficients(self.major_moment());
        let slope_here = a + b * c0;
        if slope_here == 0.0 {
            return Prediction::CriticalSphere { c0 };
        }
        // C₀ heads for the minor level (φ′ > 0) or the major level (φ′ < 0).
        let (axis, index, c_end) = if slope_here > 0.0 {
            (AxisKind::Minor, minor, self.inertia[minor] * h)
        } else {
            (AxisKind::Major, major, self.inertia[major] * h)
        };
        // A zero of the affine φ′ between here and the end stops it on C_*.
        if b != 0.0 {
            let c_star = -a / b;
            let (lo, hi) = if c_end < c0 { (c_end, c0) } else { (c0, c_end) };
            if c_star >= lo && c_star <= hi {
                return Prediction::CriticalSphere { c0: c_star };
            }
        }
        let magnitude = (2.0 * c_end).sqrt();
        let separatrix = self.inertia[middle] * h;
        let decided = match axis {
            AxisKind::Minor => c0 < separatrix,
            _ => c0 > separatrix,
        };
        if decided && x[index] != 0.0 {
            let mut point = [0.0; 3];
            point[index] = magnitude.copysign(x[index]);
            Prediction::Equilibrium { point, axis }
        } else {
            Prediction::EitherEnd {
                axis,
                magnitude,
                index,
            }
        }
    }

    /// The free-body separatrix level `C₀ = I₂h` on the level `H = h`.
    #[must_use]
    pub fn separatrix_casimir(&self, h: f64) -> f64 {
        self.inertia[self.axis_index(AxisKind::Middle)] * h
    }
}

impl VectorField<3> for RigidBody {
    /// `c + g·(c × ω)` with `c = x × ω` and `g = k·φ′(C₀)`: the torque
    /// `g·G∇C₀ = g·(ω(ω·x) − |ω|²x)` is `g·(c × ω)` (as the SIMD ensemble
    /// kernel writes it), two cross products where the dot products took
    /// more; the typed field's quadratic path is the same sum in the same
    /// order, so the rigid body typed rounds as this one.
    #[inline]
    fn eval(&self, x: &Vector<3>) -> Vector<3> {
        let (ka, kb) = self.torque_coefficients;
        let omega = self.angular_velocity(x);
        let free = cross(x, &omega);
        let turn = cross(&free, &omega);
        let g = ka + kb * Self::standard_casimir(x);
        [
            free[0] + g * turn[0],
            free[1] + g * turn[1],
            free[2] + g * turn[2],
        ]
    }

    fn exact_flow_from(
        &self,
        anchor: &Vector<3>,
        elapsed: f64,
        _x: &Vector<3>,
        h: f64,
    ) -> Option<Vector<3>> {
        if self.effective_gain() != 0.0 {
            return None;
        }
        crate::systems::exact::FreeBody::new(self.inertia, anchor)
            .ok()
            .map(|f| f.at(elapsed + h))
    }

    fn paper_parts(&self) -> Option<&dyn PaperParts<3>> {
        Some(self)
    }
}

impl PaperParts<3> for RigidBody {
    fn variables(&self) -> usize {
        3
    }
    fn dissipation_gain(&self) -> f64 {
        self.effective_gain()
    }
    fn h_value(&self, x: &Vector<3>) -> f64 {
        self.energy(x)
    }
    fn h_gradient(&self, x: &Vector<3>) -> Vector<3> {
        self.angular_velocity(x)
    }
    fn c_value(&self, x: &Vector<3>) -> f64 {
        self.case_casimir(x)
    }
    fn c_gradient(&self, x: &Vector<3>) -> Vector<3> {
        HamiltonPoisson::casimir_gradient(self, x)
    }
    fn k0_value(&self, x: &Vector<3>) -> Option<f64> {
        Some(Self::standard_casimir(x))
    }
    fn k0_gradient(&self, x: &Vector<3>) -> Vector<3> {
        *x
    }
    fn phi_value(&self, k: f64) -> f64 {
        self.case.phi(k, self.major_moment())
    }
    fn phi_derivative(&self, k: f64) -> f64 {
        self.case.phi_prime(k, self.major_moment())
    }
    fn poisson_apply(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        cross(x, v)
    }
}

impl HamiltonPoisson<3> for RigidBody {
    fn hamiltonian(&self, x: &Vector<3>) -> f64 {
        self.energy(x)
    }
    fn hamiltonian_gradient(&self, x: &Vector<3>) -> Vector<3> {
        self.angular_velocity(x)
    }
    /// `Π₋(x)·v = x × v` (paper §4).
    fn poisson(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        cross(x, v)
    }
    fn casimir(&self, x: &Vector<3>) -> f64 {
        self.case_casimir(x)
    }
    /// `∇φ(C₀) = φ′(C₀)·x`.
    fn casimir_gradient(&self, x: &Vector<3>) -> Vector<3> {
        let phi_prime = self
            .case
            .phi_prime(Self::standard_casimir(x), self.major_moment());
        x.map(|v| phi_prime * v)
    }
}

impl Subject for RigidBody {
    fn grad_h(&self, x: &Vector<3>) -> Vector<3> {
        self.hamiltonian_gradient(x)
    }
    fn grad_c(&self, x: &Vector<3>) -> Vector<3> {
        self.casimir_gradient(x)
    }
    fn poisson(&self, x: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        HamiltonPoisson::poisson(self, x, v)
    }
    fn gain(&self) -> f64 {
        self.effective_gain()
    }
    fn field(&self, x: &Vector<3>) -> Vector<3> {
        self.eval(x)
    }
    fn apply_g(&self, grad_h: &Vector<3>, v: &Vector<3>) -> Vector<3> {
        dissipation_matrix_apply(grad_h, v)
    }
}
