//! Discrete curvature at the vertices of a triangle mesh (Meyer, Desbrun,
//! Schröder and Barr, "Discrete differential-geometry operators for
//! triangulated 2-manifolds", VisMath III, 2003).
//!
//! - Mean-curvature normal `K = (1/(2 A)) Σ (cot α + cot β)(x_i - x_j)`,
//!   `H = |K|/2`, signed positive where the surface bends away from its
//!   outward normal (a sphere has `H = 1/R`).
//! - Gaussian curvature `K_G = (2π - Σθ)/A` from the angle deficit.
//! - Principal curvatures `κ1,2 = H ± sqrt(max(0, H² - K_G))`.
//! - `A` is the mixed area: the Voronoi area for non-obtuse triangles, and
//!   area/2 at an obtuse corner, area/4 at the others.
//!
//! Vertex curvature at a sharp edge measures the edge; the curvature of a
//! surface patch, free of the creases at its border, is [`patch_curvature`].

use std::f64::consts::PI;

use nalgebra::{Matrix2, Matrix6, Vector2, Vector3, Vector6};
use serde::Serialize;

use super::topology::EdgeTable;
use super::Mesh;

/// Curvature at each vertex (zero for unused vertices).
#[derive(Debug, Clone, Serialize)]
pub struct Curvature {
    /// Signed mean curvature `H` (1/m).
    pub mean: Vec<f64>,
    /// Gaussian curvature `K_G` (1/m^2).
    pub gaussian: Vec<f64>,
    /// Larger principal curvature `κ1` (1/m).
    pub k1: Vec<f64>,
    /// Smaller principal curvature `κ2` (1/m).
    pub k2: Vec<f64>,
    /// Mixed (Voronoi) area of each vertex (m^2).
    pub area: Vec<f64>,
    /// Angle deficit `2π - Σθ` (interior vertices) or `π - Σθ` (boundary).
    pub deficit: Vec<f64>,
    /// Whether the vertex lies on the boundary.
    pub boundary: Vec<bool>,
    /// Area-weighted outward unit normal of each vertex.
    pub normal: Vec<Vector3<f64>>,
}

impl Curvature {
    /// The sum of the angle deficits over interior vertices, which for a
    /// closed surface equals `2πχ` (discrete Gauss-Bonnet).
    pub fn total_deficit(&self) -> f64 {
        self.deficit
            .iter()
            .zip(&self.boundary)
            .filter(|(_, b)| !**b)
            .map(|(d, _)| d)
            .sum()
    }

    /// `max(|κ1|, |κ2|)` at vertex `v`.
    pub fn max_abs(&self, v: usize) -> f64 {
        self.k1[v].abs().max(self.k2[v].abs())
    }
}

fn cot(a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    let s = a.cross(&b).norm();
    if s <= 1e-300 {
        0.0
    } else {
        a.dot(&b) / s
    }
}

/// Computes [`Curvature`] for every vertex.
pub fn curvature(mesh: &Mesh, table: &EdgeTable) -> Curvature {
    let n = mesh.vertices.len();
    let mut area = vec![0.0; n];
    let mut angle = vec![0.0; n];
    let mut lap = vec![Vector3::zeros(); n];
    let mut normal = vec![Vector3::zeros(); n];
    let mut used = vec![false; n];
    for (f, face) in mesh.faces.iter().enumerate() {
        let p = mesh.corners(f);
        let cross = mesh.face_cross(f);
        let ta = 0.5 * cross.norm();
        for k in 0..3 {
            let i = face[k] as usize;
            used[i] = true;
            normal[i] += cross;
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            let (u, v) = (b - a, c - a);
            angle[i] += u.cross(&v).norm().atan2(u.dot(&v));
            // Cotangent of the angle at this corner weights the opposite edge.
            let ct = cot(u, v);
            let (j, l) = (face[(k + 1) % 3] as usize, face[(k + 2) % 3] as usize);
            let d = mesh.vertices[j] - mesh.vertices[l];
            lap[j] += ct * d;
            lap[l] -= ct * d;
        }
        if ta <= 0.0 {
            continue;
        }
        // Mixed area.
        let obtuse = (0..3).find(|&k| {
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            (b - a).dot(&(c - a)) < 0.0
        });
        for k in 0..3 {
            let i = face[k] as usize;
            match obtuse {
                Some(o) => area[i] += if o == k { ta / 2.0 } else { ta / 4.0 },
                None => {
                    let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
                    // (1/8)(|ab|² cot C + |ac|² cot B)
                    let cot_c = cot(a - c, b - c);
                    let cot_b = cot(a - b, c - b);
                    area[i] +=
                        ((b - a).norm_squared() * cot_c + (c - a).norm_squared() * cot_b) / 8.0;
                }
            }
        }
    }
    let mut boundary = vec![false; n];
    for e in table.boundary_edges() {
        boundary[e.a as usize] = true;
        boundary[e.b as usize] = true;
    }
    let mut mean = vec![0.0; n];
    let mut gaussian = vec![0.0; n];
    let mut k1 = vec![0.0; n];
    let mut k2 = vec![0.0; n];
    let mut deficit = vec![0.0; n];
    for i in 0..n {
        if !used[i] {
            continue;
        }
        let nl = normal[i].norm();
        if nl > 0.0 {
            normal[i] /= nl;
        }
        deficit[i] = if boundary[i] { PI } else { 2.0 * PI } - angle[i];
        if boundary[i] || area[i] <= 0.0 {
            continue;
        }
        let kvec = lap[i] / (2.0 * area[i]);
        let h = 0.5 * kvec.norm() * kvec.dot(&normal[i]).signum();
        let kg = deficit[i] / area[i];
        let disc = (h * h - kg).max(0.0).sqrt();
        mean[i] = h;
        gaussian[i] = kg;
        k1[i] = h + disc;
        k2[i] = h - disc;
    }
    Curvature {
        mean,
        gaussian,
        k1,
        k2,
        area,
        deficit,
        boundary,
        normal,
    }
}

/// Principal curvatures of one patch, from its own faces only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchCurvature {
    /// Larger principal curvature `κ1` (1/m), positive where the patch bends
    /// away from its outward normal (a sphere: `1/R`).
    pub k1: f64,
    /// Smaller principal curvature `κ2` (1/m).
    pub k2: f64,
}

impl PatchCurvature {
    /// `max(|κ1|, |κ2|)` (1/m).
    pub fn max_abs(&self) -> f64 {
        self.k1.abs().max(self.k2.abs())
    }

    /// `|κ1 + κ2| / 2` (1/m).
    pub fn mean_abs(&self) -> f64 {
        (0.5 * (self.k1 + self.k2)).abs()
    }
}

/// The curvature of a patch from its own faces and vertices only, so that
/// the crease between two patches (the edge of a cube) adds nothing: a flat
/// patch has zero curvature however few triangles it has, where vertex
/// curvature (Meyer et al.) at the corners of a two-triangle face measures
/// the cube's edges.
///
/// The estimator is the osculating jet (Cazals and Pouget, "Estimating
/// differential quantities using polynomial fitting of osculating jets",
/// CAGD 22, 2005): the height `z` of the patch's vertices above the plane
/// of its mean normal `normal` through their centroid is fitted by the
/// quadric `z ≈ c0 + c1 x + c2 y + c3 x² + c4 x y + c5 y²` (weighted least
/// squares, each vertex weighted by a third of the area of its faces in the
/// patch), and the principal curvatures are those of that height field at
/// the centroid (the eigenvalues of `I⁻¹ II`). Vertices of a polyhedral
/// sphere or cylinder lie on the surface, so the fit recovers `1/r` even
/// on a strip two or three faces wide.
///
/// When the vertices cannot fix a quadric (a two-triangle face has four
/// corners, a strip one face wide two rows), the normals are fitted instead
/// ([`normal_fit`]).
pub fn patch_curvature(mesh: &Mesh, faces: &[usize], normal: &Vector3<f64>) -> PatchCurvature {
    let flat = PatchCurvature { k1: 0.0, k2: 0.0 };
    let len = normal.norm();
    if faces.is_empty() || len.is_nan() || len <= 0.0 {
        return flat;
    }
    let n = normal.normalize();
    jet_fit(mesh, faces, &n).unwrap_or_else(|| normal_fit(mesh, faces, &n))
}

/// The vertices of `faces`, each with a third of the area of its faces.
fn weighted_vertices(mesh: &Mesh, faces: &[usize]) -> Vec<(Vector3<f64>, f64)> {
    let mut weight: std::collections::HashMap<u32, f64> = std::collections::HashMap::new();
    let mut order = Vec::new();
    for &f in faces {
        let a = mesh.face_area(f) / 3.0;
        for v in mesh.faces[f] {
            let w = weight.entry(v).or_insert_with(|| {
                order.push(v);
                0.0
            });
            *w += a;
        }
    }
    order
        .into_iter()
        .map(|v| (mesh.vertices[v as usize], weight[&v]))
        .collect()
}

/// The osculating-jet fit of [`patch_curvature`], or `None` when the
/// vertices do not determine a quadric.
fn jet_fit(mesh: &Mesh, faces: &[usize], n: &Vector3<f64>) -> Option<PatchCurvature> {
    let pts = weighted_vertices(mesh, faces);
    let total: f64 = pts.iter().map(|(_, w)| w).sum();
    if pts.len() < 6 || total.is_nan() || total <= 0.0 {
        return None;
    }
    let centre = pts.iter().map(|(p, w)| p * *w).sum::<Vector3<f64>>() / total;
    // In-plane frame along the principal axes of the vertices' spread, each
    // axis scaled to unit spread, so that a long narrow patch is fitted as
    // well conditioned as a round one.
    let (u0, v0) = super::sections::plane_basis(n);
    let mut cov = Matrix2::<f64>::zeros();
    for (p, w) in &pts {
        let d = p - centre;
        let q = Vector2::new(d.dot(&u0), d.dot(&v0));
        cov += *w / total * q * q.transpose();
    }
    let eig = cov.symmetric_eigen();
    let mut axes = [Vector3::zeros(); 2];
    let mut sigma = [0.0; 2];
    for k in 0..2 {
        let e = eig.eigenvectors.column(k);
        axes[k] = u0 * e[0] + v0 * e[1];
        sigma[k] = eig.eigenvalues[k].max(0.0).sqrt();
    }
    if !(sigma[0] > 0.0 && sigma[1] > 0.0) {
        return None;
    }
    let mut m = Matrix6::<f64>::zeros();
    let mut rhs = Vector6::<f64>::zeros();
    for (p, w) in &pts {
        let d = p - centre;
        let (x, y) = (d.dot(&axes[0]) / sigma[0], d.dot(&axes[1]) / sigma[1]);
        let phi = Vector6::new(1.0, x, y, x * x, x * y, y * y);
        m += (*w / total) * phi * phi.transpose();
        rhs += (*w / total) * d.dot(n) * phi;
    }
    let e = m.symmetric_eigen();
    let top = e.eigenvalues.max();
    let low = e.eigenvalues.min();
    if top.is_nan() || low.is_nan() || low <= 1e-6 * top {
        return None;
    }
    let c = m.cholesky()?.solve(&rhs);
    // Gradient and Hessian of z in metres.
    let g = Vector2::new(c[1] / sigma[0], c[2] / sigma[1]);
    let hess = Matrix2::new(
        2.0 * c[3] / (sigma[0] * sigma[0]),
        c[4] / (sigma[0] * sigma[1]),
        c[4] / (sigma[0] * sigma[1]),
        2.0 * c[5] / (sigma[1] * sigma[1]),
    );
    // First and second fundamental forms of the graph at the centroid; the
    // surface bending away from the outward normal (z falling) is positive.
    let first = Matrix2::identity() + g * g.transpose();
    let second = -hess / (1.0 + g.norm_squared()).sqrt();
    let shape = first.try_inverse()? * second;
    principal(&shape)
}

/// Principal curvatures: the eigenvalues of the symmetric part of `s` (the
/// shape operator is self-adjoint; its asymmetric part is fitting error).
fn principal(s: &Matrix2<f64>) -> Option<PatchCurvature> {
    let sym = (s + s.transpose()) / 2.0;
    let e = sym.symmetric_eigenvalues();
    let (a, b) = (e[0], e[1]);
    (a.is_finite() && b.is_finite()).then(|| PatchCurvature {
        k1: a.max(b),
        k2: a.min(b),
    })
}

/// The shape operator fitted to the patch's face normals: the least-squares
/// `S` of `n_f ≈ n̄ + S (c_f - x̄)` over the faces `f` (outward normal `n_f`
/// at the centroid `c_f`, weighted by face area, in the tangent plane of
/// `n`), the normal-variation fit of Rusinkiewicz, "Estimating curvatures
/// and their derivatives on triangle meshes" (3DPVT 2004), taken over a
/// whole patch. Centroids that do not span the plane (two triangles, a
/// strip) are fitted along the directions they do span (pseudo-inverse); a
/// single face, or faces sharing one normal, are flat.
pub fn normal_fit(mesh: &Mesh, faces: &[usize], n: &Vector3<f64>) -> PatchCurvature {
    let flat = PatchCurvature { k1: 0.0, k2: 0.0 };
    let weights: Vec<f64> = faces.iter().map(|&f| mesh.face_area(f)).collect();
    let total: f64 = weights.iter().sum();
    if faces.len() < 2 || total.is_nan() || total <= 0.0 {
        return flat;
    }
    let centroid = faces
        .iter()
        .zip(&weights)
        .map(|(&f, w)| mesh.face_centroid(f) * *w)
        .sum::<Vector3<f64>>()
        / total;
    let (u, v) = super::sections::plane_basis(n);
    let mut dd = Matrix2::<f64>::zeros();
    let mut nd = Matrix2::<f64>::zeros();
    for (&f, w) in faces.iter().zip(&weights) {
        let d = mesh.face_centroid(f) - centroid;
        let nf = mesh.face_normal(f);
        let d2 = Vector2::new(d.dot(&u), d.dot(&v));
        let n2 = Vector2::new(nf.dot(&u), nf.dot(&v));
        dd += *w * d2 * d2.transpose();
        nd += *w * n2 * d2.transpose();
    }
    // Pseudo-inverse of the spread of the centroids: directions along which
    // they do not spread carry no information about the normal's change.
    let eig = dd.symmetric_eigen();
    let top = eig.eigenvalues.max();
    if top.is_nan() || top <= 0.0 {
        return flat;
    }
    let mut pinv = Matrix2::<f64>::zeros();
    for k in 0..2 {
        let l = eig.eigenvalues[k];
        if l > 1e-9 * top {
            let e = eig.eigenvectors.column(k);
            pinv += e * e.transpose() / l;
        }
    }
    principal(&(nd * pinv)).unwrap_or(flat)
}
