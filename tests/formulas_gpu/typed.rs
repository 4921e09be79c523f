//! Typed systems on the GPU: formulas compiled to WGSL
//! (`casimir::render::formula_wgsl`) evaluated by a compute shader against
//! the core's f64 jets at random points, and the typed kernel's fates against
//! the CPU's (`casimir fate --device cpu`) and against the rigid body's own
//! shader.
//!
//! They need an adapter that computes; `scripts/check.sh` runs them on Mesa's
//! lavapipe, hence `#[ignore]` for a plain `cargo test`.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::native::headless::Gpu;
use casimir::render::formula_wgsl::{gradient_fn, second_fn};
use casimir::render::typed_kernel::JETS;
use casimir_core::expr::{Dual, Formula, Hyper, Names};

fn gpu() -> Gpu {
    Gpu::new().expect("a GPU adapter (install mesa-vulkan-drivers for lavapipe)")
}

/// `f` and its jet at each point, on the GPU: `vec4` per point (value and
/// gradient, or value, φ′, φ″, 0 for a function of `c`).
fn evaluate(gpu: &Gpu, function: &str, points: &[[f32; 4]], of_c: bool) -> Vec<[f32; 4]> {
    let call = if of_c {
        "let r = f(q.x); out[i] = vec4<f32>(r, 0.0);"
    } else {
        "out[i] = f(q.xyz);"
    };
    let source = format!(
        "{JETS}\n{function}\n@group(0) @binding(0) var<storage, read> points: array<vec4<f32>>;\n\
         @group(0) @binding(1) var<storage, read_write> out: array<vec4<f32>>;\n\
         @compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3<u32>) {{\n\
         let i = id.x; if i >= arrayLength(&points) {{ return; }} let q = points[i]; {call} }}\n"
    );
    let data = super::dispatch(gpu, source, bytemuck::cast_slice(points), points.len());
    bytemuck::pod_collect_to_vec(&data)
}

/// Whether `gpu` is `cpu` to f32 accuracy: relative to the size of the
/// terms (`scale`, the largest |value| of the formula's jets at the point).
fn close(gpu: f32, cpu: f64, scale: f64) -> bool {
    let gpu = f64::from(gpu);
    (gpu - cpu).abs() <= 2e-4 * (cpu.abs() + scale) || (!cpu.is_finite() && !gpu.is_finite())
}

const SPACE: [&str; 8] = [
    "x^2/(2*I1) + y^2/(2*I2) + z^2/(2*I3)",
    "x*y*z - 3*x/y + (x - 2)^3 / 7",
    "sqrt(x^2 + y^2 + 1) + exp(-z^2) * sin(3*x) - cos(y)/2",
    "ln(1 + x^2) * tan(y/3) + sinh(z) - cosh(x/2) + tanh(x*y)",
    "abs(x - y)^1.5 + (x^2 + 1)^(y/4) + z^-2",
    "-x^2 + -(y - z)^2 / (1 + x^2)^2",
    "2^x * 3 - x/3 + y/0.7 + pi*z - e",
    "(x + y + z)^5 - x^4*y + 1e-3*z^7",
];

fn points() -> Vec<[f64; 3]> {
    // A deterministic scatter in [-1.7, 1.7]³, away from z = 0 (z^-2).
    (0..200)
        .map(|i| {
            let t = f64::from(i);
            [
                1.7 * (0.37 * t).sin(),
                1.7 * (0.61 * t + 1.0).cos(),
                0.3 + 1.4 * (0.23 * t).sin().abs(),
            ]
        })
        .collect()
}

#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn compiled_formulas_give_the_core_s_values_and_gradients() {
    let gpu = gpu();
    let names = Names::space(&[("I1".into(), 4.0), ("I2".into(), 1.5), ("I3".into(), 1.0)]);
    let pts = points();
    let input: Vec<[f32; 4]> = pts
        .iter()
        .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32, 0.0])
        .collect();
    for src in SPACE {
        let f = Formula::parse(src, &names).expect(src);
        let out = evaluate(&gpu, &gradient_fn("f", &f).expect(src), &input, false);
        let mut compared = 0;
        for (p, g) in pts.iter().zip(&out) {
            let d = f.eval::<Dual>(p);
            let scale = d.g.iter().fold(d.v.abs(), |m, v| m.max(v.abs()));
            if !scale.is_finite() {
                continue;
            }
            compared += 1;
            assert!(
                close(g[0], d.v, scale),
                "{src} at {p:?}: value {} vs {}",
                g[0],
                d.v
            );
            for i in 0..3 {
                assert!(
                    close(g[i + 1], d.g[i], scale),
                    "{src} at {p:?}: d/dx{} {} vs {}",
                    i + 1,
                    g[i + 1],
                    d.g[i]
                );
            }
        }
        assert!(compared > 150, "{src}: {compared} points compared");
    }
    // φ of one variable, with φ″.
    let arg = Names::casimir_argument(&[("a".into(), 0.6)]);
    for src in [
        "c",
        "-c",
        "(c - a)^2/2",
        "c^2*exp(-c) + ln(c + 2)/c",
        "sqrt(c) * sin(c)^3 / (1 + c)",
        "c^(c/3)",
    ] {
        let f = Formula::parse(src, &arg).expect(src);
        let cs: Vec<f64> = (0..100).map(|i| 0.05 + 0.04 * f64::from(i)).collect();
        let input: Vec<[f32; 4]> = cs.iter().map(|&c| [c as f32, 0.0, 0.0, 0.0]).collect();
        let out = evaluate(&gpu, &second_fn("f", Some(&f)).expect(src), &input, true);
        for (&c, g) in cs.iter().zip(&out) {
            let hy = f.eval::<Hyper>(&[c]);
            let want = [hy.v, hy.g[0], hy.h[0][0]];
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..3 {
                assert!(
                    close(g[k], want[k], scale),
                    "{src} at c = {c}: lane {k}: {} vs {}",
                    g[k],
                    want[k]
                );
            }
        }
    }
}

/// The typed kernel's fates of `n` starts around `x0` (radius `radius`) and
/// the CPU's (DP5(4), rtol 1e-9), and how many agree.
fn typed_against_cpu(
    gpu: &Gpu,
    system: &casimir_core::custom::CustomSystem,
    x0: [f64; 3],
    radius: f64,
    n: usize,
) -> (Vec<casimir_core::custom_fate::CustomOutcome>, usize) {
    use casimir_core::custom_fate::{CustomSettler, map, starts};
    let h = system.energy(&x0);
    let view = casimir_core::custom::view_radius(&x0);
    let settler = CustomSettler::new(&system.equilibria(h, view), view);
    let (points, missed) = starts(system, &x0, radius, n);
    assert_eq!(missed, 0);
    let cpu = map(system, &settler, &points, 3000.0, 2);
    let (on_gpu, _) =
        casimir::native::headless::gpu_typed_fates(gpu, system, &settler, &points, 3000.0).unwrap();
    let same = cpu
        .iter()
        .zip(&on_gpu)
        .filter(|(a, b)| a.fate == b.fate)
        .count();
    (on_gpu, same)
}

fn preset(key: &str, phi: Option<&str>) -> casimir_core::custom::CustomSystem {
    let p = casimir_core::custom::Preset::named(key).unwrap();
    let mut spec = p.spec();
    if let Some(phi) = phi {
        phi.clone_into(&mut spec.phi);
        spec.parameters.push(("a".to_owned(), 0.1));
    }
    spec.compile(1.0).unwrap()
}

/// The rigid body typed as formulas splits between the two minor-axis ends
/// in interleaved spirals (radius 3: the whole ellipsoid): the typed kernel
/// gives the CPU's fate and the built-in shader's fate to ≥ 99 %.
/// Maxwell–Bloch: every start to its one stable equilibrium, and with
/// φ = (c − a)²/2 every start to the circle K = a where the torque vanishes
/// (the cycle test).
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn typed_fates_on_the_gpu_are_the_cpu_s_and_the_built_in_shader_s() {
    use casimir_core::custom_fate::CustomFate;
    let gpu = gpu();
    let n = 1000;
    let rigid = preset("rigid-body", None);
    let x0 = [-0.1, 0.2, 0.175];
    let (typed, same) = typed_against_cpu(&gpu, &rigid, x0, 3.0, n);
    assert!(
        same * 100 >= n * 99,
        "rigid body typed: {same} of {n} agree with the CPU"
    );
    let ends: Vec<usize> = [1, 2]
        .iter()
        .map(|&k| {
            typed
                .iter()
                .filter(|o| o.fate == CustomFate::Equilibrium(k))
                .count()
        })
        .collect();
    assert!(
        ends[0] > n / 4 && ends[1] > n / 4,
        "both minor ends are reached: {ends:?}"
    );
    // The built-in shader on the same starts: eq2 is −x₃'s end, eq3 +x₃'s.
    let body = casimir_core::RigidBody::new([4.0, 1.5, 1.0], casimir_core::Case::I, 1.0).unwrap();
    let starts: Vec<[f64; 3]> = typed.iter().map(|o| o.start).collect();
    let built_in = casimir::native::headless::gpu_fates(&gpu, &body, &starts, 3000.0).unwrap();
    let same = typed
        .iter()
        .zip(&built_in)
        .filter(|(t, b)| match t.fate {
            CustomFate::Equilibrium(1) => b.fate.label() == "-3",
            CustomFate::Equilibrium(2) => b.fate.label() == "+3",
            _ => false,
        })
        .count();
    assert!(
        same * 100 >= n * 99,
        "{same} of {n} agree with the built-in shader"
    );

    let mb = preset("maxwell-bloch", None);
    let (fates, same) = typed_against_cpu(&gpu, &mb, [0.5, 0.6, -0.4], 1.0, 400);
    assert!(same * 100 >= 400 * 99, "Maxwell–Bloch: {same} of 400 agree");
    assert!(fates.iter().all(|o| o.fate == CustomFate::Equilibrium(0)));
    let cycle = preset("maxwell-bloch", Some("(c - a)^2/2"));
    let (fates, same) = typed_against_cpu(&gpu, &cycle, [0.5, 0.6, -0.4], 1.0, 400);
    assert!(
        same * 100 >= 400 * 99,
        "Maxwell–Bloch with φ: {same} of 400 agree"
    );
    assert!(fates.iter().all(|o| o.fate == CustomFate::Cycle));
}

/// The app with `#system=rigid-body&fates=on`: once the first level of the
/// map is done it is drawn per fragment on the level surface — its two
/// minor ends' colours (code 2 dark red, code 3 light green) cover the
/// ellipsoid — in place of the level's orange glass; with the map off there
/// is none of either.
#[test]
#[ignore = "needs a GPU adapter that computes (lavapipe); run by scripts/check.sh"]
fn the_app_draws_a_typed_system_s_fate_map_on_its_level() {
    use casimir::app::{CasimirApp, Clock};
    let gpu = gpu();
    let shot = |fates: bool| {
        let mut app = CasimirApp::paper();
        app.load_hash(if fates {
            "#system=rigid-body&fates=on"
        } else {
            "#system=rigid-body"
        });
        app.clock = Clock::Fixed(0.0);
        // The level surfaces and the map's first level, computed here: a
        // headless app gets one render (a new renderer's texture each call).
        while !app.levels.idle() {
            app.levels.step(app.run.r3().unwrap(), 1.0);
        }
        if fates {
            let system = app.r3().unwrap().sim().custom_system().unwrap().clone();
            let x0 = app.r3().unwrap().setting().x0;
            while app.typed_fates.done.is_none() {
                app.typed_fates.step(&system, &x0, 1.0);
            }
        }
        let image = casimir::native::headless::render_app(&gpu, &mut app, (960, 600), 3).unwrap();
        let surface = app.momentum_view().surface.as_ref().map(|s| s.level);
        (image, surface)
    };
    let count = |image: &image::RgbaImage| {
        let rgb = |p: &image::Rgba<u8>| [p[0], p[1], p[2]].map(i32::from);
        let red = image
            .pixels()
            .map(rgb)
            .filter(|[r, g, b]| *r > 90 && *g < 60 && *b < 60 && *r > *g + 50)
            .count();
        let green = image
            .pixels()
            .map(rgb)
            .filter(|[r, g, b]| *g > 90 && *g > *r + 30 && *g > *b + 30)
            .count();
        (red, green)
    };
    let (on, level) = shot(true);
    assert_eq!(level, Some(Some(casimir::custom::fate_map::MAP_SLOT)));
    let (red, green) = count(&on);
    let (off, none) = shot(false);
    assert_eq!(none, None);
    let (red_off, green_off) = count(&off);
    eprintln!("map on: {red} dark red, {green} green pixels; off: {red_off}, {green_off}");
    // Measured on lavapipe at 960×600: 2702 and 7116 with the map (its
    // first level, 16×32), 256 and 120 without (the unstable equilibria's
    // red markers, the axes).
    assert!(red > 1500 && green > 3000, "{red} dark red, {green} green");
    assert!(
        red_off < 500 && green_off < 500,
        "{red_off} dark red, {green_off} green without the map"
    );
}
