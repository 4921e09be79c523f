//! The picture of a run on ℝⁿ: three of its coordinates at a time.
//!
//! A system on ℝⁿ has no level surface to draw in closed form, so each view
//! shows one triple of coordinates ([`Triple`]): the box around the run, the
//! coordinate axes, the trajectory coloured by the dissipated Casimir `C`
//! (viridis, early to late as `C` falls), the critical points of `C` on the
//! level projected into the triple (teal asymptotically stable, red unstable,
//! grey undecided; the moving ones left out), and the end state. Where the
//! triple's length is a Casimir of the structure (Γ of se(3), a and b of so(4),
//! x of so(3)), the sphere through the end state is drawn as glass, the way
//! the rigid body's momentum sphere is. Lengths are scaled so the run and the
//! points fit [`crate::scene::CUSTOM_BOX`].
//!
//! A top (se(3)) is also drawn as a body on its pivot ([`top_view`]): the
//! attitude reconstructed from `Ω` turns a cone (tip on the pivot) with a
//! crown whose body-fixed stripe shows the spin, the figure axis runs from
//! the pivot to the apex, and the apex's path on its sphere (the nutation
//! loops, the precession) is drawn coloured by `C` as the trajectory is.

use casimir_core::custom::Stability;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::poisson_run::PoissonSample;
use glam::{DQuat, Mat4, Quat, Vec3};

use crate::render::{LineStyle, MeshKind, OrbitCamera, View3d, ViewRect};
use crate::scene::{
    CUSTOM_BOX, STABLE, SceneOptions, UNSTABLE, begin_view, box_and_axes, ink, marker, solid,
    sphere_glass,
};

/// Which coordinates a view shows (`None`: the axis is 0, for n = 2), its
/// title, and whether to draw the sphere through the end state.
#[derive(Clone, Debug, PartialEq)]
pub struct Triple {
    /// The coordinates on the view's x, y and z axes.
    pub coords: [Option<usize>; 3],
    /// What the view shows, in words (for the log and the tests).
    pub title: String,
    /// Whether the triple's length is kept by the structure.
    pub sphere: bool,
}

/// The views a structure gets: so(3) one (the momentum and its sphere),
/// se(3) two (Π, and Γ on its unit sphere), so(4) two (a and b on their
/// spheres); any other system the triple asked for, or its first three
/// coordinates.
#[must_use]
pub fn triples(structure: &str, names: &[String], asked: Option<[usize; 3]>) -> Vec<Triple> {
    let title = |c: &[Option<usize>; 3]| {
        let parts: Vec<&str> = c
            .iter()
            .map(|i| i.and_then(|i| names.get(i)).map_or("0", String::as_str))
            .collect();
        format!("({})", parts.join(", "))
    };
    let make = |c: [Option<usize>; 3], sphere: bool| Triple {
        title: title(&c),
        coords: c,
        sphere,
    };
    let first = [0, 1, 2].map(|i| (i < names.len()).then_some(i));
    match (asked, structure) {
        (Some(c), _) => vec![make(c.map(Some), false)],
        (None, "so3") => vec![make(first, true)],
        (None, "se3") => vec![make(first, false), make([Some(3), Some(4), Some(5)], true)],
        (None, "so4") => vec![make(first, true), make([Some(3), Some(4), Some(5)], true)],
        (None, _) => vec![make(first, false)],
    }
}

/// The colormap value of `C` along a run: 0 at its largest `C` (the
/// start), 1 at its smallest (late), as the trajectories are shaded.
fn c_shade(samples: &[PoissonSample]) -> impl Fn(f64) -> f32 {
    let (lo, hi) = samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.c), hi.max(s.c))
        });
    let span = (hi - lo).max(1e-300);
    move |c| ((hi - c) / span) as f32
}

/// A line coloured by its points' values (viridis), `width` pixels wide.
fn by_c(width: f32) -> LineStyle {
    LineStyle {
        color: [1.0; 4],
        width,
        colormap: true,
        fade: 0.0,
        back_dim: 0.4,
    }
}

fn pick(x: &[f64], coords: &[Option<usize>; 3]) -> Vec3 {
    let at = |c: Option<usize>| c.and_then(|i| x.get(i)).copied().unwrap_or(0.0) as f32;
    Vec3::new(at(coords[0]), at(coords[1]), at(coords[2]))
}

/// Fills `view` with one triple of the run `samples` (in time order);
/// returns its scale, view units per unit of the coordinates (1 for no
/// samples).
pub fn poisson_view(
    view: &mut View3d,
    samples: &[PoissonSample],
    critical: &[Critical],
    triple: &Triple,
    camera: &OrbitCamera,
    viewport: ViewRect,
    options: &SceneOptions,
) -> f32 {
    begin_view(view, camera, viewport);
    let Some(last) = samples.last() else {
        return 1.0;
    };
    let points: Vec<Vec3> = samples.iter().map(|s| pick(&s.x, &triple.coords)).collect();
    let stable: Vec<(Vec3, Stability)> = critical
        .iter()
        .filter(|c| c.at_rest())
        .map(|c| (pick(&c.x, &triple.coords), c.stability))
        .collect();
    let reach = points
        .iter()
        .chain(stable.iter().map(|(p, _)| p))
        .map(|p| p.abs().max_element())
        .fold(0.0_f32, f32::max)
        .max(1e-12);
    let scale = CUSTOM_BOX as f32 / reach;
    let ppp = options.pixels_per_point;
    box_and_axes(view, CUSTOM_BOX as f32, ppp, options.dark);
    if triple.sphere {
        view.mesh(sphere_glass(pick(&last.x, &triple.coords).length() * scale));
    }
    let shade = c_shade(samples);
    view.polyline(
        points
            .iter()
            .zip(samples)
            .map(|(p, s)| (*p * scale, shade(s.c))),
        by_c(2.0 * ppp),
    );
    for (p, stability) in &stable {
        let color = match stability {
            Stability::Asymptotic => STABLE,
            Stability::Repelling | Stability::Saddle => UNSTABLE,
            Stability::Undecided => [0.5, 0.5, 0.5, 1.0],
        };
        view.mesh(marker(*p * scale, 0.028, color));
    }
    view.mesh(marker(
        pick(&last.x, &triple.coords) * scale,
        0.035,
        ink(options.dark),
    ));
    scale
}

/// `area` halved: into two columns when `side_by_side`, else two rows (a
/// top's Π and Γ, in the area beside or under the top).
#[must_use]
pub fn halves(area: ViewRect, side_by_side: bool) -> (ViewRect, ViewRect) {
    if side_by_side {
        let w = (area.width / 2.0).round();
        (
            ViewRect { width: w, ..area },
            ViewRect {
                x: area.x + w,
                width: area.width - w,
                ..area
            },
        )
    } else {
        let h = (area.height / 2.0).round();
        (
            ViewRect { height: h, ..area },
            ViewRect {
                y: area.y + h,
                height: area.height - h,
                ..area
            },
        )
    }
}

/// The colours of the fates `eq1, eq2, …` (then repeated), as sRGB: the
/// fate picture's and its legend's.
pub const FATE_COLORS: [[f32; 4]; 6] = [
    [0.12, 0.47, 0.71, 1.0],
    [1.00, 0.50, 0.05, 1.0],
    [0.17, 0.63, 0.17, 1.0],
    [0.84, 0.15, 0.16, 1.0],
    [0.58, 0.40, 0.74, 1.0],
    [0.55, 0.34, 0.29, 1.0],
];

/// The colour of a fate (`None`: settled nowhere, grey).
#[must_use]
pub fn fate_color(fate: Option<usize>) -> [f32; 4] {
    fate.map_or([0.55, 0.55, 0.55, 1.0], |k| {
        FATE_COLORS[k % FATE_COLORS.len()]
    })
}

/// Fills `view` with one triple of a fate map on ℝⁿ: each start a dot in
/// its fate's colour ([`fate_color`]), each critical point a start reached
/// a larger dot in the same colour, in the box and axes.
pub fn fates_view(
    view: &mut View3d,
    starts: &[(Vec<f64>, Option<usize>)],
    critical: &[Vec<f64>],
    triple: &Triple,
    camera: &OrbitCamera,
    viewport: ViewRect,
    options: &SceneOptions,
) {
    begin_view(view, camera, viewport);
    let points: Vec<(Vec3, Option<usize>)> = starts
        .iter()
        .map(|(x, f)| (pick(x, &triple.coords), *f))
        .collect();
    let reached: Vec<(Vec3, usize)> = critical
        .iter()
        .enumerate()
        .filter(|(k, _)| starts.iter().any(|(_, f)| *f == Some(*k)))
        .map(|(k, c)| (pick(c, &triple.coords), k))
        .collect();
    let reach = points
        .iter()
        .map(|(p, _)| p)
        .chain(reached.iter().map(|(p, _)| p))
        .map(|p| p.abs().max_element())
        .fold(0.0_f32, f32::max)
        .max(1e-12);
    let scale = CUSTOM_BOX as f32 / reach;
    box_and_axes(
        view,
        CUSTOM_BOX as f32,
        options.pixels_per_point,
        options.dark,
    );
    for (p, f) in &points {
        view.mesh(marker(*p * scale, 0.014, fate_color(*f)));
    }
    for (p, k) in &reached {
        view.mesh(marker(*p * scale, 0.045, fate_color(Some(*k))));
    }
}

/// The top's figure axis in view units (the pivot at the origin).
pub const TOP_LENGTH: f32 = 1.0;

/// Fills `view` with the top on its pivot at the last of `samples`, turned
/// by the last of `attitudes` (one per sample, body to space), and the
/// apex's path over all of them. Space `z` is up.
pub fn top_view(
    view: &mut View3d,
    samples: &[PoissonSample],
    attitudes: &[DQuat],
    camera: &OrbitCamera,
    viewport: ViewRect,
    options: &SceneOptions,
) {
    begin_view(view, camera, viewport);
    let Some(q) = attitudes.last() else {
        return;
    };
    let ppp = options.pixels_per_point;
    let ink = ink(options.dark);
    let l = TOP_LENGTH;
    let turn: Quat = q.as_quat();
    // The vertical through the pivot, and the apex's sphere.
    view.polyline(
        [
            (Vec3::new(0.0, 0.0, -1.25 * l), 0.0),
            (Vec3::new(0.0, 0.0, 1.25 * l), 0.0),
        ],
        crate::scene::faint(1.0, 0.6, ppp, ink),
    );
    view.mesh(sphere_glass(l));
    // The body: a cone from the pivot, a crown, a stripe fixed in it.
    let body = Mat4::from_quat(turn);
    let flip = Mat4::from_rotation_x(std::f32::consts::PI);
    view.mesh(solid(
        MeshKind::Cone,
        body * Mat4::from_translation(Vec3::new(0.0, 0.0, 0.7 * l))
            * flip
            * Mat4::from_scale(Vec3::new(0.26 * l, 0.26 * l, 0.7 * l)),
        [0.80, 0.74, 0.62, 1.0],
    ));
    view.mesh(solid(
        MeshKind::Sphere,
        body * Mat4::from_translation(Vec3::new(0.0, 0.0, 0.7 * l))
            * Mat4::from_scale(Vec3::new(0.3 * l, 0.3 * l, 0.05 * l)),
        [0.70, 0.62, 0.50, 1.0],
    ));
    view.mesh(solid(
        MeshKind::Box,
        body * Mat4::from_translation(Vec3::new(0.0, 0.0, 0.75 * l))
            * Mat4::from_scale(Vec3::new(0.29 * l, 0.03 * l, 0.012 * l)),
        [0.75, 0.22, 0.18, 1.0],
    ));
    // The figure axis, pivot to apex, and the apex's path.
    let apex = |a: &DQuat| a.as_quat() * Vec3::Z * l;
    view.polyline(
        [(Vec3::ZERO, 0.0), (apex(q), 0.0)],
        LineStyle::flat(ink, 2.0 * ppp, 0.0),
    );
    let shade = c_shade(samples);
    view.polyline(
        attitudes
            .iter()
            .zip(samples)
            .map(|(a, s)| (apex(a), shade(s.c))),
        by_c(1.6 * ppp),
    );
    view.mesh(marker(apex(q), 0.03, ink));
    view.mesh(marker(Vec3::ZERO, 0.035, ink));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The top stands on its pivot with its apex at `R e_z`, and its
    /// apex's path has a point per sample.
    #[test]
    fn the_top_is_drawn_where_its_attitude_puts_it() {
        let sample = |t: f64| PoissonSample {
            t,
            x: vec![0.0; 6],
            h: 0.0,
            c: -t,
            k: vec![1.0],
        };
        let samples = vec![sample(0.0), sample(1.0)];
        let tilt = DQuat::from_rotation_x(0.5);
        let attitudes = vec![DQuat::IDENTITY, tilt];
        let mut view = View3d::default();
        top_view(
            &mut view,
            &samples,
            &attitudes,
            &crate::app::default_momentum_camera(),
            ViewRect::full((320, 180)),
            &SceneOptions::default(),
        );
        let want = tilt.as_quat() * Vec3::Z;
        let points = |l: &crate::render::Polyline| {
            &view.points[l.start as usize..(l.start + l.len) as usize]
        };
        let axis = view
            .lines
            .iter()
            .find(|l| l.len == 2 && points(l)[0].position == [0.0; 3] && !l.style.colormap)
            .expect("the figure axis");
        let end = Vec3::from_array(points(axis)[1].position);
        assert!((end - want).length() < 1e-6, "{end} vs {want}");
        let path = view
            .lines
            .iter()
            .find(|l| l.style.colormap)
            .expect("the apex path");
        assert_eq!(path.len, 2, "a point per sample");
        assert!((Vec3::from_array(points(path)[0].position) - Vec3::Z).length() < 1e-6);
        assert!(view.meshes.iter().any(|m| m.kind == MeshKind::Cone));
    }

    #[test]
    fn each_structure_gets_its_views() {
        let names = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        let se3 = triples("se3", &names(&["m1", "m2", "m3", "g1", "g2", "g3"]), None);
        assert_eq!(se3.len(), 2);
        assert_eq!(se3[1].title, "(g1, g2, g3)");
        assert!(se3[1].sphere && !se3[0].sphere);
        let plane = triples("typed", &names(&["p", "q"]), None);
        assert_eq!(plane[0].title, "(p, q, 0)");
        let asked = triples(
            "so4",
            &names(&["a1", "a2", "a3", "b1", "b2", "b3"]),
            Some([0, 3, 5]),
        );
        assert_eq!(asked[0].title, "(a1, b1, b3)");
    }
}
