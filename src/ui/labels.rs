//! The names the panel gives the Casimir cases and the integrators, with the
//! one-line promise of each (what it keeps, where it drives the body).

use casimir_core::{CaseKind, MethodKind};

/// A case as the panel's list names it.
#[must_use]
pub fn case_label(kind: CaseKind) -> &'static str {
    match kind {
        CaseKind::Free => "Free body (no torque)",
        CaseKind::I => "Case I: C = C₀, to the minor axis",
        CaseKind::IC1 => "Remark: C = C₁, to the minor axis",
        CaseKind::II => "Case II: C = −C₀, to the major axis",
        CaseKind::III => "Case III: C = C₃, to the major axis",
    }
}

/// An integrator as the panel's list names it.
#[must_use]
pub fn integrator_label(kind: MethodKind) -> &'static str {
    match kind {
        MethodKind::Rk4 => "RK4 (fixed step)",
        MethodKind::Dp54 => "Dormand–Prince 5(4), adaptive",
        MethodKind::Dop853 => "DOP853 (Dormand–Prince 8), adaptive",
        MethodKind::Midpoint => "implicit midpoint (conserves H)",
        MethodKind::Gauss4 => "Gauss–Legendre 4 (conserves H)",
        MethodKind::DiscreteGradient => "discrete gradient (H kept, C never rises)",
        MethodKind::Exact => "exact (Jacobi elliptic; free body only)",
    }
}
