//! Mesh generation for the built-in shapes (positions and normals, u32 indices).

/// A vertex: position and normal.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
}

/// Triangle mesh data.
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle indices.
    pub indices: Vec<u32>,
}

/// A UV sphere of radius 1 with `rings` latitude bands and `segments` longitudes.
#[must_use]
pub fn sphere(rings: u32, segments: u32) -> MeshData {
    let mut vertices = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let p = [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ];
            vertices.push(Vertex {
                position: p,
                normal: p,
            });
        }
    }
    let mut indices = Vec::new();
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    MeshData { vertices, indices }
}

/// The cube `[-1, 1]³` with flat face normals.
pub fn cube() -> MeshData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0_f32, 1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            let u = (axis + 1) % 3;
            let v = (axis + 2) % 3;
            let base = vertices.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[u] = a;
                p[v] = b;
                vertices.push(Vertex {
                    position: p,
                    normal: n,
                });
            }
            if sign > 0.0 {
                indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
            } else {
                indices.extend_from_slice(&[base, base + 2, base + 1, base, base + 3, base + 2]);
            }
        }
    }
    MeshData { vertices, indices }
}

/// A cone (apex at z = 1, base radius 1 at z = 0) or a cylinder (z ∈ [0, 1]), with caps.
pub fn cone_or_cylinder(segments: u32, cone: bool) -> MeshData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let slope = if cone { 1.0 / 2f32.sqrt() } else { 0.0 };
    for s in 0..=segments {
        let phi = std::f32::consts::TAU * s as f32 / segments as f32;
        let (y, x) = phi.sin_cos();
        let side = if cone { 1.0 / 2f32.sqrt() } else { 1.0 };
        let normal = [x * side, y * side, slope];
        vertices.push(Vertex {
            position: [x, y, 0.0],
            normal,
        });
        let top = if cone { [0.0, 0.0, 1.0] } else { [x, y, 1.0] };
        vertices.push(Vertex {
            position: top,
            normal,
        });
    }
    for s in 0..segments {
        let a = 2 * s;
        indices.extend_from_slice(&[a, a + 2, a + 1, a + 1, a + 2, a + 3]);
    }
    // Base cap.
    let centre = vertices.len() as u32;
    vertices.push(Vertex {
        position: [0.0, 0.0, 0.0],
        normal: [0.0, 0.0, -1.0],
    });
    for s in 0..=segments {
        let phi = std::f32::consts::TAU * s as f32 / segments as f32;
        let (y, x) = phi.sin_cos();
        vertices.push(Vertex {
            position: [x, y, 0.0],
            normal: [0.0, 0.0, -1.0],
        });
    }
    for s in 0..segments {
        indices.extend_from_slice(&[centre, centre + 2 + s, centre + 1 + s]);
    }
    if !cone {
        let centre = vertices.len() as u32;
        vertices.push(Vertex {
            position: [0.0, 0.0, 1.0],
            normal: [0.0, 0.0, 1.0],
        });
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let (y, x) = phi.sin_cos();
            vertices.push(Vertex {
                position: [x, y, 1.0],
                normal: [0.0, 0.0, 1.0],
            });
        }
        for s in 0..segments {
            indices.extend_from_slice(&[centre, centre + 1 + s, centre + 2 + s]);
        }
    }
    MeshData { vertices, indices }
}
