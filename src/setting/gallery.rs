//! The preset gallery: the paper's settings and a few results it does not
//! draw, each a URL hash with one line of explanation (the panel lists them,
//! the README links them, and a test loads each without notices).

/// One entry of the gallery.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    /// Its title.
    pub name: &'static str,
    /// The hash that loads it.
    pub hash: &'static str,
    /// What it shows.
    pub line: &'static str,
}

/// The gallery, in the order the panel lists it.
pub const GALLERY: [Entry; 17] = [
    Entry {
        name: "Paper, Figure 1",
        hash: "#case=I&inertia=4,1.5,1&x0=-0.1,0.2,0.175&integrator=dp54",
        line: "Case I, C = C₀: the momentum sphere shrinks onto the minor axis (0, 0, √(2I₃h)).",
    },
    Entry {
        name: "Theorem 4.2 from near the major axis",
        hash: "#case=I&inertia=4,1.5,1&x0=0.5,0.1,-0.08&integrator=dp54",
        line: "Case I from a start near the major axis: it still ends on the minor axis, at the end of x₃'s sign once the separatrix is crossed.",
    },
    Entry {
        name: "Remark: C₁ with M₀ = 0.25",
        hash: "#case=I-C1&m0=0.25&inertia=4,1.5,1&x0=-0.1,0.2,0.175&integrator=dp54",
        line: "The quartic Casimir C₁ = C₀ + (C₀ − M₀²/2)²: the minor axis again, by another Lyapunov function.",
    },
    Entry {
        name: "Theorem 4.4: Case II to the major axis",
        hash: "#case=II&inertia=4,1.5,1&x0=-0.1,0.2,0.175&integrator=dp54",
        line: "C = −C₀ grows the momentum sphere: the same start now ends on the major axis (±√(2I₁h), 0, 0).",
    },
    Entry {
        name: "Case III (M₀ = 0.6) to the major axis",
        hash: "#case=III&m0=0.6&inertia=4,1.5,1&x0=0.5,0.1,-0.08&integrator=dp54",
        line: "C₃ = (C₀ − M₀²/2)² − C₀/I₁: the major axis, with the paper's (corrected) Hessian test (see casimir check).",
    },
    Entry {
        name: "Case III Hessian erratum, side by side",
        hash: "#case=III&m0=0.6&inertia=4,1.5,1&x0=0.5,0.1,-0.08&integrator=dp54&window=hessian",
        line: "§4 prints δ²L₃(x_e) = diag(8M₀², …); measured, the first entry is 2M₀² (0.72 at M₀ = 0.6). The corrected Hessian is positive definite: the conclusion stands.",
    },
    Entry {
        name: "Case III limit cycle",
        hash: "#case=III&m0=0.25&inertia=4,1.5,1&x0=0.1,0.2,0.5&integrator=dp54",
        line: "M₀ = 0.25: the critical sphere φ′(C₀) = 0 cuts the level, and the motion settles on a free-body orbit at C₀ = 0.15625, not on an axis.",
    },
    Entry {
        name: "Discrete gradient at dt = 5",
        hash: "#case=I&inertia=4,1.5,1&x0=-0.1,0.2,0.175&integrator=discrete-gradient&dt=5",
        line: "Case I with steps of 5 time units: the discrete-gradient method keeps H to round-off and lowers C at every step, so it still ends on the minor axis of the same level (RK4 at this step ends on the axis of another energy, |ΔH|/H = 8e-4).",
    },
    Entry {
        name: "Tennis-racket flip (free body)",
        hash: "#case=free&inertia=4,1.5,1&x0=0.02,0.3,0.02&integrator=dop853",
        line: "No torque, a start near the middle axis: the body flips over and back periodically (the middle axis is unstable).",
    },
    Entry {
        name: "Cloud: contraction onto the minor axis",
        hash: "#case=I&inertia=4,1.5,1&x0=-0.1,0.2,0.175&cloud=5000&seed=ball:0.3&color=start",
        line: "5 000 starts around x₀, coloured by where they began: the whole neighbourhood is drawn to the axis (asymptotic stability).",
    },
    Entry {
        name: "Maxwell–Bloch, dissipated",
        hash: "#system=maxwell-bloch",
        line: "A custom system: H = x²/2 + z, K = (y² + z²)/2; H is kept, K falls to its minimum on the level.",
    },
    Entry {
        name: "Cyclic Lotka–Volterra",
        hash: "#system=lotka-volterra",
        line: "H = xyz, K = x + y + z: the open level xyz = h and the stable point x = y = z on it.",
    },
    Entry {
        name: "Rikitake dynamo, μ = 0",
        hash: "#system=rikitake",
        line: "Rikitake's two-disk dynamo without friction, dissipated: the equilibria of the level and their verdicts.",
    },
    Entry {
        name: "Heavy top into a Staude rotation (se(3), ℝ⁶)",
        hash: "#rn=heavy-top",
        line: "The asymmetric heavy top, C = −Π·Γ dissipated with |Γ|² kept: the energy stays, the vertical angular momentum grows, and the top ends turning steadily about the vertical.",
    },
    Entry {
        name: "Lagrange top, fast and sleeping (se(3), ℝ⁶)",
        hash: "#rn=lagrange-top",
        line: "The symmetric top spun fast near the sleeping position: stable without dissipation, but a saddle of C = −Π·Γ on its level, so the dissipation tips it into a steady rotation about a tilted axis.",
    },
    Entry {
        name: "so(4) free rigid body (Manakov, ℝ⁶)",
        hash: "#rn=so4",
        line: "so(4) split as two copies of so(3): |a|² dissipated, |b|² kept; a and b each move on their sphere to the stable point of the level.",
    },
    Entry {
        name: "Rotor stabilising the middle axis (ℝ³)",
        hash: "#rn=rotor",
        line: "Bloch–Krishnaprasad–Marsden–Sánchez de Alvarez: with rotor gain k > 1 − I₃/λ₂ the middle axis is stable, and the dissipation makes it attract.",
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_loads_without_notices() {
        for e in &GALLERY {
            let (raw, notices) = crate::setting::hash::parse(e.hash);
            assert_eq!(e.hash.starts_with("#rn="), raw.rn.is_some(), "{}", e.name);
            assert!(notices.is_empty(), "{}: {notices:?}", e.name);
            assert!(raw.build().is_ok(), "{}", e.name);
            if let Some(rn) = &raw.rn {
                assert!(rn.compile(raw.gain).is_ok(), "{}", e.name);
            }
        }
    }
}
