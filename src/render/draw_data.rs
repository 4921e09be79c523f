//! Per-frame draw data: plain values, no GPU handles. A [`View3d`] is what one
//! 3D view shows (mesh instances, polylines, a particle cloud, a camera); a [`ViewRect`] is where
//! on the target it goes. The scene builder (`crate::scene`) fills them.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::cloud::{CloudSeed, Particle};

/// One point of a polyline: position and a scalar for the colormap.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LinePoint {
    /// Position in the view's world space.
    pub position: [f32; 3],
    /// Scalar in `[0, 1]` for the colormap (ignored for flat colour).
    pub value: f32,
}

/// The built-in meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeshKind {
    /// Unit sphere (scale it into an ellipsoid).
    Sphere,
    /// A coarser unit sphere for small markers.
    SmallSphere,
    /// Cube `[-1, 1]³`.
    Box,
    /// Cone of height 1 along +z, base radius 1 at z = 0.
    Cone,
    /// Cylinder of radius 1 from z = 0 to z = 1.
    Cylinder,
    /// The level surface uploaded in slot `n` by a [`LevelSurface`] (drawn
    /// only once a mesh is there).
    Level(u8),
}

/// The slots of [`MeshKind::Level`].
pub const LEVEL_SLOTS: usize = 3;

/// An extracted level surface for [`MeshKind::Level`]: uploaded when its id
/// is new for its slot, and kept until the next.
#[derive(Clone, Debug)]
pub struct LevelSurface {
    /// Which slot (below [`LEVEL_SLOTS`]).
    pub slot: u8,
    /// Identifies the mesh.
    pub id: u64,
    /// Vertices (positions and unit normals).
    pub vertices: Arc<Vec<super::geometry::Vertex>>,
    /// Triangle indices.
    pub indices: Arc<Vec<u32>>,
}

/// Whether a mesh is drawn opaque or blended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// Opaque, writes depth, drawn first.
    Opaque,
    /// Blended, after the opaque meshes: back faces (of double-sided meshes)
    /// first, then front faces.
    Translucent,
}

/// One mesh instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshDraw {
    /// Which mesh.
    pub kind: MeshKind,
    /// Model matrix.
    pub model: Mat4,
    /// sRGB colour and alpha.
    pub color: [f32; 4],
    /// Opaque or translucent.
    pub pass: Pass,
    /// Specular strength.
    pub specular: f32,
    /// Rim (Fresnel-like) alpha boost for translucent surfaces.
    pub rim: f32,
    /// For translucent meshes: draw the back faces too (the inside of the surface).
    pub double_sided: bool,
    /// A latitude-longitude grid drawn on the surface by its own shader
    /// (spheres and ellipsoids of [`MeshKind::Sphere`]).
    pub grid: Option<SurfaceGrid>,
}

/// A latitude-longitude grid on a (scaled) unit sphere, drawn in the
/// surface's fragment shader: lines of `width` pixels at the polar angles
/// `kπ/latitudes` (`0 < k < latitudes`) and the azimuths `kπ/meridians`,
/// anti-aliased and dimmed behind the origin as a [`LineStyle`] is. The same
/// picture as polylines along those circles, without a line instance per
/// segment (on lavapipe the energy ellipsoid's 19 polylines of 96 segments
/// cost 3.8–5.1 ms a frame more: `cargo bench --bench frame`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceGrid {
    /// sRGB colour and alpha.
    pub color: [f32; 4],
    /// Width in physical pixels.
    pub width: f32,
    /// How much to dim the parts behind the origin as seen from the camera.
    pub back_dim: f32,
    /// Latitude bands (one line fewer).
    pub latitudes: u32,
    /// Meridians per half turn (each a full circle's half).
    pub meridians: u32,
}

impl SurfaceGrid {
    /// The grid's uniform words: `Draw.grid` and `Draw.extra` (its colour)
    /// in common.wgsl; zeros (no grid) for `None`.
    #[must_use]
    pub fn uniform(grid: Option<&Self>) -> ([f32; 4], [f32; 4]) {
        grid.map_or(([0.0; 4], [0.0; 4]), |g| {
            (
                [
                    g.width.max(0.0),
                    g.back_dim,
                    g.latitudes as f32,
                    g.meridians as f32,
                ],
                g.color,
            )
        })
    }
}

/// How a polyline is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineStyle {
    /// sRGB colour and alpha (the colour is replaced by the colormap if `colormap`).
    pub color: [f32; 4],
    /// Width in physical pixels.
    pub width: f32,
    /// Colour by the points' scalar through viridis.
    pub colormap: bool,
    /// Fade of the first point (0 = none, 1 = transparent).
    pub fade: f32,
    /// How much to dim the parts behind the origin as seen from the camera (0 = none).
    pub back_dim: f32,
}

impl LineStyle {
    /// A line of one colour, no colormap and no fade, dimmed by `back_dim`
    /// behind the origin.
    #[must_use]
    pub fn flat(color: [f32; 4], width: f32, back_dim: f32) -> Self {
        Self {
            color,
            width,
            colormap: false,
            fade: 0.0,
            back_dim,
        }
    }
}

/// A polyline: a range of points in [`View3d::points`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polyline {
    /// First point.
    pub start: u32,
    /// Number of points (≥ 2 to draw anything).
    pub len: u32,
    /// Style.
    pub style: LineStyle,
}

/// Where a cloud's particles come from this frame.
#[derive(Clone, Debug)]
pub enum CloudSource {
    /// The CPU path: this frame's particles, uploaded as vertex data, and the
    /// start colours (uploaded again only when `colors_id` changes).
    Cpu {
        /// Momentum (xyz) and fate code (w) of every particle.
        particles: Vec<Particle>,
        /// The start colours.
        colors: Arc<Vec<[f32; 4]>>,
        /// Identifies `colors`.
        colors_id: u64,
    },
    /// The GPU path: the renderer keeps the particles of `seed` (uploaded
    /// when its id is new) and advances them by `samples` samples from time
    /// `t` in the frame's encoder before drawing.
    Gpu {
        /// The cloud's start.
        seed: Arc<CloudSeed>,
        /// The time the advance starts from.
        t: f64,
        /// Samples of `SAMPLE_DT` to advance this frame.
        samples: u32,
        /// Copy the statistics back after this frame.
        read_stats: bool,
    },
}

/// A cloud of particles drawn as sprites.
#[derive(Clone, Debug)]
pub struct CloudDraw {
    /// The particles.
    pub source: CloudSource,
    /// View units per momentum unit.
    pub scale: f32,
    /// Sprite diameter in physical pixels.
    pub size: f32,
    /// 0 by fate, 1 by C₀ (through viridis over `c_range`), 2 by start point.
    pub coloring: u32,
    /// The C₀ range of colouring 1.
    pub c_range: [f32; 2],
}

/// A fate map as the GPU samples it: `rows × cols` texels, row `i` at the
/// polar angle `θ = π(i + ½)/rows` of the unit sphere and column `j` at the
/// azimuth `φ = 2π(j + ½)/cols` (the cells of `casimir_core::fate_grid`),
/// each `[fate code, brightness·255, certified high byte, low byte]` (the
/// code as `casimir_core::fate::Fate::code`, the brightness the
/// settling-time shade, the last two Theorem 3.4's certified neighbourhoods
/// as `crate::cloud::certified` encodes them, 0 for none).
#[derive(Clone, Debug, PartialEq)]
pub struct FateTexture {
    /// Rows (θ).
    pub rows: u32,
    /// Columns (φ).
    pub cols: u32,
    /// `rows · cols` texels, row by row.
    pub texels: Vec<[u8; 4]>,
}

/// The fate map on the energy ellipsoid, drawn per fragment: the renderer's
/// 48 × 96 UV sphere placed by `model` gives the shape (or, for a typed
/// system, the level surface in slot `level`), and each fragment takes its
/// colour from `fates` at its own (θ, φ) — the direction of its model-space
/// point from the origin — the boundary between two fates drawn where their
/// bilinear weights balance, anti-aliased over one pixel (`fs_surface` in
/// `shaders/mesh.wgsl`). A new `id` re-uploads.
#[derive(Clone, Debug)]
pub struct SurfaceDraw {
    /// Identifies the fates.
    pub id: u64,
    /// The fate of every grid cell.
    pub fates: Arc<FateTexture>,
    /// Model matrix (the ellipsoid's semi-axes as a scale).
    pub model: Mat4,
    /// The grid drawn on it (that of the glass it replaces).
    pub grid: Option<SurfaceGrid>,
    /// The level surface (a [`LevelSurface`] slot) that gives the shape
    /// instead of the sphere; drawn with back faces culled, so its mesh
    /// holds both sides.
    pub level: Option<u8>,
}

/// Everything one 3D view draws in a frame.
#[derive(Clone, Debug, Default)]
pub struct View3d {
    /// Projection × view.
    pub view_proj: Mat4,
    /// Camera position (for lighting).
    pub eye: Vec3,
    /// Direction towards the light.
    pub light: Vec3,
    /// Mesh instances.
    pub meshes: Vec<MeshDraw>,
    /// All polyline points.
    pub points: Vec<LinePoint>,
    /// Polylines into `points`.
    pub lines: Vec<Polyline>,
    /// The particle cloud, if any (drawn after the opaque meshes and before
    /// the translucent ones, so the glass veils the particles behind it).
    pub cloud: Option<CloudDraw>,
    /// The fate map, if shown (opaque, drawn with the opaque meshes).
    pub surface: Option<SurfaceDraw>,
    /// Level surfaces to upload for [`MeshKind::Level`] instances.
    pub levels: Vec<LevelSurface>,
}

impl View3d {
    /// Empties the per-frame lists, keeping their capacity.
    pub fn clear(&mut self) {
        self.meshes.clear();
        self.points.clear();
        self.lines.clear();
        self.cloud = None;
        self.surface = None;
        self.levels.clear();
    }

    /// Appends a polyline.
    pub fn polyline(&mut self, points: impl IntoIterator<Item = (Vec3, f32)>, style: LineStyle) {
        let start = self.points.len() as u32;
        self.points
            .extend(points.into_iter().map(|(p, value)| LinePoint {
                position: p.to_array(),
                value,
            }));
        let len = self.points.len() as u32 - start;
        if len >= 2 {
            self.lines.push(Polyline { start, len, style });
        }
    }

    /// Appends a mesh instance.
    pub fn mesh(&mut self, draw: MeshDraw) {
        self.meshes.push(draw);
    }

    /// Replaces every surface grid (of a mesh or of the fate map) by
    /// polylines of `segments` segments along the same circles, in the same
    /// style: the way grids were drawn before the shaders drew them, kept for
    /// comparisons of picture and frame time (the snapshot tests and
    /// `cargo bench --bench frame`).
    pub fn grids_as_polylines(&mut self, segments: usize) {
        let mut grids: Vec<(Mat4, SurfaceGrid)> = Vec::new();
        for mesh in &mut self.meshes {
            if let Some(grid) = mesh.grid.take() {
                grids.push((mesh.model, grid));
            }
        }
        if let Some(surface) = &mut self.surface
            && let Some(grid) = surface.grid.take()
        {
            grids.push((surface.model, grid));
        }
        let tau = std::f32::consts::TAU;
        for (model, grid) in grids {
            let style = LineStyle::flat(grid.color, grid.width, grid.back_dim);
            let circle = |point: &dyn Fn(f32) -> Vec3| -> Vec<(Vec3, f32)> {
                (0..=segments)
                    .map(|i| {
                        let a = tau * i as f32 / segments as f32;
                        (model.transform_point3(point(a)), 0.0)
                    })
                    .collect()
            };
            for k in 1..grid.latitudes {
                let theta = std::f32::consts::PI * k as f32 / grid.latitudes as f32;
                let (r, z) = theta.sin_cos();
                self.polyline(circle(&|a| Vec3::new(r * a.cos(), r * a.sin(), z)), style);
            }
            for k in 0..grid.meridians {
                let phi = std::f32::consts::PI * k as f32 / grid.meridians as f32;
                let (s, c) = phi.sin_cos();
                self.polyline(
                    circle(&|t| Vec3::new(c * t.sin(), s * t.sin(), t.cos())),
                    style,
                );
            }
        }
    }
}

/// A rectangle of the target, in physical pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewRect {
    /// Left edge.
    pub x: f32,
    /// Top edge.
    pub y: f32,
    /// Width.
    pub width: f32,
    /// Height.
    pub height: f32,
}

impl ViewRect {
    /// The whole of a target of this size.
    #[must_use]
    pub fn full(size: (u32, u32)) -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            width: size.0 as f32,
            height: size.1 as f32,
        }
    }

    /// Width over height.
    #[must_use]
    pub fn aspect(&self) -> f32 {
        self.width / self.height.max(1.0)
    }
}
