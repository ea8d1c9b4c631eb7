//! Triangle meshes of the collision shapes (capsules, balls, cylinders,
//! boxes, hulls) for exported URDF visuals, written as binary STL, and the
//! half-disc prism of the PAMH palm.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::hand::model::{Link, Shape};

/// An indexed triangle mesh (outward, counter-clockwise triangles).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertices (m).
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[usize; 3]>,
}

impl TriMesh {
    /// Appends another mesh.
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.vertices.len();
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }

    /// Signed volume by the divergence theorem (positive for outward triangles).
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let (a, b, c) = (
                    self.vertices[t[0]],
                    self.vertices[t[1]],
                    self.vertices[t[2]],
                );
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// Binary STL bytes: an 80-byte header naming the mesh, the triangle
    /// count (u32, little endian), then per triangle its unit normal and
    /// three vertices as little-endian f32 and a zero attribute word. Binary
    /// rather than ASCII because PyBullet and MuJoCo read only binary STL.
    pub fn to_binary_stl(&self, name: &str) -> Vec<u8> {
        let mut out = Vec::with_capacity(84 + 50 * self.triangles.len());
        let mut header = [b' '; 80];
        let label = format!("feelgrasp mesh {name}");
        for (h, c) in header.iter_mut().zip(label.bytes()) {
            *h = c;
        }
        out.extend_from_slice(&header);
        out.extend_from_slice(&(self.triangles.len() as u32).to_le_bytes());
        for t in &self.triangles {
            let (a, b, c) = (
                self.vertices[t[0]],
                self.vertices[t[1]],
                self.vertices[t[2]],
            );
            let n = (b - a).cross(&(c - a));
            let n = if n.norm() > 0.0 { n.normalize() } else { n };
            for p in [n, a, b, c] {
                for x in p.iter() {
                    out.extend_from_slice(&(*x as f32).to_le_bytes());
                }
            }
            out.extend_from_slice(&[0u8; 2]);
        }
        out
    }
}

/// Segments around the axis and latitude steps per hemisphere.
const AROUND: usize = 24;
const HEMI: usize = 6;

fn basis(w: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let e = if w.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = (e - w * e.dot(w)).normalize();
    (u, w.cross(&u))
}

/// A closed surface of rings about an axis: `rings` are (centre, radius),
/// from the south pole `south` to the north pole `north`.
fn revolve(
    south: Vector3<f64>,
    rings: &[(Vector3<f64>, f64)],
    north: Vector3<f64>,
    w: &Vector3<f64>,
    around: usize,
) -> TriMesh {
    let (u, v) = basis(w);
    let mut m = TriMesh::default();
    m.vertices.push(south);
    for (c, r) in rings {
        for k in 0..around {
            let a = std::f64::consts::TAU * k as f64 / around as f64;
            m.vertices.push(c + (u * a.cos() + v * a.sin()) * *r);
        }
    }
    let north_i = m.vertices.len();
    m.vertices.push(north);
    let ring = |i: usize, k: usize| 1 + i * around + k % around;
    for k in 0..around {
        m.triangles.push([0, ring(0, k + 1), ring(0, k)]);
    }
    for i in 0..rings.len().saturating_sub(1) {
        for k in 0..around {
            m.triangles
                .push([ring(i, k), ring(i, k + 1), ring(i + 1, k + 1)]);
            m.triangles
                .push([ring(i, k), ring(i + 1, k + 1), ring(i + 1, k)]);
        }
    }
    let last = rings.len() - 1;
    for k in 0..around {
        m.triangles
            .push([north_i, ring(last, k), ring(last, k + 1)]);
    }
    m
}

/// The mesh of a capsule (a ball when `a == b`), inscribed in it.
pub fn capsule_mesh(a: &Vector3<f64>, b: &Vector3<f64>, r: f64) -> TriMesh {
    capsule_mesh_with(a, b, r, AROUND, HEMI)
}

/// The mesh of a capsule with `around` segments about its axis and `hemi`
/// latitude steps per end cap; its vertices lie on the capsule's surface.
pub fn capsule_mesh_with(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    r: f64,
    around: usize,
    hemi: usize,
) -> TriMesh {
    let (around, hemi) = (around.max(3), hemi.max(1));
    let d = b - a;
    let w = if d.norm() > 1e-15 {
        d.normalize()
    } else {
        Vector3::z()
    };
    let mut rings = Vec::new();
    let step = std::f64::consts::FRAC_PI_2 / hemi as f64;
    for k in 1..=hemi {
        let phi = -std::f64::consts::FRAC_PI_2 + k as f64 * step;
        rings.push((a + w * (r * phi.sin()), r * phi.cos()));
    }
    for k in 0..hemi {
        let phi = k as f64 * step;
        rings.push((b + w * (r * phi.sin()), r * phi.cos()));
    }
    revolve(a - w * r, &rings, b + w * r, &w, around)
}

/// The mesh of a shape in its link frame (`None` for meshes).
pub fn shape_mesh(s: &Shape) -> Option<TriMesh> {
    match s {
        Shape::Capsule { a, b, radius } => Some(capsule_mesh(a, b, *radius)),
        Shape::Sphere { center, radius } => Some(capsule_mesh(center, center, *radius)),
        Shape::Cylinder {
            pose,
            half_length,
            radius,
        } => {
            let a = (pose * Point3::new(0.0, 0.0, -half_length)).coords;
            let b = (pose * Point3::new(0.0, 0.0, *half_length)).coords;
            let w = pose.rotation * Vector3::z();
            Some(revolve(a, &[(a, *radius), (b, *radius)], b, &w, AROUND))
        }
        Shape::Cuboid { pose, half_extents } => Some(box_mesh(pose, half_extents)),
        Shape::Hull {
            vertices,
            triangles,
        } => Some(TriMesh {
            vertices: vertices.clone(),
            triangles: triangles
                .iter()
                .map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
                .collect(),
        }),
        Shape::Mesh { .. } => None,
    }
}

fn box_mesh(pose: &Isometry3<f64>, h: &Vector3<f64>) -> TriMesh {
    let mut m = TriMesh::default();
    for i in 0..8 {
        let s = |bit: usize| if i >> bit & 1 == 1 { 1.0 } else { -1.0 };
        m.vertices
            .push((pose * Point3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z)).coords);
    }
    // Faces as outward quads (corner bits x = 1, y = 2, z = 4).
    for q in [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ] {
        m.triangles.push([q[0], q[1], q[2]]);
        m.triangles.push([q[0], q[2], q[3]]);
    }
    m
}

/// The mesh of all of a link's shapes (`None` when it has none to mesh).
pub fn link_mesh(link: &Link) -> Option<TriMesh> {
    let mut m = TriMesh::default();
    for s in &link.shapes {
        if let Some(x) = shape_mesh(s) {
            m.append(&x);
        }
    }
    (!m.triangles.is_empty()).then_some(m)
}

/// Arc segments of the half-disc palm (the inscribed polygon holds
/// `sin(pi/64) / (pi/64)` = 99.96 % of the half-disc's area).
pub const HALF_DISC_SEGMENTS: usize = 64;

/// The prism over the half-disc `x >= 0, x^2 + y^2 <= radius^2` between
/// `z = -thickness` and `z = 0` (the PAMH palm plate), its arc an inscribed
/// polygon of `segments` sides. Convex, closed and outward wound; every
/// vertex is a corner (the faces are fans from the arc's first vertex), so
/// it serves as a [`Shape::Hull`] directly.
pub fn half_disc_prism(radius: f64, thickness: f64, segments: usize) -> TriMesh {
    let n = segments.max(2);
    let mut m = TriMesh::default();
    for z in [0.0, -thickness] {
        for k in 0..=n {
            let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / n as f64;
            m.vertices
                .push(Vector3::new(radius * a.cos(), radius * a.sin(), z));
        }
    }
    let top = |k: usize| k;
    let bottom = |k: usize| n + 1 + k;
    // Top (normal +z: counter-clockwise seen from above) and bottom faces.
    for k in 1..n {
        m.triangles.push([top(0), top(k), top(k + 1)]);
        m.triangles.push([bottom(0), bottom(k + 1), bottom(k)]);
    }
    // The arc's sides and the flat side along the diameter (x = 0).
    for k in 0..=n {
        let j = (k + 1) % (n + 1);
        m.triangles.push([top(k), bottom(k), bottom(j)]);
        m.triangles.push([top(k), bottom(j), top(j)]);
    }
    m
}
