//! `feel_update`: taxel readings from a real hand, and the contacts they
//! imply. The taxels are carried into the palm frame by the hand's
//! kinematics at the given joints (eq. 15, as `hand fk` places them), and
//! each reading is inverted through the skin model of `feel::taxels`: a
//! pressure `p` at or over the threshold means the object reaches
//! `d = p / k` into the skin (`k` its stiffness, the taxel taken as wholly
//! covered), so the surface is at `c - n d` (palm frame) with inward normal
//! `n`, the taxel's outward normal; the palm pose carries both into the
//! object frame. Each finger's contact is the force-weighted mean of its
//! lit taxels' (`feel::equilibrium::finger_contacts`).

use std::collections::HashSet;

use feelgrasp::feel::equilibrium::finger_contacts;
use feelgrasp::feel::{SkinModel, TaxelReading};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use serde_json::{json, Value};

use super::ops::{hand, joint_vector, to_json};
use super::protocol::Failure;
use super::service::Service;
use crate::cmd::hand_input::lib;

/// The request: the hand, its joints, the palm's pose in the object frame
/// and the readings (Pa) by taxel name; the skin's stiffness (Pa/m) and
/// threshold (Pa) default to the simulated skin's.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeelUpdateRequest {
    hand: Option<String>,
    side: Option<String>,
    params: Option<String>,
    joints: Value,
    palm_pose: Pose,
    readings: Vec<Reading>,
    stiffness: Option<f64>,
    threshold: Option<f64>,
}

/// A pose as the plans write it: `quaternion` is `[w, x, y, z]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Pose {
    position: [f64; 3],
    quaternion: [f64; 4],
}

/// One taxel's reading.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Reading {
    name: String,
    pressure: f64,
}

impl Pose {
    /// The pose, its quaternion normalised; the error names the field.
    fn isometry(&self) -> Result<Isometry3<f64>, Failure> {
        if !self.position.iter().all(|x| x.is_finite()) {
            return Err(Failure::bad(
                "palm_pose.position",
                "expected three finite numbers",
            ));
        }
        let [w, x, y, z] = self.quaternion;
        let q = Quaternion::new(w, x, y, z);
        let norm = q.norm();
        if !(norm.is_finite() && norm > 1e-9) {
            return Err(Failure::bad(
                "palm_pose.quaternion",
                "expected four finite numbers [w, x, y, z], not all zero",
            ));
        }
        Ok(Isometry3::from_parts(
            Translation3::from(Vector3::from(self.position)),
            UnitQuaternion::from_quaternion(q),
        ))
    }
}

/// A number that must be finite and at least `least` (above it if `strict`).
fn bounded(v: f64, least: f64, strict: bool, field: &str) -> Result<f64, Failure> {
    let ok = v.is_finite() && if strict { v > least } else { v >= least };
    if ok {
        Ok(v)
    } else {
        let bound = if strict { ">" } else { ">=" };
        Err(Failure::bad(
            field,
            format!("expected a finite number {bound} {least}, got {v}"),
        ))
    }
}

pub fn feel_update(service: &Service, r: FeelUpdateRequest) -> Result<String, Failure> {
    let h = hand(
        service,
        r.hand.as_deref(),
        r.side.as_deref(),
        r.params.as_deref(),
    )?;
    let m = &h.model;
    let skin = SkinModel::default();
    let k = bounded(
        r.stiffness.unwrap_or(skin.stiffness),
        0.0,
        true,
        "stiffness",
    )?;
    let threshold = bounded(
        r.threshold.unwrap_or(skin.threshold),
        0.0,
        false,
        "threshold",
    )?;
    let palm = r.palm_pose.isometry()?;
    let q = joint_vector(m, Some(&r.joints))?;
    let links = m
        .link_poses(&q)
        .map_err(|e| Failure::from_cli(&lib(e), "joints"))?;
    let mut seen = HashSet::new();
    let mut readings = Vec::with_capacity(r.readings.len());
    for (i, reading) in r.readings.iter().enumerate() {
        let field = |what: &str| format!("readings[{i}].{what}");
        let t = m
            .taxels
            .iter()
            .find(|t| t.name == reading.name)
            .ok_or_else(|| {
                Failure::bad(
                    field("name"),
                    format!("no taxel {:?} on hand {}", reading.name, m.name),
                )
            })?;
        if !seen.insert(reading.name.as_str()) {
            return Err(Failure::bad(
                field("name"),
                format!("taxel {:?} is read twice", reading.name),
            ));
        }
        let read = bounded(reading.pressure, 0.0, false, &field("pressure"))?;
        let link = links[t.link];
        let centre = link * Point3::from(t.position);
        let normal = link.rotation * t.normal.into_inner();
        let pressure = if read >= threshold && read > 0.0 {
            read
        } else {
            0.0
        };
        let (mut point, mut point_object, mut normal_object) = (None, None, None);
        if pressure > 0.0 {
            let p = centre - normal * (pressure / k);
            let (po, no) = (palm * p, palm.rotation * normal);
            point = Some([p.x, p.y, p.z]);
            point_object = Some([po.x, po.y, po.z]);
            normal_object = Some([no.x, no.y, no.z]);
        }
        readings.push(TaxelReading {
            name: t.name.clone(),
            finger: t.finger,
            digit: t.digit,
            row: t.row,
            col: t.col,
            pressure,
            force: pressure * t.size[0] * t.size[1],
            centre: [centre.x, centre.y, centre.z],
            normal: [normal.x, normal.y, normal.z],
            point,
            point_object,
            normal_object,
        });
    }
    let contacts: Vec<Value> = finger_contacts(&readings)
        .into_iter()
        .map(|(f, p, n)| {
            let force: f64 = readings.iter().filter(|r| r.finger == f && r.point.is_some()).map(|r| r.force).sum();
            let (pp, np) = (palm.inverse_transform_point(&Point3::from(p)), palm.inverse_transform_vector(&n));
            json!({"finger": f, "force": force, "point_object": [p.x, p.y, p.z], "normal_object": [n.x, n.y, n.z],
                   "point": [pp.x, pp.y, pp.z], "normal": [np.x, np.y, np.z]})
        })
        .collect();
    let lit = readings.iter().filter(|r| r.point.is_some()).count();
    to_json(&json!({
        "hand": m.name,
        "stiffness": k,
        "threshold": threshold,
        "lit": lit,
        "readings": readings,
        "contacts": contacts,
    }))
}
