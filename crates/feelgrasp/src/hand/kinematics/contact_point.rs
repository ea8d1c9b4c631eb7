//! Points on the surface of a digit, where a finger touches an object.
//!
//! The fingertip target of the closed-form IK ([`crate::hand::ik_pamh`]) is the end
//! of the digit's core segment, a capsule radius inside the surface; a
//! finger put there drives that radius into the object. A
//! [`SurfacePoint`] is instead a point on the link's collision surface with
//! the outward normal there:
//!
//! - the fingertip cap: the rounded end of the last digit's capsule (radius
//!   `r` about the core end `e`), touching in direction `d` (unit, link frame,
//!   `d . axis >= 0` with `axis` the core's outward direction at `e`): the
//!   point `e + r d`, normal `d`;
//! - a pad `(u, v)` in `[-1, 1]^2`: the pad's rectangle laid on its link's
//!   capsule (or cylinder), `u` along the core (`u half_length` from the pad centre) and
//!   `v` around it by the arc `v half_width` (angle `v half_width / r` from
//!   the pad normal toward `normal x along`); a pad on the fingertip link is
//!   laid on the cap the same way, along and across.
//!
//! A contact is the object point `p` and the inward normal `n` (DESIGN.md:
//! the direction of the finger's force): the finger's surface touches it
//! with its outward normal equal to `n`, so a fingertip cap's core end
//! stands at `p - r n`, outside the object.

use nalgebra::{Isometry3, Point3, Unit, Vector3};

use crate::hand::error::{HandError, Result};
use crate::hand::model::{HandModel, JointKind, Shape};

/// A point on a link's collision surface with the outward normal there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Link that carries the point.
    pub link: usize,
    /// Point in the link frame (m).
    pub local: Vector3<f64>,
    /// Outward unit normal in the link frame.
    pub normal: Unit<Vector3<f64>>,
}

/// Which part of a finger touches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfaceSpot {
    /// The fingertip cap, wherever its outward normal matches the contact's.
    Tip,
    /// A point of a pad in the pad's face coordinates.
    Pad {
        /// Index into [`HandModel::pads`].
        pad: usize,
        /// Along the pad, -1 .. 1.
        u: f64,
        /// Across the pad, -1 .. 1.
        v: f64,
    },
}

/// The rounded end of a finger's last digit: a hemisphere of `radius` about
/// `center`, facing `axis`, on `link`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipCap {
    /// Link that carries the cap (the capsule's link).
    pub link: usize,
    /// Core end (the capsule's end nearest the fingertip), link frame.
    pub center: Vector3<f64>,
    /// Outward direction of the core at its end (`None` for a sphere: every
    /// direction is on the cap).
    pub axis: Option<Unit<Vector3<f64>>>,
    /// Cap radius (m).
    pub radius: f64,
}

impl TipCap {
    /// The cap's surface point in direction `d` (link frame), `None` if `d`
    /// is zero, not finite, or points behind the cap (there the surface is
    /// the capsule's side, whose normal is not `d`).
    pub fn point(&self, d: &Vector3<f64>) -> Option<SurfacePoint> {
        let d = Unit::try_new(*d, 1e-12)?;
        if !d.iter().all(|v| v.is_finite()) || self.behind(&d) > 0.0 {
            return None;
        }
        Some(SurfacePoint {
            link: self.link,
            local: self.center + d.into_inner() * self.radius,
            normal: d,
        })
    }

    /// How far (rad) the direction `d` (link frame, unit) lies behind the
    /// cap's hemisphere; 0 on the cap.
    pub fn behind(&self, d: &Unit<Vector3<f64>>) -> f64 {
        match self.axis {
            Some(a) => (a.dot(d).clamp(-1.0, 1.0).acos() - std::f64::consts::FRAC_PI_2).max(0.0),
            None => 0.0,
        }
    }
}

/// The direction `normal` turned by `alpha` toward `along` and then by
/// `beta` toward `across` (the two tangents of a surface point).
fn tilt(
    normal: &Vector3<f64>,
    along: &Vector3<f64>,
    across: &Vector3<f64>,
    alpha: f64,
    beta: f64,
) -> Vector3<f64> {
    let inplane = normal * alpha.cos() + along * alpha.sin();
    inplane * beta.cos() + across * beta.sin()
}

impl HandModel {
    /// The pose of link `to` in the frame of link `from` when `to` hangs
    /// from `from` through fixed joints only (the identity when they are
    /// the same link); `None` otherwise.
    pub(crate) fn fixed_offset(&self, from: usize, to: usize) -> Option<Isometry3<f64>> {
        let mut offset = Isometry3::identity();
        let mut cur = to;
        while cur != from {
            let k = self.parent_joint.get(cur).copied().flatten()?;
            let j = &self.joints[k];
            if j.kind != JointKind::Fixed {
                return None;
            }
            offset = j.origin * offset;
            cur = j.parent;
        }
        Some(offset)
    }

    /// The fingertip cap of `finger`: the end nearest the fingertip of a
    /// capsule or sphere of the last digit's link.
    pub fn tip_cap(&self, finger: usize) -> Result<TipCap> {
        let f = self
            .fingers
            .get(finger)
            .ok_or_else(|| HandError::NotFound {
                kind: "finger",
                name: finger.to_string(),
            })?;
        let link = *f.digits.last().unwrap_or(&f.tip_link);
        // The fingertip in the digit's frame: the joints between them are
        // fixed (the common case, read off the joint origins), or move
        // only with the digit's own joints (posed at mid range).
        let offset = match self.fixed_offset(link, f.tip_link) {
            Some(offset) => offset,
            None => {
                if self.chain_dofs(link) != self.chain_dofs(f.tip_link) {
                    return Err(HandError::Invalid(format!(
                        "finger {}: the fingertip moves against its last digit",
                        f.name
                    )));
                }
                let poses = self.link_poses(&self.mid_joints())?;
                poses[link].inverse() * poses[f.tip_link]
            }
        };
        let tip = offset * Point3::from(f.tip_point);
        let mut best: Option<(f64, TipCap)> = None;
        for s in &self.links[link].shapes {
            let cands = match s {
                Shape::Capsule { a, b, radius } => {
                    let ax = Unit::try_new(b - a, 1e-12);
                    vec![(*b, ax, *radius), (*a, ax.map(|u| -u), *radius)]
                }
                Shape::Sphere { center, radius } => vec![(*center, None, *radius)],
                _ => Vec::new(),
            };
            for (c, axis, radius) in cands {
                let dist = (c - tip.coords).norm();
                if best.as_ref().is_none_or(|(d, _)| dist < *d) {
                    best = Some((
                        dist,
                        TipCap {
                            link,
                            center: c,
                            axis,
                            radius,
                        },
                    ));
                }
            }
        }
        best.map(|(_, c)| c).ok_or_else(|| {
            HandError::Invalid(format!(
                "finger {}: its last link {} has no capsule or sphere to touch with",
                f.name, self.links[link].name
            ))
        })
    }

    /// The surface point `(u, v)` of pad `pad` (see the module text): on
    /// the side of the pad link's capsule or cylinder (a pad longer than
    /// the side ends at its rims), or on the fingertip cap for a pad on a
    /// fingertip link without shapes. `u`, `v` must lie in `[-1, 1]`.
    pub fn pad_surface_point(&self, pad: usize, u: f64, v: f64) -> Result<SurfacePoint> {
        let p = self.pads.get(pad).ok_or_else(|| HandError::NotFound {
            kind: "pad",
            name: pad.to_string(),
        })?;
        if !(u.is_finite() && v.is_finite() && u.abs() <= 1.0 && v.abs() <= 1.0) {
            return Err(HandError::BadArgument(format!(
                "pad {}: (u, v) = ({u}, {v}) must lie in [-1, 1]^2",
                p.name
            )));
        }
        let n = p.normal.into_inner();
        let along = p.along.into_inner();
        let across = n.cross(&along);
        let [hl, hw] = p.half_size;
        let f = &self.fingers[p.finger];
        if self.links[p.link].shapes.is_empty() && p.link == f.tip_link {
            // A fingertip pad: laid on the cap, along and across.
            let cap = self.tip_cap(p.finger)?;
            let rel = match self.fixed_offset(cap.link, p.link) {
                Some(offset) => offset.rotation,
                None => {
                    let poses = self.link_poses(&self.mid_joints())?;
                    (poses[cap.link].inverse() * poses[p.link]).rotation
                }
            };
            let r = cap.radius;
            let d = rel * tilt(&n, &along, &across, u * hl / r, v * hw / r);
            return cap.point(&d).ok_or_else(|| {
                HandError::Invalid(format!("pad {}: ({u}, {v}) lies off the cap", p.name))
            });
        }
        for s in &self.links[p.link].shapes {
            // The side of a capsule or a cylinder: the same round surface.
            let (a, b, radius) = match s {
                Shape::Capsule { .. } | Shape::Cylinder { .. } => match s.core() {
                    Some((a, b, r)) => (a, b, r),
                    None => continue,
                },
                _ => continue,
            };
            let (a, b, radius) = (&a, &b, &radius);
            let Some(ax) = Unit::try_new(b - a, 1e-12) else {
                continue;
            };
            // The pad must lie on the capsule's side: centre at radius from
            // the core, normal radial, along the core.
            let t = (p.center - a).dot(&ax);
            let foot = a + ax.into_inner() * t;
            let on_side = ((p.center - foot).norm() - radius).abs() < 1e-9
                && (p.center - foot - n * *radius).norm() < 1e-9
                && (ax.dot(&along).abs() - 1.0).abs() < 1e-9;
            if !on_side {
                continue;
            }
            let x = (t + u * hl).clamp(0.0, (b - a).norm());
            let phi = v * hw / radius;
            let m = tilt(&n, &along, &across, 0.0, phi);
            return Ok(SurfacePoint {
                link: p.link,
                local: a + ax.into_inner() * x + m * *radius,
                normal: Unit::new_normalize(m),
            });
        }
        Err(HandError::Invalid(format!(
            "pad {}: its link {} has no capsule or cylinder whose side carries it",
            p.name, self.links[p.link].name
        )))
    }
}
