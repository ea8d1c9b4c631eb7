//! A hand described as JSON: what `feelgrasp hand info --json` and `hand
//! fk --json` print, the JSON service's `hand_fk` replies, and the Python
//! package's `Hand.info`, `Hand.fk` and `Hand.joints` return.
//!
//! ```
//! use feelgrasp::hand::{report, Pamh};
//! let m = Pamh::builtin().model;
//! let joints = report::joints_json(&m);
//! assert_eq!(joints.as_array().unwrap().len(), m.dof());
//! assert_eq!(report::taxels_json(&m, None)[0]["name"], m.taxels[0].name);
//! ```

use nalgebra::{Isometry3, Vector3};
use serde_json::{json, Value};

use super::{HandModel, TaxelPose, Workspace};

/// A vector as a JSON array `[x, y, z]`.
pub fn v3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

/// The independent joints in model order: `{"name", "lower", "upper"}`.
pub fn joints_json(m: &HandModel) -> Value {
    Value::Array(
        m.free_joints()
            .map(|j| json!({"name": j.name, "lower": j.lower, "upper": j.upper}))
            .collect(),
    )
}

/// Every taxel: name, finger, digit, row, column, position and normal. With
/// `poses` (from [`HandModel::taxels_from_links`]) in the palm frame;
/// without, in its link's frame, with the link's name and the taxel's size.
pub fn taxels_json(m: &HandModel, poses: Option<&[TaxelPose]>) -> Value {
    Value::Array(
        m.taxels
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let (p, n) = match poses {
                    Some(ps) => (ps[k].position, ps[k].normal),
                    None => (t.position, t.normal.into_inner()),
                };
                let mut o = json!({"name": t.name, "finger": t.finger, "digit": t.digit, "row": t.row,
                                   "col": t.col, "position": v3(&p), "normal": v3(&n)});
                if poses.is_none() {
                    o["link"] = json!(m.links[t.link].name);
                    o["size"] = json!(t.size);
                }
                o
            })
            .collect(),
    )
}

/// The hand's description: name, joints, fingers (with their workspace
/// volumes), taxels, pads, the meshes not loaded (`unresolved`) and the
/// workspace volumes of `ws`, computed at `resolution` (m).
pub fn info_json(m: &HandModel, ws: &Workspace, resolution: f64, unresolved: &[String]) -> Value {
    let fingers: Vec<Value> = m
        .fingers
        .iter()
        .enumerate()
        .map(|(i, f)| {
            json!({"name": f.name, "digits": f.digits.iter().map(|&d| m.links[d].name.clone()).collect::<Vec<_>>(),
                   "tip_link": m.links[f.tip_link].name, "workspace_volume": ws.fingers[i].volume(),
                   "digit_volumes": ws.digits[i].iter().map(|s| s.volume()).collect::<Vec<_>>()})
        })
        .collect();
    json!({
        "name": m.name,
        "dof": m.dof(),
        "joints": joints_json(m),
        "fingers": fingers,
        "taxels": taxels_json(m, None),
        "unresolved_meshes": unresolved,
        "pads": m.pads.iter().map(|p| json!({"name": p.name, "finger": p.finger, "digit": p.digit,
            "link": m.links[p.link].name, "center": v3(&p.center), "normal": v3(&p.normal),
            "along": v3(&p.along), "half_size": p.half_size})).collect::<Vec<_>>(),
        "workspace": {"resolution": resolution, "whole_volume": ws.whole.volume(),
                      "collision_space_volume": ws.collision.volume(), "palm_volume": ws.palm.volume()},
    })
}

/// Forward kinematics: every link frame (`poses`, from
/// [`HandModel::link_poses`]; quaternions `[x, y, z, w]`) and every taxel
/// (`taxels`) in the palm frame.
pub fn fk_json(m: &HandModel, poses: &[Isometry3<f64>], taxels: &[TaxelPose]) -> Value {
    let links: Vec<Value> = m
        .links
        .iter()
        .zip(poses)
        .map(|(l, p)| {
            let r = p.rotation.into_inner().coords;
            json!({"name": l.name, "position": v3(&p.translation.vector),
                   "quaternion": [r.x, r.y, r.z, r.w]})
        })
        .collect();
    json!({"links": links, "taxels": taxels_json(m, Some(taxels))})
}
