//! Builds the renderer's plain draw data from a [`Run`].
//!
//! The momentum view is drawn in units of the largest semi-axis of the energy
//! ellipsoid `H = h` (semi-axes `√(2Iᵢh)`), so the picture has the same size
//! whatever the energy. It shows the translucent ellipsoid with faint
//! latitude/longitude lines, the momentum sphere `|x| = √(2C₀(t))` (and the
//! initial one as a faint ghost), the free-body separatrices — the two great
//! circles of the sphere `|x|² = 2I₂h` in the planes
//! `x_minor = ±κ·x_major`, `κ² = (1/I₂ − 1/I_major)/(1/I_minor − 1/I₂)` — the
//! principal axes with their six equilibria (stable teal, unstable red), the
//! curves where the critical sphere `φ′(C₀) = 0` cuts the level (amber), the
//! predicted limit in gold, the trajectory coloured by time or by `C`, and the
//! current state. The body view shows the body turned by the attitude
//! quaternion, and the angular momentum `Rx` and angular velocity `Rω` in the
//! space frame.

pub mod poisson;

use casimir_core::attitude::to_quat;
use casimir_core::{AxisKind, Prediction};
use glam::{DVec3, Mat4, Quat, Vec3};

use crate::live::run::Run;
use crate::render::{
    LineStyle, MeshDraw, MeshKind, OrbitCamera, Pass, SurfaceGrid, View3d, ViewRect,
};

/// How the trajectory is coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrailColoring {
    /// By time, old to new.
    Time,
    /// By the value of the case's Casimir.
    Casimir,
}

/// What the user chose to show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneOptions {
    /// Trajectory colouring.
    pub coloring: TrailColoring,
    /// Show the initial momentum sphere as a ghost.
    pub ghost_sphere: bool,
    /// Show the separatrices.
    pub separatrices: bool,
    /// Colour the energy ellipsoid by the fate map.
    pub fate_map: bool,
    /// Physical pixels per logical point (line widths scale with it).
    pub pixels_per_point: f32,
    /// Draw for the dark theme (background and ink).
    pub dark: bool,
}

impl Default for SceneOptions {
    fn default() -> Self {
        Self {
            coloring: TrailColoring::Time,
            ghost_sphere: true,
            separatrices: true,
            fate_map: false,
            pixels_per_point: 1.0,
            dark: false,
        }
    }
}

/// The background of the 3D views in the light theme (a warm paper white).
pub const BACKGROUND: [f32; 4] = [0.972, 0.965, 0.949, 1.0];
/// The background in the dark theme (a blue-black, egui's dark panel tone).
pub const BACKGROUND_DARK: [f32; 4] = [0.106, 0.110, 0.125, 1.0];
const INK: [f32; 4] = [0.16, 0.17, 0.2, 1.0];
const INK_DARK: [f32; 4] = [0.86, 0.87, 0.90, 1.0];

/// The background of the theme.
#[must_use]
pub fn background(dark: bool) -> [f32; 4] {
    if dark { BACKGROUND_DARK } else { BACKGROUND }
}

/// The ink of lines and the state marker in the theme.
#[must_use]
pub fn ink(dark: bool) -> [f32; 4] {
    if dark { INK_DARK } else { INK }
}
pub(crate) const ELLIPSOID: [f32; 4] = [0.93, 0.60, 0.28, 0.30];
pub(crate) const SPHERE: [f32; 4] = [0.26, 0.48, 0.86, 0.20];
pub(crate) const STABLE: [f32; 4] = [0.05, 0.55, 0.50, 1.0];
pub(crate) const UNSTABLE: [f32; 4] = [0.82, 0.18, 0.20, 1.0];
const LIMIT: [f32; 4] = [0.98, 0.72, 0.05, 1.0];
const CRITICAL: [f32; 4] = [0.86, 0.55, 0.0, 0.95];
pub(crate) const AXIS_COLORS: [[f32; 4]; 3] = [
    [0.75, 0.25, 0.25, 0.85],
    [0.25, 0.6, 0.3, 0.85],
    [0.25, 0.35, 0.8, 0.85],
];
const MOMENTUM_ARROW: [f32; 4] = [0.9, 0.55, 0.1, 1.0];
const OMEGA_ARROW: [f32; 4] = [0.5, 0.3, 0.75, 1.0];

/// The momentum view's share of the 3D area's width (the body view has the rest).
pub const MOMENTUM_SHARE: f32 = 0.62;

/// Splits a 3D area into the momentum view (left, [`MOMENTUM_SHARE`]) and the body view.
#[must_use]
pub fn layout(area: ViewRect) -> (ViewRect, ViewRect) {
    let split = (area.width * MOMENTUM_SHARE).round();
    (
        ViewRect {
            width: split,
            ..area
        },
        ViewRect {
            x: area.x + split,
            width: area.width - split,
            ..area
        },
    )
}

/// Splits a 3D area into the momentum view (top, [`MOMENTUM_SHARE`] of the
/// height) and the body view below it: a tablet in portrait.
#[must_use]
pub fn stacked(area: ViewRect) -> (ViewRect, ViewRect) {
    let split = (area.height * MOMENTUM_SHARE).round();
    (
        ViewRect {
            height: split,
            ..area
        },
        ViewRect {
            y: area.y + split,
            height: area.height - split,
            ..area
        },
    )
}

pub(crate) fn v3(x: &[f64; 3], scale: f64) -> Vec3 {
    (glam::DVec3::from_array(*x) * scale).as_vec3()
}

fn circle(
    center: Vec3,
    u: Vec3,
    v: Vec3,
    radius: f32,
    n: usize,
) -> impl Iterator<Item = (Vec3, f32)> {
    (0..=n).map(move |i| {
        let a = std::f32::consts::TAU * i as f32 / n as f32;
        (center + (u * a.cos() + v * a.sin()) * radius, 0.0)
    })
}

pub(crate) fn faint(width: f32, alpha: f32, ppp: f32, ink: [f32; 4]) -> LineStyle {
    LineStyle::flat([ink[0], ink[1], ink[2], alpha], width * ppp, 0.7)
}

/// Starts a view: clears it and sets the camera and light (a key light over
/// the viewer's shoulder); the background is the clear colour of the whole
/// target, [`BACKGROUND`].
pub(crate) fn begin_view(view: &mut View3d, camera: &OrbitCamera, viewport: ViewRect) {
    view.clear();
    view.view_proj = camera.view_proj(1.0, viewport.aspect());
    view.eye = camera.eye(1.0);
    view.light = Vec3::new(0.4, 0.3, 0.85) + view.eye.normalize() * 0.6;
}

/// The momentum sphere's glass, of radius `radius` about the origin.
pub(crate) fn sphere_glass(radius: f32) -> MeshDraw {
    MeshDraw {
        kind: MeshKind::Sphere,
        model: Mat4::from_scale(Vec3::splat(radius)),
        color: SPHERE,
        pass: Pass::Translucent,
        specular: 0.3,
        rim: 0.8,
        // Its far half is seen through both front faces and adds little; one
        // blended pass fewer keeps CPU adapters interactive.
        double_sided: false,
        grid: None,
    }
}

/// The view box of half side `b` (faint edges) and the coordinate axes
/// through it, as the typed and the ℝⁿ views draw them.
pub(crate) fn box_and_axes(view: &mut View3d, b: f32, ppp: f32, dark: bool) {
    let corner = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { -b } else { b },
            if i & 2 == 0 { -b } else { b },
            if i & 4 == 0 { -b } else { b },
        )
    };
    for a in 0..8u32 {
        for bit in [1u32, 2, 4] {
            if a & bit == 0 {
                view.polyline(
                    [(corner(a), 0.0), (corner(a | bit), 0.0)],
                    faint(1.0, 0.35, ppp, ink(dark)),
                );
            }
        }
    }
    for (axis, color) in AXIS_COLORS.iter().enumerate() {
        let mut e = Vec3::ZERO;
        e[axis] = b;
        view.polyline(
            [(-e, 0.0), (e, 0.0)],
            LineStyle::flat(*color, 1.5 * ppp, 0.5),
        );
    }
}

pub(crate) fn marker(center: Vec3, radius: f32, color: [f32; 4]) -> MeshDraw {
    MeshDraw {
        kind: MeshKind::SmallSphere,
        model: Mat4::from_translation(center) * Mat4::from_scale(Vec3::splat(radius)),
        color,
        pass: Pass::Opaque,
        specular: 0.35,
        rim: 0.0,
        double_sided: false,
        grid: None,
    }
}

/// The energy ellipsoid (semi-axes `semi`, in view units) with its grid of
/// latitudes (every π/8) and meridians (every π/12), drawn by the glass's
/// own shader ([`SurfaceGrid`]).
fn energy_ellipsoid(view: &mut View3d, semi_f: Vec3, ppp: f32, ink: [f32; 4]) {
    view.mesh(MeshDraw {
        kind: MeshKind::Sphere,
        model: Mat4::from_scale(semi_f),
        color: ELLIPSOID,
        pass: Pass::Translucent,
        specular: 0.25,
        rim: 0.9,
        double_sided: true,
        grid: Some(ellipsoid_grid(ppp, ink)),
    });
}

/// The energy ellipsoid's grid: faint lines one point wide.
fn ellipsoid_grid(ppp: f32, ink: [f32; 4]) -> SurfaceGrid {
    let style = faint(1.0, 0.22, ppp, ink);
    SurfaceGrid {
        color: style.color,
        width: style.width,
        back_dim: style.back_dim,
        latitudes: 8,
        meridians: 12,
    }
}

/// Puts a finished fate map (its grid as a texture) on the energy
/// ellipsoid of a momentum view built by [`momentum_view`]: the opaque
/// coloured surface replaces the translucent glass (the only double-sided
/// mesh there) and draws its grid, a hair inside it so the lines on it stay
/// on top.
pub fn attach_fate_map(
    view: &mut View3d,
    run: &Run,
    fates: &std::sync::Arc<crate::render::FateTexture>,
    id: u64,
) {
    let h = run.sim().initial_energy().max(1e-300);
    let scale = momentum_scale(run);
    let semi = run
        .sim()
        .body()
        .inertia()
        .map(|i| ((2.0 * i * h).sqrt() * scale * 0.998) as f32);
    let glass = view
        .meshes
        .iter()
        .position(|m| m.kind == MeshKind::Sphere && m.double_sided);
    let grid = glass.and_then(|i| view.meshes.remove(i).grid);
    view.surface = Some(crate::render::SurfaceDraw {
        id,
        fates: std::sync::Arc::clone(fates),
        model: Mat4::from_scale(Vec3::from_array(semi)),
        grid,
        level: None,
    });
}

/// Half the side of a custom system's view box, in view units.
pub const CUSTOM_BOX: f64 = 0.62;

/// View units per momentum unit in the momentum view: one over the largest
/// semi-axis `√(2I_max h)` of the energy ellipsoid.
#[must_use]
pub fn momentum_scale(run: &Run) -> f64 {
    let sim = run.sim();
    if sim.custom_system().is_some() {
        // A custom system is shown in its view box, half side 2|x₀|, drawn
        // 0.62 across so that the whole box fits the default camera.
        return CUSTOM_BOX / casimir_core::custom::view_radius(&run.setting().x0);
    }
    let h = sim.initial_energy().max(1e-300);
    let radius = sim
        .body()
        .inertia()
        .iter()
        .map(|i| (2.0 * i * h).sqrt())
        .fold(0.0, f64::max)
        .max(1e-150);
    1.0 / radius
}

/// Fills `view` with the momentum-space picture of `run`.
pub fn momentum_view(
    view: &mut View3d,
    run: &Run,
    camera: &OrbitCamera,
    viewport: ViewRect,
    options: &SceneOptions,
) {
    begin_view(view, camera, viewport);
    let sim = run.sim();
    let body = sim.body();
    let inertia = body.inertia();
    let h = sim.initial_energy().max(1e-300);
    let semi: [f64; 3] = inertia.map(|i| (2.0 * i * h).sqrt());
    let scale = momentum_scale(run);
    let ppp = options.pixels_per_point;
    let semi_f = glam::DVec3::from_array(semi).as_vec3() * scale as f32;

    energy_ellipsoid(view, semi_f, ppp, ink(options.dark));

    // Momentum spheres: now (translucent) and at t = 0 (ghost circles).
    let x = sim.momentum();
    let r_now = (casimir_core::vector::norm(&x) * scale) as f32;
    view.mesh(sphere_glass(r_now));
    if options.ghost_sphere {
        let r0 = (casimir_core::vector::norm(&run.setting().x0) * scale) as f32;
        for (u, v) in [(Vec3::X, Vec3::Y), (Vec3::Y, Vec3::Z), (Vec3::Z, Vec3::X)] {
            view.polyline(
                circle(Vec3::ZERO, u, v, r0, 128),
                LineStyle::flat([0.26, 0.48, 0.86, 0.45], 1.2 * ppp, 0.6),
            );
        }
    }

    // Separatrices: great circles of |x|² = 2I₂h through the middle axis.
    let [minor, middle, major] = body.axes_by_moment();
    let (i_minor, i2, i_major) = (inertia[minor], inertia[middle], inertia[major]);
    if options.separatrices && i_minor < i2 && i2 < i_major {
        let kappa = ((1.0 / i2 - 1.0 / i_major) / (1.0 / i_minor - 1.0 / i2)).sqrt();
        let r_sep = ((2.0 * i2 * h).sqrt() * scale) as f32;
        let mut e_mid = Vec3::ZERO;
        e_mid[middle] = 1.0;
        for sign in [1.0_f32, -1.0] {
            let mut u = Vec3::ZERO;
            u[major] = 1.0;
            u[minor] = sign * kappa as f32;
            view.polyline(
                circle(Vec3::ZERO, e_mid, u.normalize(), r_sep, 192),
                LineStyle::flat([0.35, 0.2, 0.45, 0.75], 1.6 * ppp, 0.6),
            );
        }
    }

    // The critical sphere's curves on the level (Case III, the Remark): where
    // the torque vanishes and a trajectory may end on a free-body orbit.
    for curve in casimir_core::fate::critical_curves(body, h, 256) {
        view.polyline(
            curve.iter().map(|x| (v3(x, scale), 0.0)),
            LineStyle::flat(CRITICAL, 2.4 * ppp, 0.6),
        );
    }

    // Principal axes and the six equilibria on this level.
    for axis in 0..3 {
        let mut e = Vec3::ZERO;
        e[axis] = 1.0;
        let reach = semi_f[axis] + 0.25;
        view.polyline(
            [(-e * reach, 0.0), (e * reach, 0.0)],
            LineStyle::flat(AXIS_COLORS[axis], 1.5 * ppp, 0.5),
        );
    }
    let limit = run.prediction();
    for eq in body.equilibria(h) {
        let color = if eq.axis == AxisKind::Middle {
            UNSTABLE
        } else {
            STABLE
        };
        view.mesh(marker(v3(&eq.point, scale), 0.028, color));
    }
    match limit {
        Prediction::Equilibrium { point, .. } => view.mesh(marker(v3(&point, scale), 0.05, LIMIT)),
        Prediction::EitherEnd {
            index, magnitude, ..
        } => {
            for sign in [1.0, -1.0] {
                let mut p = [0.0; 3];
                p[index] = sign * magnitude;
                view.mesh(marker(
                    v3(&p, scale),
                    0.042,
                    [LIMIT[0], LIMIT[1], LIMIT[2], 1.0],
                ));
            }
        }
        _ => {}
    }

    let body = *body;
    trajectory(view, run, viewport, scale, options, &|x| {
        body.case_casimir(x)
    });
    view.mesh(marker(v3(&x, scale), 0.035, ink(options.dark)));
}

/// The trajectory, oldest to newest, thinned to about one point per pixel of
/// screen travel (a 100 000-point trail is mostly sub-pixel steps), coloured
/// by time or by `C`.
pub(crate) fn trajectory(
    view: &mut View3d,
    run: &Run,
    viewport: ViewRect,
    scale: f64,
    options: &SceneOptions,
    casimir: &dyn Fn(&[f64; 3]) -> f64,
) {
    let trail = &run.trail;
    let ppp = options.pixels_per_point;
    if trail.len() >= 2 {
        let t_now = trail.t[trail.len() - 1].max(1e-300);
        // The range of C along the trail, needed only when colouring by C.
        let (c_lo, c_hi) = if options.coloring == TrailColoring::Casimir {
            trail
                .x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    let c = casimir(x);
                    (lo.min(c), hi.max(c))
                })
        } else {
            (0.0, 1.0)
        };
        let c_span = (c_hi - c_lo).max(1e-300);
        let coloring = options.coloring;
        let half = glam::Vec2::new(0.5 * viewport.width, 0.5 * viewport.height);
        let view_proj = view.view_proj;
        let to_px = |p: Vec3| {
            let c = view_proj * p.extend(1.0);
            glam::Vec2::new(c.x, c.y) / c.w.max(1e-6) * half
        };
        let min_step = 0.75 * ppp;
        let last = trail.len() - 1;
        let mut kept_px = glam::Vec2::splat(f32::INFINITY);
        let points = trail
            .t
            .iter()
            .zip(&trail.x)
            .enumerate()
            .filter_map(|(i, (t, x))| {
                let p = v3(x, scale);
                let px = to_px(p);
                if i != 0 && i != last && px.distance(kept_px) < min_step {
                    return None;
                }
                kept_px = px;
                let value = match coloring {
                    TrailColoring::Time => (t / t_now) as f32,
                    TrailColoring::Casimir => ((casimir(x) - c_lo) / c_span) as f32,
                };
                Some((p, value))
            });
        view.polyline(
            points,
            LineStyle {
                color: [1.0, 1.0, 1.0, 1.0],
                width: 3.5 * ppp,
                colormap: true,
                fade: 0.75,
                back_dim: 0.65,
            },
        );
    }
}

/// The body's half-extents: a uniform box when the inertias satisfy the triangle
/// inequality (`Iᵢ = m(lⱼ² + lₖ²)/12`), else Poinsot's inertia ellipsoid
/// (semi-axes ∝ `1/√Iᵢ`). Returns the shape, its half-extents (largest 0.8), and
/// whether a real body has these inertias.
#[must_use]
pub fn body_shape(inertia: [f64; 3]) -> (MeshKind, Vec3, bool) {
    let [a, b, c] = inertia;
    let squares = [b + c - a, a + c - b, a + b - c];
    let real = casimir_core::rigid_body::inertias_are_physical(inertia);
    let (kind, extents, real) = if real {
        (MeshKind::Box, squares.map(|s| (6.0 * s).sqrt() * 0.5), true)
    } else {
        (MeshKind::Sphere, inertia.map(|i| 1.0 / i.sqrt()), false)
    };
    let max = extents.iter().cloned().fold(0.0, f64::max).max(1e-300);
    let e = extents.map(|v| (0.8 * v / max) as f32);
    (kind, Vec3::from_array(e), real)
}

/// An opaque mesh instance with the arrows' and the top's light specular.
pub(crate) fn solid(kind: MeshKind, model: Mat4, color: [f32; 4]) -> MeshDraw {
    MeshDraw {
        kind,
        model,
        color,
        pass: Pass::Opaque,
        specular: 0.3,
        rim: 0.0,
        double_sided: false,
        grid: None,
    }
}

fn arrow(view: &mut View3d, direction: Vec3, length: f32, color: [f32; 4]) {
    let drawable = length.is_finite() && length > 1e-4;
    if !drawable || !direction.is_finite() || direction.length_squared() == 0.0 {
        return;
    }
    let dir = direction.normalize();
    let rotation = Quat::from_rotation_arc(Vec3::Z, dir);
    let head = (0.16_f32).min(length * 0.4);
    let shaft = length - head;
    view.mesh(solid(
        MeshKind::Cylinder,
        Mat4::from_rotation_translation(rotation, Vec3::ZERO)
            * Mat4::from_scale(Vec3::new(0.022, 0.022, shaft)),
        color,
    ));
    view.mesh(solid(
        MeshKind::Cone,
        Mat4::from_rotation_translation(rotation, dir * shaft)
            * Mat4::from_scale(Vec3::new(0.06, 0.06, head)),
        color,
    ));
}

/// Fills `view` with the rotating body, oriented by the attitude quaternion.
pub fn body_view(
    view: &mut View3d,
    run: &Run,
    camera: &OrbitCamera,
    viewport: ViewRect,
    options: &SceneOptions,
) {
    begin_view(view, camera, viewport);
    let sim = run.sim();
    let body = sim.body();
    let q = to_quat(&sim.attitude()).normalize();
    let rotation = q.as_quat();
    let (kind, extents, _) = body_shape(body.inertia());
    view.mesh(MeshDraw {
        kind,
        model: Mat4::from_rotation_translation(rotation, Vec3::ZERO) * Mat4::from_scale(extents),
        color: [0.80, 0.78, 0.74, 1.0],
        pass: Pass::Opaque,
        specular: 0.25,
        rim: 0.0,
        double_sided: false,
        grid: None,
    });
    // Body axes, turning with the body.
    for axis in 0..3 {
        let mut e = Vec3::ZERO;
        e[axis] = 1.0;
        let tip = rotation * e * (extents[axis] + 0.18);
        view.polyline(
            [(-tip, 0.0), (tip, 0.0)],
            LineStyle::flat(AXIS_COLORS[axis], 2.0 * options.pixels_per_point, 0.0),
        );
    }
    // Space-frame angular momentum R x and angular velocity R ω, relative to t = 0.
    let x = sim.momentum();
    let omega = body.angular_velocity(&x);
    let x0 = run.setting().x0;
    let omega0 = body.angular_velocity(&x0);
    let spatial = |v: &[f64; 3]| (q * DVec3::from_array(*v)).as_vec3();
    let n = |v: &[f64; 3]| casimir_core::vector::norm(v);
    arrow(
        view,
        spatial(&x),
        (1.25 * n(&x) / n(&x0).max(1e-300)) as f32,
        MOMENTUM_ARROW,
    );
    arrow(
        view,
        spatial(&omega),
        (1.25 * n(&omega) / n(&omega0).max(1e-300)).min(2.0) as f32,
        OMEGA_ARROW,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fate map replaces the glass of the energy ellipsoid and draws the
    /// grid that glass carried.
    #[test]
    fn the_fate_map_takes_over_the_glass_and_its_grid() {
        let run = Run::new(casimir_core::Setting::paper(), 16).expect("a run");
        let mut view = View3d::default();
        let options = SceneOptions::default();
        let viewport = ViewRect::full((320, 180));
        momentum_view(
            &mut view,
            &run,
            &crate::app::default_momentum_camera(),
            viewport,
            &options,
        );
        let glass_grid = view
            .meshes
            .iter()
            .find(|m| m.double_sided)
            .and_then(|m| m.grid)
            .expect("the glass carries the grid");
        let fates = std::sync::Arc::new(crate::render::FateTexture {
            rows: 1,
            cols: 1,
            texels: vec![[5, 255, 0, 255]],
        });
        attach_fate_map(&mut view, &run, &fates, 7);
        assert!(
            view.meshes.iter().all(|m| !m.double_sided),
            "the glass is gone"
        );
        let surface = view.surface.as_ref().expect("a fate map");
        assert_eq!(surface.grid, Some(glass_grid));
    }
}
