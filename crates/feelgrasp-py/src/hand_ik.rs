//! `Hand.ik`: joint angles that put a fingertip or a taxel at a target,
//! or that touch a contact with the finger's surface (the fingertip cap
//! or a pad point). The same requests and answers as `feelgrasp hand ik
//! --json` (glue ported from the CLI, whose code is not in the library).

use feelgrasp::hand::ik_pamh::DigitPoint;
use feelgrasp::hand::{
    DlsOptions, IkAnswer, IkRequest, IkSolution, PointTarget, SurfaceAnswer, SurfaceRequest,
    SurfaceSolution, SurfaceSpot,
};
use nalgebra::Vector3;
use pyo3::prelude::*;
use serde_json::{json, Value};

use crate::args::{floats, vec3};
use crate::errors::bad;
use crate::hand::{hand_error, v3, Hand};

/// Where a pad touches: a point `(u, v)` of its face, or anywhere on it.
pub enum PadPoint {
    Uv(f64, f64),
    Any,
}

/// What `ik` was asked, checked.
pub struct Request {
    finger: usize,
    target: Option<Vector3<f64>>,
    normal: Option<Vector3<f64>>,
    contact: Option<Vector3<f64>>,
    pad: Option<PadPoint>,
    pad_name: Option<String>,
    tolerance: f64,
    normal_tolerance: f64,
    taxel: Option<String>,
}

fn opt_vec3(v: Option<&Bound<'_, PyAny>>, arg: &str) -> PyResult<Option<Vector3<f64>>> {
    match v {
        Some(v) if !v.is_none() => Ok(Some(Vector3::from(vec3(v, arg)?))),
        _ => Ok(None),
    }
}

impl Request {
    /// Reads and checks the arguments of `Hand.ik` as the CLI checks its flags.
    #[allow(clippy::too_many_arguments)]
    pub fn read(
        finger: usize,
        target: Option<&Bound<'_, PyAny>>,
        normal: Option<&Bound<'_, PyAny>>,
        contact: Option<&Bound<'_, PyAny>>,
        pad: Option<&Bound<'_, PyAny>>,
        pad_name: Option<String>,
        tolerance: f64,
        normal_tolerance: f64,
        taxel: Option<String>,
    ) -> PyResult<Request> {
        let target = opt_vec3(target, "target")?;
        let normal = opt_vec3(normal, "normal")?;
        let contact = opt_vec3(contact, "contact")?;
        let pad = match pad {
            Some(p) if p.is_none() => None,
            Some(p) if p.extract::<String>().is_ok_and(|s| s == "any") => Some(PadPoint::Any),
            Some(p) => {
                let uv = floats(p, "pad", &[Some(2)])?.data;
                if uv.iter().any(|x| x.abs() > 1.0) {
                    return Err(bad("pad: needs (u, v), each in [-1, 1], or \"any\""));
                }
                Some(PadPoint::Uv(uv[0], uv[1]))
            }
            None => None,
        };
        if contact.is_some() && (target.is_some() || taxel.is_some()) {
            return Err(bad("contact: excludes target and taxel"));
        }
        if contact.is_some() && normal.is_none() {
            return Err(bad("contact: needs normal (the inward contact normal)"));
        }
        if contact.is_none() && target.is_none() {
            return Err(bad("target: give a target (or a contact with its normal)"));
        }
        if pad.is_some() && contact.is_none() {
            return Err(bad("pad: applies with contact only"));
        }
        if pad_name.is_some() && pad.is_none() {
            return Err(bad("pad_name: applies with pad only"));
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(bad(format!(
                "tolerance is {tolerance}: must be a positive length (m)"
            )));
        }
        if !(normal_tolerance.is_finite() && normal_tolerance >= 0.0) {
            return Err(bad(format!(
                "normal_tolerance is {normal_tolerance}: must be a non-negative angle (rad)"
            )));
        }
        Ok(Request {
            finger,
            target,
            normal,
            contact,
            pad,
            pad_name,
            tolerance,
            normal_tolerance,
            taxel,
        })
    }
}

/// The answer to `a`, as `hand ik --json` gives it.
pub fn ik(h: &Hand, a: &Request) -> PyResult<Value> {
    let m = &h.model;
    if a.finger >= m.fingers.len() {
        return Err(bad(format!(
            "finger {}: the hand has {} fingers",
            a.finger,
            m.fingers.len()
        )));
    }
    if let Some(contact) = a.contact {
        return surface_ik(h, a, contact);
    }
    let finger = a.finger;
    let target = a.target.unwrap_or_default();
    let (tol, ntol) = (a.tolerance, a.normal_tolerance);
    let lib = |e| hand_error("ik", e);
    let mut rest = vec![0.0f64; m.dof()];
    m.clamp(&mut rest);
    let taxel = match &a.taxel {
        Some(name) => {
            let t = m
                .taxels
                .iter()
                .find(|t| &t.name == name)
                .ok_or_else(|| bad(format!("taxel: no taxel {name}")))?;
            if t.finger != finger {
                return Err(bad(format!(
                    "taxel: {name} is on finger {}, not {finger}",
                    t.finger
                )));
            }
            Some(t.clone())
        }
        None => None,
    };
    let point_name = taxel
        .as_ref()
        .map(|t| t.name.clone())
        .unwrap_or_else(|| "tip".into());
    let mut value = if let Some(p) = &h.pamh {
        let point = match &taxel {
            None => DigitPoint::Tip,
            Some(t) => {
                // The taxel in its digit's link frame (the fingertip array sits on `f{i}_tip`).
                let digit_link = m.fingers[finger].digits[t.digit.clamp(1, 3) - 1];
                let poses = m.link_poses(&rest).map_err(lib)?;
                let rel = poses[digit_link].inverse() * poses[t.link];
                DigitPoint::OnDigit {
                    digit: t.digit,
                    local: (rel * nalgebra::Point3::from(t.position)).coords,
                    normal: rel.rotation * t.normal.into_inner(),
                }
            }
        };
        let req = IkRequest {
            finger,
            point,
            target,
            normal: a.normal.map(|n| (n, ntol)),
            tolerance: tol,
        };
        let sol = |s: &IkSolution| {
            json!({"joints": s.joints, "psi_branch": s.branch.psi_branch, "elbow": s.branch.elbow,
                   "position_error": s.position_error, "normal_error": s.normal_error})
        };
        match p.ik(&req, &rest).map_err(lib)? {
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
        let f = &m.fingers[finger];
        let (link, local, own) = match &taxel {
            Some(t) => (t.link, t.position, t.normal.into_inner()),
            None => (f.tip_link, f.tip_point, f.tip_normal.into_inner()),
        };
        let t = PointTarget {
            link,
            local,
            target,
            normal: a.normal.map(|n| (own, n)),
        };
        let opts = DlsOptions {
            tolerance: tol,
            normal_tolerance: ntol,
            ..DlsOptions::default()
        };
        let s = m.ik_dls_restarts(&t, 16, &opts).map_err(lib)?;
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
    value["point"] = json!(point_name);
    value["tolerance"] = json!(tol);
    if a.normal.is_some() {
        value["normal_tolerance"] = json!(ntol);
    }
    Ok(value)
}

/// The pad that `pad_name` (or by default the finger's last digit) names.
fn pad_index(h: &Hand, a: &Request) -> PyResult<usize> {
    let m = &h.model;
    let finger = a.finger;
    let pad = match &a.pad_name {
        Some(name) => m
            .pads
            .iter()
            .position(|p| &p.name == name)
            .ok_or_else(|| bad(format!("pad_name: no pad {name}")))?,
        None => {
            let last = m.fingers[finger].digits.last().copied();
            m.pads
                .iter()
                .position(|p| p.finger == finger && Some(p.link) == last)
                .or_else(|| m.pads.iter().position(|p| p.finger == finger))
                .ok_or_else(|| bad(format!("finger {finger}: has no pads")))?
        }
    };
    if m.pads[pad].finger != finger {
        return Err(bad(format!(
            "pad_name: {} is on finger {}, not {finger}",
            m.pads[pad].name, m.pads[pad].finger
        )));
    }
    Ok(pad)
}

/// Touches `contact` (inward normal `a.normal`) with the finger's surface.
fn surface_ik(h: &Hand, a: &Request, contact: Vector3<f64>) -> PyResult<Value> {
    let m = &h.model;
    let finger = a.finger;
    let normal = a.normal.unwrap_or_default();
    if normal.norm() <= 1e-12 {
        return Err(bad("normal: must be a non-zero vector"));
    }
    let lib = |e| hand_error("ik", e);
    let (spot, point_name) = match &a.pad {
        None => (SurfaceSpot::Tip, "tip".to_string()),
        Some(p) => {
            // `any`: anywhere on the face (u, v found with the joints).
            let (u, v) = match p {
                PadPoint::Uv(u, v) => (*u, *v),
                PadPoint::Any => (f64::NAN, f64::NAN),
            };
            let pad = pad_index(h, a)?;
            (SurfaceSpot::Pad { pad, u, v }, m.pads[pad].name.clone())
        }
    };
    let req = SurfaceRequest {
        finger,
        spot,
        contact,
        normal,
        tolerance: a.tolerance,
        normal_tolerance: a.normal_tolerance,
    };
    let mut rest = vec![0.0f64; m.dof()];
    m.clamp(&mut rest);
    let anywhere = matches!(a.pad, Some(PadPoint::Any));
    let (method, answer) = match (&h.pamh, spot) {
        (Some(p), SurfaceSpot::Pad { pad, .. }) if anywhere => {
            ("analytic", p.ik_pad_face(&req, pad, &rest).map_err(lib)?)
        }
        (None, _) if anywhere => {
            return Err(bad(
                "pad: \"any\" needs the PAMH's closed form; give a pad point (u, v)",
            ))
        }
        (Some(p), _) => ("analytic", p.ik_surface(&req, &rest).map_err(lib)?),
        (None, _) => (
            "dls",
            m.ik_surface_dls(&req, 16, &DlsOptions::default())
                .map_err(lib)?,
        ),
    };
    let sol = |s: &SurfaceSolution| {
        let mut v = json!({"joints": s.joints, "position_error": s.position_error,
                           "normal_error": s.normal_error,
                           "surface_point": {"link": m.links[s.point.link].name,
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
    let mut value = match &answer {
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
    value["finger"] = json!(finger);
    value["point"] = json!(point_name);
    value["contact"] = v3(&contact);
    value["normal"] = v3(&normal.normalize());
    value["tolerance"] = json!(a.tolerance);
    value["normal_tolerance"] = json!(a.normal_tolerance);
    Ok(value)
}
