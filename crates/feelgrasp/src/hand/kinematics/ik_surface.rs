//! Inverse kinematics for a contact touched with a digit's surface
//! ([`crate::hand::contact_point`]): the contact `p` with inward normal `n` is
//! met by a surface point at `p` whose outward normal is `n`.
//!
//! - Fingertip cap (radius `r`, core end `e`): the cap touches `p` with
//!   normal `n` exactly when `e = p - r n` and `n` lies on the cap's
//!   hemisphere; so the core end is solved for `p - r n` (PAMH: the closed
//!   form of [`Pamh::ik`]) and the branches whose cap faces away from `n`
//!   are refused (there the capsule's side would be inside the object).
//! - Pad point `(u, v)` (link point `s`, normal `m`): position and normal
//!   fix the finger. For the PAMH the finger is planar: the position of `s`
//!   is the two-link law of [`Pamh::ik`] (both elbows; the thumb's two psi
//!   roots put `p` at the point's height `s_z` off the finger's plane), and
//!   the normal is then an orientation condition on every branch: in the
//!   plane its angle is `theta2 + theta3 + atan2(m_y, m_x)` (digit 3) or
//!   `theta2 + atan2(m_y, m_x)` (digit 2), off the plane its component
//!   `m_z` along the joint axes is unchanged by the joints. Every branch
//!   within limits that meets both is reported.
//!
//! Any other hand: damped least squares ([`HandModel::ik_dls_restarts`])
//! for the same targets (the core end for the cap; point and normal for a pad).

use nalgebra::{Point3, Unit, Vector3};

use crate::hand::contact_point::{SurfacePoint, SurfaceSpot, TipCap};
use crate::hand::error::{HandError, Result};
use crate::hand::ik_dls::{
    angle_between, DlsOptions, PointTarget, IK_NORMAL_TOLERANCE, IK_TOLERANCE,
};
use crate::hand::ik_pamh::{DigitPoint, IkAnswer, IkBranch, IkRequest, IkSolution};
use crate::hand::model::HandModel;
use crate::hand::pamh::Pamh;

/// A contact to touch with a finger's surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceRequest {
    /// Finger index.
    pub finger: usize,
    /// What touches: the fingertip cap or a pad point.
    pub spot: SurfaceSpot,
    /// Contact point on the object, palm frame (m).
    pub contact: Vector3<f64>,
    /// Inward contact normal (into the object), palm frame.
    pub normal: Vector3<f64>,
    /// Position tolerance (m).
    pub tolerance: f64,
    /// Normal tolerance (rad).
    pub normal_tolerance: f64,
}

impl SurfaceRequest {
    /// The request with the default tolerances [`IK_TOLERANCE`] and
    /// [`IK_NORMAL_TOLERANCE`].
    pub fn new(
        finger: usize,
        spot: SurfaceSpot,
        contact: Vector3<f64>,
        normal: Vector3<f64>,
    ) -> Self {
        SurfaceRequest {
            finger,
            spot,
            contact,
            normal,
            tolerance: IK_TOLERANCE,
            normal_tolerance: IK_NORMAL_TOLERANCE,
        }
    }
}

/// One configuration that touches the contact.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceSolution {
    /// Full joint vector.
    pub joints: Vec<f64>,
    /// The closed-form branch (PAMH only).
    pub branch: Option<IkBranch>,
    /// The touching surface point, in its link's frame.
    pub point: SurfacePoint,
    /// The point's pad face coordinates `(u, v)` (pads only).
    pub uv: Option<[f64; 2]>,
    /// Distance from the surface point to the contact (m).
    pub position_error: f64,
    /// Angle between the point's outward normal and the inward contact
    /// normal (rad); for the cap, how far the contact normal lies behind
    /// the cap's hemisphere.
    pub normal_error: f64,
}

/// The answer of surface IK.
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceAnswer {
    /// The configurations within both tolerances (all closed-form branches
    /// within limits for the PAMH).
    Reached(Vec<SurfaceSolution>),
    /// The surface point reaches the contact, but its normal does not turn
    /// onto the contact's (for the cap: the contact normal lies behind it).
    NormalNotMet {
        /// Smallest normal error of the reaching configurations (rad).
        best_angle: f64,
        /// The reaching configurations.
        solutions: Vec<SurfaceSolution>,
    },
    /// No point of the pad's face touches the contact within the joint
    /// limits and tolerances ([`Pamh::ik_pad_face`]).
    NoPadPoint,
    /// The surface point cannot reach the contact.
    Unreachable {
        /// Distance from the contact to what the point can reach (m; an
        /// upper bound for damped least squares).
        distance: f64,
        /// The nearest position of the point found, palm frame.
        closest: Vector3<f64>,
        /// Joints that put it there.
        joints: Vec<f64>,
    },
}

/// What the solver targets: the cap (free direction) or a fixed point.
pub(crate) enum Toucher {
    Cap(TipCap),
    Fixed(SurfacePoint),
}

/// Checks the request and returns the unit inward normal and the toucher.
pub(crate) fn prepare(m: &HandModel, req: &SurfaceRequest) -> Result<(Vector3<f64>, Toucher)> {
    if req.finger >= m.fingers.len() {
        return Err(HandError::NotFound {
            kind: "finger",
            name: req.finger.to_string(),
        });
    }
    if !req.contact.iter().all(|v| v.is_finite()) {
        return Err(HandError::BadArgument("contact point not finite".into()));
    }
    if !(req.normal.iter().all(|v| v.is_finite()) && req.normal.norm() > 1e-12) {
        return Err(HandError::BadArgument(
            "contact normal not finite or zero".into(),
        ));
    }
    for (name, t) in [
        ("position", req.tolerance),
        ("normal", req.normal_tolerance),
    ] {
        if !(t.is_finite() && t >= 0.0) {
            return Err(HandError::BadArgument(format!(
                "{name} tolerance must be finite and non-negative, got {t}"
            )));
        }
    }
    let toucher = match req.spot {
        SurfaceSpot::Tip => Toucher::Cap(m.tip_cap(req.finger)?),
        SurfaceSpot::Pad { pad, u, v } => {
            let sp = m.pad_surface_point(pad, u, v)?;
            if m.pads[pad].finger != req.finger {
                return Err(HandError::BadArgument(format!(
                    "pad {} is on finger {}, not {}",
                    m.pads[pad].name, m.pads[pad].finger, req.finger
                )));
            }
            Toucher::Fixed(sp)
        }
    };
    Ok((req.normal.normalize(), toucher))
}

/// The cap's touching point at joints `q` for inward normal `n`, and how far
/// `n` lies behind the cap.
fn cap_touch(
    m: &HandModel,
    cap: &TipCap,
    q: &[f64],
    n: &Vector3<f64>,
) -> Result<(SurfacePoint, f64)> {
    let poses = m.link_poses(q)?;
    let d = Unit::new_normalize(poses[cap.link].rotation.inverse() * n);
    let point = SurfacePoint {
        link: cap.link,
        local: cap.center + d.into_inner() * cap.radius,
        normal: d,
    };
    Ok((point, cap.behind(&d)))
}

/// Sorts solutions into an answer by the normal tolerance.
pub(crate) fn by_normal(sols: Vec<SurfaceSolution>, tol: f64) -> SurfaceAnswer {
    let best = sols
        .iter()
        .map(|s| s.normal_error)
        .fold(f64::INFINITY, f64::min);
    let ok: Vec<SurfaceSolution> = sols
        .iter()
        .filter(|s| s.normal_error <= tol)
        .cloned()
        .collect();
    if ok.is_empty() {
        SurfaceAnswer::NormalNotMet {
            best_angle: best,
            solutions: sols,
        }
    } else {
        SurfaceAnswer::Reached(ok)
    }
}

impl Pamh {
    /// A surface point of a link of finger `i` in the frame of its digit
    /// (2 or 3; a fingertip-link point goes to digit 3's frame).
    fn on_digit(&self, i: usize, sp: &SurfacePoint) -> Result<DigitPoint> {
        let m = &self.model;
        let f = &m.fingers[i];
        let digit_link = |j: usize| f.digits[j - 1];
        let (digit, rel) = if sp.link == f.tip_link {
            let poses = m.link_poses(&m.mid_joints())?;
            (3, poses[digit_link(3)].inverse() * poses[f.tip_link])
        } else if let Some(j) = (2..=3).find(|&j| digit_link(j) == sp.link) {
            (j, nalgebra::Isometry3::identity())
        } else {
            return Err(HandError::BadArgument(format!(
                "link {} is not a moving digit of finger {i}",
                m.links[sp.link].name
            )));
        };
        Ok(DigitPoint::OnDigit {
            digit,
            local: (rel * Point3::from(sp.local)).coords,
            normal: rel.rotation * sp.normal.into_inner(),
        })
    }

    /// Surface IK by the closed form (see the module text). `rest` gives
    /// the other fingers' joints.
    pub fn ik_surface(&self, req: &SurfaceRequest, rest: &[f64]) -> Result<SurfaceAnswer> {
        self.ik_surface_with(req, rest, true)
    }

    /// [`Pamh::ik_surface`]; without `nearest` an unreachable contact is
    /// answered at once ([`Pamh::ik_with`]).
    pub(crate) fn ik_surface_with(
        &self,
        req: &SurfaceRequest,
        rest: &[f64],
        nearest: bool,
    ) -> Result<SurfaceAnswer> {
        let (n, toucher) = prepare(&self.model, req)?;
        match toucher {
            Toucher::Cap(cap) => {
                let point = self.on_digit(
                    req.finger,
                    &SurfacePoint {
                        link: cap.link,
                        local: cap.center,
                        normal: cap.axis.unwrap_or(Vector3::x_axis()),
                    },
                )?;
                let ik = IkRequest {
                    finger: req.finger,
                    point,
                    target: req.contact - n * cap.radius,
                    normal: None,
                    tolerance: req.tolerance,
                };
                let sols = match self.ik_with(&ik, rest, nearest)? {
                    IkAnswer::Reached(s) | IkAnswer::NormalNotMet { solutions: s, .. } => s,
                    IkAnswer::Unreachable {
                        distance,
                        closest,
                        joints,
                    } => {
                        return Ok(SurfaceAnswer::Unreachable {
                            distance,
                            closest: closest + n * cap.radius,
                            joints,
                        })
                    }
                };
                let mut out = Vec::with_capacity(sols.len());
                for s in sols {
                    let (point, behind) = cap_touch(&self.model, &cap, &s.joints, &n)?;
                    out.push(SurfaceSolution {
                        branch: Some(s.branch),
                        point,
                        uv: None,
                        position_error: s.position_error,
                        normal_error: behind,
                        joints: s.joints,
                    });
                }
                Ok(by_normal(out, req.normal_tolerance))
            }
            Toucher::Fixed(sp) => {
                let ik = IkRequest {
                    finger: req.finger,
                    point: self.on_digit(req.finger, &sp)?,
                    target: req.contact,
                    normal: Some((n, req.normal_tolerance)),
                    tolerance: req.tolerance,
                };
                let uv = match req.spot {
                    SurfaceSpot::Pad { u, v, .. } => Some([u, v]),
                    SurfaceSpot::Tip => None,
                };
                let wrap = |s: IkSolution| SurfaceSolution {
                    branch: Some(s.branch),
                    point: sp,
                    uv,
                    position_error: s.position_error,
                    normal_error: s.normal_error,
                    joints: s.joints,
                };
                Ok(match self.ik_with(&ik, rest, nearest)? {
                    IkAnswer::Reached(s) => {
                        SurfaceAnswer::Reached(s.into_iter().map(wrap).collect())
                    }
                    IkAnswer::NormalNotMet {
                        best_angle,
                        solutions,
                    } => SurfaceAnswer::NormalNotMet {
                        best_angle,
                        solutions: solutions.into_iter().map(wrap).collect(),
                    },
                    IkAnswer::Unreachable {
                        distance,
                        closest,
                        joints,
                    } => SurfaceAnswer::Unreachable {
                        distance,
                        closest,
                        joints,
                    },
                })
            }
        }
    }
}

impl HandModel {
    /// Surface IK for any hand by damped least squares from `starts` seeds
    /// ([`HandModel::ik_dls_restarts`]); the tolerances of `req` replace
    /// those of `opt`. One configuration at most.
    pub fn ik_surface_dls(
        &self,
        req: &SurfaceRequest,
        starts: usize,
        opt: &DlsOptions,
    ) -> Result<SurfaceAnswer> {
        let (n, toucher) = prepare(self, req)?;
        let opt = DlsOptions {
            tolerance: req.tolerance,
            normal_tolerance: req.normal_tolerance,
            ..*opt
        };
        let (target, offset) = match &toucher {
            Toucher::Cap(cap) => (
                PointTarget {
                    link: cap.link,
                    local: cap.center,
                    target: req.contact - n * cap.radius,
                    normal: None,
                },
                n * cap.radius,
            ),
            Toucher::Fixed(sp) => (
                PointTarget {
                    link: sp.link,
                    local: sp.local,
                    target: req.contact,
                    normal: Some((sp.normal.into_inner(), n)),
                },
                Vector3::zeros(),
            ),
        };
        let s = self.ik_dls_restarts(&target, starts, &opt)?;
        if s.residual > req.tolerance {
            return Ok(SurfaceAnswer::Unreachable {
                distance: s.residual,
                closest: s.position + offset,
                joints: s.joints,
            });
        }
        let (point, normal_error) = match &toucher {
            Toucher::Cap(cap) => cap_touch(self, cap, &s.joints, &n)?,
            Toucher::Fixed(sp) => {
                let poses = self.link_poses(&s.joints)?;
                (
                    *sp,
                    angle_between(&(poses[sp.link].rotation * sp.normal.into_inner()), &n),
                )
            }
        };
        Ok(by_normal(
            vec![SurfaceSolution {
                joints: s.joints,
                branch: None,
                point,
                uv: match req.spot {
                    SurfaceSpot::Pad { u, v, .. } => Some([u, v]),
                    SurfaceSpot::Tip => None,
                },
                position_error: s.residual,
                normal_error,
            }],
            req.normal_tolerance,
        ))
    }
}
