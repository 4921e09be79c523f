//! Typed systems' tests: the presets, their equilibria and stability, and
//! the field against the built-in rigid body.

use super::*;
use crate::RigidBody;

fn system(p: &Preset) -> CustomSystem {
    p.spec().compile(0.0).expect("presets compile")
}

#[test]
fn presets_reproduce_their_fields() {
    let x: Vector<3> = [0.3, -0.7, 0.45];
    let (a, b, c) = (x[0], x[1], x[2]);
    let want = [
        ("maxwell-bloch", [b, a * c, -a * b]),
        ("rikitake", [b * c, a * (c - 1.0), -a * b]),
        ("lotka-volterra", [a * (b - c), b * (c - a), c * (a - b)]),
    ];
    for (key, f) in want {
        let got = system(Preset::named(key).expect("exists")).eval(&x);
        for i in 0..3 {
            assert!((got[i] - f[i]).abs() < 1e-15, "{key} {i}: {got:?} vs {f:?}");
        }
    }
    let free = RigidBody::new([4.0, 1.5, 1.0], crate::Case::Free, 1.0).expect("valid");
    let rb = system(Preset::named("rigid-body").expect("exists")).eval(&x);
    let gy = system(Preset::named("gyrostat").expect("exists")).eval(&x);
    let want = free.eval(&x);
    for i in 0..3 {
        assert!((rb[i] - want[i]).abs() < 1e-15);
    }
    // The gyrostat's rotor adds x × (−l/I) to the free body's field.
    let rotor = cross(&x, &[0.0, 0.0, -0.05]);
    for i in 0..3 {
        assert!((gy[i] - want[i] - rotor[i]).abs() < 1e-15, "{gy:?}");
    }
}

#[test]
fn rigid_body_equilibria_are_the_axes_classified_as_the_paper_says() {
    let mut spec = Preset::named("rigid-body").expect("exists").spec();
    let sys = spec.compile(1.0).expect("compiles");
    let h = sys.energy(&crate::base::paper::PAPER_X0);
    let eq = sys.equilibria(h, view_radius(&crate::base::paper::PAPER_X0));
    assert_eq!(eq.len(), 6, "{eq:?}");
    for e in &eq {
        let axis = (0..3)
            .max_by(|&i, &j| e.x[i].abs().total_cmp(&e.x[j].abs()))
            .expect("3");
        let want = match axis {
            2 => Stability::Asymptotic, // minor axis, Case I
            0 => Stability::Repelling,  // major axis
            _ => Stability::Saddle,
        };
        assert_eq!(e.stability, want, "{e:?}");
        let expected = (2.0 * [4.0, 1.5, 1.0][axis] * h).sqrt();
        assert!((e.x[axis].abs() - expected).abs() < 1e-12);
    }
    // Case II (C = −C₀) turns the verdicts round.
    spec.phi = "-c".to_owned();
    let eq = spec
        .compile(1.0)
        .expect("compiles")
        .equilibria(h, view_radius(&crate::base::paper::PAPER_X0));
    let major = eq.iter().find(|e| e.x[0].abs() > 0.1).expect("major axis");
    assert_eq!(major.stability, Stability::Asymptotic);
}

#[test]
fn the_field_with_a_quartic_casimir_and_a_gain_is_the_built_in_remark() {
    // The Remark's C₁ = C₀ + (C₀ − M₀²/2)² as φ, at gain 0.7.
    let spec = SystemSpec {
        hamiltonian: "x^2/8 + y^2/3 + z^2/2".into(),
        casimir: "(x^2 + y^2 + z^2)/2".into(),
        phi: "c + (c - m^2/2)^2".into(),
        parameters: vec![("m".into(), 0.25)],
    };
    let typed = spec.compile(0.7).expect("compiles");
    let body = RigidBody::new([4.0, 1.5, 1.0], crate::Case::IC1 { m0: 0.25 }, 0.7).expect("valid");
    for x in [[0.3, -0.7, 0.45], [-0.1, 0.2, 0.175], [0.5, 0.1, -0.08]] {
        let (a, b) = (typed.eval(&x), body.eval(&x));
        for i in 0..3 {
            assert!(
                (a[i] - b[i]).abs() <= 1e-15 * (1.0 + b[i].abs()),
                "{a:?} vs {b:?}"
            );
        }
        let (ga, gb) = (
            HamiltonPoisson::casimir_gradient(&typed, &x),
            body.casimir_gradient(&x),
        );
        for i in 0..3 {
            assert!((ga[i] - gb[i]).abs() <= 1e-15, "{ga:?} vs {gb:?}");
        }
    }
}

#[test]
fn the_eigenvalues_at_the_minor_axis_are_the_closed_form() {
    // Case I at (0, 0, z): ∇²C − λ∇²H = I − I₃·diag(1/I) on the tangent
    // plane span(e₁, e₂): 1 − I₃/I₁ = 3/4 and 1 − I₃/I₂ = 1/3.
    let sys = Preset::named("rigid-body")
        .expect("exists")
        .spec()
        .compile(1.0)
        .expect("ok");
    let e = sys.classify([0.0, 0.0, 0.3]);
    assert!((e.eigenvalues[0] - 1.0 / 3.0).abs() < 1e-14, "{e:?}");
    assert!((e.eigenvalues[1] - 0.75).abs() < 1e-14, "{e:?}");
    // At the major axis: 1 − I₁/I₂ and 1 − I₁/I₃, both negative.
    let e = sys.classify([0.5, 0.0, 0.0]);
    assert!((e.eigenvalues[0] - (1.0 - 4.0)).abs() < 1e-14, "{e:?}");
    assert!(
        (e.eigenvalues[1] - (1.0 - 4.0 / 1.5)).abs() < 1e-14,
        "{e:?}"
    );
    // At the middle axis, exactly: 1 − I₂/I₁ > 0 > 1 − I₂/I₃.
    let e = sys.classify([0.0, -0.3, 0.0]);
    assert!((e.eigenvalues[0] - (1.0 - 1.5)).abs() < 1e-14, "{e:?}");
    assert!(
        (e.eigenvalues[1] - (1.0 - 1.5 / 4.0)).abs() < 1e-14,
        "{e:?}"
    );
    assert_eq!(e.stability, Stability::Saddle);
}

#[test]
fn a_polynomial_beyond_the_small_table_takes_its_own_path() {
    // H = x⁴/4 + y²/2 + z²/2 (degree 4: not the shared table of cubics),
    // K = C₀: ẋ = x × ∇H + x·∇H... written out: ∇H = (x³, y, z), ∇K = x.
    let sys = SystemSpec {
        hamiltonian: "x^4/4 + y^2/2 + z^2/2".into(),
        casimir: "(x^2 + y^2 + z^2)/2".into(),
        phi: "c".into(),
        parameters: vec![],
    }
    .compile(0.5)
    .expect("compiles");
    let x: Vector<3> = [0.7, -0.4, 0.9];
    let gh = [x[0].powi(3), x[1], x[2]];
    let free = cross(&x, &gh);
    let torque = dissipation_matrix_apply(&gh, &x);
    let f = sys.eval(&x);
    for i in 0..3 {
        let want = free[i] + 0.5 * torque[i];
        assert!((f[i] - want).abs() < 1e-15, "{f:?}");
    }
}

#[test]
fn lotka_volterra_has_its_stable_point_on_the_diagonal() {
    let sys = PRESETS[4].spec().compile(1.0).expect("compiles");
    let eq = sys.equilibria(1.0, view_radius(&PRESETS[4].x0));
    let diag = eq
        .iter()
        .find(|e| (e.x[0] - 1.0).abs() < 1e-9 && (e.x[1] - 1.0).abs() < 1e-9)
        .expect("(1, 1, 1) is on xyz = 1");
    assert_eq!(diag.stability, Stability::Asymptotic, "{eq:?}");
    // ∇²C = 0, ∇²H = J − I, λ = 1: δ²L = I − J, which is I on the plane ⊥ (1, 1, 1).
    for e in diag.eigenvalues {
        assert!((e - 1.0).abs() < 1e-13, "{diag:?}");
    }
}

#[test]
fn the_casimir_jet_through_phi_is_the_jet_of_the_composition() {
    // C = φ(K) with φ(c) = c²/2 + 3c, against C typed out as a formula of x.
    let k = "x^2/3 + y*z - z^3/4";
    let through_phi = SystemSpec {
        hamiltonian: "x^2 + y^2/2 + z^2/3".into(),
        casimir: k.into(),
        phi: "c^2/2 + 3*c".into(),
        parameters: vec![],
    }
    .compile(1.0)
    .expect("compiles");
    let typed = SystemSpec {
        casimir: format!("({k})^2/2 + 3*({k})"),
        phi: "c".into(),
        ..through_phi_spec(k)
    }
    .compile(1.0)
    .expect("compiles");
    for x in [[0.3, -0.7, 0.45], [1.2, 0.4, -0.9], [-0.2, 0.0, 0.6]] {
        let (a, b) = (through_phi.casimir_jet(&x), typed.casimir_jet(&x));
        assert!((a.v - b.v).abs() < 1e-13, "{a:?} {b:?}");
        for i in 0..3 {
            assert!((a.g[i] - b.g[i]).abs() < 1e-13, "{a:?} {b:?}");
            for j in 0..3 {
                assert!((a.h[i][j] - b.h[i][j]).abs() < 1e-12, "{i}{j}: {a:?} {b:?}");
            }
        }
        let g = HamiltonPoisson::casimir_gradient(&through_phi, &x);
        for i in 0..3 {
            assert!((g[i] - b.g[i]).abs() < 1e-13);
        }
        assert!((through_phi.dissipated_casimir(&x) - b.v).abs() < 1e-13);
    }
}

fn through_phi_spec(k: &str) -> SystemSpec {
    SystemSpec {
        hamiltonian: "x^2 + y^2/2 + z^2/3".into(),
        casimir: k.into(),
        phi: "c".into(),
        parameters: vec![],
    }
}

#[test]
fn bad_formulas_name_their_part() {
    let spec = SystemSpec {
        hamiltonian: "x^2".into(),
        casimir: "y +".into(),
        phi: "c".into(),
        parameters: vec![],
    };
    let e = spec.compile(1.0).expect_err("K is bad");
    assert_eq!(e.part, Part::Casimir);
    assert!(e.to_string().starts_with("K = \"y +\": at column 4"), "{e}");
}
