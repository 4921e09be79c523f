//! Systems on ℝⁿ from the literature, each with its source and one line on
//! what the dissipation does to it ([`POISSON_PRESETS`]).

use super::{Algebra, PoissonSpec};

/// A named system on ℝⁿ and a start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoissonPreset {
    /// Its key on the command line and in the page (`--preset`, `#preset=`).
    pub key: &'static str,
    /// Its name.
    pub name: &'static str,
    /// The Lie–Poisson structure.
    pub algebra: Algebra,
    /// `H`.
    pub hamiltonian: &'static str,
    /// The dissipated Casimir `C`.
    pub casimir: &'static str,
    /// The kept Casimirs.
    pub keep: &'static [&'static str],
    /// The parameters and their values.
    pub parameters: &'static [(&'static str, f64)],
    /// A start.
    pub x0: &'static [f64],
    /// What the dissipation does, in one line.
    pub about: &'static str,
    /// Where the system comes from.
    pub source: &'static str,
}

impl PoissonPreset {
    /// Its text, ready to compile.
    #[must_use]
    pub fn spec(&self) -> PoissonSpec {
        let parameters: Vec<(String, f64)> = self
            .parameters
            .iter()
            .map(|&(n, v)| (n.to_owned(), v))
            .collect();
        PoissonSpec::with_algebra(
            self.algebra,
            self.hamiltonian,
            self.casimir,
            self.keep,
            &parameters,
        )
    }

    /// The preset of a key.
    #[must_use]
    pub fn named(key: &str) -> Option<&'static PoissonPreset> {
        POISSON_PRESETS.iter().find(|p| p.key == key.trim())
    }
}

/// The heavy top's energy: kinetic plus `Mgl χ·Γ`, `χ = e₃`.
const HEAVY_TOP_H: &str = "m1^2/(2*I1) + m2^2/(2*I2) + m3^2/(2*I3) + Mgl*g3";

/// The systems on ℝⁿ casimir ships.
pub const POISSON_PRESETS: [PoissonPreset; 4] = [
    PoissonPreset {
        key: "heavy-top",
        name: "Heavy top (se(3)*)",
        algebra: Algebra::Se3,
        hamiltonian: HEAVY_TOP_H,
        casimir: "-(m1*g1 + m2*g2 + m3*g3)",
        keep: &["g1^2 + g2^2 + g3^2"],
        parameters: &[("I1", 2.0), ("I2", 1.6), ("I3", 1.0), ("Mgl", 1.0)],
        x0: &[0.3, -0.2, 0.9, 0.6, 0.0, 0.8],
        about: "energy and |Γ|² kept, the vertical angular momentum Π·Γ grows until the top turns steadily about the vertical (a Staude rotation, Ω ∥ Γ)",
        source: "Lagrange's heavy top in body coordinates (Π body angular momentum, Γ the vertical); Staude (1894) for its permanent rotations",
    },
    PoissonPreset {
        key: "lagrange-top",
        name: "Lagrange top, fast (se(3)*)",
        algebra: Algebra::Se3,
        hamiltonian: HEAVY_TOP_H,
        casimir: "-(m1*g1 + m2*g2 + m3*g3)",
        keep: &["g1^2 + g2^2 + g3^2"],
        parameters: &[("I1", 1.0), ("I2", 1.0), ("I3", 0.5), ("Mgl", 1.0)],
        x0: &[0.05, 0.0, 3.0, 0.05, 0.0, 0.998_749_217_771_909],
        about: "the symmetric top near the sleeping top, spun fast (m3² = 9 > 4·Mgl·I1, stable without dissipation): the sleeping top is a saddle of C = −Π·Γ on its level, so the dissipation tips it into a steady rotation about a tilted axis (one of a circle of them, by the symmetry)",
        source: "Lagrange (1788); m3² > 4·Mgl·I1 is the classical condition for the sleeping top to be stable (its energy–Casimir proof: e.g. Holm, Marsden, Ratiu & Weinstein, Phys. Rep. 123, 1985)",
    },
    PoissonPreset {
        key: "so4",
        name: "so(4) free rigid body (Manakov)",
        algebra: Algebra::So4,
        hamiltonian: "(a1+b1)^2/(2*(J2+J3)) + (a2+b2)^2/(2*(J3+J1)) + (a3+b3)^2/(2*(J1+J2)) + (a1-b1)^2/(2*(J1+J4)) + (a2-b2)^2/(2*(J2+J4)) + (a3-b3)^2/(2*(J3+J4))",
        casimir: "(a1^2 + a2^2 + a3^2)/2",
        keep: &["b1^2 + b2^2 + b3^2"],
        parameters: &[("J1", 1.0), ("J2", 2.0), ("J3", 3.0), ("J4", 4.0)],
        x0: &[0.4, 0.3, 0.5, 0.2, -0.5, 0.3],
        about: "M = JΩ + ΩJ on so(4) = so(3) ⊕ so(3): |a| shrinks with the energy and |b| kept, to a steady rotation",
        source: "Manakov (1976); the split M_jk = a_i + b_i, M_i4 = a_i − b_i ((i, j, k) cyclic)",
    },
    PoissonPreset {
        key: "rotor",
        name: "Rigid body with a rotor (middle axis stabilised)",
        algebra: Algebra::So3,
        hamiltonian: "x^2/(2*l1) + y^2/(2*l2) + (1 - k)*z^2/(2*I3)",
        casimir: "(x^2 + y^2 + z^2)/2",
        keep: &[],
        parameters: &[("l1", 2.0), ("l2", 1.5), ("I3", 1.0), ("k", 0.6)],
        x0: &[0.3, 1.0, 0.4],
        about: "the rotor's feedback makes the middle axis stable for k > 1 − I3/l2 (here 1/3); the dissipation makes it attract",
        source: "Bloch, Krishnaprasad, Marsden & Sánchez de Alvarez, Automatica 28 (1992): the closed-loop body with rotor feedback is Lie–Poisson with this H",
    },
];
