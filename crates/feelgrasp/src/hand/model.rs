//! The hand model that every hand fills and the planner sees: a kinematic
//! tree of links and joints, collision geometry, fingers, taxels and
//! actuators. Frames follow DESIGN.md: the root link is the palm frame, `z`
//! along the palm normal toward the object, SI units.

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use super::drive::actuator::Actuator;
use super::error::{HandError, Result};

/// How a joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about `axis` by the joint value (rad).
    Revolute,
    /// Translation along `axis` by the joint value (m).
    Prismatic,
    /// No motion.
    Fixed,
}

/// A joint that copies another: `value = multiplier * master + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// Index of the master joint in [`HandModel::joints`].
    pub master: usize,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset (rad or m).
    pub offset: f64,
}

/// One joint of the tree. The child frame is `parent * origin * motion(value)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name (the URDF joint name).
    pub name: String,
    /// Motion type.
    pub kind: JointKind,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Lower limit (rad or m).
    pub lower: f64,
    /// Upper limit (rad or m).
    pub upper: f64,
    /// Copy of another joint, if any (mimic joints are not in the joint vector).
    pub mimic: Option<Mimic>,
    /// Drive of an independent joint.
    pub actuator: Actuator,
}

/// Collision geometry of a link, in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// All points within `radius` of the segment `a`-`b`.
    Capsule {
        /// First end of the core segment.
        a: Vector3<f64>,
        /// Second end of the core segment.
        b: Vector3<f64>,
        /// Radius.
        radius: f64,
    },
    /// A ball.
    Sphere {
        /// Centre.
        center: Vector3<f64>,
        /// Radius.
        radius: f64,
    },
    /// A solid cylinder along the `z` axis of its pose.
    Cylinder {
        /// Pose of the cylinder centre.
        pose: Isometry3<f64>,
        /// Half of the length.
        half_length: f64,
        /// Radius.
        radius: f64,
    },
    /// A box.
    Cuboid {
        /// Pose of the box centre.
        pose: Isometry3<f64>,
        /// Half extents along the box axes.
        half_extents: Vector3<f64>,
    },
    /// The convex hull of a loaded mesh, in the link frame.
    Hull {
        /// Hull vertices.
        vertices: Vec<Vector3<f64>>,
        /// Hull triangles (outward).
        triangles: Vec<[u32; 3]>,
    },
    /// A mesh file that was not loaded, kept by reference (not used for
    /// collision or workspace).
    Mesh {
        /// Pose of the mesh.
        pose: Isometry3<f64>,
        /// File name as written in the description.
        filename: String,
        /// Scale per axis.
        scale: Vector3<f64>,
    },
}

impl Shape {
    /// The core segment and radius that this shape is the offset of (a
    /// cuboid, cylinder or hull is bounded by the capsule along its longest
    /// axis); `None` for meshes not loaded.
    pub fn core(&self) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
        match self {
            Shape::Capsule { a, b, radius } => Some((*a, *b, *radius)),
            Shape::Sphere { center, radius } => Some((*center, *center, *radius)),
            Shape::Cuboid { pose, half_extents } => {
                let h = half_extents;
                let (k, long) = if h.x >= h.y && h.x >= h.z {
                    (0, h.x)
                } else if h.y >= h.z {
                    (1, h.y)
                } else {
                    (2, h.z)
                };
                let mut dir = Vector3::zeros();
                dir[k] = 1.0;
                let others: f64 = (0..3)
                    .filter(|&i| i != k)
                    .map(|i| h[i] * h[i])
                    .sum::<f64>()
                    .sqrt();
                let half_core = (long - others).max(0.0);
                let a = pose * nalgebra::Point3::from(-dir * half_core);
                let b = pose * nalgebra::Point3::from(dir * half_core);
                Some((a.coords, b.coords, others.max(long - half_core)))
            }
            Shape::Cylinder {
                pose,
                half_length,
                radius,
            } => {
                // Bounded by the capsule of the same axis, length and radius.
                let a = pose * nalgebra::Point3::new(0.0, 0.0, -half_length);
                let b = pose * nalgebra::Point3::new(0.0, 0.0, *half_length);
                Some((a.coords, b.coords, *radius))
            }
            Shape::Hull { vertices, .. } => hull_capsule(vertices),
            Shape::Mesh { .. } => None,
        }
    }
}

/// A capsule that holds every point: its core runs through the middle of
/// the bounding box along its longest side.
fn hull_capsule(points: &[Vector3<f64>]) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
    let first = points.first()?;
    let (mut lo, mut hi) = (*first, *first);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let ext = hi - lo;
    let k = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let c = (lo + hi) * 0.5;
    let (mut a, mut b) = (c, c);
    a[k] = lo[k];
    b[k] = hi[k];
    let r = points
        .iter()
        .map(|p| {
            let mut d = p - c;
            d[k] = 0.0;
            d.norm()
        })
        .fold(0.0, f64::max);
    Some((a, b, r.max(1e-9)))
}

/// A rigid link.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Name (the URDF link name).
    pub name: String,
    /// Collision geometry in the link frame.
    pub shapes: Vec<Shape>,
}

/// A finger: a chain of digits ending in a fingertip.
#[derive(Debug, Clone, PartialEq)]
pub struct Finger {
    /// Name.
    pub name: String,
    /// Links of the digits, proximal to distal (digit 1 is `digits[0]`).
    pub digits: Vec<usize>,
    /// The link that carries the fingertip.
    pub tip_link: usize,
    /// The fingertip point in the tip link frame.
    pub tip_point: Vector3<f64>,
    /// Outward normal of the fingertip, in the tip link frame.
    pub tip_normal: Unit<Vector3<f64>>,
}

/// One tactile sensor (taxel).
#[derive(Debug, Clone, PartialEq)]
pub struct Taxel {
    /// Name, e.g. `f1_d2_r0_c2`.
    pub name: String,
    /// Finger index.
    pub finger: usize,
    /// Digit number (1 = proximal).
    pub digit: usize,
    /// Row along the digit (0 = proximal); the fingertip array is row 3.
    pub row: usize,
    /// Column across the digit.
    pub col: usize,
    /// Link that carries it.
    pub link: usize,
    /// Centre in the link frame.
    pub position: Vector3<f64>,
    /// Outward normal in the link frame.
    pub normal: Unit<Vector3<f64>>,
    /// Side lengths (m) along the digit and across it.
    pub size: [f64; 2],
}

impl Taxel {
    /// The taxel's frame in its link's (columns): along its first side
    /// (`size[0]`), along its second, its outward normal. The first side
    /// runs along the digit: the link's `x` axis projected on the taxel,
    /// or its `z` axis where the normal is `x` (the fingertip). The skin's
    /// samples, the scene's skin plates, the 3-D view and the planner's
    /// test of what a taxel can feel share it.
    pub fn frame(&self) -> Matrix3<f64> {
        let n = self.normal.into_inner();
        let mut a = n.cross(&Vector3::y()).normalize();
        for axis in [Vector3::x(), Vector3::z()] {
            let t = axis - n * n.dot(&axis);
            if t.norm() > 0.5 {
                a = t.normalize();
                break;
            }
        }
        Matrix3::from_columns(&[a, n.cross(&a), n])
    }
}

/// A contact surface: a rectangular pad on a digit (or a fingertip cap),
/// where the planner may put a contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Pad {
    /// Name, e.g. `f1_d2_pad`.
    pub name: String,
    /// Finger index.
    pub finger: usize,
    /// Digit number (1 = proximal).
    pub digit: usize,
    /// Link that carries it.
    pub link: usize,
    /// Centre in the link frame.
    pub center: Vector3<f64>,
    /// Outward normal in the link frame.
    pub normal: Unit<Vector3<f64>>,
    /// Direction of the pad's length (along the digit), in the link frame,
    /// orthogonal to the normal.
    pub along: Unit<Vector3<f64>>,
    /// Half length along `along` and half width across (m).
    pub half_size: [f64; 2],
}

/// Where the value of a joint comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Source {
    Fixed,
    Free(usize),
    Mimic {
        index: usize,
        multiplier: f64,
        offset: f64,
    },
}

/// A hand: the only type the planner sees.
#[derive(Debug, Clone, PartialEq)]
pub struct HandModel {
    /// Name.
    pub name: String,
    /// Links; index 0 is the palm (root).
    pub links: Vec<Link>,
    /// Joints, in the order given (URDF file order).
    pub joints: Vec<Joint>,
    /// Fingers.
    pub fingers: Vec<Finger>,
    /// Taxels.
    pub taxels: Vec<Taxel>,
    /// Contact surfaces (digit pads, fingertips); see [`HandModel::with_pads`].
    pub pads: Vec<Pad>,
    /// Indices (into `joints`) of the independent joints: the joint vector,
    /// in model order.
    pub(crate) free: Vec<usize>,
    /// Value source of every joint.
    pub(crate) sources: Vec<Source>,
    /// Joint whose child is each link (`None` for the root).
    pub(crate) parent_joint: Vec<Option<usize>>,
    /// Joints in evaluation order (parents first).
    pub(crate) topo: Vec<usize>,
}

impl HandModel {
    /// Builds and checks a model: link 0 must be the root, every other link
    /// the child of exactly one joint, no cycles, axes non-zero, limits finite and ordered, mimic
    /// masters independent joints, finger and taxel links valid.
    pub fn new(
        name: impl Into<String>,
        links: Vec<Link>,
        joints: Vec<Joint>,
        fingers: Vec<Finger>,
        taxels: Vec<Taxel>,
    ) -> Result<Self> {
        let n = links.len();
        if n == 0 {
            return Err(HandError::Invalid("a hand needs at least one link".into()));
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        for (k, j) in joints.iter().enumerate() {
            if j.parent >= n || j.child >= n {
                return Err(HandError::Invalid(format!(
                    "joint {} refers to a missing link",
                    j.name
                )));
            }
            if j.child == 0 {
                return Err(HandError::Invalid(format!(
                    "joint {} has the root link {} as its child",
                    j.name, links[0].name
                )));
            }
            if parent_joint[j.child].is_some() {
                return Err(HandError::Invalid(format!(
                    "link {} is the child of two joints",
                    links[j.child].name
                )));
            }
            parent_joint[j.child] = Some(k);
            if j.kind != JointKind::Fixed
                && (!(j.lower.is_finite() && j.upper.is_finite()) || j.lower > j.upper)
            {
                return Err(HandError::Invalid(format!(
                    "joint {} has bad limits [{}, {}]",
                    j.name, j.lower, j.upper
                )));
            }
            let a = j.axis.into_inner();
            if !(a.iter().all(|v| v.is_finite()) && (a.norm() - 1.0).abs() < 1e-9) {
                return Err(HandError::Invalid(format!(
                    "joint {} has a bad axis",
                    j.name
                )));
            }
            let o = &j.origin;
            if !(o.translation.vector.iter().all(|v| v.is_finite())
                && o.rotation.coords.iter().all(|v| v.is_finite()))
            {
                return Err(HandError::Invalid(format!(
                    "joint {} has a non-finite origin",
                    j.name
                )));
            }
        }
        for (l, pj) in parent_joint.iter().enumerate().skip(1) {
            if pj.is_none() {
                return Err(HandError::Invalid(format!(
                    "link {} is not connected to the root {}",
                    links[l].name, links[0].name
                )));
            }
        }
        // Order joints parents first (depth from the root); a cycle shows as
        // a link that never reaches the root.
        let mut depth = vec![usize::MAX; n];
        depth[0] = 0;
        for l in 1..n {
            let mut path = Vec::new();
            let mut cur = l;
            while depth[cur] == usize::MAX {
                if path.len() > n {
                    return Err(HandError::Invalid(format!(
                        "the joints form a cycle through link {}",
                        links[l].name
                    )));
                }
                path.push(cur);
                cur = match parent_joint[cur] {
                    Some(k) => joints[k].parent,
                    None => {
                        return Err(HandError::Invalid(format!(
                            "link {} is not connected to the root",
                            links[cur].name
                        )))
                    }
                };
            }
            let mut d = depth[cur];
            for &p in path.iter().rev() {
                d += 1;
                depth[p] = d;
            }
        }
        // Evaluation order: parents first (by depth of the child link).
        let mut topo: Vec<usize> = (0..joints.len()).collect();
        topo.sort_by_key(|&k| (depth[joints[k].child], k));
        for j in joints.iter() {
            if let Some(m) = j.mimic.as_ref() {
                if m.master >= joints.len() {
                    return Err(HandError::Invalid(format!(
                        "joint {} mimics a missing joint",
                        j.name
                    )));
                }
            }
        }
        // The joint vector: independent moving joints in the given order.
        let free: Vec<usize> = (0..joints.len())
            .filter(|&k| joints[k].kind != JointKind::Fixed && joints[k].mimic.is_none())
            .collect();
        let mut sources = vec![Source::Fixed; joints.len()];
        for (i, &k) in free.iter().enumerate() {
            sources[k] = Source::Free(i);
        }
        for k in 0..joints.len() {
            if joints[k].kind == JointKind::Fixed {
                continue;
            }
            if let Some(m) = joints[k].mimic {
                let Source::Free(index) = sources[m.master] else {
                    return Err(HandError::Invalid(format!(
                        "joint {} mimics {}, which is not an independent moving joint",
                        joints[k].name, joints[m.master].name
                    )));
                };
                if !(m.multiplier.is_finite() && m.offset.is_finite()) {
                    return Err(HandError::Invalid(format!(
                        "joint {} has a non-finite mimic factor",
                        joints[k].name
                    )));
                }
                sources[k] = Source::Mimic {
                    index,
                    multiplier: m.multiplier,
                    offset: m.offset,
                };
            }
        }
        for f in &fingers {
            if f.tip_link >= n || f.digits.iter().any(|&d| d >= n) {
                return Err(HandError::Invalid(format!(
                    "finger {} refers to a missing link",
                    f.name
                )));
            }
        }
        for t in &taxels {
            if t.link >= n || t.finger >= fingers.len() {
                return Err(HandError::Invalid(format!(
                    "taxel {} refers to a missing link or finger",
                    t.name
                )));
            }
        }
        Ok(HandModel {
            name: name.into(),
            links,
            joints,
            fingers,
            taxels,
            pads: Vec::new(),
            free,
            sources,
            parent_joint,
            topo,
        })
    }

    /// The model with its contact surfaces, checked: valid finger and link,
    /// finite centre, sizes non-negative, `along` orthogonal to `normal`.
    pub fn with_pads(mut self, pads: Vec<Pad>) -> Result<Self> {
        for p in &pads {
            if p.finger >= self.fingers.len() || p.link >= self.links.len() {
                return Err(HandError::Invalid(format!(
                    "pad {} refers to a missing finger or link",
                    p.name
                )));
            }
            let finite = p
                .center
                .iter()
                .chain(p.normal.iter())
                .chain(p.along.iter())
                .all(|v| v.is_finite());
            if !finite || p.half_size.iter().any(|h| !(h.is_finite() && *h >= 0.0)) {
                return Err(HandError::Invalid(format!(
                    "pad {}: non-finite or negative geometry",
                    p.name
                )));
            }
            if p.normal.dot(&p.along).abs() > 1e-9 {
                return Err(HandError::Invalid(format!(
                    "pad {}: along is not orthogonal to the normal",
                    p.name
                )));
            }
        }
        self.pads = pads;
        Ok(self)
    }

    /// Number of independent joints (the length of a joint vector).
    pub fn dof(&self) -> usize {
        self.free.len()
    }

    /// The independent joints, in model order.
    pub fn free_joints(&self) -> impl Iterator<Item = &Joint> {
        self.free.iter().map(move |&k| &self.joints[k])
    }

    /// Lower and upper limits of the joint vector.
    pub fn limits(&self) -> Vec<(f64, f64)> {
        self.free_joints().map(|j| (j.lower, j.upper)).collect()
    }

    /// Index of a link by name.
    pub fn link_index(&self, name: &str) -> Result<usize> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| HandError::NotFound {
                kind: "link",
                name: name.to_string(),
            })
    }

    /// Checks a joint vector: length, finiteness and limits (with 1e-9 slack).
    pub fn check_joints(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.dof() {
            return Err(HandError::SizeMismatch {
                input: q.len(),
                required: self.dof(),
            });
        }
        for (v, j) in q.iter().zip(self.free_joints()) {
            if !v.is_finite() {
                return Err(HandError::NonFinite {
                    joint: j.name.clone(),
                    value: *v,
                });
            }
            if *v < j.lower - 1e-9 || *v > j.upper + 1e-9 {
                return Err(HandError::OutOfLimits {
                    joint: j.name.clone(),
                    value: *v,
                    lower: j.lower,
                    upper: j.upper,
                });
            }
        }
        Ok(())
    }

    /// Values of every joint (fixed 0, mimic from its master) for a joint vector.
    pub(crate) fn joint_value(&self, k: usize, q: &[f64]) -> f64 {
        match self.sources[k] {
            Source::Fixed => 0.0,
            Source::Free(i) => q[i],
            Source::Mimic {
                index,
                multiplier,
                offset,
            } => multiplier * q[index] + offset,
        }
    }

    /// The joint vector with every joint at the middle of its range.
    pub fn mid_joints(&self) -> Vec<f64> {
        self.free_joints()
            .map(|j| 0.5 * (j.lower + j.upper))
            .collect()
    }

    /// The joint vector clamped into the limits.
    pub fn clamp(&self, q: &mut [f64]) {
        for (v, j) in q.iter_mut().zip(self.free_joints()) {
            *v = v.clamp(j.lower, j.upper);
        }
    }
}
