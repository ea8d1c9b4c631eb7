//! The signed distance of one posed link shape to the object's triangle
//! mesh (see [`crate::hand::clearance`] for what the numbers mean): capsule and
//! ball cores by [`crate::hand::segment_mesh`] and the mesh's pseudo-normal inside
//! test, other shapes by parry's closest points and contact.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::ClosestPoints;

use crate::hand::collision::{guarded, nv, parry_separation, pv, to_pose, LinkShape, Separation};
use crate::hand::error::{HandError, Result};
use crate::object::queries::MeshQuery;

/// Closest points between a shape at `pose` and the mesh (at the identity);
/// `None` when they intersect. The distance comes first (a best-first
/// descent of the mesh's tree), then the witness points within just that
/// margin: asking for them with no margin visits far more triangles.
fn mesh_closest(
    pose: &Pose,
    shape: &dyn parry3d_f64::shape::Shape,
    mesh: &MeshQuery,
) -> Result<Option<(Vector3<f64>, Vector3<f64>)>> {
    let d = guarded("link-object distance", || {
        parry3d_f64::query::distance(pose, shape, &Pose::IDENTITY, mesh.trimesh()).ok()
    })?
    .distance;
    if d <= 0.0 {
        return Ok(None);
    }
    let margin = d * (1.0 + 1e-9) + 1e-15;
    let cp = guarded("link-object distance", || {
        parry3d_f64::query::closest_points(pose, shape, &Pose::IDENTITY, mesh.trimesh(), margin)
            .ok()
    })?;
    match cp {
        ClosestPoints::WithinMargin(p, q) => Ok(Some((nv(p), nv(q)))),
        ClosestPoints::Intersecting => Ok(None),
        ClosestPoints::Disjoint => Err(HandError::Geometry(
            "link-object distance: no closest points found".into(),
        )),
    }
}

fn inside(mesh: &MeshQuery, p: &Vector3<f64>) -> bool {
    mesh.contains(p)
}

/// The deepest point of the core segment `a b` in the object: the smallest
/// signed distance along it by golden-section search (exact for a convex
/// object, whose signed distance is convex along a line; a local minimum,
/// so a lower bound on the depth, for a non-convex one), ends included.
fn deepest_core_point(mesh: &MeshQuery, a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    let at = |t: f64| a + (b - a) * t;
    let sd = |t: f64| mesh.signed_distance(&at(t));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0, 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (sd(x1), sd(x2));
    // 0.618^28 of the core length: below a micrometre for a 0.1 m core.
    for _ in 0..28 {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = sd(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = sd(x2);
        }
    }
    let mid = 0.5 * (lo + hi);
    [0.0, 1.0, mid]
        .into_iter()
        .map(|t| (sd(t), t))
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .map_or(*a, |(_, t)| at(t))
}

/// Signed distance of one shape of a link at `w` to the object mesh.
pub(crate) fn object_separation(
    w: &Isometry3<f64>,
    s: &LinkShape,
    mesh: &MeshQuery,
) -> Result<Separation> {
    let pose = to_pose(&(w * s.local));
    if let Some((a, b, r)) = s.core {
        let (a, b) = ((w * Point3::from(a)).coords, (w * Point3::from(b)).coords);
        let point_core = (b - a).norm() <= 1e-12 * (1.0 + a.norm());
        let closest = if point_core {
            None
        } else {
            crate::hand::segment_mesh::segment_mesh_closest(mesh, &a, &b)
        };
        if let Some((p, q)) = closest {
            if p != q && !inside(mesh, &p) {
                // Outside: the surface point nearest the core, less the radius.
                let d = (q - p).norm();
                let u = (q - p) / d;
                return Ok(Separation {
                    signed_distance: d - r,
                    point_a: p + u * r,
                    point_b: q,
                });
            }
        }
        // Inside or crossing the surface: the deepest core point, its depth
        // plus the radius.
        let c = if point_core {
            a
        } else {
            deepest_core_point(mesh, &a, &b)
        };
        let cp = mesh.closest_point(&c);
        let sd = cp.signed_distance.min(0.0);
        let gap = cp.point - c;
        let u = if gap.norm() > 0.0 {
            gap / gap.norm()
        } else {
            Vector3::zeros()
        };
        return Ok(if cp.signed_distance > 0.0 && point_core {
            // A ball centre outside: its distance less the radius.
            Separation {
                signed_distance: cp.signed_distance - r,
                point_a: c + u * r,
                point_b: cp.point,
            }
        } else {
            Separation {
                signed_distance: sd - r,
                point_a: c - u * r,
                point_b: cp.point,
            }
        });
    }
    match mesh_closest(&pose, s.shape.0.as_ref(), mesh)? {
        Some((p, q)) => {
            let d = (q - p).norm();
            if !inside(mesh, &p) {
                return Ok(Separation {
                    signed_distance: d,
                    point_a: p,
                    point_b: q,
                });
            }
            // Wholly inside: the distance out plus the shape's width that way.
            let u = (q - p) / d;
            let sm = s
                .shape
                .0
                .as_support_map()
                .ok_or_else(|| HandError::Geometry("a link shape has no support map".into()))?;
            let hi = nv(sm.support_point(&pose, pv(&u))).dot(&u);
            let lo = nv(sm.support_point(&pose, pv(&-u))).dot(&u);
            Ok(Separation {
                signed_distance: -(d + (hi - lo)),
                point_a: p,
                point_b: q,
            })
        }
        None => {
            let epa = contact_with_mesh(&pose, s, mesh)?;
            // A polyhedron is at least as deep as its deepest vertex; EPA
            // against one small triangle can report less.
            let Some(poly) = s.shape.0.as_convex_polyhedron() else {
                return Ok(epa);
            };
            let w_shape = w * s.local;
            let deepest = poly
                .points()
                .iter()
                .map(|v| {
                    let x = (w_shape * Point3::new(v.x, v.y, v.z)).coords;
                    (x, mesh.closest_point(&x))
                })
                .min_by(|a, b| a.1.signed_distance.total_cmp(&b.1.signed_distance));
            Ok(match deepest {
                Some((x, c)) if c.signed_distance < epa.signed_distance => Separation {
                    signed_distance: c.signed_distance,
                    point_a: x,
                    point_b: c.point,
                },
                _ => epa,
            })
        }
    }
}

/// parry's contact between an overlapping shape and the mesh: the deepest
/// per-triangle penetration.
fn contact_with_mesh(pose: &Pose, s: &LinkShape, mesh: &MeshQuery) -> Result<Separation> {
    parry_separation(
        "link-object penetration",
        pose,
        s.shape.0.as_ref(),
        &Pose::IDENTITY,
        mesh.trimesh(),
    )
}

/// Whether one shape of a link at `w` penetrates the object by more than
/// `tol` (the verdict of [`object_separation`] against `-tol`, found
/// without measuring the distance): a capsule or ball of radius `r > tol`
/// penetrates deeper than `tol` exactly when its core comes within `r -
/// tol` of the surface or lies inside, so the core's exact distance to
/// the surface is compared with `r - tol` and, when it is farther, one
/// core point is tested for being inside. Other shapes are cleared by
/// their bounding ball when it stays off the surface and outside, and
/// are otherwise measured (always, for a negative `tol`, a margin off
/// the surface) when they meet the surface or lie inside.
pub(crate) fn object_penetrates(
    w: &Isometry3<f64>,
    s: &LinkShape,
    mesh: &MeshQuery,
    tol: f64,
) -> Result<bool> {
    let exact = || -> Result<bool> { Ok(object_separation(w, s, mesh)?.signed_distance < -tol) };
    if let Some((a, b, r)) = s.core {
        if r <= tol {
            return exact();
        }
        let (a, b) = ((w * Point3::from(a)).coords, (w * Point3::from(b)).coords);
        // The core's exact distance to the surface (closed-form triangle
        // distances down the mesh's tree).
        let near = crate::hand::segment_mesh::segment_mesh_within(mesh, &a, &b, r - tol);
        return Ok(near || inside(mesh, &(0.5 * (a + b))));
    }
    // A quick way out: the shape's bounding ball (centre `c`, radius `R`)
    // farther than `R` (and the margin, for a negative `tol`) from the
    // surface, with its centre outside, keeps the whole shape out.
    let c = (w * Point3::from(s.ball.0)).coords;
    let reach = s.ball.1 + (-tol).max(0.0);
    if !crate::hand::segment_mesh::segment_mesh_within(mesh, &c, &c, reach) && !inside(mesh, &c) {
        return Ok(false);
    }
    let pose = to_pose(&(w * s.local));
    if tol < 0.0 {
        // A margin off the surface: no surface point within the margin
        // (a descent pruned at the margin) and the centre outside keep
        // the shape out; otherwise it is measured.
        let cp = guarded("link-object distance", || {
            parry3d_f64::query::closest_points(
                &pose,
                s.shape.0.as_ref(),
                &Pose::IDENTITY,
                mesh.trimesh(),
                -tol,
            )
            .ok()
        })?;
        return match cp {
            ClosestPoints::Disjoint if !inside(mesh, &c) => Ok(false),
            _ => exact(),
        };
    }
    let meets = guarded("link-object intersection", || {
        parry3d_f64::query::intersection_test(
            &pose,
            s.shape.0.as_ref(),
            &Pose::IDENTITY,
            mesh.trimesh(),
        )
        .ok()
        .map(|i| i.intersecting)
    })?;
    if meets || inside(mesh, &(w * s.local).translation.vector) {
        return exact();
    }
    Ok(false)
}
