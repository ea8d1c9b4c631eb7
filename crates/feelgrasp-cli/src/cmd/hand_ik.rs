//! `feelgrasp hand ik`: joint angles that put a fingertip or a taxel at a
//! target. Every answer carries joints: the solutions when the target is
//! reached within the tolerance, otherwise the closest joints found with
//! their distance to the target. With `--contact` the finger's surface
//! touches the object instead ([`surface_ik`]).

use std::fmt::Write as _;

use feelgrasp::hand::ik_report::{self, PickError, PointIk};
use feelgrasp::hand::{SurfaceRequest, SurfaceSpot};
use serde_json::{json, Value};

use crate::exit::bad_input;

use super::hand_input::{lib, load, parse_length, parse_vec3, print, HandChoice};

/// What `hand ik` was asked.
pub(super) struct IkArgs<'a> {
    pub(super) finger: usize,
    pub(super) target: &'a str,
    pub(super) normal: Option<&'a str>,
    /// A contact to touch with the finger's surface (with `normal`).
    pub(super) contact: Option<&'a str>,
    /// A pad point u,v (with `contact`).
    pub(super) pad: Option<&'a str>,
    /// The pad of `pad`.
    pub(super) pad_name: Option<&'a str>,
    /// Position tolerance, a length such as `1e-6` or `0.001mm`.
    pub(super) tolerance: &'a str,
    /// Normal tolerance (rad).
    pub(super) normal_tolerance: f64,
    pub(super) taxel: Option<&'a str>,
}

pub(super) fn ik(c: &HandChoice, a: &IkArgs) -> anyhow::Result<()> {
    if a.contact.is_some() {
        return surface_ik(c, a);
    }
    let h = load(c)?;
    let m = &h.model;
    let finger = a.finger;
    let target = parse_vec3(a.target, "--target")?;
    let normal = a.normal.map(|n| parse_vec3(n, "--normal")).transpose()?;
    let tol = parse_length(a.tolerance)
        .map_err(|e| bad_input(format!("--tolerance (position, m): {e}")))?;
    let ntol = a.normal_tolerance;
    if !(ntol.is_finite() && ntol >= 0.0) {
        return Err(bad_input(
            "--normal-tolerance must be a non-negative angle (rad)",
        ));
    }
    if finger >= m.fingers.len() {
        return Err(bad_input(format!(
            "--finger {finger}: the hand has {} fingers",
            m.fingers.len()
        )));
    }
    let taxel = match a.taxel {
        Some(name) => Some(ik_report::taxel_on(m, finger, name).map_err(|e| match e {
            PickError::OnFinger(f) => {
                bad_input(format!("taxel {name} is on finger {f}, not {finger}"))
            }
            _ => bad_input(format!("no taxel {name}")),
        })?),
        None => None,
    };
    let req = PointIk {
        finger,
        taxel,
        target,
        normal,
        tolerance: tol,
        normal_tolerance: ntol,
    };
    let value = ik_report::point_answer(m, h.pamh.as_ref(), &req).map_err(lib)?;
    print(c.json, &value, table(&value))
}

/// A joint vector as `hand fk --joints` takes it.
fn joints_list(v: &Value) -> String {
    v.as_array()
        .into_iter()
        .flatten()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// The human-readable answer: every solution, or the closest joints found.
fn table(v: &Value) -> String {
    let mut t = String::new();
    let head = format!(
        "finger {} {} ({}):",
        v["finger"],
        v["point"].as_str().unwrap_or(""),
        v["method"].as_str().unwrap_or("")
    );
    let solutions = v["solutions"].as_array().cloned().unwrap_or_default();
    if v["reached"] == json!(true) {
        let _ = writeln!(
            t,
            "{head} reached within {} m, {} solution{}",
            v["tolerance"],
            solutions.len(),
            if solutions.len() == 1 { "" } else { "s" }
        );
    } else {
        match v["reason"].as_str().unwrap_or("") {
            "normal" => {
                let _ = writeln!(
                    t,
                    "{head} not reached: position reached, best normal error {} rad exceeds {} rad",
                    v["best_normal_error"], v["normal_tolerance"]
                );
            }
            "no pad point" => {
                let _ = writeln!(
                    t,
                    "{head} not reached: no point of the pad's face touches the contact within the limits"
                );
            }
            reason => {
                let _ = writeln!(
                    t,
                    "{head} not reached ({reason}): distance {} m (tolerance {} m)",
                    v["distance"], v["tolerance"]
                );
                if let Some(p) = v["closest"].as_array() {
                    let _ = writeln!(
                        t,
                        "  closest point {}",
                        p.iter()
                            .map(|x| x.to_string())
                            .collect::<Vec<_>>()
                            .join(" ")
                    );
                }
                let _ = writeln!(t, "  joints {}", joints_list(&v["joints"]));
            }
        }
    }
    for (k, s) in solutions.iter().enumerate() {
        let mut line = format!(
            "  solution {}: joints {}  position error {:.3e} m",
            k + 1,
            joints_list(&s["joints"]),
            s["position_error"].as_f64().unwrap_or(f64::NAN)
        );
        if v.get("normal_tolerance").is_some() {
            let _ = write!(
                line,
                "  normal error {:.3e} rad",
                s["normal_error"].as_f64().unwrap_or(f64::NAN)
            );
        }
        if let (Some(p), Some(e)) = (s.get("psi_branch"), s.get("elbow")) {
            let _ = write!(line, "  psi branch {p}, elbow {e}");
        }
        if let Some(uv) = s.get("uv") {
            let _ = write!(line, "  pad point {}", joints_list(uv));
        }
        if let Some(sp) = s.get("surface_point") {
            let _ = write!(
                line,
                "\n    touching point {} {} (link frame), outward normal {}",
                sp["link"].as_str().unwrap_or(""),
                joints_list(&sp["local"]),
                joints_list(&sp["normal"])
            );
        }
        let _ = writeln!(t, "{line}");
    }
    t
}

/// `hand ik --contact P --normal N [--pad u,v [--pad-name NAME]]`: joints
/// that touch the contact P (inward normal N) with the finger's surface,
/// the fingertip cap or a pad point.
fn surface_ik(c: &HandChoice, a: &IkArgs) -> anyhow::Result<()> {
    let h = load(c)?;
    let m = &h.model;
    let finger = a.finger;
    if finger >= m.fingers.len() {
        return Err(bad_input(format!(
            "--finger {finger}: the hand has {} fingers",
            m.fingers.len()
        )));
    }
    let contact = parse_vec3(a.contact.unwrap_or_default(), "--contact")?;
    let normal = parse_vec3(a.normal.unwrap_or_default(), "--normal")?;
    if !(normal.iter().all(|v| v.is_finite()) && normal.norm() > 1e-12) {
        return Err(bad_input("--normal must be a non-zero vector"));
    }
    let tol = parse_length(a.tolerance)
        .map_err(|e| bad_input(format!("--tolerance (position, m): {e}")))?;
    let ntol = a.normal_tolerance;
    if !(ntol.is_finite() && ntol >= 0.0) {
        return Err(bad_input(
            "--normal-tolerance must be a non-negative angle (rad)",
        ));
    }
    let (spot, point_name) = match a.pad {
        None => (SurfaceSpot::Tip, "tip".to_string()),
        Some(uv) => {
            // `any`: anywhere on the face (u, v found with the joints).
            let uv = if uv == "any" {
                vec![f64::NAN, f64::NAN]
            } else {
                let uv = super::hand_input::parse_list(uv, "--pad")?;
                if uv.len() != 2 || uv.iter().any(|x| !(x.is_finite() && x.abs() <= 1.0)) {
                    return Err(bad_input("--pad needs u,v, each in [-1, 1], or any"));
                }
                uv
            };
            let pad = ik_report::pad_on(m, finger, a.pad_name).map_err(|e| match e {
                PickError::NoSuchName => bad_input(format!(
                    "--pad-name: no pad {}",
                    a.pad_name.unwrap_or_default()
                )),
                PickError::NoPads => bad_input(format!("finger {finger} has no pads")),
                PickError::OnFinger(f) => bad_input(format!(
                    "--pad-name {}: the pad is on finger {f}, not {finger}",
                    a.pad_name.unwrap_or_default()
                )),
            })?;
            (
                SurfaceSpot::Pad {
                    pad,
                    u: uv[0],
                    v: uv[1],
                },
                m.pads[pad].name.clone(),
            )
        }
    };
    let req = SurfaceRequest {
        finger,
        spot,
        contact,
        normal,
        tolerance: tol,
        normal_tolerance: ntol,
    };
    let Some((method, answer)) = ik_report::solve_surface(m, h.pamh.as_ref(), &req).map_err(lib)?
    else {
        return Err(bad_input(
            "--pad any needs the PAMH's closed form; give a pad point u,v",
        ));
    };
    let value = ik_report::surface_answer(m, method, &answer, &req, &point_name);
    print(c.json, &value, table(&value))
}
