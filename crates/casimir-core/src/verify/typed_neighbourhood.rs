//! Theorem 3.4's certified neighbourhood for a typed system
//! ([`crate::systems::custom`]), on a mesh of its energy level.
//!
//! A typed level need not be a closed surface, nor star-shaped (Maxwell–
//! Bloch's is a parabolic cylinder), so it is not parametrised: [`TypedLevel`]
//! samples `H − h` on a `n³` grid of the view cube `|xᵢ| ≤ R` and extracts
//! the surface with Naive Surface Nets (the `fast-surface-nets` crate), each
//! vertex then moved onto the level by Newton's method along `∇H`. The
//! vertices are the cells of a [`LevelGrid`]: their neighbours are the
//! triangles' edges, their areas a third of each triangle's, and the
//! vertices within a voxel of the cube's faces are its edge (the level goes
//! on beyond them, unseen). `C` is the typed `C = φ(K)` at each vertex; with
//! `ψ = H + C` the Lyapunov function on the level is `L = C − C(x_e)`.
//!
//! [`typed_neighbourhoods`] floods from each asymptotically stable
//! equilibrium of the level ([`crate::verify::neighbourhood::certified`]): it stops at a
//! pass, a maximum, or the cube's faces, and snaps to the exact `C` of the
//! level's other equilibria (the list `casimir check` prints). A
//! neighbourhood that reaches the faces is bounded by the cube, not by the
//! dynamics; its `through` says so.

use fast_surface_nets::ndshape::{RuntimeShape, Shape};
use fast_surface_nets::{SurfaceNetsBuffer, surface_nets};

use crate::base::vector::{Vector, cross, norm, sub};
use crate::ensembles::custom_cloud::onto_custom_level;
use crate::systems::custom::{CustomSystem, Equilibrium, Stability};
use crate::verify::neighbourhood::{Critical, LevelGrid, Neighbourhood, certified};

/// Grid points per side of the cube the level is meshed in.
pub const MESH_GRID: u32 = 64;

/// A mesh of a typed system's level in the cube `|xᵢ| ≤ radius`.
#[derive(Clone, Debug)]
pub struct TypedLevel {
    /// `C` at the vertices, their areas, neighbours and edge.
    pub grid: LevelGrid,
    /// The vertices, on the level.
    pub points: Vec<Vector<3>>,
    /// The mesh's triangles.
    pub triangles: Vec<[u32; 3]>,
    radius: f64,
    n: u32,
    /// Voxel stride → vertex index (`u32::MAX` for none).
    stride_to_index: Vec<u32>,
}

impl TypedLevel {
    /// The mesh of `H = h` in the cube `|xᵢ| ≤ radius` on an `n³` grid
    /// (module docs); `None` if the level does not cross the cube.
    #[must_use]
    pub fn new(system: &CustomSystem, h: f64, radius: f64, n: u32) -> Option<Self> {
        let shape = RuntimeShape::<u32, 3>::new([n, n, n]);
        let step = 2.0 * radius / f64::from(n - 1);
        let at = |i: [u32; 3]| i.map(|k| -radius + step * f64::from(k));
        let values: Vec<f32> = (0..shape.size())
            .map(|s| {
                let v = system.energy(&at(shape.delinearize(s))) - h;
                // Outside the domain (NaN) counts as "above the level".
                if v.is_finite() {
                    v.clamp(-1e30, 1e30) as f32
                } else {
                    1e30
                }
            })
            .collect();
        let mut buffer = SurfaceNetsBuffer::default();
        surface_nets(&values, &shape, [0; 3], [n - 1; 3], &mut buffer);
        if buffer.positions.is_empty() {
            return None;
        }
        let mut edge = Vec::with_capacity(buffer.positions.len());
        let points: Vec<Vector<3>> = buffer
            .positions
            .iter()
            .map(|p| {
                let x = p.map(|c| -radius + step * f64::from(c));
                let near_face = p.iter().any(|&c| c < 1.0 || c > (n - 2) as f32);
                let on = onto_custom_level(system, &x, h);
                edge.push(near_face || on.is_none());
                on.unwrap_or(x)
            })
            .collect();
        let mut links = vec![Vec::<u32>::new(); points.len()];
        let mut areas = vec![0.0; points.len()];
        for t in buffer.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]];
            let area = 0.5
                * norm(&cross(
                    &sub(&points[b as usize], &points[a as usize]),
                    &sub(&points[c as usize], &points[a as usize]),
                ));
            for (u, v) in [(a, b), (b, c), (c, a)] {
                links[u as usize].push(v);
                links[v as usize].push(u);
            }
            for v in [a, b, c] {
                areas[v as usize] += area / 3.0;
            }
        }
        for l in &mut links {
            l.sort_unstable();
            l.dedup();
        }
        let values = points
            .iter()
            .map(|x| system.dissipated_casimir(x))
            .collect();
        Some(Self {
            grid: LevelGrid {
                rows: 1,
                cols: points.len(),
                values,
                areas,
                links: Some(links),
                edge,
            },
            points,
            triangles: buffer
                .indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
            radius,
            n,
            stride_to_index: buffer.stride_to_index,
        })
    }

    /// The vertex nearest `x` among those of its voxel and the 26 around
    /// it; `None` off the mesh.
    #[must_use]
    pub fn nearest(&self, x: &Vector<3>) -> Option<usize> {
        let step = 2.0 * self.radius / f64::from(self.n - 1);
        let shape = RuntimeShape::<u32, 3>::new([self.n, self.n, self.n]);
        let voxel = x.map(|v| ((v + self.radius) / step).floor());
        let mut best: Option<(f64, usize)> = None;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let v = [
                        voxel[0] + f64::from(dx),
                        voxel[1] + f64::from(dy),
                        voxel[2] + f64::from(dz),
                    ];
                    if v.iter().any(|&c| !(0.0..f64::from(self.n)).contains(&c)) {
                        continue;
                    }
                    let s = shape.linearize(v.map(|c| c as u32)) as usize;
                    let Some(&k) = self.stride_to_index.get(s) else {
                        continue;
                    };
                    if k == u32::MAX {
                        continue;
                    }
                    let d = norm(&sub(x, &self.points[k as usize]));
                    if best.is_none_or(|(b, _)| d < b) {
                        best = Some((d, k as usize));
                    }
                }
            }
        }
        best.filter(|(d, _)| *d <= 2.0 * step).map(|(_, k)| k)
    }

    /// Whether the point `x` of the level lies in `hood` (as
    /// [`Neighbourhood::contains`] on its nearest vertex).
    #[must_use]
    pub fn contains(&self, hood: &Neighbourhood, system: &CustomSystem, x: &Vector<3>) -> bool {
        self.nearest(x)
            .is_some_and(|k| hood.contains(&self.grid, k, system.dissipated_casimir(x)))
    }
}

impl TypedLevel {
    /// The boundary of `hood` on the mesh as polylines: in each triangle
    /// whose vertices lie on both sides, the segment between the points of
    /// its two crossed edges where `C` is the component's edge value
    /// (`casimir_bound − margin`), linearly interpolated; the segments are
    /// chained through the edges they share. A vertex outside the component
    /// yet below that value (beyond a pass) counts as far outside.
    #[must_use]
    pub fn contour(&self, hood: &Neighbourhood) -> Vec<Vec<Vector<3>>> {
        use std::collections::HashMap;
        let edge_value = hood.casimir_bound - hood.margin;
        let v = &self.grid.values;
        // Signed: > 0 inside, < 0 outside.
        let side = |k: usize| {
            if hood.cells[k] {
                (edge_value - v[k]).max(f64::MIN_POSITIVE)
            } else if v[k] >= edge_value {
                (edge_value - v[k]).min(-f64::MIN_POSITIVE)
            } else {
                -f64::MAX.sqrt()
            }
        };
        let key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
        let point = |a: u32, b: u32| {
            let (fa, fb) = (side(a as usize), side(b as usize));
            let t = (fa / (fa - fb)).clamp(0.0, 1.0);
            let (p, q) = (self.points[a as usize], self.points[b as usize]);
            std::array::from_fn(|i| p[i] + t * (q[i] - p[i]))
        };
        // Each crossed edge's (up to two) segments.
        let mut segments: Vec<[(u32, u32); 2]> = Vec::new();
        let mut at_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for t in &self.triangles {
            let crossed: Vec<(u32, u32)> = [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]
                .into_iter()
                .filter(|&(a, b)| (side(a as usize) > 0.0) != (side(b as usize) > 0.0))
                .map(|(a, b)| key(a, b))
                .collect();
            if let [e0, e1] = crossed[..] {
                for e in [e0, e1] {
                    at_edge.entry(e).or_default().push(segments.len());
                }
                segments.push([e0, e1]);
            }
        }
        let mut used = vec![false; segments.len()];
        let mut lines = Vec::new();
        for first in 0..segments.len() {
            if used[first] {
                continue;
            }
            used[first] = true;
            let mut chain = std::collections::VecDeque::from(segments[first].to_vec());
            for forward in [true, false] {
                loop {
                    let end = if forward {
                        chain[chain.len() - 1]
                    } else {
                        chain[0]
                    };
                    let next = at_edge[&end].iter().copied().find(|&s| !used[s]);
                    let Some(s) = next else { break };
                    used[s] = true;
                    let [a, b] = segments[s];
                    let other = if a == end { b } else { a };
                    if forward {
                        chain.push_back(other);
                    } else {
                        chain.push_front(other);
                    }
                }
            }
            lines.push(chain.iter().map(|&(a, b)| point(a, b)).collect());
        }
        lines
    }
}

/// The certified neighbourhood of each asymptotically stable equilibrium in
/// `equilibria` (the level's list, as `casimir check` prints it), with its
/// index in that list, on the mesh of the level in the cube `|xᵢ| ≤ radius`.
#[must_use]
pub fn typed_neighbourhoods(
    system: &CustomSystem,
    h: f64,
    radius: f64,
    equilibria: &[Equilibrium],
) -> Option<(TypedLevel, Vec<(usize, Neighbourhood)>)> {
    typed_neighbourhoods_on(system, h, radius, equilibria, MESH_GRID)
}

/// [`typed_neighbourhoods`] on an `n³` grid (the app takes a coarser one
/// than the command line's [`MESH_GRID`]).
#[must_use]
pub fn typed_neighbourhoods_on(
    system: &CustomSystem,
    h: f64,
    radius: f64,
    equilibria: &[Equilibrium],
    n: u32,
) -> Option<(TypedLevel, Vec<(usize, Neighbourhood)>)> {
    if system.gain == 0.0 || n < 4 {
        return None;
    }
    let level = TypedLevel::new(system, h, radius, n)?;
    let criticals: Vec<Critical> = equilibria
        .iter()
        .enumerate()
        .map(|(k, e)| Critical {
            label: format!("eq{}", k + 1),
            points: vec![e.x],
            value: system.dissipated_casimir(&e.x),
        })
        .collect();
    let hoods = equilibria
        .iter()
        .enumerate()
        .filter(|(_, e)| e.stability == Stability::Asymptotic)
        .filter_map(|(k, e)| {
            let seed = level.grid.descend(level.nearest(&e.x)?);
            let mut n = certified(&level.grid, seed, &e.x, &criticals, |p| level.nearest(p))?;
            n.label = format!("eq{}", k + 1);
            n.lyapunov_bound = n.casimir_bound - system.dissipated_casimir(&e.x);
            if n.through.is_none() && n.at_edge {
                n.through = Some("the view cube's faces".to_owned());
            }
            Some((k, n))
        })
        .collect();
    Some((level, hoods))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::custom_fate::{CustomFate, CustomSettler, classify, starts};
    use crate::systems::custom::{Preset, view_radius};

    fn preset(key: &str) -> (CustomSystem, Vector<3>) {
        let p = Preset::named(key).expect("preset");
        (p.spec().compile(1.0).expect("compiles"), p.x0)
    }

    #[test]
    fn the_rigid_body_typed_is_certified_up_to_the_middle_axis() {
        let (system, x0) = preset("rigid-body");
        let h = system.energy(&x0);
        let view = view_radius(&x0);
        let list = system.equilibria(h, view);
        let (_, hoods) = typed_neighbourhoods(&system, h, view, &list).expect("a mesh");
        assert_eq!(hoods.len(), 2, "both ends of the minor axis");
        for (_, n) in &hoods {
            assert!((n.casimir_bound - 1.5 * h).abs() < 1e-12, "C₀ = I₂h: {n:?}");
            assert!(n.fraction > 0.05 && n.fraction < 0.5, "{}", n.fraction);
        }
    }

    #[test]
    fn no_start_inside_a_typed_neighbourhood_ends_elsewhere_on_any_preset() {
        let mut inside_total = 0;
        for p in &crate::systems::custom::PRESETS {
            let (system, x0) = preset(p.key);
            let h = system.energy(&x0);
            let view = view_radius(&x0);
            let list = system.equilibria(h, view);
            let Some((level, hoods)) = typed_neighbourhoods(&system, h, view, &list) else {
                continue;
            };
            let settler = CustomSettler::new(&list, view);
            let (s, _) = starts(&system, &x0, 0.6, 300);
            for x in &s {
                for (k, n) in &hoods {
                    if level.contains(n, &system, x) {
                        inside_total += 1;
                        let fate = classify(&system, &settler, x, 3000.0).fate;
                        assert_eq!(
                            fate,
                            CustomFate::Equilibrium(*k),
                            "{}: {x:?} in {}",
                            p.key,
                            n.label
                        );
                    }
                }
            }
        }
        assert!(inside_total > 100, "{inside_total} starts inside");
    }

    #[test]
    fn the_typed_rigid_bodys_outline_lies_on_the_separatrix() {
        // Each cap's boundary is one closed curve on C₀ = I₂h (to the
        // margin), through points near the middle axis's ends.
        let (system, x0) = preset("rigid-body");
        let h = system.energy(&x0);
        let view = view_radius(&x0);
        let list = system.equilibria(h, view);
        let (level, hoods) = typed_neighbourhoods(&system, h, view, &list).expect("a mesh");
        for (_, n) in &hoods {
            let lines = level.contour(n);
            let longest = lines.iter().map(Vec::len).max().unwrap_or(0);
            let total: usize = lines.iter().map(Vec::len).sum();
            assert!(
                longest * 10 >= total * 9,
                "one main curve: {longest} of {total}"
            );
            for p in lines.iter().flatten() {
                let c0 = 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                assert!(
                    (c0 / (1.5 * h) - 1.0).abs() < 0.03,
                    "{p:?}: C0/I2h = {}",
                    c0 / (1.5 * h)
                );
                assert!(
                    ((system.energy(p) - h) / h).abs() < 0.02,
                    "on the level: {p:?}"
                );
            }
        }
    }

    #[test]
    fn an_open_level_is_certified_only_inside_the_cube() {
        // Maxwell–Bloch's level is a parabolic cylinder: the flood reaches the
        // cube's faces before any pass, and the neighbourhood keeps off them.
        let (system, x0) = preset("maxwell-bloch");
        let h = system.energy(&x0);
        let view = view_radius(&x0);
        let list = system.equilibria(h, view);
        let (level, hoods) = typed_neighbourhoods(&system, h, view, &list).expect("a mesh");
        assert_eq!(hoods.len(), 1);
        let n = &hoods[0].1;
        assert_eq!(n.through.as_deref(), Some("the view cube's faces"));
        assert!(level.grid.edge.iter().any(|e| *e), "the mesh has an edge");
        for (k, inside) in n.cells.iter().enumerate() {
            assert!(
                !(*inside && level.grid.is_edge(k)),
                "an edge vertex is inside"
            );
        }
        assert!(n.fraction > 0.1, "{}", n.fraction);
    }
}
