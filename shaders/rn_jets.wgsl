// Forward-mode derivatives in f32 on ℝⁿ (n ≤ 9) for a system on ℝⁿ's
// formulas compiled to WGSL (src/render/kernels/formula_wgsl.rs, rn_fn).
// Follows shaders/jets.wgsl, whose d_* functions give (f(a), f′(a), f″(a)).
//
// A jet is R(value, gradient), the gradient a mat3x3<f32> whose columns hold
// the coordinates 1–3, 4–6 and 7–9 (a state of ℝⁿ is the same mat3x3, the
// unused coordinates 0). Every operation on the gradient is one matrix
// operation, with no loop (Mesa's lavapipe ends an advance's loops early
// when a loop runs inside the field's functions: shaders/jets.wgsl).

struct R {
    v: f32,
    g: mat3x3<f32>,
};

fn r_add(a: R, b: R) -> R {
    return R(a.v + b.v, a.g + b.g);
}

fn r_sub(a: R, b: R) -> R {
    return R(a.v - b.v, a.g - b.g);
}

fn r_scale(a: R, c: f32) -> R {
    return R(a.v * c, a.g * c);
}

fn r_chain(a: R, f: vec3<f32>) -> R {
    return R(f.x, a.g * f.y);
}

fn r_mul(a: R, b: R) -> R {
    return R(a.v * b.v, a.g * b.v + b.g * a.v);
}

fn r_div(a: R, b: R) -> R {
    let q = a.v / b.v;
    return R(q, (a.g - b.g * q) * (1.0 / b.v));
}

// a⁰ = 1 and a¹ = a, also at a = 0 (where n·a^(n−1) would be 0·∞).
fn r_powi(a: R, n: i32) -> R {
    if n == 0 {
        return R(1.0, mat3x3<f32>());
    }
    if n == 1 {
        return a;
    }
    return r_chain(a, d_powi(a.v, n));
}

fn r_powf(a: R, p: f32) -> R {
    return r_chain(a, d_powf(a.v, p));
}

// a^b = exp(b·ln a), as the core's Jet::pow.
fn r_pow(a: R, b: R) -> R {
    let v = pow(a.v, b.v);
    return r_chain(r_mul(b, r_chain(a, d_ln(a.v))), vec3<f32>(v, v, v));
}

// Σ aᵢbᵢ over ℝ⁹.
fn m_dot(a: mat3x3<f32>, b: mat3x3<f32>) -> f32 {
    return dot(a[0], b[0]) + dot(a[1], b[1]) + dot(a[2], b[2]);
}

// v less its component along the unit (or zero) q.
fn m_off(v: mat3x3<f32>, q: mat3x3<f32>) -> mat3x3<f32> {
    return v - q * m_dot(q, v);
}

// r/|r| where |r| is above 10⁻⁵ of `length` (what r was before its parts
// along the basis were taken off) and finite, or 0: the vector is then
// dropped from the basis, as the core's linalg::orthonormal drops it.
fn m_unit(r: mat3x3<f32>, length: f32) -> mat3x3<f32> {
    let rest = sqrt(m_dot(r, r));
    if rest > 1e-5 * length && rest < 3.0e38 {
        return r * (1.0 / rest);
    }
    return mat3x3<f32>();
}
