//! `Hand.ik`: joint angles that put a fingertip or a taxel at a target,
//! or that touch a contact with the finger's surface (the fingertip cap
//! or a pad point). The same requests and answers as `feelgrasp hand ik
//! --json`: the arguments are checked here, the answers built by
//! `feelgrasp::hand::ik_report`, which the CLI calls too.

use feelgrasp::hand::ik_report::{self, PickError, PointIk};
use feelgrasp::hand::{SurfaceRequest, SurfaceSpot};
use nalgebra::Vector3;
use pyo3::prelude::*;
use serde_json::Value;

use crate::args::{floats, vec3};
use crate::errors::bad;
use crate::hand::{hand_error, Hand};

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
    let taxel = match &a.taxel {
        Some(name) => Some(ik_report::taxel_on(m, finger, name).map_err(|e| match e {
            PickError::OnFinger(f) => bad(format!("taxel: {name} is on finger {f}, not {finger}")),
            _ => bad(format!("taxel: no taxel {name}")),
        })?),
        None => None,
    };
    let req = PointIk {
        finger,
        taxel,
        target: a.target.unwrap_or_default(),
        normal: a.normal,
        tolerance: a.tolerance,
        normal_tolerance: a.normal_tolerance,
    };
    ik_report::point_answer(m, h.pamh.as_ref(), &req).map_err(|e| hand_error("ik", e))
}

/// The pad that `pad_name` (or by default the finger's last digit) names.
fn pad_index(h: &Hand, a: &Request) -> PyResult<usize> {
    let finger = a.finger;
    let name = a.pad_name.as_deref();
    ik_report::pad_on(&h.model, finger, name).map_err(|e| match e {
        PickError::NoSuchName => bad(format!("pad_name: no pad {}", name.unwrap_or_default())),
        PickError::NoPads => bad(format!("finger {finger}: has no pads")),
        PickError::OnFinger(f) => bad(format!(
            "pad_name: {} is on finger {f}, not {finger}",
            name.unwrap_or_default()
        )),
    })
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
    let Some((method, answer)) = ik_report::solve_surface(m, h.pamh.as_ref(), &req).map_err(lib)?
    else {
        return Err(bad(
            "pad: \"any\" needs the PAMH's closed form; give a pad point (u, v)",
        ));
    };
    Ok(ik_report::surface_answer(
        m,
        method,
        &answer,
        &req,
        &point_name,
    ))
}
