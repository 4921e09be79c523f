//! Every scene shader (`shaders/common.wgsl` joined in front of its own file,
//! as the renderer builds it) parses and validates with naga, so a broken
//! shader fails here rather than in a user's browser; and naga's layout of the
//! shared uniform structs has exactly the size of their Rust mirrors, so the
//! two cannot drift apart. The GLSL ES capabilities that WebGL2 lacks are left
//! out of the validator's capability set on purpose.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::render::{DrawUniform, ViewUniform, shaders};

fn validate(name: &str, own: &str) -> naga::Module {
    let source = shaders::source(own);
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
    module
}

#[test]
fn every_shader_validates() {
    for (name, own, entry_points) in [
        (
            "mesh.wgsl",
            shaders::MESH,
            &["vs_main", "fs_main", "vs_surface", "fs_surface"][..],
        ),
        ("line.wgsl", shaders::LINE, &["vs_main", "fs_main"][..]),
        (
            "sprites.wgsl",
            shaders::SPRITES,
            &["vs_main", "fs_main", "vs_splat", "fs_splat"][..],
        ),
        ("cloud_splat.wgsl", shaders::CLOUD_SPLAT, &["cs_splat"][..]),
    ] {
        let module = validate(name, own);
        for entry_point in entry_points {
            assert!(
                module.entry_points.iter().any(|e| e.name == *entry_point),
                "{name} lacks {entry_point}"
            );
        }
    }
    // The compute shader stands alone (no common part; WebGL2 never builds it).
    let module = naga::front::wgsl::parse_str(shaders::CLOUD_ADVANCE).unwrap_or_else(|e| {
        panic!(
            "cloud_advance.wgsl: {}",
            e.emit_to_string(shaders::CLOUD_ADVANCE)
        )
    });
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| {
        panic!(
            "cloud_advance.wgsl: {}",
            e.emit_to_string(shaders::CLOUD_ADVANCE)
        )
    });
    assert!(module.entry_points.iter().any(|e| e.name == "cs_advance"));
    assert_eq!(
        wgsl_size(&module, "Params") as usize,
        std::mem::size_of::<casimir::render::cloud::AdvanceParams>(),
        "cloud_advance.wgsl's Params and AdvanceParams differ in size"
    );
    // Every .wgsl file in shaders/ is one of those or the common part.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for entry in std::fs::read_dir(&dir).expect("shaders/ exists") {
        let path = entry.expect("readable entry").path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            [
                "common.wgsl",
                "mesh.wgsl",
                "line.wgsl",
                "sprites.wgsl",
                "cloud_advance.wgsl",
                "cloud_splat.wgsl",
                "jets.wgsl",
                "typed_advance.wgsl",
                "rn_jets.wgsl",
                "rn_advance.wgsl"
            ]
            .contains(&name.as_str()),
            "{name} is not built by render::shaders"
        );
    }
}

/// The size naga gives the struct `name` in `module`.
fn wgsl_size(module: &naga::Module, name: &str) -> u32 {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    layouter[handle].size
}

#[test]
fn uniform_structs_match_their_rust_mirrors() {
    for own in [shaders::MESH, shaders::LINE] {
        let module = validate("shader", own);
        assert_eq!(
            wgsl_size(&module, "View") as usize,
            std::mem::size_of::<ViewUniform>()
        );
        assert_eq!(
            wgsl_size(&module, "Draw") as usize,
            std::mem::size_of::<DrawUniform>()
        );
    }
    // The check can fail: common.wgsl's Draw with one more field no longer
    // matches DrawUniform.
    let grown = shaders::COMMON.replace(
        "extra: vec4<f32>,",
        "extra: vec4<f32>,\n    more: vec4<f32>,",
    );
    let source = format!("{grown}\n{}", shaders::LINE);
    let module = naga::front::wgsl::parse_str(&source).expect("parses");
    assert_ne!(
        wgsl_size(&module, "Draw") as usize,
        std::mem::size_of::<DrawUniform>()
    );
}

/// Where a value comes from, for [`uniform_branches`]: ordered so that the
/// source of an expression is the largest of its operands'.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Source {
    /// Literals and constants, and local variables (a loop counter: lavapipe
    /// inlines uniform trip counts too).
    Constant,
    /// A uniform buffer (and constants).
    Uniform,
    /// Anything else: inputs, storage, textures, calls.
    Varying,
}

fn source_of(
    module: &naga::Module,
    f: &naga::Function,
    e: naga::Handle<naga::Expression>,
) -> Source {
    use naga::Expression as E;
    let s = |h| source_of(module, f, h);
    match &f.expressions[e] {
        E::Literal(_) | E::Constant(_) | E::Override(_) | E::ZeroValue(_) | E::LocalVariable(_) => {
            Source::Constant
        }
        E::GlobalVariable(g)
            if module.global_variables[*g].space == naga::AddressSpace::Uniform =>
        {
            Source::Uniform
        }
        E::Compose { components, .. } => components
            .iter()
            .map(|&c| s(c))
            .max()
            .unwrap_or(Source::Constant),
        E::Access { base, index } => s(*base).max(s(*index)),
        E::AccessIndex { base, .. } => s(*base),
        E::Splat { value, .. } => s(*value),
        E::Swizzle { vector, .. } => s(*vector),
        E::Load { pointer } => s(*pointer),
        E::Unary { expr, .. } | E::As { expr, .. } => s(*expr),
        E::Relational { argument, .. } => s(*argument),
        E::Binary { left, right, .. } => s(*left).max(s(*right)),
        E::Select {
            condition,
            accept,
            reject,
        } => s(*condition).max(s(*accept)).max(s(*reject)),
        E::Math {
            arg,
            arg1,
            arg2,
            arg3,
            ..
        } => [Some(*arg), *arg1, *arg2, *arg3]
            .into_iter()
            .flatten()
            .map(s)
            .max()
            .unwrap_or(Source::Constant),
        _ => Source::Varying,
    }
}

/// The lines (in `source`) of the branches and loop exits of `module` whose
/// condition comes from uniforms alone. In a compute shader lavapipe
/// compiled such a shader again with the uniform's value inlined, at every
/// dispatch: ~1.5–2 ms each, the largest cost of a cloud frame before it was
/// found (`cargo bench --bench frame`: the frame with a one-particle cloud
/// went from 14.4–14.8 to 11.5–12.4 ms). The compute shaders select between
/// outcomes or read such values from storage instead. (The render shaders'
/// branches on uniforms showed no such cost: frames without a cloud did not
/// get faster when they were removed, so they stay.)
fn uniform_branches(module: &naga::Module, source: &str) -> Vec<String> {
    let mut found = Vec::new();
    let functions = module
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter().map(|e| &e.function));
    for f in functions {
        visit(module, f, &f.body, false, false, &mut |f, statement, _| {
            let condition = match statement {
                naga::Statement::If { condition, .. } => Some(*condition),
                naga::Statement::Switch { selector, .. } => Some(*selector),
                naga::Statement::Loop { break_if, .. } => *break_if,
                _ => None,
            };
            if let Some(e) = condition.filter(|&e| source_of(module, f, e) == Source::Uniform) {
                found.push(source_line(source, f, e));
            }
        });
    }
    found
}

/// `"line N: text"`, the line of `source` where expression `e` of `f` is.
fn source_line(source: &str, f: &naga::Function, e: naga::Handle<naga::Expression>) -> String {
    let line = f.expressions.get_span(e).location(source).line_number;
    let text = source.lines().nth(line as usize - 1).unwrap_or("").trim();
    format!("line {line}: {text}")
}

/// Calls `each` on every statement of `block` (of `f`) and of the blocks
/// nested in it, with whether it runs in a loop (`looped`, or inside a loop
/// of `block`); with `follow_calls`, also on the statements of the functions
/// called in a loop, as in one.
fn visit(
    module: &naga::Module,
    f: &naga::Function,
    block: &naga::Block,
    looped: bool,
    follow_calls: bool,
    each: &mut dyn FnMut(&naga::Function, &naga::Statement, bool),
) {
    for statement in block.iter() {
        each(f, statement, looped);
        let mut nested =
            |b: &naga::Block, looped: bool| visit(module, f, b, looped, follow_calls, each);
        match statement {
            naga::Statement::Block(b) => nested(b, looped),
            naga::Statement::If { accept, reject, .. } => {
                nested(accept, looped);
                nested(reject, looped);
            }
            naga::Statement::Switch { cases, .. } => {
                for case in cases {
                    nested(&case.body, looped);
                }
            }
            naga::Statement::Loop {
                body, continuing, ..
            } => {
                nested(body, true);
                nested(continuing, true);
            }
            naga::Statement::Call { function, .. } if follow_calls && looped => {
                let callee = &module.functions[*function];
                visit(module, callee, &callee.body, true, follow_calls, each);
            }
            _ => {}
        }
    }
}

/// The compute shaders as the renderer builds them: name, source and module
/// (a typed system's advance for each preset).
fn compute_shaders() -> Vec<(String, String, naga::Module)> {
    let mut all = vec![
        (
            "cloud_splat.wgsl".to_owned(),
            shaders::source(shaders::CLOUD_SPLAT),
        ),
        (
            "cloud_advance.wgsl".to_owned(),
            shaders::CLOUD_ADVANCE.to_owned(),
        ),
    ];
    for p in casimir_core::custom::PRESETS {
        let system = p.spec().compile(1.0).expect("a preset compiles");
        let source = casimir::render::typed_kernel::shader_source(&system).expect("has WGSL");
        all.push((format!("typed_advance.wgsl ({})", p.key), source));
    }
    for p in &casimir_core::poisson::presets::POISSON_PRESETS {
        let system = p.spec().compile(1.0).expect("a preset compiles");
        let source = casimir::render::rn_kernel::shader_source(&system).expect("has WGSL");
        all.push((format!("rn_advance.wgsl ({})", p.key), source));
    }
    all.into_iter()
        .map(|(name, source)| {
            let module = naga::front::wgsl::parse_str(&source).expect("parses");
            (name, source, module)
        })
        .collect()
}

#[test]
fn no_compute_shader_branches_on_uniforms_alone() {
    for (name, source, module) in compute_shaders() {
        let found = uniform_branches(&module, &source);
        assert!(
            found.is_empty(),
            "{name} branches on uniforms alone: {found:#?}"
        );
    }
    // The check can fail: branches like those this test was written against
    // (the colouring in sprite_rgb, the advance's loops over a uniform
    // count) are found; one that also reads an input is not.
    let source = format!(
        "{}\n{}",
        shaders::COMMON,
        "@fragment fn fs(@location(0) v: f32) -> @location(0) vec4<f32> {
            var c = vec4<f32>(0.0);
            if draw.params.y > 1.5 { c.x = 1.0; } else if draw.params.y > 0.5 { c.y = 1.0; }
            if draw.params.z > 0.5 { return draw.color; }
            for (var i = 0u; i < u32(draw.extra.x); i++) { c.z += 0.1; }
            if v > draw.params.x { c.w = 1.0; }
            return c;
        }"
    );
    let module = naga::front::wgsl::parse_str(&source).expect("parses");
    let found = uniform_branches(&module, &source);
    assert_eq!(found.len(), 4, "{found:#?}");
    assert!(found.iter().all(|f| !f.contains("v > draw")), "{found:#?}");
}

/// Whether `e` is a pointer into a storage buffer the shader only reads.
fn in_read_only_storage(
    module: &naga::Module,
    f: &naga::Function,
    e: naga::Handle<naga::Expression>,
) -> bool {
    match &f.expressions[e] {
        naga::Expression::GlobalVariable(g) => matches!(
            module.global_variables[*g].space,
            naga::AddressSpace::Storage { access } if !access.contains(naga::StorageAccess::STORE)
        ),
        naga::Expression::Access { base, .. } | naga::Expression::AccessIndex { base, .. } => {
            in_read_only_storage(module, f, *base)
        }
        _ => false,
    }
}

/// The lines (in `source`) where a loop of `module`, or a function called in
/// one, reads a read-only storage buffer. On lavapipe such a read is a masked
/// per-lane load that LLVM cannot move out of the loop: the cloud's advance,
/// which read its parameters from storage in every field evaluation, ran at
/// 2.2×10⁷ particle-steps/s, and 1.1×10⁸ once it read them once
/// (`casimir fate --n 20000 --t-max 400 --device gpu`, the same fates to the
/// bit). Parameters that do not change are read once, before the loop.
fn storage_reads_in_loops(module: &naga::Module, source: &str) -> Vec<String> {
    let mut found = Vec::new();
    for entry in &module.entry_points {
        let f = &entry.function;
        visit(
            module,
            f,
            &f.body,
            false,
            true,
            &mut |f, statement, looped| {
                let naga::Statement::Emit(range) = statement else {
                    return;
                };
                for e in range.clone().filter(|_| looped) {
                    if let naga::Expression::Load { pointer } = f.expressions[e]
                        && in_read_only_storage(module, f, pointer)
                    {
                        found.push(source_line(source, f, e));
                    }
                }
            },
        );
    }
    found.sort();
    found.dedup();
    found
}

#[test]
fn no_compute_loop_reads_read_only_storage() {
    for (name, source, module) in compute_shaders() {
        let found = storage_reads_in_loops(&module, &source);
        assert!(
            found.is_empty(),
            "{name} reads read-only storage in a loop: {found:#?}"
        );
    }
    // The check can fail: a read in a function called in a loop (as the
    // advance's field evaluation read its parameters) and one in the loop
    // itself are found; one before the loop, and a write, are not.
    let source = "
        @group(0) @binding(0) var<storage, read> p: vec4<f32>;
        @group(0) @binding(1) var<storage, read_write> out: array<f32>;
        fn f(x: f32) -> f32 { return x * p.x; }
        @compute @workgroup_size(1) fn cs() {
            let once = p.w;
            var x = 0.0;
            for (var i = 0u; i < 4u; i++) {
                x = f(x) + p.y + once;
                out[i] = x;
            }
        }";
    let module = naga::front::wgsl::parse_str(source).expect("parses");
    let found = storage_reads_in_loops(&module, source);
    assert_eq!(found.len(), 2, "{found:#?}");
    assert!(found[0].contains("x * p.x"), "{found:#?}");
    assert!(found[1].contains("p.y"), "{found:#?}");
}

/// Validates a kernel's whole advance shader with naga, and checks its
/// `Params` against the Rust mirror's size.
fn validate_kernel(source: &str, mirror: usize, name: &str) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| format!("parse: {}", e.emit_to_string(source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| format!("validate: {}", e.emit_to_string(source)))?;
    assert!(module.entry_points.iter().any(|e| e.name == "cs_advance"));
    assert_eq!(
        wgsl_size(&module, "Params") as usize,
        mirror,
        "{name}'s Params and its Rust mirror differ in size"
    );
    Ok(())
}

/// A typed system's advance shader, validated ([`validate_kernel`]).
fn validate_typed(system: &casimir_core::custom::CustomSystem) -> Result<(), String> {
    let source = casimir::render::typed_kernel::shader_source(system)?;
    validate_kernel(
        &source,
        std::mem::size_of::<casimir::render::typed_kernel::TypedParams>(),
        "typed_advance.wgsl",
    )
}

/// A system on ℝⁿ's advance shader, validated ([`validate_kernel`]).
fn validate_rn(system: &casimir_core::poisson::PoissonSystem) -> Result<(), String> {
    let source = casimir::render::rn_kernel::shader_source(system)?;
    validate_kernel(
        &source,
        std::mem::size_of::<casimir::render::rn_kernel::RnParams>(),
        "rn_advance.wgsl",
    )
}

#[test]
fn every_rn_preset_s_kernel_validates_and_a_broken_one_does_not() {
    for p in &casimir_core::poisson::presets::POISSON_PRESETS {
        let system = p.spec().compile(1.0).expect("a preset compiles");
        validate_rn(&system).unwrap_or_else(|e| panic!("{}: {e}", p.key));
    }
    // The check can fail: the field returning a jet where a state is due.
    let system = casimir_core::poisson::presets::POISSON_PRESETS[0]
        .spec()
        .compile(1.0)
        .expect("compiles");
    let source = casimir::render::rn_kernel::shader_source(&system)
        .expect("has WGSL")
        .replace(
            "    return f - pc * (k * m_dot(gh, gh));",
            "    return h_r(x);",
        );
    let module = naga::front::wgsl::parse_str(&source).expect("parses");
    assert!(
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty()
        )
        .validate(&module)
        .is_err()
    );
}

#[test]
fn every_preset_s_typed_kernel_validates() {
    for p in casimir_core::custom::PRESETS {
        let system = p.spec().compile(1.0).expect("a preset compiles");
        validate_typed(&system).unwrap_or_else(|e| panic!("{}: {e}", p.key));
    }
    // The check can fail: a generated function that returns the wrong jet.
    let system = casimir_core::custom::PRESETS[0]
        .spec()
        .compile(1.0)
        .expect("compiles");
    let source = casimir::render::typed_kernel::shader_source(&system)
        .expect("has WGSL")
        .replace(
            "fn phi_jet(c: f32) -> vec3<f32> {\n    return vec3<f32>(c, 1.0, 0.0);",
            "fn phi_jet(c: f32) -> vec3<f32> {\n    return vec4<f32>(c, 1.0, 0.0, 0.0);",
        );
    let module = naga::front::wgsl::parse_str(&source).expect("parses");
    assert!(
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty()
        )
        .validate(&module)
        .is_err()
    );
}

const FUNCS: [&str; 10] = [
    "sqrt", "exp", "ln", "sin", "cos", "tan", "sinh", "cosh", "tanh", "abs",
];
const OPERATORS: [&str; 5] = ["+", "-", "*", "/", "^"];

/// A random formula of the grammar (docs/typed-systems.md) in `vars`.
fn formula(vars: &'static [&'static str]) -> impl proptest::strategy::Strategy<Value = String> {
    use proptest::prelude::*;
    let leaf = prop_oneof![
        proptest::sample::select(vars).prop_map(str::to_owned),
        (-50i32..50).prop_map(|n| format!("{}", f64::from(n) / 8.0)),
        Just("pi".to_owned()),
        Just("1e-3".to_owned()),
    ];
    leaf.prop_recursive(5, 40, 3, |inner| {
        prop_oneof![
            (
                inner.clone(),
                inner.clone(),
                proptest::sample::select(&OPERATORS[..])
            )
                .prop_map(|(a, b, op)| format!("({a}) {op} ({b})")),
            (inner.clone(), -4i32..6).prop_map(|(a, n)| format!("({a})^{n}")),
            (inner.clone(), proptest::sample::select(&FUNCS[..]))
                .prop_map(|(a, f)| format!("{f}({a})")),
            inner.prop_map(|a| format!("-({a})")),
        ]
    })
}

/// Any system of the grammar compiles to a shader naga accepts, or is
/// refused with a reason (a constant out of f32's range, a tape too long);
/// of 64 drawn (a fixed seed), those that compile are counted, and most of
/// them must give a shader (a generator that only made refused systems, or a
/// compiler that refused everything, would pass the per-system test alone).
#[test]
fn random_typed_systems_compile_to_valid_wgsl_or_say_why_not() {
    use proptest::strategy::{Strategy, ValueTree};
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut compiled, mut shaders) = (0, 0);
    for _ in 0..64 {
        let draw = |vars: &'static [&'static str],
                    runner: &mut proptest::test_runner::TestRunner| {
            formula(vars).new_tree(runner).expect("a formula").current()
        };
        let spec = casimir_core::custom::SystemSpec {
            hamiltonian: draw(&["x", "y", "z", "x1"], &mut runner),
            casimir: draw(&["x", "y", "z"], &mut runner),
            phi: draw(&["c"], &mut runner),
            parameters: Vec::new(),
        };
        let Ok(system) = spec.compile(1.0) else {
            continue;
        };
        compiled += 1;
        match validate_typed(&system) {
            Ok(()) => shaders += 1,
            Err(e) => {
                assert!(
                    !e.starts_with("parse") && !e.starts_with("validate"),
                    "{spec:?}: {e}"
                );
                assert!(e.contains("finite f32") || e.contains("at most"), "{e}");
            }
        }
    }
    eprintln!("{compiled} of 64 random systems compile; {shaders} of them give a valid shader");
    assert!(
        compiled >= 32,
        "only {compiled} of 64 random systems compile"
    );
    assert!(
        shaders * 4 >= compiled * 3,
        "only {shaders} of {compiled} give a shader"
    );
}
