//! Exploration: repeated grasps on an object that stays where it rests,
//! each next one chosen from what has been felt so far. Two strategies
//! ([`Strategy`]):
//! - **the unexplored area** (the default): every contact a lit taxel
//!   implied is a felt region (a ball of `felt_radius`), and the next grasp
//!   is the planner's best `feel` grasp with those regions given as
//!   [`PlanConfig::felt`], whose novelty term ranks grasps by their share
//!   of contacts outside them (docs/planner.md, "Ranking");
//! - **the variance** (closer fits on five of six built-ins in six
//!   grasps, but the mug's handle goes unfelt; docs/feel.md) of a
//!   Gaussian-process implicit surface observed at
//!   the felt contacts (Dragiev, Toussaint and Gienger, ICRA 2011): of the
//!   planner's best `candidates` feel grasps (the felt regions given as
//!   above), the one whose planned contacts have the largest mean posterior
//!   deviation, where touch would teach the most.
//!
//! Either strategy sees only the felt contacts; the object's mesh serves
//! the planner's feasibility stages and the simulated contact, never the
//! choice of where to feel next.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use serde::Serialize;

use super::equilibrium::{equilibrium, Equilibrium};
use super::execute::{execute, ExecuteOptions, Execution};
use super::learn::implicit::{uncertainty, ImplicitOptions};
use crate::goal::Goal;
use crate::object::queries::MeshQuery;
use crate::object::Analysis;
use crate::plan::config::FeltRegion;
use crate::plan::schema::{PlannedGrasp, Pose};
use crate::plan::{plan, Gripper, PlanConfig, PlanError};

/// How the next grasp is chosen (see the module's docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// The planner's best grasp, preferring contacts outside the felt regions.
    UnexploredArea,
    /// Of the planner's best `candidates`, the one where the implicit
    /// surface is least certain.
    Variance {
        /// Planned grasps to choose from.
        candidates: usize,
    },
}

/// How to explore.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExploreOptions {
    /// Grasps to make.
    pub grasps: usize,
    /// Radius of the region each felt contact marks as felt (m).
    pub felt_radius: f64,
    /// How the next grasp is chosen.
    pub strategy: Strategy,
    /// The implicit surface the variance strategy observes (its kernel).
    pub implicit: ImplicitOptions,
    /// How each grasp is carried out.
    pub execute: ExecuteOptions,
}

impl Default for ExploreOptions {
    fn default() -> Self {
        ExploreOptions {
            grasps: 6,
            felt_radius: 0.01,
            strategy: Strategy::UnexploredArea,
            implicit: ImplicitOptions::default(),
            execute: ExecuteOptions::default(),
        }
    }
}

/// Where a grasp of an exploration started: the planned grasp it carried
/// out (what [`super::executed`] needs to write it in the plan's schema).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedStart {
    /// Its rank in that step's plan.
    pub rank: usize,
    /// The palm in the object frame.
    pub palm_pose: Pose,
    /// Joint angles before closing (rad), by joint name.
    pub preshape: BTreeMap<String, f64>,
    /// The planned joint angles (rad), by joint name.
    pub joint_angles: BTreeMap<String, f64>,
}

/// One grasp of an exploration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExploreStep {
    /// 1 for the first grasp.
    pub step: usize,
    /// The felt regions the planner was given.
    pub felt_regions: usize,
    /// The planned grasp carried out, when the planner found one.
    pub planned: Option<PlannedStart>,
    /// The executed grasp, when the planner found one.
    pub execution: Option<Execution>,
    /// Why there is none.
    pub reason: Option<String>,
    /// Contacts implied by the lit taxels (object frame) with their inward
    /// normals.
    pub contacts: Vec<([f64; 3], [f64; 3])>,
    /// How many of them lie outside every region felt before.
    pub new_contacts: usize,
    /// Whether the contacts made leave the object where it rests (the
    /// `feel` goal's test on them, [`fn@super::equilibrium`]).
    pub equilibrium: Option<Equilibrium>,
}

/// Explores the object of `analysis` with `gripper`, planning with `cfg`
/// (its goal is set to `feel`, its felt regions replaced at every step).
pub fn explore(
    analysis: &Analysis,
    gripper: Gripper,
    cfg: &PlanConfig,
    opts: &ExploreOptions,
) -> Result<Vec<ExploreStep>, PlanError> {
    if !(opts.felt_radius.is_finite() && opts.felt_radius > 0.0) {
        return Err(PlanError::BadSetting {
            field: "felt_radius",
            reason: "must be a positive length".into(),
        });
    }
    if let Strategy::Variance { candidates } = opts.strategy {
        if candidates == 0 {
            return Err(PlanError::BadSetting {
                field: "candidates",
                reason: "the variance strategy needs at least one candidate".into(),
            });
        }
    }
    let query = MeshQuery::new(&analysis.mesh)?;
    let hand = gripper.model();
    let names: Vec<String> = hand.free_joints().map(|j| j.name.clone()).collect();
    let mut felt: Vec<Vector3<f64>> = Vec::new();
    let mut felt_normals: Vec<Vector3<f64>> = Vec::new();
    let mut steps = Vec::with_capacity(opts.grasps);
    for step in 1..=opts.grasps {
        let mut c = cfg.clone();
        c.goal = Goal::Feel;
        c.top = match opts.strategy {
            Strategy::Variance { candidates } if !felt.is_empty() => candidates,
            _ => 1,
        };
        c.felt = felt
            .iter()
            .map(|p| FeltRegion {
                centre: *p,
                radius: opts.felt_radius,
            })
            .collect();
        let planned = plan(analysis, gripper, &c)?;
        let chosen = if planned.grasps.len() > 1 {
            most_uncertain(&planned.grasps, &felt, &felt_normals, &opts.implicit)?
        } else {
            0
        };
        let Some(g) = planned.grasps.get(chosen) else {
            steps.push(ExploreStep {
                step,
                felt_regions: c.felt.len(),
                planned: None,
                execution: None,
                reason: planned.report.empty_because.clone(),
                contacts: Vec::new(),
                new_contacts: 0,
                equilibrium: None,
            });
            continue;
        };
        let palm = g.palm_pose.isometry();
        let pre: Vec<f64> = names.iter().map(|n| g.preshape[n]).collect();
        let at: Vec<f64> = names.iter().map(|n| g.joint_angles[n]).collect();
        let e = execute(hand, &palm, &pre, &at, &query, &opts.execute)?;
        let contacts: Vec<([f64; 3], [f64; 3])> = e
            .taxels
            .iter()
            .filter_map(|t| Some((t.point_object?, t.normal_object?)))
            .collect();
        let new_contacts = contacts
            .iter()
            .filter(|(p, _)| {
                let p = Vector3::from(*p);
                felt.iter().all(|f| (p - f).norm() > opts.felt_radius)
            })
            .count();
        felt.extend(contacts.iter().map(|(p, _)| Vector3::from(*p)));
        felt_normals.extend(contacts.iter().map(|(_, n)| Vector3::from(*n)));
        let balance = equilibrium(
            &e.taxels,
            cfg.mu,
            cfg.edges,
            &analysis.center_of_mass,
            analysis.max_radius,
        );
        steps.push(ExploreStep {
            step,
            felt_regions: c.felt.len(),
            planned: Some(PlannedStart {
                rank: g.rank,
                palm_pose: g.palm_pose,
                preshape: g.preshape.clone(),
                joint_angles: g.joint_angles.clone(),
            }),
            execution: Some(e),
            reason: None,
            contacts,
            new_contacts,
            equilibrium: Some(balance),
        });
    }
    Ok(steps)
}

/// The index of the grasp whose planned contacts have the largest mean
/// posterior deviation of the implicit surface observed at the felt
/// contacts (the first of equals: the planner's order breaks ties).
fn most_uncertain(
    grasps: &[PlannedGrasp],
    felt: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    implicit: &ImplicitOptions,
) -> Result<usize, PlanError> {
    let u = uncertainty(felt, normals, implicit).map_err(|e| PlanError::BadSetting {
        field: "implicit",
        reason: e.to_string(),
    })?;
    let mut best = (0, f64::NEG_INFINITY);
    for (k, g) in grasps.iter().enumerate() {
        let n = g.contacts.len().max(1) as f64;
        let sd: f64 = g
            .contacts
            .iter()
            .map(|c| u.sd(&Vector3::from(c.point)))
            .sum::<f64>()
            / n;
        if sd > best.1 {
            best = (k, sd);
        }
    }
    Ok(best.0)
}
