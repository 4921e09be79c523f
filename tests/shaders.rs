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
                "cloud_splat.wgsl"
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
