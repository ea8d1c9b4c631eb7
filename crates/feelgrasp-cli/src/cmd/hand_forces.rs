//! `feelgrasp hand forces`: can the hand exert these contact forces here?

use std::fmt::Write as _;

use feelgrasp::hand::FingerForce;
use serde_json::json;

use crate::exit::bad_input;

use super::hand_input::{joint_vector, lib, load, parse_vec3, print, HandChoice};

pub(super) fn forces_cmd(
    c: &HandChoice,
    joints: Option<&str>,
    forces: &[String],
) -> anyhow::Result<()> {
    let h = load(c)?;
    let m = &h.model;
    let q = joint_vector(m, joints)?;
    let poses = m.link_poses(&q).map_err(lib)?;
    let mut list = Vec::new();
    for f in forces {
        let (finger, rest) = f.split_once(':').ok_or_else(|| {
            bad_input(format!(
                "--force {f:?}: expected FINGER:fx,fy,fz[@px,py,pz]"
            ))
        })?;
        let finger: usize = finger
            .trim()
            .parse()
            .map_err(|_| bad_input(format!("--force {f:?}: bad finger index")))?;
        let fg = m.fingers.get(finger).ok_or_else(|| {
            bad_input(format!(
                "--force {f:?}: the hand has {} fingers",
                m.fingers.len()
            ))
        })?;
        let (force, point) = match rest.split_once('@') {
            Some((a, b)) => (
                parse_vec3(a, "--force")?,
                Some(parse_vec3(b, "--force point")?),
            ),
            None => (parse_vec3(rest, "--force")?, None),
        };
        let local = match point {
            Some(p) => {
                poses[fg.tip_link]
                    .inverse_transform_point(&nalgebra::Point3::from(p))
                    .coords
            }
            None => fg.tip_point,
        };
        list.push(FingerForce {
            link: fg.tip_link,
            point: local,
            force,
        });
    }
    let r = m.check_forces(&q, &list).map_err(lib)?;
    let names: Vec<String> = m.free_joints().map(|j| j.name.clone()).collect();
    let value = json!({
        "joints": names,
        "torques": r.torques,
        "rod_torques": r.rod_torques,
        "limits": m.free_joints().map(|j| j.actuator.joint_torque_limit).collect::<Vec<_>>(),
        "margin": r.margin,
        "critical_joint": names.get(r.critical_joint),
        "feasible": r.feasible,
    });
    let mut t = String::new();
    for (k, n) in names.iter().enumerate() {
        let _ = writeln!(
            t,
            "  {n:<14} tau {:>10.5} N m   rod {:>10.6} N m",
            r.torques[k], r.rod_torques[k]
        );
    }
    let _ = writeln!(
        t,
        "margin {:.5} N m: {}",
        r.margin,
        if r.feasible {
            "feasible"
        } else {
            "not feasible"
        }
    );
    print(c.json, &value, t)
}
