//! Reading a plan back: the parts of `plan.json` (schema `feelgrasp-plan`,
//! see docs/planner.md) that a scene needs. Unknown fields are ignored, so
//! that fields added later do not break older readers; a plan of another
//! schema or version is refused.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

use super::error::{ExportError, Result};
use crate::goal::Goal;
use crate::plan::schema::PLAN_SCHEMA_VERSION;
use crate::restraint::contact::ContactModel;

/// The schema name a plan carries.
pub const PLAN_SCHEMA: &str = "feelgrasp-plan";

/// A pose as the plan writes it.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct PoseEntry {
    /// Position (m).
    pub position: [f64; 3],
    /// Unit quaternion `[w, x, y, z]`.
    pub quaternion: [f64; 4],
}

impl PoseEntry {
    /// The isometry; `None` unless finite with a quaternion of length about 1.
    pub fn isometry(&self) -> Option<Isometry3<f64>> {
        let [w, x, y, z] = self.quaternion;
        let q = Quaternion::new(w, x, y, z);
        let finite = self
            .position
            .iter()
            .chain(&self.quaternion)
            .all(|v| v.is_finite());
        if !finite || (q.norm() - 1.0).abs() > 1e-6 {
            return None;
        }
        let [px, py, pz] = self.position;
        Some(Isometry3::from_parts(
            Translation3::new(px, py, pz),
            UnitQuaternion::from_quaternion(q),
        ))
    }
}

/// The object of a plan.
#[derive(Debug, Clone, Deserialize)]
pub struct ObjectEntry {
    /// Where the mesh came from.
    pub source: String,
    /// The mesh written beside the plan.
    pub mesh_file: Option<String>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (object frame).
    pub center_of_mass: [f64; 3],
    /// Friction coefficient.
    pub mu: f64,
    /// The object frame in the table frame.
    pub pose_on_table: PoseEntry,
}

/// The hand of a plan.
#[derive(Debug, Clone, Deserialize)]
pub struct HandEntry {
    /// Name.
    pub name: String,
    /// The URDF written beside the plan.
    pub urdf_file: Option<String>,
    /// The palm link.
    pub root_link: String,
    /// The free joints, joint-vector order.
    pub joints: Vec<String>,
    /// Link pairs allowed to touch.
    #[serde(default)]
    pub allowed_contacts: Vec<(String, String)>,
    /// Whether the contacts were made with the taxels' skin (the executed
    /// grasps of `feelgrasp feel`, `executed.json`): the scene then carries
    /// the skin as geometry. Planned grasps touch with the links' solids.
    #[serde(default)]
    pub taxel_skin: bool,
}

/// The settings a scene needs.
#[derive(Debug, Clone, Deserialize)]
pub struct SettingsEntry {
    /// Contact model.
    pub model: ContactModel,
    /// Smallest normal force (N).
    pub min_normal_force: f64,
}

/// One contact of a grasp.
#[derive(Debug, Clone, Deserialize)]
pub struct ContactEntry {
    /// Point (object frame).
    pub point: [f64; 3],
    /// Inward normal (object frame).
    pub normal: [f64; 3],
    /// Finger name.
    pub finger: String,
    /// Digit number.
    pub digit: usize,
    /// The touching link.
    pub link: String,
    /// The touching point in the link frame.
    pub link_point: [f64; 3],
}

/// The squeeze of a grasp.
#[derive(Debug, Clone, Deserialize)]
pub struct SqueezeEntry {
    /// Joint torques (N m) by joint name.
    pub joint_torques: BTreeMap<String, f64>,
    /// The factor of the squeeze to feel.
    pub feel_scale: f64,
}

/// One grasp.
#[derive(Debug, Clone, Deserialize)]
pub struct GraspEntry {
    /// Rank, 1 for the best.
    pub rank: usize,
    /// The palm in the object frame.
    pub palm_pose: PoseEntry,
    /// Joint angles before closing.
    pub preshape: BTreeMap<String, f64>,
    /// Joint angles of the grasp.
    pub joint_angles: BTreeMap<String, f64>,
    /// The contacts.
    pub contacts: Vec<ContactEntry>,
    /// Joint torques of the first load case.
    pub joint_torques: BTreeMap<String, f64>,
    /// The squeeze with no load.
    #[serde(default)]
    pub squeeze: Option<SqueezeEntry>,
}

/// A plan as read back.
#[derive(Debug, Clone, Deserialize)]
pub struct PlanFile {
    /// `feelgrasp-plan`.
    pub schema: String,
    /// The schema version.
    pub version: u32,
    /// The object.
    pub object: ObjectEntry,
    /// The hand.
    pub hand: HandEntry,
    /// The goal.
    pub goal: Goal,
    /// The settings.
    pub settings: SettingsEntry,
    /// The grasps, best first.
    pub grasps: Vec<GraspEntry>,
    /// Folder the plan's files are named relative to.
    #[serde(skip)]
    pub folder: PathBuf,
}

/// Where a plan is: `plan.json` itself or the folder that holds it.
pub fn plan_path(given: &Path) -> PathBuf {
    if given.is_dir() {
        given.join("plan.json")
    } else {
        given.to_path_buf()
    }
}

impl PlanFile {
    /// Reads `path` (a `plan.json` or the folder holding one) and checks its
    /// schema, version and the values a scene relies on.
    pub fn read(path: &Path) -> Result<PlanFile> {
        let file = plan_path(path);
        let text = std::fs::read_to_string(&file).map_err(|e| ExportError::Io {
            path: file.clone(),
            reason: e.to_string(),
        })?;
        let mut plan = PlanFile::parse(&text).map_err(|e| e.in_file(&file))?;
        plan.folder = file.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(plan)
    }

    /// Parses and checks a plan's text.
    pub fn parse(text: &str) -> Result<PlanFile> {
        let head: serde_json::Value =
            serde_json::from_str(text).map_err(|e| ExportError::bad("plan", e.to_string()))?;
        let schema = head.get("schema").and_then(|s| s.as_str()).unwrap_or("");
        if schema != PLAN_SCHEMA {
            return Err(ExportError::bad(
                "schema",
                format!("{schema:?} is not a plan (expected {PLAN_SCHEMA:?})"),
            ));
        }
        let version = head.get("version").and_then(|v| v.as_u64());
        if version != Some(PLAN_SCHEMA_VERSION as u64) {
            return Err(ExportError::bad(
                "version",
                format!(
                    "{} is not supported (this feelgrasp reads version {PLAN_SCHEMA_VERSION})",
                    head.get("version")
                        .map(|v| v.to_string())
                        .unwrap_or("missing".into())
                ),
            ));
        }
        let plan: PlanFile =
            serde_json::from_value(head).map_err(|e| ExportError::bad("plan", e.to_string()))?;
        plan.check()?;
        Ok(plan)
    }

    fn check(&self) -> Result<()> {
        let o = &self.object;
        if !(o.mass.is_finite() && o.mass > 0.0) {
            return Err(ExportError::bad("object.mass", "must be positive"));
        }
        if !(o.mu.is_finite() && o.mu >= 0.0) {
            return Err(ExportError::bad("object.mu", "must be finite and >= 0"));
        }
        if !o.center_of_mass.iter().all(|v| v.is_finite()) {
            return Err(ExportError::bad("object.center_of_mass", "must be finite"));
        }
        if o.pose_on_table.isometry().is_none() {
            return Err(ExportError::bad("object.pose_on_table", "not a pose"));
        }
        for (k, g) in self.grasps.iter().enumerate() {
            let field = |f: &str| format!("grasps[{k}].{f}");
            if g.palm_pose.isometry().is_none() {
                return Err(ExportError::bad(field("palm_pose"), "not a pose"));
            }
            for j in &self.hand.joints {
                for (name, map) in [("joint_angles", &g.joint_angles), ("preshape", &g.preshape)] {
                    match map.get(j) {
                        Some(v) if v.is_finite() => {}
                        _ => {
                            return Err(ExportError::bad(
                                field(name),
                                format!("joint {j:?} is missing or not finite"),
                            ))
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The grasp of rank `rank` (1 for the best).
    pub fn grasp(&self, rank: usize) -> Result<&GraspEntry> {
        self.grasps.iter().find(|g| g.rank == rank).ok_or_else(|| {
            ExportError::bad(
                "--grasp",
                if self.grasps.is_empty() {
                    format!("{rank}: the plan has no grasps")
                } else {
                    format!(
                        "{rank}: out of range (the plan has grasps 1 to {})",
                        self.grasps.len()
                    )
                },
            )
        })
    }

    /// A file the plan names, relative to its folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.folder.join(name)
    }

    /// The object frame in the table frame.
    pub fn object_on_table(&self) -> Isometry3<f64> {
        self.object
            .pose_on_table
            .isometry()
            .unwrap_or_else(Isometry3::identity)
    }

    /// The centre of mass.
    pub fn center_of_mass(&self) -> Vector3<f64> {
        Vector3::from(self.object.center_of_mass)
    }
}
