//! The dissipation cases of the paper's §4 and Remark, as a closed enum.
//!
//! Every Casimir of the free rigid body is `C = φ(C₀)` with `C₀ = ½|x|²`, so
//! `∇C = φ′(C₀) x` and the torque is `k·φ′(C₀)·Gx`. For all the paper's cases
//! `φ′` is affine in `C₀`, `φ′(c) = a + b·c`, which [`Case::phi_prime_coefficients`]
//! exposes for vectorised code.
//!
//! | case  | Casimir `C`                          | stabilised axis |
//! |-------|--------------------------------------|-----------------|
//! | Free  | none (the torque is switched off)    | — (periodic)    |
//! | I     | `C₀`                                 | minor (`I₃`)    |
//! | I-C1  | `C₁ = C₀ + (C₀ − M₀²/2)²`            | minor           |
//! | II    | `C₂ = −C₀`                           | major (`I₁`)    |
//! | III   | `C₃ = (C₀ − M₀²/2)² − C₀/I₁`         | major           |

use crate::base::error::ParameterError;

/// A dissipation case (paper §4, Case I, the Remark, Case II, Case III).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Case {
    /// The free rigid body `ξ_Π` (no torque).
    Free,
    /// Case I: `C = C₀`; drives the motion to the minor axis.
    I,
    /// The Remark after Theorem 4.2: `C₁ = C₀ + (C₀ − M₀²/2)²`; minor axis.
    IC1 {
        /// The parameter `M₀` of the Casimir.
        m0: f64,
    },
    /// Case II: `C₂ = −C₀`; drives the motion to the major axis.
    II,
    /// Case III: `C₃ = (C₀ − M₀²/2)² − C₀/I₁`; major axis.
    III {
        /// The parameter `M₀` of the Casimir.
        m0: f64,
    },
}

/// Which principal axis an equilibrium lies on, by the size of its moment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum AxisKind {
    /// The axis of the smallest moment (`I₃` in the paper's order): stable.
    Minor,
    /// The axis of the middle moment (`I₂`): unstable.
    Middle,
    /// The axis of the largest moment (`I₁`): stable.
    Major,
}

impl Case {
    /// All case names accepted by [`Case::parse`], in display order.
    pub const NAMES: [&'static str; 5] = ["free", "I", "I-C1", "II", "III"];

    /// Parses a command-line / URL case name; `m0` is required by `I-C1` and `III`.
    ///
    /// # Errors
    /// An unknown name, or a non-finite `m0`.
    pub fn parse(name: &str, m0: f64) -> Result<Self, ParameterError> {
        let case = CaseKind::parse(name)?.with_m0(m0);
        if !m0.is_finite() && case.m0().is_some() {
            return Err(ParameterError::M0(m0));
        }
        Ok(case)
    }

    /// The case without its parameter.
    #[must_use]
    pub fn kind(&self) -> CaseKind {
        match self {
            Self::Free => CaseKind::Free,
            Self::I => CaseKind::I,
            Self::IC1 { .. } => CaseKind::IC1,
            Self::II => CaseKind::II,
            Self::III { .. } => CaseKind::III,
        }
    }

    /// The short name used on the command line and in URLs.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Free => "free",
            Self::I => "I",
            Self::IC1 { .. } => "I-C1",
            Self::II => "II",
            Self::III { .. } => "III",
        }
    }

    /// The Casimir as a formula, for display.
    #[must_use]
    pub fn formula(&self) -> &'static str {
        match self {
            Self::Free => "no torque (free rigid body)",
            Self::I => "C = C₀ = ½|x|²",
            Self::IC1 { .. } => "C₁ = C₀ + (C₀ − M₀²/2)²",
            Self::II => "C₂ = −C₀",
            Self::III { .. } => "C₃ = (C₀ − M₀²/2)² − C₀/I₁",
        }
    }

    /// The parameter `M₀` of the Casimir, where the case has one.
    #[must_use]
    pub fn m0(&self) -> Option<f64> {
        match self {
            Self::IC1 { m0 } | Self::III { m0 } => Some(*m0),
            _ => None,
        }
    }

    /// The axis whose equilibria this case makes asymptotically stable.
    #[must_use]
    pub fn target_axis(&self) -> Option<AxisKind> {
        match self {
            Self::Free => None,
            Self::I | Self::IC1 { .. } => Some(AxisKind::Minor),
            Self::II | Self::III { .. } => Some(AxisKind::Major),
        }
    }

    /// Whether the torque is on.
    #[must_use]
    pub fn is_dissipative(&self) -> bool {
        !matches!(self, Self::Free)
    }

    /// `(a, b)` with `φ′(C₀) = a + b·C₀`; `i1` is the paper's `I₁` used by Case III.
    #[must_use]
    pub fn phi_prime_coefficients(&self, i1: f64) -> (f64, f64) {
        match *self {
            Self::Free | Self::I => (1.0, 0.0),
            Self::IC1 { m0 } => (1.0 - m0 * m0, 2.0),
            Self::II => (-1.0, 0.0),
            Self::III { m0 } => (-m0 * m0 - 1.0 / i1, 2.0),
        }
    }

    /// `φ(C₀)`: the Casimir as a function of the standard one.
    #[must_use]
    pub fn phi(&self, c0: f64, i1: f64) -> f64 {
        match *self {
            Self::Free | Self::I => c0,
            Self::IC1 { m0 } => c0 + (c0 - 0.5 * m0 * m0).powi(2),
            Self::II => -c0,
            Self::III { m0 } => (c0 - 0.5 * m0 * m0).powi(2) - c0 / i1,
        }
    }

    /// `φ′(C₀)`.
    #[must_use]
    pub fn phi_prime(&self, c0: f64, i1: f64) -> f64 {
        let (a, b) = self.phi_prime_coefficients(i1);
        a + b * c0
    }
}

/// A case without its parameter `M₀`: what a user picks from a list, before
/// the parameter is attached ([`CaseKind::with_m0`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CaseKind {
    /// See [`Case::Free`].
    Free,
    /// See [`Case::I`].
    I,
    /// See [`Case::IC1`].
    IC1,
    /// See [`Case::II`].
    II,
    /// See [`Case::III`].
    III,
}

impl Case {
    /// Every case with the parameters the paper uses: the Remark's `C₁` with
    /// `M₀ = 0.25`, Case III with `M₀ = 0.6` (the tests, checks and benches
    /// iterate over this one list).
    pub const PAPER: [Self; 5] = [
        Self::Free,
        Self::I,
        Self::IC1 { m0: 0.25 },
        Self::II,
        Self::III { m0: 0.6 },
    ];
}

impl CaseKind {
    /// Every kind, in the paper's order.
    pub const ALL: [Self; 5] = [Self::Free, Self::I, Self::IC1, Self::II, Self::III];

    /// Parses a command-line / URL case name (`free`, `I`, `I-C1`, `II`, `III`,
    /// or the aliases `1`, `IC1`, `2`, `3`).
    ///
    /// # Errors
    /// An unknown name.
    pub fn parse(name: &str) -> Result<Self, ParameterError> {
        Ok(match name {
            "free" | "Free" => Self::Free,
            "I" | "1" => Self::I,
            "I-C1" | "IC1" | "i-c1" => Self::IC1,
            "II" | "2" => Self::II,
            "III" | "3" => Self::III,
            other => return Err(ParameterError::Case(other.to_owned())),
        })
    }

    /// The short name.
    #[must_use]
    pub fn name(self) -> &'static str {
        self.with_m0(0.0).name()
    }

    /// Whether the Casimir has the parameter `M₀` (the Remark's `C₁`, Case III).
    #[must_use]
    pub fn needs_m0(self) -> bool {
        matches!(self, Self::IC1 | Self::III)
    }

    /// The case with its parameter (ignored by the cases without one).
    #[must_use]
    pub fn with_m0(self, m0: f64) -> Case {
        match self {
            Self::Free => Case::Free,
            Self::I => Case::I,
            Self::IC1 => Case::IC1 { m0 },
            Self::II => Case::II,
            Self::III => Case::III { m0 },
        }
    }
}

impl std::fmt::Display for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.m0() {
            Some(m0) => write!(f, "{} (M₀ = {m0})", self.name()),
            None => f.write_str(self.name()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> [Case; 5] {
        Case::PAPER
    }

    #[test]
    fn names_round_trip_and_formulas_name_their_casimir() {
        for case in all() {
            assert_eq!(Case::parse(case.name(), case.m0().unwrap_or(0.0)), Ok(case));
        }
        assert_eq!(Case::NAMES, all().map(|c| c.name()));
        let formulas = all().map(|c| c.formula());
        assert_eq!(formulas[1], "C = C₀ = ½|x|²");
        assert!(formulas[2].starts_with("C₁ = ") && formulas[4].starts_with("C₃ = "));
        for (i, a) in formulas.iter().enumerate() {
            assert!(
                formulas[i + 1..].iter().all(|b| b != a),
                "distinct formulas"
            );
        }
    }

    #[test]
    fn m0_is_checked_only_where_the_case_uses_it() {
        assert!(matches!(
            Case::parse("III", f64::NAN),
            Err(ParameterError::M0(_))
        ));
        assert!(matches!(
            Case::parse("I-C1", f64::INFINITY),
            Err(ParameterError::M0(_))
        ));
        assert_eq!(Case::parse("I", f64::NAN), Ok(Case::I));
        assert_eq!(Case::parse("III", 0.5), Ok(Case::III { m0: 0.5 }));
        assert!(matches!(
            Case::parse("IV", 0.0),
            Err(ParameterError::Case(_))
        ));
    }

    #[test]
    fn kinds_name_and_parse_like_their_cases() {
        for (kind, case) in CaseKind::ALL.into_iter().zip(Case::PAPER) {
            assert_eq!(kind.name(), case.name());
            assert_eq!(CaseKind::parse(kind.name()), Ok(kind));
            assert_eq!(case.kind(), kind);
            assert_eq!(kind.needs_m0(), case.m0().is_some());
            assert_eq!(kind.with_m0(case.m0().unwrap_or(0.0)), case);
        }
        assert_eq!(CaseKind::ALL.map(CaseKind::name), Case::NAMES);
    }

    #[test]
    fn display_names_the_case_and_its_parameter() {
        assert_eq!(Case::III { m0: 0.6 }.to_string(), "III (M₀ = 0.6)");
        assert_eq!(Case::II.to_string(), "II");
    }

    #[test]
    fn each_case_targets_the_paper_s_axis() {
        assert_eq!(Case::Free.target_axis(), None);
        assert_eq!(Case::I.target_axis(), Some(AxisKind::Minor));
        assert_eq!(Case::IC1 { m0: 0.25 }.target_axis(), Some(AxisKind::Minor));
        assert_eq!(Case::II.target_axis(), Some(AxisKind::Major));
        assert_eq!(Case::III { m0: 0.6 }.target_axis(), Some(AxisKind::Major));
    }

    /// φ is the paper's formula for every case, and φ′ is its derivative
    /// (central differences), at several values of C₀: the torque uses φ′,
    /// the Lyapunov functions φ, and the two must be one function.
    #[test]
    fn phi_is_the_paper_s_and_phi_prime_its_derivative() {
        let i1 = 4.0;
        for c0 in [0.01, 0.03, 0.1, 0.4, 1.3] {
            let m = 0.25_f64;
            let paper = [
                (Case::Free, c0),
                (Case::I, c0),
                (
                    Case::IC1 { m0: m },
                    c0 + (c0 - m * m / 2.0) * (c0 - m * m / 2.0),
                ),
                (Case::II, -c0),
                (
                    Case::III { m0: m },
                    (c0 - m * m / 2.0) * (c0 - m * m / 2.0) - c0 / i1,
                ),
            ];
            for (case, value) in paper {
                assert!((case.phi(c0, i1) - value).abs() < 1e-15, "{case}: φ({c0})");
                let h = 1e-6;
                let slope = (case.phi(c0 + h, i1) - case.phi(c0 - h, i1)) / (2.0 * h);
                assert!(
                    (case.phi_prime(c0, i1) - slope).abs() < 1e-8,
                    "{case}: φ′({c0})"
                );
            }
        }
    }
}
