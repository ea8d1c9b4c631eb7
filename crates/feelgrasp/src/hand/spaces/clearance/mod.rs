//! The clearance of a posed hand: the hand at joint angles `q` with its palm
//! (root link) at a pose in the object frame, against (a) the object's
//! triangle mesh, (b) the table plane under the object's resting pose and
//! (c) its own links. One [`ClearanceReport`] holds the signed distance of
//! every link to the object and to the table and of every checked pair of
//! links, the worst offender and a verdict against a tolerance.
//!
//! - **Object.** The mesh itself, exact for a non-convex object (never its
//!   convex hull): parry's closest points between the link shape and the
//!   triangles, and the mesh's pseudo-normal inside test (Bærentzen and
//!   Aanæs 2005) to tell a link wholly inside from one outside. A capsule or
//!   ball is measured from its core segment: signed distance = the
//!   smallest signed distance of a core point less the radius. Apart, this
//!   is the exact distance ([`crate::hand::segment_mesh`]); when
//!   the core stays outside but the capsule overlaps, the exact depth of the
//!   deepest ball of the capsule; when the core reaches inside, the depth of
//!   its deepest point (golden-section search along the core: exact for a
//!   convex object, a lower bound otherwise) plus the radius. Other shapes
//!   (boxes, cylinders, hulls) are exact apart; overlapping, they report
//!   parry's deepest per-triangle penetration (EPA against each triangle it
//!   crosses: exact for a shallow overlap through one face) or, for boxes
//!   and hulls, the depth of their deepest vertex, whichever is larger (a
//!   lower bound when the shape reaches deep between its vertices); wholly
//!   inside, the distance to the surface plus the shape's width that way.
//! - **Table.** The plane `z = 0` of the table frame, `+z` up, placed in the
//!   object frame by the object's resting pose (object frame in the table
//!   frame, DESIGN.md): the signed height of each link's lowest point, exact
//!   (the support point of the convex shape).
//! - **Hand.** Every pair of links with geometry except adjacent ones
//!   (parent and child in the kinematic tree, looking through links with no
//!   geometry, such as PAMH's `f{i}_d0` carriages) and pairs the caller
//!   allows to touch; the palm against the fingers is included. The skipped
//!   pairs and the links without geometry are listed in the report.

use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};

use crate::hand::collision::{
    link_separation, nv, prepare_links, pv, to_pose, LinkShape, Separation,
};
use crate::hand::error::{HandError, Result};
use crate::hand::link_object::object_separation;
use crate::hand::model::{HandModel, JointKind};
use crate::object::queries::MeshQuery;

mod verdict;

/// The clearance tolerance the planner uses (m): a penetration up to this
/// depth is accepted (the contacts themselves touch the object).
pub const PLANNER_TOLERANCE: f64 = 0.5e-3;

/// What a link is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairClass {
    /// A hand link against the object mesh.
    HandObject,
    /// A hand link against the table plane.
    HandTable,
    /// Two links of the hand.
    HandHand,
}

/// The signed distance of one hand link to the object, the table or another
/// link, with witness points, all in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Proximity {
    /// The pair class.
    pub class: PairClass,
    /// The hand link.
    pub link: Arc<str>,
    /// `object`, `table` or the other link's name.
    pub other: Arc<str>,
    /// Signed distance (negative: penetration of that depth) and witness
    /// points on the link (`point_a`) and on the other (`point_b`).
    pub separation: Separation,
}

impl Proximity {
    /// The signed distance (m).
    pub fn signed_distance(&self) -> f64 {
        self.separation.signed_distance
    }

    /// The penetration depth (m), 0 when apart.
    pub fn penetration(&self) -> f64 {
        (-self.separation.signed_distance).max(0.0)
    }
}

/// Why a pair of links is not checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkipReason {
    /// Parent and child in the kinematic tree (through links with no geometry).
    Adjacent,
    /// Allowed to touch by the caller.
    Allowed,
}

/// A pair of links that is not checked, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SkippedPair {
    /// One link.
    pub a: String,
    /// The other link.
    pub b: String,
    /// Why.
    pub reason: SkipReason,
}

/// The clearance of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceReport {
    /// Every link with geometry against the object (when one was given).
    pub object: Vec<Proximity>,
    /// Every link with geometry against the table (when a resting pose was given).
    pub table: Vec<Proximity>,
    /// Every checked pair of links.
    pub hand: Vec<Proximity>,
    /// Pairs of links not checked.
    pub skipped: Vec<SkippedPair>,
    /// Links with no collision geometry (nothing to check).
    pub without_geometry: Vec<String>,
    /// The accepted penetration depth (m).
    pub tolerance: f64,
}

impl ClearanceReport {
    fn class(&self, class: PairClass) -> &[Proximity] {
        match class {
            PairClass::HandObject => &self.object,
            PairClass::HandTable => &self.table,
            PairClass::HandHand => &self.hand,
        }
    }

    /// The smallest signed distance of a pair class, with its links.
    pub fn smallest(&self, class: PairClass) -> Option<&Proximity> {
        self.class(class)
            .iter()
            .min_by(|a, b| a.signed_distance().total_cmp(&b.signed_distance()))
    }

    /// The worst offender over every class: the smallest signed distance.
    pub fn worst(&self) -> Option<&Proximity> {
        [
            PairClass::HandObject,
            PairClass::HandTable,
            PairClass::HandHand,
        ]
        .into_iter()
        .filter_map(|c| self.smallest(c))
        .min_by(|a, b| a.signed_distance().total_cmp(&b.signed_distance()))
    }

    /// Every penetration, deepest first.
    pub fn penetrations(&self) -> Vec<&Proximity> {
        let mut out: Vec<&Proximity> = self
            .object
            .iter()
            .chain(&self.table)
            .chain(&self.hand)
            .filter(|p| p.signed_distance() < 0.0)
            .collect();
        out.sort_by(|a, b| a.signed_distance().total_cmp(&b.signed_distance()));
        out
    }

    /// The verdict: clear when no penetration is deeper than the tolerance.
    pub fn is_clear(&self) -> bool {
        self.worst()
            .is_none_or(|w| w.signed_distance() >= -self.tolerance)
    }
}

/// Where the hand stands: the palm (root link) pose in the object frame,
/// the object mesh (optional) and the object's resting pose on the table
/// (optional; the object frame in the table frame).
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    /// The hand's root link in the object frame.
    pub palm_pose: Isometry3<f64>,
    /// The object, built with [`MeshQuery::new`] (pseudo-normals).
    pub object: Option<&'a MeshQuery>,
    /// The object frame in the table frame.
    pub resting_pose: Option<Isometry3<f64>>,
}

/// A hand prepared for clearance queries: its shapes checked and built
/// once, the pairs of links to check chosen once.
#[derive(Debug, Clone)]
pub struct HandClearance {
    hand: HandModel,
    shapes: Vec<Vec<LinkShape>>,
    names: Vec<Arc<str>>,
    pairs: Vec<(usize, usize)>,
    skipped: Vec<SkippedPair>,
    without_geometry: Vec<String>,
    /// Links with geometry fixed to the root (every joint on the way is
    /// fixed), with their poses in the root's frame: where they are does
    /// not depend on the joints.
    rigid: Vec<(usize, Isometry3<f64>)>,
    /// Whether the table tests ([`HandClearance::verdict`],
    /// [`HandClearance::clear_of_table`]) leave out the rigid links: set
    /// by [`HandClearance::with_rigid_links_on_table_checked`].
    rigid_checked: bool,
}

/// Whether every joint between `link` and the root is fixed.
fn fixed_to_root(hand: &HandModel, link: usize) -> bool {
    let mut cur = link;
    while let Some(k) = hand.parent_joint[cur] {
        if hand.joints[k].kind != JointKind::Fixed {
            return false;
        }
        cur = hand.joints[k].parent;
    }
    true
}

/// The nearest ancestor of `link` that has geometry, if any: the link it
/// is adjacent to, whose contact with it is never checked.
pub fn geometric_parent(hand: &HandModel, link: usize) -> Option<usize> {
    let mut cur = link;
    while let Some(k) = hand.parent_joint[cur] {
        cur = hand.joints[k].parent;
        if !hand.links[cur].shapes.is_empty() {
            return Some(cur);
        }
    }
    None
}

impl HandClearance {
    /// Prepares `hand` with no pairs allowed to touch beyond adjacent links.
    pub fn new(hand: &HandModel) -> Result<HandClearance> {
        Self::with_allowed(hand, &[])
    }

    /// Prepares `hand`; the named pairs of links are allowed to touch (the
    /// model itself marks none: URDF has no such list). Every collision
    /// shape is checked: a degenerate one or a mesh that was not loaded is
    /// an error naming the link; an unknown link name is an error.
    pub fn with_allowed(hand: &HandModel, allowed: &[(&str, &str)]) -> Result<HandClearance> {
        let shapes = prepare_links(hand)?;
        let mut allowed_ids = Vec::new();
        for (a, b) in allowed {
            let (a, b) = (hand.link_index(a)?, hand.link_index(b)?);
            allowed_ids.push((a.min(b), a.max(b)));
        }
        let n = hand.links.len();
        let gp: Vec<Option<usize>> = (0..n).map(|l| geometric_parent(hand, l)).collect();
        let (mut pairs, mut skipped) = (Vec::new(), Vec::new());
        for a in 0..n {
            for b in a + 1..n {
                if shapes[a].is_empty() || shapes[b].is_empty() {
                    continue;
                }
                let reason = if gp[a] == Some(b) || gp[b] == Some(a) {
                    Some(SkipReason::Adjacent)
                } else if allowed_ids.contains(&(a, b)) {
                    Some(SkipReason::Allowed)
                } else {
                    None
                };
                match reason {
                    Some(reason) => skipped.push(SkippedPair {
                        a: hand.links[a].name.clone(),
                        b: hand.links[b].name.clone(),
                        reason,
                    }),
                    None => pairs.push((a, b)),
                }
            }
        }
        let rest = hand.mid_joints();
        let poses = hand.link_poses(&rest)?;
        let rigid = (0..n)
            .filter(|&l| !shapes[l].is_empty() && fixed_to_root(hand, l))
            .map(|l| (l, poses[l]))
            .collect();
        Ok(HandClearance {
            hand: hand.clone(),
            rigid,
            rigid_checked: false,
            names: hand
                .links
                .iter()
                .map(|l| Arc::from(l.name.as_str()))
                .collect(),
            without_geometry: (0..n)
                .filter(|&l| shapes[l].is_empty())
                .map(|l| hand.links[l].name.clone())
                .collect(),
            shapes,
            pairs,
            skipped,
        })
    }

    /// The hand it was prepared for.
    pub fn hand(&self) -> &HandModel {
        &self.hand
    }

    /// The pairs of links checked against each other.
    pub fn checked_pairs(&self) -> Vec<(String, String)> {
        self.pairs
            .iter()
            .map(|&(a, b)| (self.names[a].to_string(), self.names[b].to_string()))
            .collect()
    }

    /// The clearance of the hand at `q` in `scene`, against a tolerance (m,
    /// the penetration depth accepted; the planner uses
    /// [`PLANNER_TOLERANCE`]).
    pub fn check(&self, q: &[f64], scene: &Scene, tolerance: f64) -> Result<ClearanceReport> {
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(HandError::BadArgument(format!(
                "clearance tolerance must be finite and non-negative, got {tolerance}"
            )));
        }
        let pp = &scene.palm_pose;
        if !(pp.translation.vector.iter().all(|v| v.is_finite())
            && pp.rotation.coords.iter().all(|v| v.is_finite()))
        {
            return Err(HandError::BadArgument("palm pose is not finite".into()));
        }
        let rest = scene.resting_pose;
        if let Some(r) = rest {
            if !(r.translation.vector.iter().all(|v| v.is_finite())
                && r.rotation.coords.iter().all(|v| v.is_finite()))
            {
                return Err(HandError::BadArgument("resting pose is not finite".into()));
            }
        }
        if let Some(m) = scene.object {
            if !m.is_oriented() {
                return Err(HandError::BadArgument(
                    "the object query has no pseudo-normals: build it with MeshQuery::new".into(),
                ));
            }
        }
        let mut poses = self.hand.link_poses(q)?;
        for p in poses.iter_mut() {
            *p = pp * *p;
        }
        let object_name: Arc<str> = Arc::from("object");
        let table_name: Arc<str> = Arc::from("table");
        let mut report = ClearanceReport {
            object: Vec::new(),
            table: Vec::new(),
            hand: Vec::new(),
            skipped: self.skipped.clone(),
            without_geometry: self.without_geometry.clone(),
            tolerance,
        };
        // The table plane in the object frame: a point and the up normal.
        let table = rest.map(|r| {
            let inv = r.inverse();
            (inv.translation.vector, inv.rotation * Vector3::z())
        });
        for (l, shapes) in self.shapes.iter().enumerate() {
            if shapes.is_empty() {
                continue;
            }
            let w = &poses[l];
            if let Some(mesh) = scene.object {
                let mut best: Option<Separation> = None;
                for s in shapes {
                    let sep = object_separation(w, s, mesh)?;
                    if best.is_none_or(|b| sep.signed_distance < b.signed_distance) {
                        best = Some(sep);
                    }
                }
                if let Some(separation) = best {
                    report.object.push(Proximity {
                        class: PairClass::HandObject,
                        link: self.names[l].clone(),
                        other: object_name.clone(),
                        separation,
                    });
                }
            }
            if let Some((origin, up)) = table {
                let mut best: Option<Separation> = None;
                for s in shapes {
                    let sep = table_separation(w, s, &origin, &up)?;
                    if best.is_none_or(|b| sep.signed_distance < b.signed_distance) {
                        best = Some(sep);
                    }
                }
                if let Some(separation) = best {
                    report.table.push(Proximity {
                        class: PairClass::HandTable,
                        link: self.names[l].clone(),
                        other: table_name.clone(),
                        separation,
                    });
                }
            }
        }
        for &(a, b) in &self.pairs {
            if let Some(separation) =
                link_separation(&poses[a], &self.shapes[a], &poses[b], &self.shapes[b])?
            {
                report.hand.push(Proximity {
                    class: PairClass::HandHand,
                    link: self.names[a].clone(),
                    other: self.names[b].clone(),
                    separation,
                });
            }
        }
        Ok(report)
    }
}

/// The signed height above the table plane (through `origin`, unit normal
/// `up`) of the lowest point of a shape of a link at `w`.
fn table_separation(
    w: &Isometry3<f64>,
    s: &LinkShape,
    origin: &Vector3<f64>,
    up: &Vector3<f64>,
) -> Result<Separation> {
    let low = match s.core {
        Some((a, b, r)) => {
            let (a, b) = ((w * Point3::from(a)).coords, (w * Point3::from(b)).coords);
            let c = if (a - origin).dot(up) <= (b - origin).dot(up) {
                a
            } else {
                b
            };
            c - up * r
        }
        None => {
            let pose = to_pose(&(w * s.local));
            let sm = s
                .shape
                .0
                .as_support_map()
                .ok_or_else(|| HandError::Geometry("a link shape has no support map".into()))?;
            nv(sm.support_point(&pose, pv(&-up)))
        }
    };
    let h = (low - origin).dot(up);
    Ok(Separation {
        signed_distance: h,
        point_a: low,
        point_b: low - up * h,
    })
}
