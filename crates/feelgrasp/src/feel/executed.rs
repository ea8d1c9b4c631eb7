//! The grasps an exploration carried out, written in the plan's schema
//! (`feelgrasp-plan`, read back by [`crate::export::PlanFile`]) so that the
//! validation's MuJoCo scenes (`feelgrasp export mjcf`) and judge
//! (`validate/simulate.py`) check them as they check planned ones:
//!
//! - the palm pose and the preshape are the planned grasp's;
//! - `joint_angles` are the angles the execution reached
//!   ([`super::Execution::joints`]);
//! - `contacts` are the contacts made: one per finger and link whose taxels
//!   read a force, the force-weighted mean of the points and inward normals
//!   the lit taxels imply (object frame, as [`fn@super::equilibrium`] takes
//!   them), with the link point in the link frame;
//! - the joint torques (and the squeeze, at `feel_scale` 1) are what the
//!   force servo applies: `tau = sum_t J_t^T f_t` over the lit taxels, `J_t`
//!   the linear rows of the Jacobian of taxel `t`'s implied contact point
//!   and `f_t` its force along its normal (the force on the object), so
//!   that a servo holding the reached angles and pushing with `tau`
//!   presses each finger as the execution left it.
//!
//! The hand entry says `taxel_skin: true`: the contacts were made with the
//! taxels' skin (planar pads that stand off the round digits at their
//! sides, [`super::taxels`]), which the scene then carries as geometry.
//! A grasp whose execution failed (no grasp planned, a finger closed
//! without touching, touching where no taxel reads, a link touching where
//! none of its taxels reads, or a skin plate in the table, which the
//! execution against the object alone does not see)
//! is left out with the reason ([`ExecutedError::is_left_out`]).

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;
use thiserror::Error;

use super::equilibrium::Equilibrium;
use super::execute::{ExecuteOptions, FingerOutcome, FingerRun};
use super::explore::ExploreStep;
use crate::goal::Goal;
use crate::hand::error::HandError;
use crate::hand::model::HandModel;
use crate::hand::skin::skin_below_table;
use crate::plan::config::PlanConfig;
use crate::plan::schema::{Plan, PlanHand, PlanObject, Pose, PLAN_SCHEMA_VERSION};

/// Why a step gives no executed grasp, or the conversion failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ExecutedError {
    /// The planner found no grasp for the step.
    #[error("no grasp was planned: {0}")]
    NotPlanned(String),
    /// A finger closed to the end of its path without touching.
    #[error("{finger} closed to the end of its path without touching the object")]
    NoContact {
        /// The finger.
        finger: String,
    },
    /// A link touches the object where none of its taxels reads
    /// ([`FingerOutcome::UnfeltTouch`]).
    #[error("{finger}: {links} touches the object where none of its taxels reads (that force is not felt)")]
    UnfeltTouch {
        /// The finger.
        finger: String,
        /// The links touching unfelt.
        links: String,
    },
    /// A skin plate of a finger is in the table at the preshape or the
    /// reached angles: the execution, against the object alone, did not
    /// see the table, which would have stopped the finger.
    #[error("{taxel}'s skin is {depth_mm:.2} mm into the table at the {at}")]
    SkinInTable {
        /// The taxel.
        taxel: String,
        /// How deep (mm).
        depth_mm: f64,
        /// `preshape` or `reached angles`.
        at: &'static str,
    },
    /// A finger touched where its taxels read less than the target force.
    #[error("{finger} touches the object off its taxels ({force:.2} N read)")]
    OffTaxels {
        /// The finger.
        finger: String,
        /// The force its taxels read (N).
        force: f64,
    },
    /// The planned grasp lacks a joint of the hand.
    #[error("the planned grasp has no angle for joint {0:?}")]
    MissingJoint(String),
    /// The hand's kinematics refused the joints.
    #[error("kinematics: {0}")]
    Hand(#[from] HandError),
}

impl ExecutedError {
    /// Whether the step is left out (its execution failed) rather than the
    /// conversion being wrong.
    pub fn is_left_out(&self) -> bool {
        matches!(
            self,
            ExecutedError::NotPlanned(_)
                | ExecutedError::NoContact { .. }
                | ExecutedError::OffTaxels { .. }
                | ExecutedError::UnfeltTouch { .. }
                | ExecutedError::SkinInTable { .. }
        )
    }

    /// A short name of the reason, for tables.
    pub fn kind(&self) -> &'static str {
        match self {
            ExecutedError::NotPlanned(_) => "not_planned",
            ExecutedError::NoContact { .. } => "no_contact",
            ExecutedError::OffTaxels { .. } => "off_taxels",
            ExecutedError::UnfeltTouch { .. } => "unfelt_touch",
            ExecutedError::SkinInTable { .. } => "skin_in_table",
            ExecutedError::MissingJoint(_) => "missing_joint",
            ExecutedError::Hand(_) => "kinematics",
        }
    }
}

/// A contact the execution made (the fields of a planned contact that a
/// scene reads, and what the taxels felt).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutedContact {
    /// Point (object frame): the force-weighted mean of the lit taxels'.
    pub point: [f64; 3],
    /// Inward normal (object frame).
    pub normal: [f64; 3],
    /// Finger name.
    pub finger: String,
    /// Digit number.
    pub digit: usize,
    /// The link whose taxels felt it.
    pub link: String,
    /// The point in the link frame at the reached angles.
    pub link_point: [f64; 3],
    /// The force on the object (N, object frame): the taxels' forces along
    /// their normals.
    pub force: [f64; 3],
    /// The lit taxels.
    pub taxels: Vec<String>,
}

/// The squeeze of an executed grasp: the forces the servo reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutedSqueeze {
    /// Force on the object per contact (N, object frame), contact order.
    pub forces: Vec<[f64; 3]>,
    /// Joint torques (N m) by joint name, `sum_t J_t^T f_t`.
    pub joint_torques: BTreeMap<String, f64>,
    /// 1: the forces reached are the feeling forces.
    pub feel_scale: f64,
}

/// One executed grasp in the plan's schema.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutedGrasp {
    /// The exploration step (`grasp_K` of the scenes is step `K`).
    pub rank: usize,
    /// The planned grasp's rank in its step's plan.
    pub planned_rank: usize,
    /// The palm in the object frame, as planned.
    pub palm_pose: Pose,
    /// Joint angles before closing, as planned.
    pub preshape: BTreeMap<String, f64>,
    /// Joint angles the execution reached.
    pub joint_angles: BTreeMap<String, f64>,
    /// The planned joint angles, for comparison.
    pub planned_joint_angles: BTreeMap<String, f64>,
    /// The contacts made.
    pub contacts: Vec<ExecutedContact>,
    /// The servo's joint torques (N m), as `squeeze.joint_torques`.
    pub joint_torques: BTreeMap<String, f64>,
    /// The squeeze reached.
    pub squeeze: ExecutedSqueeze,
    /// Sum of the contact forces (N, object frame): what is left for the
    /// table and friction to carry.
    pub net_force: [f64; 3],
    /// Their moment about the centre of mass (N m, object frame).
    pub net_moment: [f64; 3],
    /// Per finger, how its closing ended.
    pub fingers: Vec<FingerRun>,
    /// The equilibrium test on the contacts made.
    pub equilibrium: Option<Equilibrium>,
}

/// A step with no executed grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeftOut {
    /// The exploration step.
    pub step: usize,
    /// [`ExecutedError::kind`].
    pub kind: &'static str,
    /// Why.
    pub reason: String,
}

/// The hand entry, with the skin the contacts were made with.
#[derive(Debug, Clone, Serialize)]
pub struct ExecutedHand {
    /// The planner's hand entry.
    #[serde(flatten)]
    pub hand: PlanHand,
    /// The contacts were made with the taxels' skin.
    pub taxel_skin: bool,
}

/// `executed.json`: the executed grasps in the plan's schema.
#[derive(Debug, Clone, Serialize)]
pub struct ExecutedPlan {
    /// `feelgrasp-plan`.
    pub schema: &'static str,
    /// The plan schema's version.
    pub version: u32,
    /// What this file holds.
    pub source: &'static str,
    /// The object, as planned.
    pub object: PlanObject,
    /// The hand.
    pub hand: ExecutedHand,
    /// `feel`.
    pub goal: Goal,
    /// The planner's settings.
    pub settings: PlanConfig,
    /// How the grasps were carried out.
    pub execution: ExecuteOptions,
    /// The executed grasps, step order.
    pub grasps: Vec<ExecutedGrasp>,
    /// The steps left out, with why.
    pub left_out: Vec<LeftOut>,
}

/// Per (finger, link) of the lit taxels: the summed force, the
/// force-weighted sums of points and normals (the force vector), the taxels.
type Group = (f64, Vector3<f64>, Vector3<f64>, Vec<String>);

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The executed grasp of `step`, with `hand` the model it was executed
/// with, `com` the object's centre of mass (object frame) and `on_table`
/// the object frame in the table frame. Fails with a left-out reason
/// ([`ExecutedError::is_left_out`]) when the execution did not squeeze
/// with every finger, or a skin plate is in the table.
pub fn executed_grasp(
    hand: &HandModel,
    step: &ExploreStep,
    com: &Vector3<f64>,
    on_table: &Isometry3<f64>,
) -> Result<ExecutedGrasp, ExecutedError> {
    let (Some(planned), Some(e)) = (&step.planned, &step.execution) else {
        let why = step
            .reason
            .clone()
            .unwrap_or_else(|| "no reason given".into());
        return Err(ExecutedError::NotPlanned(why));
    };
    for f in &e.fingers {
        match f.outcome {
            FingerOutcome::Squeezing => {}
            FingerOutcome::NoContact => {
                return Err(ExecutedError::NoContact {
                    finger: f.finger.clone(),
                })
            }
            FingerOutcome::OffTaxels => {
                return Err(ExecutedError::OffTaxels {
                    finger: f.finger.clone(),
                    force: f.force,
                })
            }
            FingerOutcome::UnfeltTouch => {
                return Err(ExecutedError::UnfeltTouch {
                    finger: f.finger.clone(),
                    links: f.unfelt.join(", "),
                });
            }
        }
    }
    let names: Vec<String> = hand.free_joints().map(|j| j.name.clone()).collect();
    for n in &names {
        if !planned.preshape.contains_key(n) {
            return Err(ExecutedError::MissingJoint(n.clone()));
        }
    }
    let q = &e.joints;
    hand.check_joints(q)?;
    let palm = planned.palm_pose.isometry();
    let pre: Vec<f64> = names.iter().map(|n| planned.preshape[n]).collect();
    for (at, joints) in [("preshape", &pre), ("reached angles", q)] {
        if let Some((k, depth)) = skin_below_table(hand, joints, &palm, on_table)? {
            return Err(ExecutedError::SkinInTable {
                taxel: hand.taxels[k].name.clone(),
                depth_mm: 1e3 * depth,
                at,
            });
        }
    }
    let poses = hand.link_poses(q)?;
    let mut tau = vec![0.0; hand.dof()];
    let mut groups: BTreeMap<(usize, usize), Group> = BTreeMap::new();
    let mut digit_of = BTreeMap::new();
    for (t, r) in hand.taxels.iter().zip(&e.taxels) {
        let (Some(p), Some(po), Some(no)) = (r.point, r.point_object, r.normal_object) else {
            continue;
        };
        if r.force <= 0.0 {
            continue;
        }
        // The servo's share: J^T f at the implied point, palm frame.
        let local = poses[t.link].inverse() * Point3::from(p);
        let jac = hand.jacobian(q, t.link, &local.coords)?;
        let f_palm = Vector3::from(r.normal) * r.force;
        let jt = jac.rows(0, 3).transpose() * f_palm;
        for (k, v) in jt.iter().enumerate() {
            tau[k] += v;
        }
        let g = groups
            .entry((t.finger, t.link))
            .or_insert_with(|| (0.0, Vector3::zeros(), Vector3::zeros(), Vec::new()));
        g.0 += r.force;
        g.1 += Vector3::from(po) * r.force;
        g.2 += Vector3::from(no) * r.force;
        g.3.push(r.name.clone());
        digit_of.entry((t.finger, t.link)).or_insert(t.digit);
    }
    let mut contacts = Vec::new();
    let (mut net_f, mut net_m) = (Vector3::zeros(), Vector3::zeros());
    for ((f, l), (w, p, n, taxels)) in groups {
        let point = p / w;
        let force = n;
        let normal = n.normalize();
        let link_point = (palm * poses[l]).inverse() * Point3::from(point);
        net_f += force;
        net_m += (point - com).cross(&force);
        contacts.push(ExecutedContact {
            point: arr(&point),
            normal: arr(&normal),
            finger: hand.fingers[f].name.clone(),
            digit: digit_of[&(f, l)],
            link: hand.links[l].name.clone(),
            link_point: arr(&link_point.coords),
            force: arr(&force),
            taxels,
        });
    }
    let by_name = |v: &[f64]| -> BTreeMap<String, f64> {
        names.iter().cloned().zip(v.iter().copied()).collect()
    };
    let torques = by_name(&tau);
    Ok(ExecutedGrasp {
        rank: step.step,
        planned_rank: planned.rank,
        palm_pose: planned.palm_pose,
        preshape: planned.preshape.clone(),
        joint_angles: by_name(q),
        planned_joint_angles: planned.joint_angles.clone(),
        squeeze: ExecutedSqueeze {
            forces: contacts.iter().map(|c| c.force).collect(),
            joint_torques: torques.clone(),
            feel_scale: 1.0,
        },
        contacts,
        joint_torques: torques,
        net_force: arr(&net_f),
        net_moment: arr(&net_m),
        fingers: e.fingers.clone(),
        equilibrium: step.equilibrium.clone(),
    })
}

/// `executed.json` of an exploration: the object, hand and settings of
/// `plan` (the plan `feelgrasp feel --out` writes beside it, with its file
/// names), every step's executed grasp, and the steps left out.
pub fn executed_plan(
    plan: &Plan,
    hand: &HandModel,
    steps: &[ExploreStep],
    execution: &ExecuteOptions,
) -> Result<ExecutedPlan, ExecutedError> {
    let com = Vector3::from(plan.object.center_of_mass);
    let on_table = plan.object.pose_on_table.isometry();
    let mut grasps = Vec::new();
    let mut left_out = Vec::new();
    for s in steps {
        match executed_grasp(hand, s, &com, &on_table) {
            Ok(g) => grasps.push(g),
            Err(e) if e.is_left_out() => left_out.push(LeftOut {
                step: s.step,
                kind: e.kind(),
                reason: e.to_string(),
            }),
            Err(e) => return Err(e),
        }
    }
    Ok(ExecutedPlan {
        schema: crate::export::plan_file::PLAN_SCHEMA,
        version: PLAN_SCHEMA_VERSION,
        source: "feelgrasp feel: the grasps as executed",
        object: plan.object.clone(),
        hand: ExecutedHand {
            hand: plan.hand.clone(),
            taxel_skin: true,
        },
        goal: Goal::Feel,
        settings: plan.settings.clone(),
        execution: *execution,
        grasps,
        left_out,
    })
}
