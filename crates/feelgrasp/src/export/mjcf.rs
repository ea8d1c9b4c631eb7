//! A plan's grasps as MuJoCo scenes (MJCF, MuJoCo documentation "XML
//! Reference"): the table (the plane z = 0), the object on it with a free
//! joint, its mass and inertia from its mesh at the plan's mass, its convex
//! pieces as collision geoms ([`super::decompose`]) and its mesh as a
//! visual; the hand from the model the planner used
//! ([`super::mjcf_hand`]), its palm a mocap body at the planned pose (with
//! the taxels' skin as plates when the plan's contacts were made with it,
//! `hand.taxel_skin`: the executed grasps of `feelgrasp feel`); and
//! four keyframes:
//!
//! - `preshape`: the hand open (the plan's preshape), servos holding it;
//! - `grasp`: the hand at the planned joint angles, servos holding them;
//! - `squeeze_hold`: the same pose, each servo's target beyond the planned
//!   angle by `tau / kp`, so that at the planned angles it pushes with the
//!   plan's squeeze torque `tau` (a position servo at its target pushes
//!   with no force);
//! - `squeeze_feel`: the same with `tau` times the plan's `feel_scale`, the
//!   lightest touch that keeps every contact.
//!
//! Every geom has the plan's friction (MuJoCo takes the larger of a pair's
//! two), the contact dimension of the plan's contact model (3 hard, 4 soft
//! with its torsion, 1 frictionless), elliptic cones and `impratio` 10 (the
//! settings MuJoCo's documentation advises against slip in grasping).

use std::fmt::Write as _;

use nalgebra::{Isometry3, Vector3};
use serde::Serialize;

use super::decompose::{convex_pieces, Decomposition, DecompositionOptions};
use super::error::{ExportError, Result};
use super::mjcf_hand::{hand_xml, HandXmlOptions, Servo};
use super::plan_file::{GraspEntry, PlanFile};
use super::xml::{attr, list, num, quat, vec3};
use crate::goal::Goal;
use crate::hand::inertia::ALUMINIUM_DENSITY;
use crate::hand::mesh::TriMesh;
use crate::hand::HandModel;
use crate::object::mass::{mass_properties, signed_volume};
use crate::object::Mesh;
use crate::restraint::contact::ContactModel;

/// The scene description's schema name (`grasp_K.json`).
pub const SCENE_SCHEMA: &str = "feelgrasp-scene";
/// Its version.
pub const SCENE_SCHEMA_VERSION: u32 = 1;

/// Standard gravity (m/s^2), as the planner's.
pub const GRAVITY: f64 = crate::plan::config::GRAVITY;

/// How to build the scenes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneOptions {
    /// Time step (s).
    pub timestep: f64,
    /// Density of the hand's links (kg/m^3).
    pub hand_density: f64,
    /// The object's convex decomposition.
    pub decomposition: DecompositionOptions,
    /// Contact time constant (s; MuJoCo's `solref[0]`, at least twice the
    /// time step).
    pub contact_timeconst: f64,
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions {
            timestep: 0.001,
            hand_density: ALUMINIUM_DENSITY,
            decomposition: DecompositionOptions::default(),
            contact_timeconst: 0.004,
        }
    }
}

/// A planned contact as the scene gives it.
#[derive(Debug, Clone, Serialize)]
pub struct SceneContact {
    /// Finger name.
    pub finger: String,
    /// Digit number.
    pub digit: usize,
    /// The touching link (its body's name).
    pub link: String,
    /// The touching point in the link frame.
    pub link_point: [f64; 3],
    /// The contact point in the table (world) frame.
    pub point: [f64; 3],
}

/// What a validator needs to know of a scene (`grasp_K.json`).
#[derive(Debug, Clone, Serialize)]
pub struct SceneInfo {
    /// [`SCENE_SCHEMA`].
    pub schema: &'static str,
    /// [`SCENE_SCHEMA_VERSION`].
    pub version: u32,
    /// The scene's MJCF file.
    pub scene: String,
    /// The grasp's rank in its plan.
    pub grasp: usize,
    /// The plan's goal.
    pub goal: Goal,
    /// The object's source.
    pub object_source: String,
    /// The object's body.
    pub object_body: &'static str,
    /// Its mass (kg).
    pub object_mass: f64,
    /// Its convex pieces.
    pub object_pieces: usize,
    /// Its volume over its hull's.
    pub object_hull_share: f64,
    /// How far its pieces reach outside its surface (m).
    pub object_bulge: f64,
    /// Friction.
    pub mu: f64,
    /// Contact model name.
    pub contact_model: &'static str,
    /// Gravity magnitude (m/s^2).
    pub gravity: f64,
    /// Time step (s).
    pub timestep: f64,
    /// The hand's palm body.
    pub palm_body: String,
    /// Free joints (and their actuators), joint-vector order.
    pub joints: Vec<String>,
    /// Servo gains (N m/rad), same order.
    pub kp: Vec<f64>,
    /// Torque limits (N m), same order.
    pub torque_limits: Vec<f64>,
    /// Preshape angles, same order.
    pub preshape: Vec<f64>,
    /// Planned angles, same order.
    pub joint_angles: Vec<f64>,
    /// Squeeze torques to hold, same order (keyframe `squeeze_hold`).
    pub squeeze_hold_torques: Vec<f64>,
    /// Squeeze torques to feel, same order (keyframe `squeeze_feel`).
    pub squeeze_feel_torques: Vec<f64>,
    /// Where the squeeze torques come from: `squeeze` (the plan's squeeze)
    /// or `first load case` (a plan without one).
    pub squeeze_source: &'static str,
    /// The keyframes.
    pub keys: [&'static str; 4],
    /// The planned contacts.
    pub contacts: Vec<SceneContact>,
}

/// The scenes of a plan: shared mesh files and one MJCF per grasp.
#[derive(Debug, Clone)]
pub struct SceneSet {
    /// `(file name under meshes/, bytes)`.
    pub mesh_files: Vec<(String, Vec<u8>)>,
    /// Per grasp: `(file stem, MJCF text, description)`.
    pub scenes: Vec<(String, String, SceneInfo)>,
    /// The object's decomposition.
    pub decomposition: Decomposition,
}

fn tri_mesh(v: &[Vector3<f64>], t: &[[u32; 3]]) -> TriMesh {
    TriMesh {
        vertices: v.to_vec(),
        triangles: t.iter().map(|t| t.map(|i| i as usize)).collect(),
    }
}

fn checked_joints(plan: &PlanFile, hand: &HandModel) -> Result<()> {
    let names: Vec<&str> = hand.free_joints().map(|j| j.name.as_str()).collect();
    let planned: Vec<&str> = plan.hand.joints.iter().map(String::as_str).collect();
    if names != planned {
        return Err(ExportError::bad(
            "hand.joints",
            format!("the plan's joints {planned:?} are not the hand's free joints {names:?}"),
        ));
    }
    if hand.links[0].name != plan.hand.root_link {
        return Err(ExportError::bad(
            "hand.root_link",
            format!(
                "{:?} is not the hand's root link {:?}",
                plan.hand.root_link, hand.links[0].name
            ),
        ));
    }
    Ok(())
}

fn by_joint(plan: &PlanFile, map: &std::collections::BTreeMap<String, f64>) -> Vec<f64> {
    plan.hand
        .joints
        .iter()
        .map(|j| map.get(j).copied().unwrap_or(0.0))
        .collect()
}

/// Scenes of the grasps `ranks` of `plan`, with `hand` the model the
/// planner used and `mesh` the object (object frame).
pub fn mjcf_scenes(
    plan: &PlanFile,
    ranks: &[usize],
    hand: &HandModel,
    mesh: &Mesh,
    opts: &SceneOptions,
) -> Result<SceneSet> {
    if !(opts.timestep > 0.0 && opts.contact_timeconst >= 2.0 * opts.timestep) {
        return Err(ExportError::bad(
            "timestep",
            "must be positive and at most half the contact time constant",
        ));
    }
    checked_joints(plan, hand)?;
    let grasps: Vec<&GraspEntry> = ranks
        .iter()
        .map(|&r| plan.grasp(r))
        .collect::<Result<_>>()?;
    let volume = signed_volume(mesh);
    let props = (volume > 0.0)
        .then(|| mass_properties(mesh, plan.object.mass / volume))
        .flatten()
        .ok_or_else(|| ExportError::bad("object", "the mesh encloses no volume"))?;
    let decomposition = convex_pieces(mesh, &opts.decomposition)?;
    let mut mesh_files = Vec::new();
    let mut object_assets = String::new();
    let mut object_geoms = String::new();
    for (k, p) in decomposition.pieces.iter().enumerate() {
        let name = format!("object_piece{k}");
        mesh_files.push((
            format!("{name}.stl"),
            tri_mesh(&p.vertices, &p.triangles).to_binary_stl(&name),
        ));
        let _ = writeln!(
            object_assets,
            "    <mesh name=\"{name}\" file=\"{name}.stl\"/>"
        );
        let _ = writeln!(
            object_geoms,
            "      <geom name=\"{name}\" type=\"mesh\" mesh=\"{name}\" rgba=\"0.8 0.6 0.3 1\"/>"
        );
    }
    mesh_files.push((
        "object_visual.stl".into(),
        tri_mesh(&mesh.vertices, &mesh.faces).to_binary_stl("object"),
    ));
    let _ = writeln!(
        object_assets,
        "    <mesh name=\"object_visual\" file=\"object_visual.stl\"/>"
    );
    let _ = writeln!(
        object_geoms,
        "      <geom name=\"object_visual\" type=\"mesh\" mesh=\"object_visual\" contype=\"0\" \
         conaffinity=\"0\" group=\"2\" rgba=\"0.8 0.6 0.3 0.4\"/>"
    );
    let on_table = plan.object_on_table();
    let inertia = &props.inertia;
    let object_body = format!(
        "    <body name=\"object\" pos=\"{}\" quat=\"{}\">\n      <freejoint name=\"object_free\"/>\n      \
         <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>\n{object_geoms}    </body>\n",
        vec3(&on_table.translation.vector),
        quat(&on_table.rotation),
        vec3(&props.center_of_mass),
        num(props.mass),
        num(inertia[(0, 0)]),
        num(inertia[(1, 1)]),
        num(inertia[(2, 2)]),
        num(inertia[(0, 1)]),
        num(inertia[(0, 2)]),
        num(inertia[(1, 2)])
    );
    let mut scenes = Vec::new();
    let mut hand_files_done = false;
    for g in grasps {
        let palm = on_table * g.palm_pose.isometry().unwrap_or_else(Isometry3::identity);
        let q = by_joint(plan, &g.joint_angles);
        let hx = hand_xml(
            hand,
            &HandXmlOptions {
                palm,
                density: opts.hand_density,
                timestep: opts.timestep,
                joints: &q,
                allowed: &plan.hand.allowed_contacts,
                skin: plan.hand.taxel_skin,
            },
        )?;
        if !hand_files_done {
            mesh_files.extend(hx.files.iter().cloned());
            hand_files_done = true;
        }
        let (hold, feel_scale, squeeze_source) = match &g.squeeze {
            Some(s) => (by_joint(plan, &s.joint_torques), s.feel_scale, "squeeze"),
            None => (by_joint(plan, &g.joint_torques), 1.0, "first load case"),
        };
        let feel: Vec<f64> = hold.iter().map(|t| t * feel_scale).collect();
        let squeeze = [hold, feel];
        let stem = format!("grasp_{}", g.rank);
        let xml = scene_xml(
            plan,
            g,
            hand,
            &hx,
            &object_assets,
            &object_body,
            &squeeze,
            opts,
        );
        let info = scene_info(
            plan,
            g,
            hand,
            &hx.servos,
            &decomposition,
            &stem,
            squeeze,
            squeeze_source,
            opts,
        );
        scenes.push((stem, xml, info));
    }
    Ok(SceneSet {
        mesh_files,
        scenes,
        decomposition,
    })
}

fn contact_params(plan: &PlanFile) -> (&'static str, usize, f64) {
    match plan.settings.model {
        ContactModel::Frictionless => ("frictionless", 1, 0.0),
        ContactModel::Hard => ("hard", 3, 0.0),
        ContactModel::Soft { torsion } => ("soft", 4, torsion),
    }
}

#[allow(clippy::too_many_arguments)]
fn scene_xml(
    plan: &PlanFile,
    g: &GraspEntry,
    hand: &HandModel,
    hx: &super::mjcf_hand::HandXml,
    object_assets: &str,
    object_body: &str,
    squeeze: &[Vec<f64>; 2],
    opts: &SceneOptions,
) -> String {
    let (_, condim, torsion) = contact_params(plan);
    let mu = plan.object.mu;
    let on_table = plan.object_on_table();
    let mut x = String::new();
    let _ = writeln!(
        x,
        "<mujoco model=\"{}\">",
        attr(&format!(
            "feelgrasp {} {} grasp {}",
            plan.hand.name, plan.object.source, g.rank
        ))
    );
    let _ = writeln!(
        x,
        "  <compiler angle=\"radian\" meshdir=\"meshes\" autolimits=\"true\"/>"
    );
    let _ = writeln!(
        x,
        "  <option timestep=\"{}\" gravity=\"0 0 {}\" cone=\"elliptic\" impratio=\"10\" \
         integrator=\"implicitfast\"/>",
        num(opts.timestep),
        num(-GRAVITY)
    );
    let _ = writeln!(
        x,
        "  <default>\n    <geom friction=\"{} {} 0.0001\" condim=\"{condim}\" solref=\"{} 1\" \
         solimp=\"0.95 0.99 0.001\"/>\n  </default>",
        num(mu),
        num(torsion.max(1e-6)),
        num(opts.contact_timeconst)
    );
    let _ = write!(x, "  <asset>\n{object_assets}{}  </asset>\n", hx.assets);
    let _ = writeln!(x, "  <worldbody>");
    let _ = writeln!(
        x,
        "    <light name=\"top\" pos=\"0 0 1\" dir=\"0 0 -1\" directional=\"true\"/>"
    );
    let _ = writeln!(
        x,
        "    <geom name=\"table\" type=\"plane\" size=\"0.5 0.5 0.01\" rgba=\"0.7 0.7 0.75 1\"/>"
    );
    x.push_str(object_body);
    x.push_str(&hx.body);
    let _ = writeln!(x, "  </worldbody>");
    let _ = write!(x, "  <contact>\n{}  </contact>\n", hx.excludes);
    if !hx.equalities.is_empty() {
        let _ = write!(x, "  <equality>\n{}  </equality>\n", hx.equalities);
    }
    let _ = write!(x, "  <actuator>\n{}  </actuator>\n", hx.actuators);
    // qpos: the object's free joint, then the hand's joints depth first.
    let q = by_joint(plan, &g.joint_angles);
    let pre = by_joint(plan, &g.preshape);
    let qpos = |v: &[f64]| {
        let t = on_table.translation.vector;
        let r = on_table.rotation.quaternion();
        let mut all = vec![t.x, t.y, t.z, r.w, r.i, r.j, r.k];
        all.extend(hx.qpos_joints.iter().map(|&ji| hand.joint_value(ji, v)));
        list(&all)
    };
    let target = |tau: &[f64]| -> Vec<f64> {
        hx.servos
            .iter()
            .zip(q.iter().zip(tau))
            .map(|(s, (qk, tk))| qk + tk / s.kp)
            .collect()
    };
    let (hold, feel) = (target(&squeeze[0]), target(&squeeze[1]));
    let _ = writeln!(x, "  <keyframe>");
    for (name, pos, ctrl) in [
        ("preshape", &pre, &pre),
        ("grasp", &q, &q),
        ("squeeze_feel", &q, &feel),
        ("squeeze_hold", &q, &hold),
    ] {
        let _ = writeln!(
            x,
            "    <key name=\"{name}\" qpos=\"{}\" ctrl=\"{}\"/>",
            qpos(pos),
            list(ctrl)
        );
    }
    let _ = writeln!(x, "  </keyframe>");
    let _ = writeln!(x, "</mujoco>");
    x
}

#[allow(clippy::too_many_arguments)]
fn scene_info(
    plan: &PlanFile,
    g: &GraspEntry,
    hand: &HandModel,
    servos: &[Servo],
    d: &Decomposition,
    stem: &str,
    squeeze: [Vec<f64>; 2],
    squeeze_source: &'static str,
    opts: &SceneOptions,
) -> SceneInfo {
    let [squeeze_hold_torques, squeeze_feel_torques] = squeeze;
    let on_table = plan.object_on_table();
    let contacts = g
        .contacts
        .iter()
        .map(|c| SceneContact {
            finger: c.finger.clone(),
            digit: c.digit,
            link: c.link.clone(),
            link_point: c.link_point,
            point: {
                let p = on_table * nalgebra::Point3::from(c.point);
                [p.x, p.y, p.z]
            },
        })
        .collect();
    SceneInfo {
        schema: SCENE_SCHEMA,
        version: SCENE_SCHEMA_VERSION,
        scene: format!("{stem}.xml"),
        grasp: g.rank,
        goal: plan.goal,
        object_source: plan.object.source.clone(),
        object_body: "object",
        object_mass: plan.object.mass,
        object_pieces: d.pieces.len(),
        object_hull_share: d.hull_share,
        object_bulge: d.bulge,
        mu: plan.object.mu,
        contact_model: contact_params(plan).0,
        gravity: GRAVITY,
        timestep: opts.timestep,
        palm_body: hand.links[0].name.clone(),
        joints: plan.hand.joints.clone(),
        kp: servos.iter().map(|s| s.kp).collect(),
        torque_limits: servos.iter().map(|s| s.torque_limit).collect(),
        preshape: by_joint(plan, &g.preshape),
        joint_angles: by_joint(plan, &g.joint_angles),
        squeeze_hold_torques,
        squeeze_feel_torques,
        squeeze_source,
        keys: ["preshape", "grasp", "squeeze_feel", "squeeze_hold"],
        contacts,
    }
}
