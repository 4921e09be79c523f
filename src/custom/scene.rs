//! The momentum view of a custom Hamilton–Poisson system.
//!
//! A custom system has no ellipsoid or sphere in closed form, so the view
//! shows what [`crate::custom::levels::LevelJob`] has computed: the level surfaces
//! `H = h` (orange glass, the same colour as the rigid body's energy
//! ellipsoid) and `K = K(x(t))` (blue glass, as the momentum sphere), clipped
//! to the view box drawn around them, the equilibria on the level coloured by
//! Theorem 3.4's verdict (teal asymptotically stable, red unstable, grey
//! undecided), Theorem 3.4's certified neighbourhoods outlined in warm
//! white, the trajectory and the current state. Lengths are in units of
//! the box's half side, [`casimir_core::custom::view_radius`].

use casimir_core::custom::Stability;
use glam::{Mat4, Vec3};

use crate::custom::levels::{LevelJob, LevelMesh};
use crate::live::run::Run;
use crate::render::draw_data::LevelSurface;
use crate::render::{LineStyle, MeshDraw, MeshKind, OrbitCamera, Pass, View3d, ViewRect};
use crate::scene::{
    ELLIPSOID, SPHERE, STABLE, SceneOptions, UNSTABLE, begin_view, ink, marker, momentum_scale,
    trajectory, v3,
};

const UNDECIDED: [f32; 4] = [0.5, 0.5, 0.5, 1.0];

fn level(view: &mut View3d, slot: u8, mesh: &LevelMesh, scale: f32, color: [f32; 4]) {
    view.levels.push(LevelSurface {
        slot,
        id: mesh.id,
        vertices: mesh.vertices.clone(),
        indices: mesh.indices.clone(),
    });
    view.mesh(MeshDraw {
        kind: MeshKind::Level(slot),
        model: Mat4::from_scale(Vec3::splat(scale)),
        color,
        pass: Pass::Translucent,
        specular: 0.25,
        rim: 0.8,
        // Level surfaces may be open (planes, saddles): show both sides.
        double_sided: true,
        grid: None,
    });
}

/// Fills `view` with the picture of a custom run.
pub fn custom_view(
    view: &mut View3d,
    run: &Run,
    levels: &LevelJob,
    camera: &OrbitCamera,
    viewport: ViewRect,
    options: &SceneOptions,
) {
    begin_view(view, camera, viewport);
    let Some(system) = run.sim().custom_system() else {
        return;
    };
    let scale = momentum_scale(run);
    let ppp = options.pixels_per_point;
    // The view box (the surfaces are clipped to it) and the coordinate axes.
    crate::scene::box_and_axes(view, crate::scene::CUSTOM_BOX as f32, ppp, options.dark);
    let s = scale as f32;
    if let Some(mesh) = &levels.energy {
        level(view, 0, mesh, s, ELLIPSOID);
    }
    if let Some(mesh) = &levels.casimir {
        level(view, 1, mesh, s, SPHERE);
    }
    // Theorem 3.4's certified neighbourhoods, outlined on the level.
    if let Some(c) = &levels.certified {
        for line in &c.contours {
            view.polyline(
                line.iter().map(|p| (v3(p, scale), 0.0)),
                LineStyle::flat([1.0, 0.96, 0.82, 1.0], 2.0 * ppp, 0.5),
            );
        }
    }
    for e in levels.equilibria.iter().flatten() {
        let color = match e.stability {
            Stability::Asymptotic => STABLE,
            Stability::Repelling | Stability::Saddle => UNSTABLE,
            Stability::Undecided => UNDECIDED,
        };
        view.mesh(marker(v3(&e.x, scale), 0.028, color));
    }
    let system = system.clone();
    trajectory(view, run, viewport, scale, options, &|x| {
        system.dissipated_casimir(x)
    });
    view.mesh(marker(
        v3(&run.sim().momentum(), scale),
        0.035,
        ink(options.dark),
    ));
}
