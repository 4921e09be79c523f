// Forward-mode derivatives in f32 for formulas compiled to WGSL
// (src/render/formula_wgsl.rs): the operations a formula's tape calls.
//
// Two kinds of jet, as the core's interpreter has (base/expr/jet.rs):
//   j_*  vec4<f32>(value, ∂/∂x, ∂/∂y, ∂/∂z), a value and its gradient in ℝ³
//        (H and K of a typed system);
//   s_*  vec3<f32>(value, d/dc, d²/dc²), a value with its first two
//        derivatives in one variable (φ of C = φ(K), whose φ″ the cycle
//        test needs).
// Sums, differences, negation and constant multiples are linear in every
// lane and are written inline by the generator; everything else goes through
// a chain rule with (f(a), f′(a), f″(a)) from the d_* functions below, the
// same derivatives as the core's Func::with_derivatives.

fn j_chain(a: vec4<f32>, f: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(f.x, f.y * a.yzw);
}

fn s_chain(a: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(f.x, f.y * a.y, f.y * a.z + f.z * a.y * a.y);
}

fn j_mul(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(a.x * b.x, a.yzw * b.x + a.x * b.yzw);
}

fn s_mul(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.x * b.x, a.y * b.x + a.x * b.y, a.z * b.x + 2.0 * a.y * b.y + a.x * b.z);
}

fn j_div(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    let q = a.x / b.x;
    return vec4<f32>(q, (a.yzw - q * b.yzw) / b.x);
}

fn s_div(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let r = 1.0 / b.x;
    return s_mul(a, s_chain(b, vec3<f32>(r, -r * r, 2.0 * r * r * r)));
}

// v^n (n of either sign) by squaring, without a loop: Mesa's lavapipe ended
// the advance's loops early (after ~1 000 steps of a dispatch, no error)
// when a loop ran inside the field's functions; |n| ≥ 32 takes pow().
fn ipow(v: f32, n: i32) -> f32 {
    let e = abs(n);
    var r = 1.0;
    if e < 32 {
        var b = v;
        if (e & 1) != 0 {
            r = b;
        }
        b = b * b;
        if (e & 2) != 0 {
            r = r * b;
        }
        b = b * b;
        if (e & 4) != 0 {
            r = r * b;
        }
        b = b * b;
        if (e & 8) != 0 {
            r = r * b;
        }
        b = b * b;
        if (e & 16) != 0 {
            r = r * b;
        }
    } else {
        r = pow(abs(v), f32(e));
        if (e & 1) != 0 && v < 0.0 {
            r = -r;
        }
    }
    return select(r, 1.0 / r, n < 0);
}

fn d_powi(v: f32, n: i32) -> vec3<f32> {
    let m = f32(n);
    return vec3<f32>(ipow(v, n), m * ipow(v, n - 1), m * (m - 1.0) * ipow(v, n - 2));
}

// a⁰ = 1 and a¹ = a, also at a = 0 (where n·a^(n−1) would be 0·∞).
fn j_powi(a: vec4<f32>, n: i32) -> vec4<f32> {
    if n == 0 {
        return vec4<f32>(1.0, 0.0, 0.0, 0.0);
    }
    if n == 1 {
        return a;
    }
    return j_chain(a, d_powi(a.x, n));
}

fn s_powi(a: vec3<f32>, n: i32) -> vec3<f32> {
    if n == 0 {
        return vec3<f32>(1.0, 0.0, 0.0);
    }
    if n == 1 {
        return a;
    }
    return s_chain(a, d_powi(a.x, n));
}

fn d_powf(v: f32, p: f32) -> vec3<f32> {
    return vec3<f32>(pow(v, p), p * pow(v, p - 1.0), p * (p - 1.0) * pow(v, p - 2.0));
}

fn j_powf(a: vec4<f32>, p: f32) -> vec4<f32> {
    return j_chain(a, d_powf(a.x, p));
}

fn s_powf(a: vec3<f32>, p: f32) -> vec3<f32> {
    return s_chain(a, d_powf(a.x, p));
}

fn d_sqrt(v: f32) -> vec3<f32> {
    let s = sqrt(v);
    return vec3<f32>(s, 0.5 / s, -0.25 / (s * v));
}

fn d_exp(v: f32) -> vec3<f32> {
    let e = exp(v);
    return vec3<f32>(e, e, e);
}

fn d_ln(v: f32) -> vec3<f32> {
    return vec3<f32>(log(v), 1.0 / v, -1.0 / (v * v));
}

fn d_sin(v: f32) -> vec3<f32> {
    let s = sin(v);
    return vec3<f32>(s, cos(v), -s);
}

fn d_cos(v: f32) -> vec3<f32> {
    let c = cos(v);
    return vec3<f32>(c, -sin(v), -c);
}

fn d_tan(v: f32) -> vec3<f32> {
    let t = tan(v);
    let sec2 = 1.0 + t * t;
    return vec3<f32>(t, sec2, 2.0 * t * sec2);
}

fn d_sinh(v: f32) -> vec3<f32> {
    return vec3<f32>(sinh(v), cosh(v), sinh(v));
}

fn d_cosh(v: f32) -> vec3<f32> {
    return vec3<f32>(cosh(v), sinh(v), cosh(v));
}

fn d_tanh(v: f32) -> vec3<f32> {
    let t = tanh(v);
    let sech2 = 1.0 - t * t;
    return vec3<f32>(t, sech2, -2.0 * t * sech2);
}

fn d_abs(v: f32) -> vec3<f32> {
    return vec3<f32>(abs(v), select(1.0, -1.0, v < 0.0), 0.0);
}

// a^b = exp(b·ln a), as the core's Jet::pow.
fn j_pow(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    let v = pow(a.x, b.x);
    return j_chain(j_mul(b, j_chain(a, d_ln(a.x))), vec3<f32>(v, v, v));
}

fn s_pow(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let v = pow(a.x, b.x);
    return s_chain(s_mul(b, s_chain(a, d_ln(a.x))), vec3<f32>(v, v, v));
}
