//! The stages between a palm pose and a configuration: the workspace and
//! the palm's table test (eqs. 5-7), the collision space (eqs. 8-9) and
//! the inverse kinematics, on a chunk of palm poses; for a hand that
//! closes onto the object, the goal's test on the contacts it made.

use std::time::Instant;

use nalgebra::{Isometry3, Vector3};

use super::{timed, Assignment, Count, SearchContext, CSPACE, IK, WORKSPACE};
use crate::goal::Goal;
use crate::hand::model::HandModel;
use crate::object::queries::MeshQuery;
use crate::plan::approach::TABLE_CLEARANCE;
use crate::plan::candidates::{in_region, Candidate};
use crate::plan::closing::Placement;
use crate::plan::error::Result;
use crate::plan::felt::link_can_feel;
use crate::plan::grasp_check::{collision_space_pairs, in_workspace};
use crate::plan::palm_pamh::{palm_holds_vertex, touch_at};
use crate::plan::ranking::{centre_term, epsilon_term, novelty_term, ScoreTerms};
use crate::plan::restraint_stage::{plan_restraint_test, RestraintVerdict};
use crate::plan::touch::Configuration;
use crate::plan::Gripper;
use crate::restraint::contact::Contact;

/// A palm pose the palm-pose stage proposes.
pub(super) enum Seed {
    /// Solved in closed form (the PAMH); the inverse kinematics follows.
    Solved(Isometry3<f64>),
    /// Fitted by the optimiser, with its joints.
    Fitted(Configuration),
    /// Placed open over the tuple; the fingers close onto the object.
    Closing(Placement),
}

impl Seed {
    pub(super) fn palm(&self) -> &Isometry3<f64> {
        match self {
            Seed::Solved(p) => p,
            Seed::Fitted(c) => &c.palm,
            Seed::Closing(p) => &p.palm,
        }
    }
}

/// What a closing made: its contacts and the score's terms known for them.
pub(super) struct Made {
    pub(super) contacts: [Candidate; 3],
    pub(super) terms: ScoreTerms,
}

/// The pad radius of the surface score of a closing's contacts (m), as the
/// candidate stage scores its sites.
const PAD_RADIUS: f64 = 0.0075;

/// The goal's test on the contacts a closing made, and the score's terms
/// for them; `Err` names why they fail.
fn judge_made(
    ctx: &SearchContext,
    contacts: [Candidate; 3],
) -> Result<std::result::Result<Made, String>> {
    let cfg = ctx.cfg;
    let a = ctx.analysis;
    if let Some(region) = cfg.keep_free.as_ref() {
        for c in &contacts {
            if in_region(region, a, c.face, &c.point)? {
                return Ok(Err("a finger closes onto the region to keep free".into()));
            }
        }
    }
    let cs: Vec<Contact> = contacts
        .iter()
        .map(|c| Contact::new_unchecked(c.point, c.normal, cfg.mu))
        .collect();
    let verdict = plan_restraint_test(cfg, a, &cs);
    let epsilon = match verdict {
        RestraintVerdict::Fail(r) => return Ok(Err(format!("where the fingers close: {r}"))),
        RestraintVerdict::Pass { epsilon } => epsilon,
    };
    let pts: Vec<Vector3<f64>> = contacts.iter().map(|c| c.point).collect();
    let terms = ScoreTerms {
        epsilon: epsilon_term(epsilon),
        force_margin: 1.0,
        centre: centre_term(a, &pts),
        surface: contacts.iter().map(|c| c.surface).sum::<f64>() / 3.0,
        joints: 1.0,
        novelty: novelty_term(&cfg.felt, &pts),
    };
    Ok(Ok(Made { contacts, terms }))
}

/// Workspace, collision space and inverse kinematics on a chunk of palm
/// poses: the configurations that touch every contact, with their count of
/// finger pairs in the collision space and, for a closing, the contacts it
/// made. A closing's placement passes the workspace test: its fingers go
/// where they touch, not to the tuple's contacts.
#[allow(clippy::too_many_arguments)]
pub(super) fn pose_chunk(
    ctx: &SearchContext,
    asg: &Assignment,
    pts: &[Vector3<f64>; 3],
    nrm: &[Vector3<f64>; 3],
    feet: &[(usize, Vector3<f64>)],
    poses: Vec<Seed>,
    n: &mut [Count],
) -> Result<Vec<(Configuration, usize, Option<Made>)>> {
    n[WORKSPACE].input += poses.len();
    let before = poses.len();
    let mut held = 0;
    let poses: Vec<Seed> = timed(&mut n[WORKSPACE], || {
        poses
            .into_iter()
            .filter(|s| {
                matches!(s, Seed::Closing(_)) || in_workspace(ctx.workspace, s.palm(), feet)
            })
            .filter(|s| {
                // The PAMH's solved palm poses: the palm plate must not
                // hold the object (a quick test on the hull's vertices).
                let holds = match (ctx.gripper, s) {
                    (Gripper::Pamh(pamh), Seed::Solved(palm)) => {
                        palm_holds_vertex(pamh, palm, ctx.hull)
                    }
                    _ => false,
                };
                held += usize::from(holds);
                !holds
            })
            .collect()
    });
    // The palm and the links bolted to it are placed by the palm pose
    // alone: the table test on them, before the inverse kinematics, at the
    // strictest height the later stages ask for (the approach's
    // TABLE_CLEARANCE, less the penetration tolerance); they would refuse
    // the same configurations, and the clearance leaves these links out
    // (HandClearance::with_rigid_links_on_table_checked, plan::pipeline).
    let mut in_table = 0;
    let mut kept = Vec::with_capacity(poses.len());
    let allowed = ctx.cfg.penetration_tolerance - TABLE_CLEARANCE;
    timed(&mut n[WORKSPACE], || -> Result<()> {
        for s in poses {
            let clear = ctx
                .clearance
                .rigid_clear_of_table(s.palm(), &ctx.on_table, allowed)?;
            if clear {
                kept.push(s);
            } else {
                in_table += 1;
            }
        }
        Ok(())
    })?;
    let poses = kept;
    n[WORKSPACE].output += poses.len();
    let reasons = &mut n[WORKSPACE].reasons;
    reasons.add_many(
        "a contact outside its finger's workspace (eqs. 5-7)",
        before - poses.len() - held - in_table,
    );
    reasons.add_many("the palm plate would hold the object", held);
    reasons.add_many("the palm would penetrate the table", in_table);
    n[CSPACE].input += poses.len();
    let pairs: Vec<usize> = timed(&mut n[CSPACE], || {
        poses
            .iter()
            .map(|s| collision_space_pairs(ctx.workspace, s.palm(), feet))
            .collect()
    });
    n[CSPACE].output += poses.len();
    n[IK].input += poses.len();
    let mut configs: Vec<(Configuration, usize, Option<Made>)> = Vec::new();
    let ik_start = Instant::now();
    let by_finger = asg.pamh_order();
    let fp = by_finger.map(|k| pts[k]);
    let fnrm = by_finger.map(|k| nrm[k]);
    for (seed, cs) in poses.into_iter().zip(pairs) {
        let mut why: String = "a finger cannot touch its contact with its surface".into();
        let found: Vec<(Configuration, Option<Made>)> = match (ctx.gripper, seed) {
            (Gripper::Pamh(pamh), seed) => {
                let mut list = touch_at(pamh, seed.palm(), &fp, &fnrm)?;
                // Touches back into the tuple's order.
                for cf in &mut list {
                    let mut t = cf.touches.clone();
                    for (slot, &k) in by_finger.iter().enumerate() {
                        t[k] = cf.touches[slot].clone();
                    }
                    cf.touches = t;
                }
                list.into_iter().map(|c| (c, None)).collect()
            }
            (Gripper::Model(_), Seed::Fitted(cf))
                if cf.normal_error <= GENERIC_NORMAL_TOLERANCE =>
            {
                vec![(cf, None)]
            }
            (Gripper::Model(_), Seed::Closing(p)) => match ctx.closing {
                None => Vec::new(),
                Some(closing) => {
                    match closing.close(&p, &asg.fingers, ctx.query, ctx.analysis, PAD_RADIUS)? {
                        Err(r) => {
                            why = r.into();
                            Vec::new()
                        }
                        Ok(closed) => match judge_made(ctx, closed.contacts)? {
                            Err(r) => {
                                why = r;
                                Vec::new()
                            }
                            Ok(made) => vec![(closed.config, Some(made))],
                        },
                    }
                }
            },
            _ => Vec::new(),
        };
        // For the PAMH's `feel`, every touch must be felt (plan::felt). Any
        // other hand's taxels may cover little of its links (the
        // Barrett-like hand's only the distal pads): not applied there.
        let sensed = matches!(ctx.gripper, Gripper::Pamh(_)) && ctx.cfg.goal == Goal::Feel;
        let found = if sensed {
            let touched = !found.is_empty();
            let mut felt = Vec::with_capacity(found.len());
            for (cf, made) in found {
                if felt_everywhere(ctx.gripper.model(), &cf, ctx.query)? {
                    felt.push((cf, made));
                }
            }
            if touched && felt.is_empty() {
                why = "a contact lies where no taxel would feel it".into();
            }
            felt
        } else {
            found
        };
        if found.is_empty() {
            n[IK].reasons.add(&why);
        } else {
            n[IK].output += 1;
        }
        configs.extend(found.into_iter().map(|(f, m)| (f, cs, m)));
    }
    n[IK].seconds += ik_start.elapsed().as_secs_f64();
    n[IK].configurations += configs.len();
    Ok(configs)
}

/// Whether every touching link of `cf` can feel the object
/// ([`link_can_feel`]: a taxel of its body within a millimetre of the mesh).
fn felt_everywhere(hand: &HandModel, cf: &Configuration, object: &MeshQuery) -> Result<bool> {
    let links = hand.link_poses(&cf.joints)?;
    Ok(cf
        .touches
        .iter()
        .all(|t| link_can_feel(hand, &links, &cf.palm, object, t.link)))
}

/// Normal tolerance of the optimiser's touches (rad): a round link's side
/// turns freely about its axis; only a cylinder's tilt along its axis
/// counts, and up to 20 degrees of it is taken up by the pad's compliance.
pub const GENERIC_NORMAL_TOLERANCE: f64 = 0.35;
