//! Geometric queries on a mesh through parry3d-f64: closest point and signed
//! distance (inside from the mesh's pseudo-normals, Bærentzen and Aanæs,
//! IEEE TVCG 11(3), 2005), ray casting, and seeded uniform sampling of the
//! surface.
//!
//! Normals here are **outward**: a [`RayHit`] and a [`SurfaceSample`] carry
//! their face's outward unit normal (pointing away from the material, as
//! the counter-clockwise winding gives it), whereas a contact site
//! ([`super::sites::ContactSite`]) carries the **inward** one, the direction
//! a finger pushes (DESIGN.md). [`RayHit::inward_normal`] and
//! [`SurfaceSample::inward_normal`] give the inward one.

use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::Vector3;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::{PointQuery, PointQueryWithLocation, Ray, RayCast};
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::error::{ObjectError, Result};
use super::inside_cache::{InsideCache, Known};
use super::Mesh;

fn pv(v: &Vector3<f64>) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

fn nv(v: PVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// The closest surface point to a query point.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct ClosestPoint {
    /// The surface point (m).
    pub point: Vector3<f64>,
    /// Distance, negative inside a closed outward-wound mesh (m).
    pub signed_distance: f64,
    /// The face it lies on.
    pub face: usize,
}

/// Where a ray meets the surface. Its `normal` is **outward**; a contact
/// there pushes along [`RayHit::inward_normal`].
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct RayHit {
    /// Ray parameter (distance for a unit direction).
    pub t: f64,
    /// The hit point (m).
    pub point: Vector3<f64>,
    /// The face's **outward** unit normal (away from the material; the
    /// opposite of a contact site's normal).
    pub normal: Vector3<f64>,
    /// The face hit.
    pub face: usize,
}

impl RayHit {
    /// The **inward** unit normal at the hit, `-normal`: the direction a
    /// finger touching there pushes, as a contact site carries it.
    pub fn inward_normal(&self) -> Vector3<f64> {
        -self.normal
    }
}

/// A point on the surface with its **outward** normal; a contact there
/// pushes along [`SurfaceSample::inward_normal`].
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct SurfaceSample {
    /// The point (m).
    pub point: Vector3<f64>,
    /// The **outward** unit normal of its face (away from the material;
    /// the opposite of a contact site's normal).
    pub normal: Vector3<f64>,
    /// Its face.
    pub face: usize,
}

impl SurfaceSample {
    /// The **inward** unit normal at the sample, `-normal`: the direction a
    /// finger touching there pushes, as a contact site carries it.
    pub fn inward_normal(&self) -> Vector3<f64> {
        -self.normal
    }
}

/// A mesh prepared for queries (a bounding-volume hierarchy and pseudo-normals).
pub struct MeshQuery {
    trimesh: TriMesh,
    normals: Vec<Vector3<f64>>,
    /// The mesh's bounding box, and inside verdicts over it.
    bounds: (Vector3<f64>, Vector3<f64>),
    inside: InsideCache,
}

impl std::fmt::Debug for MeshQuery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshQuery")
            .field("faces", &self.normals.len())
            .finish()
    }
}

impl MeshQuery {
    /// Prepares `mesh` (which should be checked and outward-wound) for all
    /// queries, signed distance included.
    pub fn new(mesh: &Mesh) -> Result<MeshQuery> {
        Self::with_flags(mesh, TriMeshFlags::ORIENTED)
    }

    /// Prepares `mesh` for unsigned queries only (distance, closest point,
    /// rays); cheaper to build. Signed distances from it are unsigned.
    pub fn unsigned(mesh: &Mesh) -> Result<MeshQuery> {
        Self::with_flags(mesh, TriMeshFlags::empty())
    }

    fn with_flags(mesh: &Mesh, flags: TriMeshFlags) -> Result<MeshQuery> {
        mesh.validate()?;
        let verts: Vec<PVec> = mesh.vertices.iter().map(pv).collect();
        let faces = mesh.faces.clone();
        let built = catch_unwind(AssertUnwindSafe(|| {
            TriMesh::with_flags(verts, faces, flags)
        }));
        let trimesh = match built {
            Ok(Ok(t)) => t,
            Ok(Err(e)) => {
                return Err(ObjectError::Geometry {
                    file: mesh.name.clone(),
                    what: "building the query structure",
                    reason: e.to_string(),
                })
            }
            Err(_) => {
                return Err(ObjectError::Geometry {
                    file: mesh.name.clone(),
                    what: "building the query structure",
                    reason: "degenerate mesh".into(),
                })
            }
        };
        let normals = (0..mesh.faces.len()).map(|f| mesh.face_normal(f)).collect();
        let aabb = trimesh.local_aabb();
        let bounds = (nv(aabb.mins), nv(aabb.maxs));
        let inside = InsideCache::new(bounds.0, bounds.1);
        Ok(MeshQuery {
            trimesh,
            normals,
            bounds,
            inside,
        })
    }

    /// The parry triangle mesh itself (for shape-against-mesh queries; built
    /// with pseudo-normals by [`MeshQuery::new`], so its inside test is sound).
    pub fn trimesh(&self) -> &TriMesh {
        &self.trimesh
    }

    /// Whether the mesh was built with pseudo-normals (by [`MeshQuery::new`]),
    /// so that signed distances and the inside test are meaningful.
    pub fn is_oriented(&self) -> bool {
        self.trimesh.pseudo_normals().is_some()
    }

    /// The closest surface point to `p`, with signed distance.
    pub fn closest_point(&self, p: &Vector3<f64>) -> ClosestPoint {
        let (proj, (face, _)) = self
            .trimesh
            .project_local_point_and_get_location(pv(p), false);
        let point = nv(proj.point);
        let d = (point - p).norm();
        ClosestPoint {
            point,
            signed_distance: if proj.is_inside { -d } else { d },
            face: face as usize,
        }
    }

    /// Whether `p` is inside the object (the pseudo-normal test of
    /// [`MeshQuery::closest_point`]; meaningful for a mesh built by
    /// [`MeshQuery::new`]). Points outside the bounding box are outside, and
    /// most others are answered from [`InsideCache`]'s grid.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        let (lo, hi) = &self.bounds;
        if (0..3).any(|k| !(p[k] >= lo[k] && p[k] <= hi[k])) {
            return false;
        }
        match self.inside.lookup(p, |c| self.signed_distance(c)) {
            Known::Inside => true,
            Known::Outside => false,
            Known::Ask => self.trimesh.contains_local_point(pv(p)),
        }
    }

    /// Signed distance from `p` to the surface (negative inside).
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        self.closest_point(p).signed_distance
    }

    /// Unsigned distance from `p` to the surface (parry's gives it negative
    /// inside a mesh with pseudo-normals; this one never does).
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        self.trimesh.distance_to_local_point(pv(p), false).abs()
    }

    /// The first hit of the ray `origin + t dir`, `0 <= t <= max_t`.
    pub fn ray_cast(
        &self,
        origin: &Vector3<f64>,
        dir: &Vector3<f64>,
        max_t: f64,
    ) -> Option<RayHit> {
        let ray = Ray::new(pv(origin), pv(dir));
        let hit = self
            .trimesh
            .cast_local_ray_and_get_normal(&ray, max_t, false)?;
        // The hit's feature id is local to a triangle: find the face by
        // projecting the hit point.
        let face = self
            .closest_point(&(origin + dir * hit.time_of_impact))
            .face;
        Some(RayHit {
            t: hit.time_of_impact,
            point: origin + dir * hit.time_of_impact,
            normal: self.normals[face],
            face,
        })
    }
}

/// `n` points uniformly distributed over the surface by area, from `seed`.
pub fn sample_surface(mesh: &Mesh, n: usize, seed: u64) -> Vec<SurfaceSample> {
    let mut cdf = Vec::with_capacity(mesh.faces.len());
    let mut acc = 0.0;
    for f in 0..mesh.faces.len() {
        acc += mesh.face_area(f);
        cdf.push(acc);
    }
    if acc.is_nan() || acc <= 0.0 {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let x = rng.gen::<f64>() * acc;
            let f = cdf.partition_point(|&c| c < x).min(mesh.faces.len() - 1);
            let [a, b, c] = mesh.corners(f);
            let (r1, r2): (f64, f64) = (rng.gen(), rng.gen());
            let s = r1.sqrt();
            let p = a * (1.0 - s) + b * (s * (1.0 - r2)) + c * (s * r2);
            SurfaceSample {
                point: p,
                normal: mesh.face_normal(f),
                face: f,
            }
        })
        .collect()
}
