//! Interference between fingers: the paper's use of the collision space,
//! and the exact link-link queries behind it.
//!
//! Collision space (eqs. (8)-(9)) is a filter, not a proof: it says which
//! pairs of *contacts* two fingers compete for, but two fingers can meet
//! away from their contacts (the thumb at psi near +-90 deg against a fixed
//! digit). So [`check_grasp_interference`] always runs the real link-link
//! check on the final configuration for every pair of fingers, and keeps
//! the collision-space membership as a statistic only. It is not used as an
//! early accept: a contact outside `WD_i n WD_j` says nothing about the
//! rest of the two fingers, and even an empty `WD_i n WD_j` is computed on
//! voxels whose error is of the order of the resolution, so it cannot prove
//! a clearance either.
//!
//! Link geometry goes to parry3d-f64 as it is: capsules and balls exactly
//! (their pairs analytically from the core segments, Ericson 5.1.9), boxes
//! and cylinders exactly, a loaded mesh as its convex hull (the only form
//! the model keeps). A mesh that was not loaded has no geometry to check:
//! it is an [`HandError::Unsupported`] error, never skipped.

use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Rot3, Vector};
use parry3d_f64::query::ClosestPoints;
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cylinder, Segment, SharedShape};

use crate::hand::error::{HandError, Result};
use crate::hand::model::{HandModel, Shape};
use crate::hand::workspace::Workspace;

pub(crate) fn pv(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

pub(crate) fn nv(p: Vector) -> Vector3<f64> {
    Vector3::new(p.x, p.y, p.z)
}

/// An nalgebra isometry as a parry pose.
pub(crate) fn to_pose(w: &Isometry3<f64>) -> Pose {
    let q = w.rotation.into_inner().coords;
    Pose::from_parts(
        pv(&w.translation.vector),
        Rot3::from_xyzw(q.x, q.y, q.z, q.w),
    )
}

/// Closest points of segments `p0 p1` and `q0 q1` (Ericson, Real-Time
/// Collision Detection, 5.1.9).
pub fn segment_segment_closest(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    q0: &Vector3<f64>,
    q1: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let eps = 1e-30;
    let (s, t);
    if a <= eps && e <= eps {
        return (*p0, *q0);
    }
    if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > eps * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p0 + d1 * s, q0 + d2 * t)
}

/// Closest distance between segments `p0 p1` and `q0 q1`.
pub fn segment_segment_distance(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    q0: &Vector3<f64>,
    q1: &Vector3<f64>,
) -> f64 {
    let (a, b) = segment_segment_closest(p0, p1, q0, q1);
    (a - b).norm()
}

fn finite(p: &Vector3<f64>) -> bool {
    p.iter().all(|x| x.is_finite())
}

fn finite_pose(w: &Isometry3<f64>) -> bool {
    finite(&w.translation.vector) && w.rotation.coords.iter().all(|x| x.is_finite())
}

/// One collision shape of a link, checked and built once, in the link
/// frame: the parry shape at `local`, and for capsules and balls the core
/// segment and radius (link frame) for the exact analytic pair distance.
#[derive(Clone)]
pub struct LinkShape {
    /// Pose of the parry shape in the link frame.
    pub(crate) local: Isometry3<f64>,
    /// The parry shape.
    pub(crate) shape: SharedShape,
    /// Core segment ends and radius, for capsules and balls.
    pub(crate) core: Option<(Vector3<f64>, Vector3<f64>, f64)>,
    /// The shape's bounding ball in the link frame: centre and radius
    /// (computed once: for a hull it is a pass over its vertices).
    pub(crate) ball: (Vector3<f64>, f64),
    /// The shape's bounding box in its own frame (after `local`): lowest
    /// and highest corners.
    pub(crate) aabb: (Vector3<f64>, Vector3<f64>),
}

impl LinkShape {
    /// The shape `shape` at `local` in its link's frame, with its core.
    pub(crate) fn new(
        local: Isometry3<f64>,
        shape: SharedShape,
        core: Option<(Vector3<f64>, Vector3<f64>, f64)>,
    ) -> LinkShape {
        let b = shape.0.compute_local_bounding_sphere();
        let centre = (local * Point3::new(b.center.x, b.center.y, b.center.z)).coords;
        let bb = shape.0.compute_local_aabb();
        let v = |p: Vector| Vector3::new(p.x, p.y, p.z);
        LinkShape {
            local,
            shape,
            core,
            ball: (centre, b.radius),
            aabb: (v(bb.mins), v(bb.maxs)),
        }
    }
}

impl std::fmt::Debug for LinkShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinkShape")
            .field("local", &self.local)
            .field("core", &self.core)
            .finish()
    }
}

/// Checks one collision shape of link `link` and builds it for parry:
/// non-finite or non-positive sizes (a zero-length capsule is fine, it is a
/// ball; a zero radius is not), a hull that is flat or empty, and a mesh
/// that was never loaded are typed errors naming the link.
pub fn prepare_shape(link: &str, s: &Shape) -> Result<LinkShape> {
    let bad = |what: &str| HandError::Geometry(format!("link {link}: {what}"));
    Ok(match s {
        Shape::Capsule { a, b, radius } => {
            if !(finite(a) && finite(b) && radius.is_finite() && *radius > 0.0) {
                return Err(bad("capsule with non-finite ends or a non-positive radius"));
            }
            LinkShape::new(
                Isometry3::identity(),
                SharedShape::new(Capsule::new(pv(a), pv(b), *radius)),
                Some((*a, *b, *radius)),
            )
        }
        Shape::Sphere { center, radius } => {
            if !(finite(center) && radius.is_finite() && *radius > 0.0) {
                return Err(bad(
                    "sphere with a non-finite centre or a non-positive radius",
                ));
            }
            LinkShape::new(
                Isometry3::translation(center.x, center.y, center.z),
                SharedShape::new(Ball::new(*radius)),
                Some((*center, *center, *radius)),
            )
        }
        Shape::Cuboid { pose, half_extents } => {
            if !(finite_pose(pose) && finite(half_extents) && half_extents.iter().all(|h| *h > 0.0))
            {
                return Err(bad("box with a non-finite pose or a non-positive side"));
            }
            // As a convex polyhedron: parry's box-triangle closest points
            // (0.31.1) miss the nearest face of a subdivided mesh.
            let h = half_extents;
            let corners: Vec<Vector> = (0..8)
                .map(|k| {
                    let sx = if k & 1 == 0 { -h.x } else { h.x };
                    let sy = if k & 2 == 0 { -h.y } else { h.y };
                    let sz = if k & 4 == 0 { -h.z } else { h.z };
                    Vector::new(sx, sy, sz)
                })
                .collect();
            let hull = catch_unwind(AssertUnwindSafe(|| {
                ConvexPolyhedron::from_convex_hull(&corners)
            }))
            .ok()
            .flatten()
            .ok_or_else(|| bad("box that parry cannot build"))?;
            LinkShape::new(*pose, SharedShape::new(hull), None)
        }
        Shape::Cylinder {
            pose,
            half_length,
            radius,
        } => {
            if !(finite_pose(pose)
                && half_length.is_finite()
                && *half_length > 0.0
                && radius.is_finite()
                && *radius > 0.0)
            {
                return Err(bad(
                    "cylinder with a non-finite pose or a non-positive size",
                ));
            }
            // parry's cylinders lie along y; turn y onto the URDF z axis.
            LinkShape::new(
                pose * Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2),
                SharedShape::new(Cylinder::new(*half_length, *radius)),
                None,
            )
        }
        Shape::Hull {
            vertices,
            triangles,
        } => {
            let n = vertices.len();
            if n < 4
                || triangles.is_empty()
                || !vertices.iter().all(finite)
                || triangles.iter().flatten().any(|&i| i as usize >= n)
            {
                return Err(bad(
                    "convex hull with too few, non-finite or missing vertices",
                ));
            }
            let pts: Vec<Vector> = vertices.iter().map(pv).collect();
            let hull = catch_unwind(AssertUnwindSafe(|| {
                ConvexPolyhedron::from_convex_mesh(pts, triangles)
            }))
            .ok()
            .flatten()
            .ok_or_else(|| bad("convex hull that is flat or not convex"))?;
            LinkShape::new(Isometry3::identity(), SharedShape::new(hull), None)
        }
        Shape::Mesh { filename, .. } => {
            return Err(HandError::Unsupported(format!(
                "link {link}: collision mesh {filename} was not loaded, so it cannot be \
                 checked (load the hand with its meshes to use their convex hulls)"
            )))
        }
    })
}

/// The checked shapes of every link of `hand`, in link order.
pub fn prepare_links(hand: &HandModel) -> Result<Vec<Vec<LinkShape>>> {
    hand.links
        .iter()
        .map(|l| l.shapes.iter().map(|s| prepare_shape(&l.name, s)).collect())
        .collect()
}

/// The checked shapes of the digits of the given fingers, in link order
/// (other links get none).
fn prepare_digits(hand: &HandModel, fingers: &[usize]) -> Result<Vec<Vec<LinkShape>>> {
    let mut out = vec![Vec::new(); hand.links.len()];
    for &f in fingers {
        for &l in &hand.fingers[f].digits {
            let link = &hand.links[l];
            out[l] = link
                .shapes
                .iter()
                .map(|s| prepare_shape(&link.name, s))
                .collect::<Result<_>>()?;
        }
    }
    Ok(out)
}

/// The signed separation of two posed shapes: the distance when apart, minus
/// the penetration depth when they overlap, with a witness point on each.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Separation {
    /// Distance (m), negative for a penetration of that depth.
    pub signed_distance: f64,
    /// Witness point on the first shape (m).
    pub point_a: Vector3<f64>,
    /// Witness point on the second shape (m).
    pub point_b: Vector3<f64>,
}

impl Separation {
    /// The same separation seen from the other shape.
    pub fn swapped(self) -> Separation {
        Separation {
            signed_distance: self.signed_distance,
            point_a: self.point_b,
            point_b: self.point_a,
        }
    }
}

/// Runs a parry query, turning a panic or a non-finite answer into an error.
pub(crate) fn guarded<T>(what: &str, f: impl FnOnce() -> Option<T>) -> Result<T> {
    catch_unwind(AssertUnwindSafe(f))
        .map_err(|_| HandError::Geometry(format!("{what}: the query failed on degenerate input")))?
        .ok_or_else(|| HandError::Geometry(format!("{what}: no answer from the query")))
}

/// Signed separation of two parry shapes at poses `pa`, `pb` (convex or
/// composite): parry's closest points when apart, its contact (penetration
/// depth, EPA for convex pairs) when they overlap.
pub(crate) fn parry_separation(
    what: &str,
    pa: &Pose,
    a: &dyn parry3d_f64::shape::Shape,
    pb: &Pose,
    b: &dyn parry3d_f64::shape::Shape,
) -> Result<Separation> {
    let cp = guarded(what, || {
        parry3d_f64::query::closest_points(pa, a, pb, b, f64::MAX).ok()
    })?;
    let sep = match cp {
        ClosestPoints::WithinMargin(p, q) => {
            let (p, q) = (nv(p), nv(q));
            Separation {
                signed_distance: (p - q).norm(),
                point_a: p,
                point_b: q,
            }
        }
        ClosestPoints::Intersecting => {
            let c = guarded(what, || parry3d_f64::query::contact(pa, a, pb, b, 0.0).ok())?;
            match c {
                Some(c) => Separation {
                    signed_distance: c.dist.min(0.0),
                    point_a: nv(c.point1),
                    point_b: nv(c.point2),
                },
                None => {
                    // Touching exactly: no depth to report.
                    let p = nv(pa.translation);
                    Separation {
                        signed_distance: 0.0,
                        point_a: p,
                        point_b: p,
                    }
                }
            }
        }
        ClosestPoints::Disjoint => {
            return Err(HandError::Geometry(format!(
                "{what}: no closest points found"
            )))
        }
    };
    if !(sep.signed_distance.is_finite() && finite(&sep.point_a) && finite(&sep.point_b)) {
        return Err(HandError::Geometry(format!("{what}: non-finite answer")));
    }
    Ok(sep)
}

/// Signed separation of two link shapes whose links stand at `wa`, `wb`.
/// Capsule and ball pairs are exact and analytic: the core distance minus
/// both radii (the penetration depth of two capsules is exactly the sum of
/// the radii less the core distance); other pairs go to parry.
pub(crate) fn shape_separation(
    wa: &Isometry3<f64>,
    a: &LinkShape,
    wb: &Isometry3<f64>,
    b: &LinkShape,
) -> Result<Separation> {
    if let (Some((a0, a1, ra)), Some((b0, b1, rb))) = (a.core, b.core) {
        let p = |w: &Isometry3<f64>, x: &Vector3<f64>| (w * Point3::from(*x)).coords;
        let (ca, cb) = segment_segment_closest(&p(wa, &a0), &p(wa, &a1), &p(wb, &b0), &p(wb, &b1));
        let d = (cb - ca).norm();
        let u = if d > 0.0 { (cb - ca) / d } else { Vector3::x() };
        return Ok(Separation {
            signed_distance: d - ra - rb,
            point_a: ca + u * ra,
            point_b: cb - u * rb,
        });
    }
    if let Some((a0, a1, ra)) = a.core {
        return core_separation(wa, (a0, a1, ra), a, wb, b);
    }
    if let Some((b0, b1, rb)) = b.core {
        return Ok(core_separation(wb, (b0, b1, rb), b, wa, a)?.swapped());
    }
    parry_separation(
        "link-link distance",
        &to_pose(&(wa * a.local)),
        a.shape.0.as_ref(),
        &to_pose(&(wb * b.local)),
        b.shape.0.as_ref(),
    )
}

/// A capsule or ball (core `core` of shape `a` at `wa`) against a shape
/// without a core: the core's distance to it less the radius, exact while
/// the core stays outside; a core that reaches it gives parry's contact depth
/// and at least the radius (EPA alone can miss a core lying on a face).
fn core_separation(
    wa: &Isometry3<f64>,
    core: (Vector3<f64>, Vector3<f64>, f64),
    a: &LinkShape,
    wb: &Isometry3<f64>,
    b: &LinkShape,
) -> Result<Separation> {
    let (c0, c1, r) = core;
    let p0 = (wa * Point3::from(c0)).coords;
    let p1 = (wa * Point3::from(c1)).coords;
    let pb = to_pose(&(wb * b.local));
    let seg = Segment::new(pv(&p0), pv(&p1));
    let cp = guarded("link-link distance", || {
        parry3d_f64::query::closest_points(&Pose::IDENTITY, &seg, &pb, b.shape.0.as_ref(), f64::MAX)
            .ok()
    })?;
    if let ClosestPoints::WithinMargin(p, q) = cp {
        let (p, q) = (nv(p), nv(q));
        let d = (q - p).norm();
        if d > 0.0 && d.is_finite() {
            let u = (q - p) / d;
            return Ok(Separation {
                signed_distance: d - r,
                point_a: p + u * r,
                point_b: q,
            });
        }
    }
    let c = parry_separation(
        "link-link penetration",
        &to_pose(&(wa * a.local)),
        a.shape.0.as_ref(),
        &pb,
        b.shape.0.as_ref(),
    )?;
    Ok(Separation {
        signed_distance: c.signed_distance.min(-r),
        ..c
    })
}

/// The smallest separation over every shape of one link against every shape
/// of another, links at `wa` and `wb`; `None` when either has no shapes.
pub(crate) fn link_separation(
    wa: &Isometry3<f64>,
    a: &[LinkShape],
    wb: &Isometry3<f64>,
    b: &[LinkShape],
) -> Result<Option<Separation>> {
    let mut best: Option<Separation> = None;
    for x in a {
        for y in b {
            let s = shape_separation(wa, x, wb, y)?;
            if best.is_none_or(|b| s.signed_distance < b.signed_distance) {
                best = Some(s);
            }
        }
    }
    Ok(best)
}

impl HandModel {
    /// Signed separation of the digits of fingers `i` and `j` at `q`: the
    /// smallest over every pair of their digits' collision shapes, negative
    /// for a penetration of that depth; `None` when a finger has no shapes.
    pub fn finger_separation(&self, q: &[f64], i: usize, j: usize) -> Result<Option<Separation>> {
        let n = self.fingers.len();
        if i >= n || j >= n || i == j {
            return Err(HandError::BadArgument(format!(
                "finger pair ({i}, {j}) of {n} fingers"
            )));
        }
        let poses = self.link_poses(q)?;
        let shapes = prepare_digits(self, &[i, j])?;
        finger_pair_separation(self, &poses, &shapes, i, j)
    }

    /// Smallest distance between the digits' collision shapes of fingers `i`
    /// and `j` at `q` (0 when they touch or overlap; `f64::INFINITY` when a
    /// finger has no shapes). See [`HandModel::finger_separation`] for the
    /// penetration depth.
    pub fn finger_distance(&self, q: &[f64], i: usize, j: usize) -> Result<f64> {
        Ok(self
            .finger_separation(q, i, j)?
            .map_or(f64::INFINITY, |s| s.signed_distance.max(0.0)))
    }

    /// Whether fingers `i` and `j` interfere at `q`.
    pub fn fingers_collide(&self, q: &[f64], i: usize, j: usize) -> Result<bool> {
        Ok(self.finger_distance(q, i, j)? <= 0.0)
    }
}

fn finger_pair_separation(
    hand: &HandModel,
    poses: &[Isometry3<f64>],
    shapes: &[Vec<LinkShape>],
    i: usize,
    j: usize,
) -> Result<Option<Separation>> {
    let mut best: Option<Separation> = None;
    for &la in &hand.fingers[i].digits {
        for &lb in &hand.fingers[j].digits {
            if let Some(s) = link_separation(&poses[la], &shapes[la], &poses[lb], &shapes[lb])? {
                if best.is_none_or(|b| s.signed_distance < b.signed_distance) {
                    best = Some(s);
                }
            }
        }
    }
    Ok(best)
}

/// The outcome for one pair of fingers.
#[derive(Debug, Clone, PartialEq)]
pub struct PairCheck {
    /// The two fingers (`i < j`).
    pub fingers: (usize, usize),
    /// Whether a contact assigned to either finger lies in `WD_i n WD_j`
    /// (eqs. (8)-(9)); `false` when neither has a contact. A statistic: it
    /// decides nothing.
    pub in_collision_space: bool,
    /// Signed distance between the two fingers' digits at `q` (m), negative
    /// for a penetration of that depth; `f64::INFINITY` when a finger has no
    /// shapes.
    pub distance: f64,
}

impl PairCheck {
    /// Whether the two fingers touch or overlap.
    pub fn collides(&self) -> bool {
        self.distance <= 0.0
    }
}

/// The paper's second feasibility requirement for one grasp configuration:
/// the fingers must not interfere at `q` (the fingers' IK solutions). Every
/// pair of fingers of the hand is checked with the exact link-link distance
/// (fingers without a contact still stand somewhere); whether the pair's
/// contacts fall in the collision space is recorded for each pair as a
/// statistic (see the module notes for why it is no proof). The grasp
/// passes when no pair [`PairCheck::collides`].
pub fn check_grasp_interference(
    hand: &HandModel,
    ws: &Workspace,
    q: &[f64],
    contacts: &[(usize, Vector3<f64>)],
) -> Result<Vec<PairCheck>> {
    let n = hand.fingers.len();
    for (a, &(f, _)) in contacts.iter().enumerate() {
        if f >= n {
            return Err(HandError::BadArgument(format!(
                "contact {a} is on finger {f} of {n}"
            )));
        }
        if contacts[..a].iter().any(|&(g, _)| g == f) {
            return Err(HandError::BadArgument(format!(
                "two contacts on finger {f}"
            )));
        }
    }
    let poses = hand.link_poses(q)?;
    let all: Vec<usize> = (0..n).collect();
    let shapes = prepare_digits(hand, &all)?;
    let mut out = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let in_cs = contacts
                .iter()
                .filter(|(f, _)| *f == i || *f == j)
                .any(|(_, p)| ws.in_pair(i, j, p));
            let distance = finger_pair_separation(hand, &poses, &shapes, i, j)?
                .map_or(f64::INFINITY, |s| s.signed_distance);
            out.push(PairCheck {
                fingers: (i, j),
                in_collision_space: in_cs,
                distance,
            });
        }
    }
    Ok(out)
}
