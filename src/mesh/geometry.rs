//! Built-in geometry for the scene preview: the surfaces the chapter's
//! applications light or texture. A floor and a wall (the tube light's and
//! the glow's receivers), a sphere, a box and a lathed vase (the classic
//! solid-texture object). Each vertex carries a position, a unit normal, a
//! unit tangent with its handedness (the bitangent is w·N×T), and a UV for
//! the normal map. Triangles are counter-clockwise seen from outside.

use glam::{DVec2, DVec3};

/// One vertex: position, normal, tangent (xyz, handedness w), UV.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position (world).
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Unit tangent and handedness.
    pub tangent: [f32; 4],
    /// Normal-map coordinates.
    pub uv: [f32; 2],
}

/// A triangle list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Indices, three per triangle.
    pub indices: Vec<u32>,
}

/// The built-in shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// The plane y = −1 over x, z in [−2, 2].
    Floor,
    /// The plane z = −0.6 over x, y in [−1.5, 1.5], facing +z.
    Wall,
    /// The unit sphere.
    Sphere,
    /// The cube [−0.8, 0.8]³.
    Cube,
    /// A lathed vase about +y, height 2.
    Vase,
}

impl Shape {
    /// Every shape.
    pub const ALL: [Shape; 5] = [
        Self::Floor,
        Self::Wall,
        Self::Sphere,
        Self::Cube,
        Self::Vase,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Floor => "floor",
            Self::Wall => "wall",
            Self::Sphere => "sphere",
            Self::Cube => "box",
            Self::Vase => "vase",
        }
    }

    /// Parse a command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|g| g.name().eq_ignore_ascii_case(s))
    }

    /// The mesh.
    pub fn mesh(self) -> Mesh {
        match self {
            Self::Floor => grid(
                |u, v| DVec3::new(-2.0 + 4.0 * u, -1.0, 2.0 - 4.0 * v),
                DVec3::Y,
                DVec3::X,
                32,
            ),
            Self::Wall => grid(
                |u, v| DVec3::new(-1.5 + 3.0 * u, -1.5 + 3.0 * v, -0.6),
                DVec3::Z,
                DVec3::X,
                32,
            ),
            Self::Sphere => lathe(|t| (t.sin(), -t.cos()), std::f64::consts::PI, 48, 96),
            Self::Cube => cube(0.8),
            Self::Vase => lathe(vase_profile, 1.0, 64, 96),
        }
    }
}

fn v3(p: DVec3) -> [f32; 3] {
    p.as_vec3().to_array()
}

/// A flat n×n grid of quads through `at(u, v)` with a constant frame.
fn grid(at: impl Fn(f64, f64) -> DVec3, normal: DVec3, tangent: DVec3, n: u32) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            m.vertices.push(Vertex {
                position: v3(at(u, v)),
                normal: v3(normal),
                tangent: [tangent.x as f32, tangent.y as f32, tangent.z as f32, 1.0],
                uv: [u as f32, v as f32],
            });
        }
    }
    quads(&mut m, n, n);
    m
}

/// Indices of an (nu+1)×(nv+1) vertex grid, u fastest.
fn quads(m: &mut Mesh, nu: u32, nv: u32) {
    let base = m.vertices.len() as u32 - (nu + 1) * (nv + 1);
    for j in 0..nv {
        for i in 0..nu {
            let a = base + j * (nu + 1) + i;
            let (b, c, d) = (a + 1, a + nu + 1, a + nu + 2);
            m.indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
}

/// The vase's profile: (radius, height) at t ∈ [0, 1], bottom to top.
fn vase_profile(t: f64) -> (f64, f64) {
    let y = -1.0 + 2.0 * t;
    let r = 0.35 + 0.3 * (std::f64::consts::PI * (1.2 * t + 0.15)).sin() - 0.12 * t * t;
    (r.max(0.05), y)
}

/// A surface of revolution about +y of `profile(t) = (r, y)` for t in
/// [0, t_max], `nt` rings by `na` segments; normals from the profile's
/// derivative, tangents along the turning direction.
fn lathe(profile: impl Fn(f64) -> (f64, f64), t_max: f64, nt: u32, na: u32) -> Mesh {
    let mut m = Mesh::default();
    let h = 1e-5 * t_max;
    for j in 0..=nt {
        let t = t_max * j as f64 / nt as f64;
        let (r, y) = profile(t);
        let (r0, y0) = profile((t - h).max(0.0));
        let (r1, y1) = profile((t + h).min(t_max));
        // Profile tangent (dr, dy); the outward normal in the (r, y) plane
        // is (dy, −dr).
        let d = DVec2::new(r1 - r0, y1 - y0).normalize_or(DVec2::Y);
        for i in 0..=na {
            let a = std::f64::consts::TAU * i as f64 / na as f64;
            let (s, c) = a.sin_cos();
            let radial = DVec3::new(s, 0.0, c);
            let n = (radial * d.y + DVec3::Y * -d.x).normalize_or(radial);
            let tangent = DVec3::new(c, 0.0, -s);
            m.vertices.push(Vertex {
                position: v3(radial * r + DVec3::Y * y),
                normal: v3(n),
                tangent: [tangent.x as f32, tangent.y as f32, tangent.z as f32, 1.0],
                uv: [(i as f64 / na as f64) as f32, (j as f64 / nt as f64) as f32],
            });
        }
    }
    quads(&mut m, na, nt);
    m
}

/// The cube of half size h, four vertices per face.
fn cube(h: f64) -> Mesh {
    let mut m = Mesh::default();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut n = DVec3::ZERO;
            n[axis] = sign;
            let mut t = DVec3::ZERO;
            t[(axis + 1) % 3] = 1.0;
            let b = n.cross(t);
            let corner = |u: f64, v: f64| (n + t * (2.0 * u - 1.0) + b * (2.0 * v - 1.0)) * h;
            let base = m.vertices.len() as u32;
            for (u, v) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
                m.vertices.push(Vertex {
                    position: v3(corner(u, v)),
                    normal: v3(n),
                    tangent: [t.x as f32, t.y as f32, t.z as f32, 1.0],
                    uv: [u as f32, v as f32],
                });
            }
            m.indices
                .extend_from_slice(&[base, base + 1, base + 3, base, base + 3, base + 2]);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shape_has_unit_frames_and_outward_counter_clockwise_triangles() {
        for s in Shape::ALL {
            let m = s.mesh();
            assert!(!m.indices.is_empty() && m.indices.len() % 3 == 0, "{s:?}");
            for v in &m.vertices {
                let n = glam::Vec3::from(v.normal);
                let t = glam::Vec3::from_slice(&v.tangent[..3]);
                assert!((n.length() - 1.0).abs() < 1e-4, "{s:?} normal");
                assert!((t.length() - 1.0).abs() < 1e-4, "{s:?} tangent");
                assert!(n.dot(t).abs() < 1e-3, "{s:?}: tangent not in the surface");
            }
            // The geometric normal of each triangle agrees with its
            // vertices' normals (skip degenerate ones at the poles).
            let mut agree = 0;
            let mut total = 0;
            for tri in m.indices.chunks(3) {
                let p = [tri[0], tri[1], tri[2]]
                    .map(|i| glam::Vec3::from(m.vertices[i as usize].position));
                let g = (p[1] - p[0]).cross(p[2] - p[0]);
                if g.length() < 1e-9 {
                    continue;
                }
                total += 1;
                if g.dot(glam::Vec3::from(m.vertices[tri[0] as usize].normal)) > 0.0 {
                    agree += 1;
                }
            }
            assert_eq!(agree, total, "{s:?}: {agree} of {total} triangles face out");
        }
    }
}
