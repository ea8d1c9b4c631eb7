//! Inverse kinematics answers as JSON: what `feelgrasp hand ik --json`
//! prints and the Python package's `Hand.ik` returns. Both front ends check
//! their own arguments (with their own error messages) and call these to
//! pick the taxel or pad, solve, and build the reply.
//!
//! A point request ([`point_answer`]) puts a fingertip or a taxel at a
//! target; a surface request ([`solve_surface`], then [`surface_answer`])
//! touches a contact with the fingertip cap or a pad point. The PAMH is
//! solved in closed form (`"method": "analytic"`), any other hand with
//! damped least squares (`"dls"`).

use nalgebra::{Point3, Vector3};
use serde_json::{json, Value};

use super::report::v3;
use super::{
    DigitPoint, DlsOptions, HandModel, IkAnswer, IkRequest, IkSolution, Pamh, PointTarget, Result,
    SurfaceAnswer, SurfaceRequest, SurfaceSolution, SurfaceSpot, Taxel,
};

/// Restarts of the damped least squares solver for a non-PAMH hand.
const DLS_RESTARTS: usize = 16;

/// Why a taxel or pad named for a finger cannot be used; each front end
/// words it.
#[derive(Debug, Clone, PartialEq)]
pub enum PickError {
    /// No taxel or pad has that name.
    NoSuchName,
    /// The finger has no pads at all.
    NoPads,
    /// The taxel or pad is on this other finger.
    OnFinger(usize),
}

/// The taxel `name`, which must be on `finger`.
pub fn taxel_on<'m>(
    model: &'m HandModel,
    finger: usize,
    name: &str,
) -> std::result::Result<&'m Taxel, PickError> {
    let t = model
        .taxels
        .iter()
        .find(|t| t.name == name)
        .ok_or(PickError::NoSuchName)?;
    if t.finger != finger {
        return Err(PickError::OnFinger(t.finger));
    }
    Ok(t)
}

/// The index of the pad `name` on `finger`, or without a name the pad of
/// the finger's last digit (else its first pad).
pub fn pad_on(
    model: &HandModel,
    finger: usize,
    name: Option<&str>,
) -> std::result::Result<usize, PickError> {
    let pad = match name {
        Some(name) => model
            .pads
            .iter()
            .position(|p| p.name == name)
            .ok_or(PickError::NoSuchName)?,
        None => {
            let last = model.fingers[finger].digits.last().copied();
            model
                .pads
                .iter()
                .position(|p| p.finger == finger && Some(p.link) == last)
                .or_else(|| model.pads.iter().position(|p| p.finger == finger))
                .ok_or(PickError::NoPads)?
        }
    };
    if model.pads[pad].finger != finger {
        return Err(PickError::OnFinger(model.pads[pad].finger));
    }
    Ok(pad)
}

/// A point request: put `finger`'s tip, or one of its taxels, at `target`.
pub struct PointIk<'a> {
    pub finger: usize,
    /// The taxel to place; `None`: the fingertip.
    pub taxel: Option<&'a Taxel>,
    pub target: Vector3<f64>,
    /// The wanted outward normal of the point, if any.
    pub normal: Option<Vector3<f64>>,
    /// Position tolerance (m).
    pub tolerance: f64,
    /// Normal tolerance (rad), with `normal` only.
    pub normal_tolerance: f64,
}

/// The hand's rest joints: all zero, clamped to the joint limits.
fn rest(model: &HandModel) -> Vec<f64> {
    let mut rest = vec![0.0f64; model.dof()];
    model.clamp(&mut rest);
    rest
}

/// Solves a point request and returns the answer as JSON: `method`,
/// `finger`, `reached`, the `solutions` (or `reason`, `distance`, the
/// `closest` point and its `joints`), `point` (the taxel's name or `tip`),
/// `tolerance` and, with a normal, `normal_tolerance`.
pub fn point_answer(model: &HandModel, pamh: Option<&Pamh>, a: &PointIk) -> Result<Value> {
    let finger = a.finger;
    let (tol, ntol) = (a.tolerance, a.normal_tolerance);
    let rest = rest(model);
    let mut value = if let Some(p) = pamh {
        let point = match a.taxel {
            None => DigitPoint::Tip,
            Some(t) => {
                // The taxel in its digit's link frame (the fingertip array sits on `f{i}_tip`).
                let digit_link = model.fingers[finger].digits[t.digit.clamp(1, 3) - 1];
                let poses = model.link_poses(&rest)?;
                let rel = poses[digit_link].inverse() * poses[t.link];
                DigitPoint::OnDigit {
                    digit: t.digit,
                    local: (rel * Point3::from(t.position)).coords,
                    normal: rel.rotation * t.normal.into_inner(),
                }
            }
        };
        let req = IkRequest {
            finger,
            point,
            target: a.target,
            normal: a.normal.map(|n| (n, ntol)),
            tolerance: tol,
        };
        let sol = |s: &IkSolution| {
            json!({"joints": s.joints, "psi_branch": s.branch.psi_branch, "elbow": s.branch.elbow,
                   "position_error": s.position_error, "normal_error": s.normal_error})
        };
        match p.ik(&req, &rest)? {
            IkAnswer::Reached(s) => json!({"method": "analytic", "finger": finger, "reached": true,
                                           "solutions": s.iter().map(sol).collect::<Vec<_>>()}),
            IkAnswer::NormalNotMet {
                best_angle,
                solutions,
            } => json!({"method": "analytic", "finger": finger,
                "reached": false, "reason": "normal", "best_normal_error": best_angle,
                "solutions": solutions.iter().map(sol).collect::<Vec<_>>()}),
            IkAnswer::Unreachable {
                distance,
                closest,
                joints,
            } => json!({"method": "analytic", "finger": finger, "reached": false,
                "reason": "unreachable", "distance": distance, "closest": v3(&closest), "joints": joints}),
        }
    } else {
        let f = &model.fingers[finger];
        let (link, local, own) = match a.taxel {
            Some(t) => (t.link, t.position, t.normal.into_inner()),
            None => (f.tip_link, f.tip_point, f.tip_normal.into_inner()),
        };
        let t = PointTarget {
            link,
            local,
            target: a.target,
            normal: a.normal.map(|n| (own, n)),
        };
        let opts = DlsOptions {
            tolerance: tol,
            normal_tolerance: ntol,
            ..DlsOptions::default()
        };
        let s = model.ik_dls_restarts(&t, DLS_RESTARTS, &opts)?;
        if s.converged {
            json!({"method": "dls", "finger": finger, "reached": true,
                   "solutions": [{"joints": s.joints, "position_error": s.residual,
                                  "normal_error": s.normal_error, "iterations": s.iterations}]})
        } else {
            json!({"method": "dls", "finger": finger, "reached": false, "reason": "not converged",
                   "distance": s.residual, "closest": v3(&s.position), "joints": s.joints,
                   "normal_error": s.normal_error, "iterations": s.iterations})
        }
    };
    let point_name = a.taxel.map_or("tip", |t| t.name.as_str());
    value["point"] = json!(point_name);
    value["tolerance"] = json!(tol);
    if a.normal.is_some() {
        value["normal_tolerance"] = json!(ntol);
    }
    Ok(value)
}

/// Solves a surface request: the method (`"analytic"` for the PAMH,
/// `"dls"` otherwise) and its answer. A pad spot whose `u` is NaN means
/// anywhere on the pad's face, which needs the PAMH's closed form: `None`
/// for any other hand.
pub fn solve_surface(
    model: &HandModel,
    pamh: Option<&Pamh>,
    req: &SurfaceRequest,
) -> Result<Option<(&'static str, SurfaceAnswer)>> {
    let rest = rest(model);
    let anywhere = matches!(req.spot, SurfaceSpot::Pad { u, .. } if u.is_nan());
    Ok(Some(match (pamh, req.spot) {
        (Some(p), SurfaceSpot::Pad { pad, .. }) if anywhere => {
            ("analytic", p.ik_pad_face(req, pad, &rest)?)
        }
        (None, _) if anywhere => return Ok(None),
        (Some(p), _) => ("analytic", p.ik_surface(req, &rest)?),
        (None, _) => (
            "dls",
            model.ik_surface_dls(req, DLS_RESTARTS, &DlsOptions::default())?,
        ),
    }))
}

/// A surface answer as JSON: `reached`, the `solutions` (each with the
/// touching `surface_point`, and the pad point `uv` or the PAMH branch
/// where known) or the `reason`, then the request: `method`, `finger`,
/// `point` (`point_name`: `tip` or the pad's name), `contact`, the unit
/// `normal`, `tolerance` and `normal_tolerance`.
pub fn surface_answer(
    model: &HandModel,
    method: &str,
    answer: &SurfaceAnswer,
    req: &SurfaceRequest,
    point_name: &str,
) -> Value {
    let sol = |s: &SurfaceSolution| {
        let mut v = json!({"joints": s.joints, "position_error": s.position_error,
                           "normal_error": s.normal_error,
                           "surface_point": {"link": model.links[s.point.link].name,
                                             "local": v3(&s.point.local),
                                             "normal": v3(&s.point.normal)}});
        if let Some(uv) = s.uv {
            v["uv"] = json!(uv);
        }
        if let Some(b) = &s.branch {
            v["psi_branch"] = json!(b.psi_branch);
            v["elbow"] = json!(b.elbow);
        }
        v
    };
    let mut value = match answer {
        SurfaceAnswer::Reached(s) => json!({"reached": true,
            "solutions": s.iter().map(sol).collect::<Vec<_>>()}),
        SurfaceAnswer::NormalNotMet {
            best_angle,
            solutions,
        } => json!({"reached": false, "reason": "normal", "best_normal_error": best_angle,
            "solutions": solutions.iter().map(sol).collect::<Vec<_>>()}),
        SurfaceAnswer::NoPadPoint => json!({"reached": false, "reason": "no pad point"}),
        SurfaceAnswer::Unreachable {
            distance,
            closest,
            joints,
        } => json!({"reached": false, "reason": "unreachable", "distance": distance,
            "closest": v3(closest), "joints": joints}),
    };
    value["method"] = json!(method);
    value["finger"] = json!(req.finger);
    value["point"] = json!(point_name);
    value["contact"] = v3(&req.contact);
    value["normal"] = v3(&req.normal.normalize());
    value["tolerance"] = json!(req.tolerance);
    value["normal_tolerance"] = json!(req.normal_tolerance);
    value
}
