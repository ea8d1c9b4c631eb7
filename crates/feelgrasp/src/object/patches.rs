//! Segmentation of the surface into planar and low-curvature patches by
//! region growing from the flattest faces (seeds in order of least
//! curvature). A planar patch accepts a neighbouring face whose normal is
//! within 5° of the seed's and whose corners lie within 0.01 L of the seed's
//! plane (L: the object's largest distance from its centre of mass); the
//! faces left over are grown into curved patches with a 20° normal cone.
//! Plane contacts being more stable than point and line contacts
//! (Salisbury, as cited by Bajcsy, McCarthy and Trinkle 1984), planar
//! patches rank first.

use std::collections::VecDeque;

use nalgebra::Vector3;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Triangle;
use serde::Serialize;

use super::curvature::{self, Curvature};
use super::topology::EdgeTable;
use super::Mesh;

/// How patches are grown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchOptions {
    /// Normal tolerance of planar patches (radians).
    pub planar_angle: f64,
    /// Distance tolerance of planar patches, as a fraction of L.
    pub planar_distance: f64,
    /// Normal tolerance of curved patches (radians).
    pub curved_angle: f64,
    /// Smallest patch area that can carry a contact (m^2): a 15 mm x 15 mm
    /// finger pad by default.
    pub min_area: f64,
}

impl Default for PatchOptions {
    fn default() -> Self {
        PatchOptions {
            planar_angle: 5f64.to_radians(),
            planar_distance: 0.01,
            curved_angle: 20f64.to_radians(),
            min_area: 0.015 * 0.015,
        }
    }
}

/// Planar or curved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PatchKind {
    /// Within the planar tolerances.
    Planar,
    /// Grown with the wider normal cone.
    Curved,
}

/// A patch of the surface.
#[derive(Debug, Clone, Serialize)]
pub struct Patch {
    /// Index in the patch list.
    pub id: usize,
    /// Planar or curved.
    pub kind: PatchKind,
    /// A point on the patch nearest its area centroid (m).
    pub centre: Vector3<f64>,
    /// Area-weighted outward unit normal.
    pub normal: Vector3<f64>,
    /// Area (m^2).
    pub area: f64,
    /// `|κ1 + κ2| / 2` of the patch's own fitted shape operator (1/m): see
    /// [`curvature::patch_curvature`].
    pub mean_curvature: f64,
    /// The patch's own curvature `max(|κ1|, |κ2|)` (1/m) from the fit of its
    /// normal field over its faces ([`curvature::patch_curvature`]): zero on
    /// a flat patch however few triangles it has, since the creases at its
    /// border do not enter. The figure patches are ranked and scored by.
    pub curvature: f64,
    /// Largest vertex curvature `max(|κ1|, |κ2|)` (Meyer et al.) inside the
    /// patch, at the vertices all of whose faces are in it, and at least
    /// `curvature` (1/m).
    pub max_curvature: f64,
    /// Largest distance of a corner from the patch's mean plane (m).
    pub flatness: f64,
    /// Whether the patch is large enough for a finger pad.
    pub usable: bool,
    /// The face that `centre` lies on.
    pub centre_face: usize,
    /// The faces of the patch.
    #[serde(skip)]
    pub faces: Vec<usize>,
    /// The sides of its faces on its border (vertex pairs): shared with a
    /// face of another patch, or on the mesh's boundary.
    #[serde(skip)]
    pub border: Vec<[u32; 2]>,
}

/// Per-face curvature: the mean over its corners of `max(|κ1|, |κ2|)`.
pub fn face_curvature(mesh: &Mesh, curv: &Curvature) -> Vec<f64> {
    mesh.faces
        .iter()
        .map(|f| f.iter().map(|&v| curv.max_abs(v as usize)).sum::<f64>() / 3.0)
        .collect()
}

/// Segments the surface; `length` is L (m). Patches are returned in rank
/// order: usable before unusable, planar before curved, then by least
/// [`Patch::curvature`], then by larger area.
pub fn segment(
    mesh: &Mesh,
    table: &EdgeTable,
    curv: &Curvature,
    length: f64,
    opts: &PatchOptions,
) -> Vec<Patch> {
    let nf = mesh.faces.len();
    let kf = face_curvature(mesh, curv);
    let normals: Vec<Vector3<f64>> = (0..nf).map(|f| mesh.face_normal(f)).collect();
    let areas: Vec<f64> = (0..nf).map(|f| mesh.face_area(f)).collect();
    let mut order: Vec<usize> = (0..nf).filter(|&f| areas[f] > 0.0).collect();
    order.sort_by(|&a, &b| kf[a].total_cmp(&kf[b]).then(a.cmp(&b)));
    let mut owner = vec![usize::MAX; nf];
    // Faces of a planar region found too small do not seed the planar pass
    // again (they may still join a larger planar patch).
    let mut tried = vec![false; nf];
    let mut groups: Vec<(PatchKind, Vec<usize>)> = Vec::new();
    for pass in [PatchKind::Planar, PatchKind::Curved] {
        let cos = match pass {
            PatchKind::Planar => opts.planar_angle.cos(),
            PatchKind::Curved => opts.curved_angle.cos(),
        };
        for &seed in &order {
            if owner[seed] != usize::MAX || (pass == PatchKind::Planar && tried[seed]) {
                continue;
            }
            let n0 = normals[seed];
            let p0 = mesh.face_centroid(seed);
            let id = groups.len();
            let mut faces = vec![seed];
            owner[seed] = id;
            let mut queue = VecDeque::from([seed]);
            while let Some(f) = queue.pop_front() {
                for k in 0..3 {
                    let Some(g) = table.neighbour(f, k) else {
                        continue;
                    };
                    if owner[g] != usize::MAX || areas[g] <= 0.0 || normals[g].dot(&n0) < cos {
                        continue;
                    }
                    if pass == PatchKind::Planar {
                        let far = mesh
                            .corners(g)
                            .iter()
                            .any(|c| (c - p0).dot(&n0).abs() > opts.planar_distance * length);
                        if far {
                            continue;
                        }
                    }
                    owner[g] = id;
                    faces.push(g);
                    queue.push_back(g);
                }
            }
            let area: f64 = faces.iter().map(|&f| areas[f]).sum();
            if pass == PatchKind::Planar && area < opts.min_area {
                // Too small to be a planar contact: release for the curved pass.
                for &f in &faces {
                    owner[f] = usize::MAX;
                    tried[f] = true;
                }
                continue;
            }
            groups.push((pass, faces));
        }
    }
    // `owner` holds each face's patch; the owner of a vertex is the patch
    // its faces all lie in (`MIXED` where they do not): vertex curvature is trusted only
    // inside a patch, away from the creases between patches.
    let mut vertex_owner = vec![usize::MAX; mesh.vertices.len()];
    for (f, face) in mesh.faces.iter().enumerate() {
        for &v in face {
            let o = &mut vertex_owner[v as usize];
            if *o == usize::MAX {
                *o = owner[f];
            } else if *o != owner[f] {
                *o = MIXED;
            }
        }
    }
    let ctx = Context {
        mesh,
        table,
        curv,
        normals: &normals,
        areas: &areas,
        owner: &owner,
        vertex_owner: &vertex_owner,
    };
    let mut patches: Vec<Patch> = groups
        .into_iter()
        .enumerate()
        .map(|(id, (kind, faces))| describe(&ctx, id, kind, faces, opts))
        .collect();
    patches.sort_by(|a, b| {
        (!a.usable)
            .cmp(&!b.usable)
            .then((a.kind != PatchKind::Planar).cmp(&(b.kind != PatchKind::Planar)))
            .then(a.curvature.total_cmp(&b.curvature))
            .then(b.area.total_cmp(&a.area))
    });
    for (i, p) in patches.iter_mut().enumerate() {
        p.id = i;
    }
    patches
}

/// A vertex whose faces belong to more than one patch.
const MIXED: usize = usize::MAX - 1;

/// What [`describe`] reads besides the patch itself.
struct Context<'a> {
    mesh: &'a Mesh,
    table: &'a EdgeTable,
    curv: &'a Curvature,
    normals: &'a [Vector3<f64>],
    areas: &'a [f64],
    owner: &'a [usize],
    vertex_owner: &'a [usize],
}

fn describe(
    ctx: &Context,
    id: usize,
    kind: PatchKind,
    faces: Vec<usize>,
    opts: &PatchOptions,
) -> Patch {
    let (mesh, areas) = (ctx.mesh, ctx.areas);
    let area: f64 = faces.iter().map(|&f| areas[f]).sum();
    let w = area.max(f64::MIN_POSITIVE);
    let centroid = faces
        .iter()
        .map(|&f| mesh.face_centroid(f) * areas[f])
        .sum::<Vector3<f64>>()
        / w;
    let mut normal = faces
        .iter()
        .map(|&f| ctx.normals[f] * areas[f])
        .sum::<Vector3<f64>>();
    if normal.norm() > 0.0 {
        normal.normalize_mut();
    }
    let fit = curvature::patch_curvature(mesh, &faces, &normal);
    let curvature = fit.max_abs();
    let max_curvature = faces
        .iter()
        .flat_map(|&f| mesh.faces[f])
        .filter(|&v| ctx.vertex_owner[v as usize] == id)
        .map(|v| ctx.curv.max_abs(v as usize))
        .fold(curvature, f64::max);
    let mut border = Vec::new();
    for &f in &faces {
        let face = mesh.faces[f];
        for k in 0..3 {
            let inside = ctx
                .table
                .neighbour(f, k)
                .is_some_and(|g| ctx.owner[g] == id);
            if !inside {
                border.push([face[k], face[(k + 1) % 3]]);
            }
        }
    }
    let mut flatness: f64 = 0.0;
    let mut best = (f64::INFINITY, centroid, faces[0]);
    let c = PVec::new(centroid.x, centroid.y, centroid.z);
    for &f in &faces {
        let [a, b, d] = mesh.corners(f);
        for p in [a, b, d] {
            flatness = flatness.max((p - centroid).dot(&normal).abs());
        }
        let tri = Triangle::new(
            PVec::new(a.x, a.y, a.z),
            PVec::new(b.x, b.y, b.z),
            PVec::new(d.x, d.y, d.z),
        );
        let q = tri.project_local_point(c, true).point;
        let q = Vector3::new(q.x, q.y, q.z);
        let dist = (q - centroid).norm_squared();
        if dist < best.0 {
            best = (dist, q, f);
        }
    }
    Patch {
        id: 0,
        kind,
        centre: best.1,
        normal,
        area,
        mean_curvature: fit.mean_abs(),
        curvature,
        max_curvature,
        flatness,
        usable: area >= opts.min_area,
        centre_face: best.2,
        faces,
        border,
    }
}
