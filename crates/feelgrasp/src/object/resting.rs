//! Stable resting poses on a horizontal table. The object rests on a facet
//! of its convex hull; the pose is stable when the centre of mass projects
//! inside that facet. The relative likelihood of each stable pose follows
//! the quasi-static estimate of Goldberg et al. ("Part pose statistics:
//! estimators and experiments", IEEE TRA 15(5), 1999): every facet gets the
//! solid angle it subtends at the centre of mass, and an unstable facet
//! passes its share to the facet it tips onto (across its boundary edge
//! nearest the projected centre of mass), until a stable facet is reached.
//! Solid angles by Van Oosterom and Strackee (IEEE TBME 30(2), 1983).

use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::{Matrix3, Rotation3, Vector3};
use parry3d_f64::math::Vector as PVec;
use serde::Serialize;

use super::error::{ObjectError, Result};
use super::topology::UnionFind;
use super::Mesh;

pub mod merge;

/// Hull vertices and faces.
type Hull = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

fn parry_hull(name: &str, pts: &[Vector3<f64>]) -> Result<Hull> {
    let p: Vec<PVec> = pts.iter().map(|v| PVec::new(v.x, v.y, v.z)).collect();
    let fail = |reason: String| ObjectError::Geometry {
        file: name.to_string(),
        what: "convex hull",
        reason,
    };
    let (v, f) = catch_unwind(AssertUnwindSafe(|| {
        parry3d_f64::transformation::try_convex_hull(&p)
    }))
    .map_err(|_| fail("degenerate point set".into()))?
    .map_err(|e| fail(format!("{e:?}")))?;
    if f.is_empty() {
        return Err(fail("the points are flat (no volume)".into()));
    }
    Ok((v.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect(), f))
}

/// The points not strictly inside the hull of the extreme points in 26
/// directions (the Akl-Toussaint heuristic, Inf. Process. Lett. 7(5),
/// 1978): only they can be vertices of the hull.
fn hull_candidates(pts: &[Vector3<f64>], size: f64) -> Vec<Vector3<f64>> {
    let mut extreme: Vec<usize> = Vec::new();
    for i in -1i32..=1 {
        for j in -1i32..=1 {
            for k in -1i32..=1 {
                if (i, j, k) == (0, 0, 0) {
                    continue;
                }
                let d = Vector3::new(i as f64, j as f64, k as f64);
                let best =
                    (0..pts.len()).max_by(|&a, &b| pts[a].dot(&d).total_cmp(&pts[b].dot(&d)));
                if let Some(b) = best {
                    if !extreme.contains(&b) {
                        extreme.push(b);
                    }
                }
            }
        }
    }
    let ep: Vec<Vector3<f64>> = extreme.iter().map(|&i| pts[i]).collect();
    let Ok((hv, hf)) = parry_hull("", &ep) else {
        return pts.to_vec();
    };
    let planes: Vec<(Vector3<f64>, f64)> = hf
        .iter()
        .filter_map(|f| {
            let (a, b, c) = (hv[f[0] as usize], hv[f[1] as usize], hv[f[2] as usize]);
            let n = (b - a).cross(&(c - a));
            let l = n.norm();
            (l > 0.0).then(|| (n / l, (n / l).dot(&a)))
        })
        .collect();
    // Orient the planes outward using the centroid of the extreme points.
    let c = ep.iter().sum::<Vector3<f64>>() / ep.len() as f64;
    let planes: Vec<(Vector3<f64>, f64)> = planes
        .into_iter()
        .map(|(n, d)| if n.dot(&c) > d { (-n, -d) } else { (n, d) })
        .collect();
    let eps = 1e-9 * size;
    pts.iter()
        .copied()
        .filter(|p| planes.iter().any(|(n, d)| n.dot(p) - d > -eps))
        .collect()
}

/// The convex hull of the mesh's vertices (outward wound).
pub fn convex_hull(mesh: &Mesh) -> Result<Mesh> {
    let mut used = vec![false; mesh.vertices.len()];
    for f in &mesh.faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    let pts: Vec<Vector3<f64>> = mesh
        .vertices
        .iter()
        .zip(&used)
        .filter(|(_, u)| **u)
        .map(|(v, _)| *v)
        .collect();
    let cand = hull_candidates(&pts, mesh.diagonal());
    let (v, f) = parry_hull(&mesh.name, &cand)?;
    let mut hull = Mesh::new(format!("{} (hull)", mesh.name), v, f)?;
    if super::mass::signed_volume(&hull) < 0.0 {
        hull.flip();
    }
    Ok(hull)
}

/// One way to rest on the table.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RestingPose {
    /// Outward normal of the supporting facet in the object frame; it points
    /// straight down in the pose.
    pub facet_normal: Vector3<f64>,
    /// Area of the supporting facet (m^2).
    pub facet_area: f64,
    /// Rotation taking object coordinates to table coordinates (z up), as
    /// rows.
    pub rotation: [[f64; 3]; 3],
    /// Translation after the rotation: the facet lies on z = 0 and the
    /// centre of mass is above the origin.
    pub translation: Vector3<f64>,
    /// Height of the centre of mass above the table (m).
    pub com_height: f64,
    /// Distance from the centre of mass's projection to the facet's edge
    /// (m): how far it can tip before rolling.
    pub stability_margin: f64,
    /// Relative likelihood among the stable poses (they sum to 1): the
    /// solid angle of this facet and of every unstable facet that rolls
    /// onto it, over 4π; for a merged pose, summed over its facets.
    pub probability: f64,
    /// Solid angle of the facet itself seen from the centre of mass (sr);
    /// for a merged pose, summed over its facets.
    pub solid_angle: f64,
    /// How many stable facets this pose stands for: 1, or more when poses
    /// alike up to the object's symmetry or a small angle were merged
    /// ([`merge::resting_pose_classes`]); the facet, rotation and heights
    /// are those of the most likely of them.
    pub equivalent_facets: usize,
}

impl RestingPose {
    /// The rotation as a matrix.
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        let r = &self.rotation;
        Matrix3::new(
            r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
        )
    }

    /// Where object point `x` lies in table coordinates in this pose.
    pub fn place(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation_matrix() * x + self.translation
    }
}

fn solid_angle(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> f64 {
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let num = a.dot(&b.cross(&c));
    let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
    2.0 * num.atan2(den).abs()
}

fn seg_dist(p: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(&d) / d.norm_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    (p - (a + d * t)).norm()
}

/// A facet of the convex hull the object can rest on.
#[derive(Debug, Clone, PartialEq)]
pub struct StableFacet {
    /// Outward unit normal (object frame).
    pub normal: Vector3<f64>,
    /// Area (m^2).
    pub area: f64,
    /// A point of the facet.
    pub point: Vector3<f64>,
    /// Distance from the centre of mass's projection to the facet's edge (m).
    pub margin: f64,
    /// The facet's own solid angle seen from the centre of mass (sr).
    pub solid_angle: f64,
    /// Its probability: its solid angle and those of the unstable facets
    /// that roll onto it, over their total.
    pub probability: f64,
}

impl StableFacet {
    /// Height of the centre of mass `com` above the table in this pose (m).
    pub fn com_height(&self, com: &Vector3<f64>) -> f64 {
        (com - self.point).dot(&self.normal).abs()
    }

    /// The pose resting on this facet, standing for `count` facets of
    /// total probability `probability` and solid angle `solid_angle`.
    pub fn pose(
        &self,
        com: &Vector3<f64>,
        probability: f64,
        solid_angle: f64,
        count: usize,
    ) -> RestingPose {
        let rot = Rotation3::rotation_between(&self.normal, &-Vector3::z()).unwrap_or_else(|| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        let r = *rot.matrix();
        let rc = r * com;
        let height = (r * (com - self.point)).z;
        RestingPose {
            facet_normal: self.normal,
            facet_area: self.area,
            rotation: [
                [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
            ],
            translation: Vector3::new(-rc.x, -rc.y, height - rc.z),
            com_height: height,
            stability_margin: self.margin,
            probability,
            solid_angle,
            equivalent_facets: count,
        }
    }
}

/// Stable resting poses of a solid with centre of mass `com`, one per
/// stable facet of the hull, most likely first. See
/// [`merge::resting_pose_classes`] for poses merged up to symmetry.
pub fn resting_poses(mesh: &Mesh, com: &Vector3<f64>) -> Result<Vec<RestingPose>> {
    let mut poses: Vec<RestingPose> = stable_facets(mesh, com)?
        .iter()
        .map(|f| f.pose(com, f.probability, f.solid_angle, 1))
        .collect();
    poses.sort_by(|a, b| b.probability.total_cmp(&a.probability));
    Ok(poses)
}

/// The stable facets of the convex hull of `mesh` with their probabilities
/// (Goldberg et al. 1999), in the hull's order; linear in the hull's size.
pub fn stable_facets(mesh: &Mesh, com: &Vector3<f64>) -> Result<Vec<StableFacet>> {
    let hull = convex_hull(mesh)?;
    let nf = hull.faces.len();
    let size = hull.diagonal();
    let normals: Vec<Vector3<f64>> = (0..nf).map(|f| hull.face_normal(f)).collect();
    // Join hull triangles into planar facets.
    let table = super::topology::EdgeTable::new(&hull);
    let mut uf = UnionFind::new(nf);
    for e in &table.edges {
        if let Some(f1) = e.f1 {
            let (f, g) = (e.f0.0 as usize, f1.0 as usize);
            let off = (hull.face_centroid(g) - hull.face_centroid(f))
                .dot(&normals[f])
                .abs();
            if normals[f].dot(&normals[g]) > 1.0 - 1e-9 && off < 1e-9 * size {
                uf.union(f, g);
            }
        }
    }
    let mut facets: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for f in 0..nf {
        facets.entry(uf.find(f)).or_default().push(f);
    }
    let facets: Vec<Vec<usize>> = facets.into_values().collect();
    let mut facet_of = vec![0usize; nf];
    for (i, tris) in facets.iter().enumerate() {
        for &f in tris {
            facet_of[f] = i;
        }
    }
    struct Facet {
        normal: Vector3<f64>,
        area: f64,
        x0: Vector3<f64>,
        margin: f64,
        omega: f64,
        /// Facet it tips onto, when the centre of mass projects outside.
        next: Option<usize>,
        /// Whether the centre of mass projects outside the facet.
        unstable: bool,
    }
    let mut info = Vec::with_capacity(facets.len());
    for tris in &facets {
        let area: f64 = tris.iter().map(|&f| hull.face_area(f)).sum();
        let n = tris
            .iter()
            .map(|&f| normals[f] * hull.face_area(f))
            .sum::<Vector3<f64>>();
        let n = if n.norm() > 0.0 {
            n.normalize()
        } else {
            normals[tris[0]]
        };
        let x0 = hull.face_centroid(tris[0]);
        let p = com - n * (com - x0).dot(&n);
        let inside = tris.iter().any(|&f| {
            let [a, b, c] = hull.corners(f);
            let nn = normals[f];
            [(a, b), (b, c), (c, a)]
                .iter()
                .all(|(u, v)| (v - u).cross(&(p - u)).dot(&nn) >= -1e-12 * size * size)
        });
        // Boundary edges: the margin when stable; else the facet it tips
        // onto: across an edge with the projection on its outer side, the
        // neighbour whose plane is nearest the centre of mass (tipping
        // lowers the centre of mass, so the chain of tips ends).
        let height = (com - x0).dot(&n).abs();
        let mut margin = f64::INFINITY;
        let mut tip: Option<(f64, usize)> = None;
        for &f in tris {
            let c = hull.corners(f);
            for k in 0..3 {
                let g = table.neighbour(f, k);
                if g.is_some_and(|g| facet_of[g] == facet_of[f]) {
                    continue;
                }
                let (u, v) = (c[k], c[(k + 1) % 3]);
                margin = margin.min(seg_dist(p, u, v));
                let outside = (v - u).cross(&(p - u)).dot(&normals[f]) < 0.0;
                if let (true, Some(g)) = (outside, g) {
                    let h = (com - hull.face_centroid(g)).dot(&normals[g]).abs();
                    let lower = match tip {
                        Some((best, _)) => h < best,
                        None => true,
                    };
                    if lower && h < height {
                        tip = Some((h, facet_of[g]));
                    }
                }
            }
        }
        let omega: f64 = tris
            .iter()
            .map(|&f| {
                let [a, b, c] = hull.corners(f);
                solid_angle(a - com, b - com, c - com)
            })
            .sum();
        info.push(Facet {
            normal: n,
            area,
            x0,
            margin,
            omega,
            next: if inside { None } else { tip.map(|t| t.1) },
            unstable: !inside,
        });
    }
    // Each facet's solid angle flows to the stable facet it rolls onto;
    // facets in order of rising height, so a tip's target is settled first.
    let heights: Vec<f64> = info
        .iter()
        .map(|f| (com - f.x0).dot(&f.normal).abs())
        .collect();
    let mut order: Vec<usize> = (0..info.len()).collect();
    order.sort_by(|&a, &b| heights[a].total_cmp(&heights[b]));
    let mut dest = vec![usize::MAX; info.len()];
    for &f in &order {
        dest[f] = match info[f].next {
            Some(n) if dest[n] != usize::MAX => dest[n],
            _ => f,
        };
    }
    let mut mass = vec![0.0; info.len()];
    for f in 0..info.len() {
        let d = dest[f];
        if info[d].next.is_none() && !info[d].unstable {
            mass[d] += info[f].omega;
        }
    }
    let total: f64 = mass.iter().sum();
    let mut out = Vec::new();
    for (i, f) in info.iter().enumerate() {
        if f.unstable || f.area <= 0.0 {
            continue;
        }
        out.push(StableFacet {
            normal: f.normal,
            area: f.area,
            point: f.x0,
            margin: f.margin,
            solid_angle: f.omega,
            probability: mass[i] / total.max(f64::MIN_POSITIVE),
        });
    }
    Ok(out)
}
