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

use casimir_core::custom::Stability;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::poisson_run::PoissonSample;
use glam::Vec3;

use crate::render::{LineStyle, OrbitCamera, View3d, ViewRect};
use crate::scene::{
    CUSTOM_BOX, STABLE, SceneOptions, UNSTABLE, begin_view, box_and_axes, ink, marker, sphere_glass,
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

fn pick(x: &[f64], coords: &[Option<usize>; 3]) -> Vec3 {
    let at = |c: Option<usize>| c.and_then(|i| x.get(i)).copied().unwrap_or(0.0) as f32;
    Vec3::new(at(coords[0]), at(coords[1]), at(coords[2]))
}

/// Fills `view` with one triple of the run `samples` (in time order).
pub fn poisson_view(
    view: &mut View3d,
    samples: &[PoissonSample],
    critical: &[Critical],
    triple: &Triple,
    camera: &OrbitCamera,
    viewport: ViewRect,
    options: &SceneOptions,
) {
    begin_view(view, camera, viewport);
    let Some(last) = samples.last() else {
        return;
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
    let (c_lo, c_hi) = samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.c), hi.max(s.c))
        });
    let span = (c_hi - c_lo).max(1e-300);
    view.polyline(
        points
            .iter()
            .zip(samples)
            .map(|(p, s)| (*p * scale, ((c_hi - s.c) / span) as f32)),
        LineStyle {
            color: [1.0; 4],
            width: 2.0 * ppp,
            colormap: true,
            fade: 0.0,
            back_dim: 0.4,
        },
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
