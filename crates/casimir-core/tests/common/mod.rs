//! Shared strategies for the property tests.
#![allow(dead_code, reason = "each test file uses a different subset")]

use casimir_core::{Case, RigidBody};
use proptest::prelude::*;

/// Distinct inertias in the paper's order `I₁ > I₂ > I₃`, separated by ≥ 10 %.
pub fn ordered_inertia() -> impl Strategy<Value = [f64; 3]> {
    (0.5_f64..3.0, 1.1_f64..2.5, 1.1_f64..2.5).prop_map(|(i3, r2, r1)| [i3 * r2 * r1, i3 * r2, i3])
}

/// Any positive inertias (order and equality not enforced).
pub fn any_inertia() -> impl Strategy<Value = [f64; 3]> {
    [0.2_f64..5.0, 0.2_f64..5.0, 0.2_f64..5.0]
}

/// A state in a box.
pub fn state() -> impl Strategy<Value = [f64; 3]> {
    [-1.0_f64..1.0, -1.0_f64..1.0, -1.0_f64..1.0]
}

/// One of the dissipative cases with a parameter in a sensible range.
pub fn case() -> impl Strategy<Value = Case> {
    prop_oneof![
        Just(Case::I),
        (0.0_f64..1.0).prop_map(|m0| Case::IC1 { m0 }),
        Just(Case::II),
        (0.0_f64..1.0).prop_map(|m0| Case::III { m0 }),
    ]
}

pub fn body(inertia: [f64; 3], case: Case) -> RigidBody {
    RigidBody::new(inertia, case, 1.0).expect("strategies give valid bodies")
}
