//! The hand stages, best first: palm pose, workspace, collision space,
//! inverse kinematics, clearance and forces, run on the assignments in the
//! order of the score known before them, in fixed chunks (so the answer is
//! the same on any number of threads) until enough grasps have passed.

use std::time::Instant;

use nalgebra::{Isometry3, Vector3};
use rayon::prelude::*;

use super::approach::approach;
use super::candidates::Candidate;
use super::closing::ClosingHand;
use super::config::PlanConfig;
use super::error::Result;
use super::fit_starts::kabsch;
use super::grasp_check::{clearance_fault, load_cases, ForceOutcome, ForceSetting, LoadCase};
use super::palm_fit::{fit, Toucher};
use super::palm_pamh::palm_poses;
use super::ranking::ScoreTerms;
use super::report::{ReasonCounts, StageReport};
use super::touch::{joint_term, Configuration};
use super::tuples::Tuple;
use super::Gripper;
use crate::hand::clearance::HandClearance;
use crate::hand::model::HandModel;
use crate::hand::skin::skin_below_table;
use crate::hand::workspace::Workspace;
use crate::object::queries::MeshQuery;
use crate::object::Analysis;

mod poses;
pub use poses::GENERIC_NORMAL_TOLERANCE;
use poses::{pose_chunk, Made, Seed};

/// Contacts of a tuple given to fingers: `fingers[k]` takes contact `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assignment {
    /// The tuple (candidate indices).
    pub tuple: Tuple,
    /// The finger of each contact.
    pub fingers: [usize; 3],
    /// Epsilon L1 of the contacts.
    pub epsilon: f64,
    /// The score's terms known so far.
    pub terms: ScoreTerms,
}

impl Assignment {
    /// The tuple's contact index for the PAMH's finger 1, finger 2 and
    /// thumb, in that order (the order of [`palm_poses`] and [`touch_at`]).
    pub fn pamh_order(&self) -> [usize; 3] {
        [1usize, 2, 0].map(|f| self.fingers.iter().position(|&x| x == f).unwrap_or(0))
    }
}

/// A grasp that passed every stage.
#[derive(Debug, Clone)]
pub struct Accepted {
    /// Palm pose and joints; touches in the tuple's contact order.
    pub config: Configuration,
    /// The contacts, in the tuple's order: the tuple's candidates, or
    /// where the fingers closed onto the object ([`super::closing`]).
    pub contacts: [Candidate; 3],
    /// The open hand it closes from ([`super::approach`]).
    pub preshape: Vec<f64>,
    /// The force stage's answer.
    pub forces: ForceOutcome,
    /// The terms of its score.
    pub terms: ScoreTerms,
    /// Pairs of fingers in the collision space.
    pub collision_pairs: usize,
}

impl Accepted {
    /// Its score.
    pub fn score(&self, w: &super::Weights) -> f64 {
        self.terms.score(w)
    }

    /// Its contact points, in the tuple's order.
    pub fn points(&self) -> Vec<Vector3<f64>> {
        self.contacts.iter().map(|c| c.point).collect()
    }
}

/// What the hand stages need.
pub struct SearchContext<'a> {
    /// The hand.
    pub gripper: Gripper<'a>,
    /// Settings.
    pub cfg: &'a PlanConfig,
    /// The object.
    pub analysis: &'a Analysis,
    /// The candidates the tuples index.
    pub candidates: &'a [Candidate],
    /// Each finger's pads on round links, distal first.
    pub touch: &'a [Vec<Toucher>],
    /// Vertices of the object's convex hull.
    pub hull: &'a [Vector3<f64>],
    /// The object's mesh for the clearance.
    pub query: &'a MeshQuery,
    /// The object frame in the table frame.
    pub on_table: Isometry3<f64>,
    /// The hand's workspace.
    pub workspace: &'a Workspace,
    /// The hand prepared for clearance.
    pub clearance: &'a HandClearance,
    /// The largest digit radius.
    pub radius: f64,
    /// Any hand but the PAMH, prepared for closing onto the object.
    pub closing: Option<&'a ClosingHand<'a>>,
}

impl SearchContext<'_> {
    /// The force stage's setting for `contacts` (object frame, touch order)
    /// under `cases`, with the drives' `torque_limits`.
    pub fn force_setting<'b>(
        &'b self,
        contacts: &'b [(Vector3<f64>, Vector3<f64>)],
        cases: &'b [LoadCase],
        torque_limits: &'b [f64],
    ) -> ForceSetting<'b> {
        ForceSetting {
            hand: self.gripper.model(),
            contacts,
            mu: self.cfg.mu,
            model: self.cfg.model,
            com: self.analysis.center_of_mass,
            on_table: self.on_table,
            cases,
            min_normal: self.cfg.min_normal_force,
            max_normal: self.cfg.max_normal_force,
            torque_limits,
        }
    }
}

/// The PAMH's finger of each contact: the pair to fingers 1 and 2 (both
/// ways), the third to the thumb.
const PAMH_ORDERS: [[usize; 3]; 2] = [[1, 2, 0], [2, 1, 0]];

/// Largest angle (rad) between a finger's pad normal (joints at a quarter
/// of their ranges) and its contact's normal after the best common
/// rotation, for an order of fingers to be kept (any hand but the PAMH).
const FACING_ANGLE: f64 = 1.0;

/// The orders of fingers worth trying for a tuple.
pub fn assignments(gripper: Gripper) -> Vec<[usize; 3]> {
    match gripper {
        Gripper::Pamh(_) => PAMH_ORDERS.to_vec(),
        // Every order: the closing (super::closing) places the palm for
        // any of them; the optimiser runs on those that face the contacts.
        Gripper::Model(_) => PERMUTATIONS.to_vec(),
    }
}

/// The six orders of three fingers.
const PERMUTATIONS: [[usize; 3]; 6] = [
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 0, 1],
    [2, 1, 0],
];

/// Whether the pads of `fingers` (joints at a quarter of their ranges)
/// can be turned onto the normals of tuple `t` within [`FACING_ANGLE`]
/// (Wahba's problem, by Kabsch's fit): the optimiser's precondition.
fn faces(
    hand: &HandModel,
    touch: &[Vec<Toucher>],
    c: &[Candidate],
    t: &Tuple,
    fingers: &[usize; 3],
) -> bool {
    // A quarter of every range: the open hand the optimiser also starts
    // from (at mid-range curled fingers face the palm).
    let q: Vec<f64> = hand
        .limits()
        .iter()
        .map(|(lo, hi)| lo + 0.25 * (hi - lo))
        .collect();
    let Ok(poses) = hand.link_poses(&q) else {
        return false;
    };
    let m: Vec<Vector3<f64>> = fingers
        .iter()
        .map(|&f| poses[touch[f][0].link].rotation * touch[f][0].normal)
        .collect();
    let n: Vec<Vector3<f64>> = t.iter().map(|&k| c[k].normal).collect();
    let zero = [Vector3::zeros(); 3];
    let (r, _) = kabsch(&zero, &zero, &m, &n, 1.0);
    let worst = m
        .iter()
        .zip(&n)
        .map(|(a, b)| (r * a).dot(b).clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    worst <= FACING_ANGLE
}

/// Counts of one lazy stage.
#[derive(Debug, Default, Clone)]
struct Count {
    /// Configurations made (the inverse-kinematics stage only).
    configurations: usize,
    input: usize,
    output: usize,
    not_tried: usize,
    reasons: ReasonCounts,
    seconds: f64,
}

impl Count {
    fn merge(&mut self, o: Count) {
        self.configurations += o.configurations;
        self.input += o.input;
        self.output += o.output;
        self.not_tried += o.not_tried;
        self.reasons = std::mem::take(&mut self.reasons).merge(o.reasons);
        self.seconds += o.seconds;
    }
}

const PALM: usize = 0;
const WORKSPACE: usize = 1;
const CSPACE: usize = 2;
const IK: usize = 3;
const CLEAR: usize = 4;
const FORCES: usize = 5;
const NAMES: [(&str, &str); 6] = [
    ("palm pose", "assignments"),
    ("workspace", "palm poses"),
    ("collision space", "palm poses"),
    ("inverse kinematics", "palm poses"),
    ("clearance", "configurations"),
    ("forces", "configurations"),
];

/// Most configurations of one assignment given to the clearance stage.
const MAX_TRIES: usize = 8;
/// Palm poses of one assignment taken through workspace and inverse
/// kinematics at a time; the first grasp found ends the assignment.
const POSE_CHUNK: usize = 64;
/// Assignments per chunk.
const CHUNK: usize = 16;

/// Runs the hand stages on `assignments` best first.
pub fn search(
    ctx: &SearchContext,
    assignments: &[Assignment],
) -> Result<(Vec<Accepted>, Vec<StageReport>)> {
    let cfg = ctx.cfg;
    let cases = load_cases(
        cfg.goal,
        ctx.analysis.mass,
        &cfg.task_wrenches,
        cfg.disturbance,
    );
    let target = if cfg.oversample == 0 {
        usize::MAX
    } else {
        cfg.top.saturating_mul(cfg.oversample)
    };
    let mut counts: Vec<Count> = vec![Count::default(); 6];
    let mut accepted = Vec::new();
    let mut next = 0;
    let limit = match ctx.gripper {
        Gripper::Pamh(_) => assignments.len(),
        Gripper::Model(_) => assignments.len().min(cfg.max_fits),
    };
    while next < limit && accepted.len() < target {
        let end = (next + CHUNK).min(limit);
        let outs: Vec<Result<(Vec<Count>, Vec<Accepted>)>> = assignments[next..end]
            .par_iter()
            .map(|a| try_assignment(ctx, &cases, a))
            .collect();
        for o in outs {
            let (c, acc) = o?;
            for (k, ck) in c.into_iter().enumerate() {
                counts[k].merge(ck);
            }
            accepted.extend(acc);
        }
        next = end;
    }
    counts[PALM].not_tried += assignments.len() - next;
    let reports = counts
        .into_iter()
        .enumerate()
        .map(|(k, c)| {
            let reasons = c.reasons.commonest();
            StageReport {
                name: NAMES[k].0,
                unit: NAMES[k].1,
                input: c.input,
                output: c.output,
                not_tried: c.not_tried,
                seconds: Some(c.seconds),
                reasons,
                note: match k {
                    PALM => Some(
                        "the hand stages run best first; their seconds are summed over threads"
                            .to_string(),
                    ),
                    IK => Some(format!(
                        "{} configurations from the palm poses that passed",
                        c.configurations
                    )),
                    _ => None,
                },
            }
        })
        .collect();
    Ok((accepted, reports))
}

fn timed<T>(count: &mut Count, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = f();
    count.seconds += t.elapsed().as_secs_f64();
    out
}

/// The hand stages on one assignment: the first configuration that passes
/// them all, with the counts.
fn try_assignment(
    ctx: &SearchContext,
    cases: &[LoadCase],
    asg: &Assignment,
) -> Result<(Vec<Count>, Vec<Accepted>)> {
    let mut n: Vec<Count> = vec![Count::default(); 6];
    let c = ctx.candidates;
    let pts: [Vector3<f64>; 3] = std::array::from_fn(|k| c[asg.tuple[k]].point);
    let nrm: [Vector3<f64>; 3] = std::array::from_fn(|k| c[asg.tuple[k]].normal);
    // Palm pose.
    n[PALM].input = 1;
    let poses: Vec<Seed> = timed(&mut n[PALM], || -> Result<Vec<Seed>> {
        Ok(match ctx.gripper {
            Gripper::Pamh(pamh) => {
                let by_finger = asg.pamh_order();
                let fp = by_finger.map(|k| pts[k]);
                let fnrm = by_finger.map(|k| nrm[k]);
                palm_poses(pamh, &fp, &fnrm, ctx.radius)
                    .into_iter()
                    .filter(|p| (ctx.on_table * p).translation.vector.z > 0.0)
                    .map(Seed::Solved)
                    .collect()
            }
            Gripper::Model(hand) => {
                let mut out = Vec::new();
                let tuple = &asg.tuple;
                if faces(hand, ctx.touch, c, tuple, &asg.fingers) {
                    for set in 0..2 {
                        let tl: Vec<&Toucher> = asg
                            .fingers
                            .iter()
                            .map(|&f| ctx.touch[f].get(set).unwrap_or(&ctx.touch[f][0]))
                            .collect();
                        if let Some(conf) = fit(hand, &tl, &pts, &nrm, &ctx.on_table) {
                            if (ctx.on_table * conf.palm).translation.vector.z > 0.0 {
                                out.push(Seed::Fitted(conf));
                                break;
                            }
                        }
                    }
                }
                if let Some(closing) = ctx.closing {
                    let com = ctx.analysis.center_of_mass;
                    for p in closing.placements(&pts, &nrm, &asg.fingers, &com, ctx.query)? {
                        if (ctx.on_table * p.palm).translation.vector.z > 0.0 {
                            out.push(Seed::Closing(p));
                        }
                    }
                }
                out
            }
        })
    })?;
    if poses.is_empty() {
        n[PALM]
            .reasons
            .add("no palm pose above the table touches every contact");
        return Ok((n, Vec::new()));
    }
    n[PALM].output = 1;
    // The hand stages on the palm poses in chunks: the first grasp found
    // ends the assignment.
    let tuple_contacts: [Candidate; 3] = asg.tuple.map(|k| c[k]);
    let feet: Vec<(usize, Vector3<f64>)> = (0..3)
        .map(|k| (asg.fingers[k], pts[k] - nrm[k] * ctx.radius))
        .collect();
    let hand = ctx.gripper.model();
    let contacts: Vec<(Vector3<f64>, Vector3<f64>)> = (0..3).map(|k| (pts[k], nrm[k])).collect();
    let torque_limits = hand.drive_torque_limits();
    let setting = ctx.force_setting(&contacts, cases, &torque_limits);
    let limits = hand.limits();
    let total_poses = poses.len();
    // Best first, one grasp per assignment, at most MAX_TRIES clearance
    // checks; exhaustive (oversample 0), every configuration and every
    // grasp it holds.
    let exhaustive = ctx.cfg.oversample == 0;
    let max_tries = if exhaustive { usize::MAX } else { MAX_TRIES };
    let mut found: Vec<Accepted> = Vec::new();
    let mut tries = 0;
    let mut seen = 0;
    let mut rest = poses.into_iter();
    loop {
        let chunk: Vec<_> = rest.by_ref().take(POSE_CHUNK).collect();
        if chunk.is_empty() || tries >= max_tries {
            n[WORKSPACE].not_tried += total_poses - seen;
            break;
        }
        seen += chunk.len();
        let configs = pose_chunk(ctx, asg, &pts, &nrm, &feet, chunk, &mut n)?;
        let mut scored: Vec<(f64, Configuration, usize, Option<Made>)> = configs
            .into_iter()
            .map(|(cf, cs, made)| (joint_term(&limits, &cf.joints), cf, cs, made))
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        // Clearance and forces, best joints first.
        let total = scored.len();
        for (k, (jt, cf, cs, made)) in scored.into_iter().enumerate() {
            if tries >= max_tries {
                n[CLEAR].not_tried += total - k;
                break;
            }
            tries += 1;
            n[CLEAR].input += 1;
            let fault = timed(&mut n[CLEAR], || {
                clearance_fault(
                    ctx.clearance,
                    &cf,
                    ctx.query,
                    &ctx.on_table,
                    ctx.cfg.penetration_tolerance,
                )
            })?;
            if let Some(r) = fault {
                n[CLEAR].reasons.add(r);
                continue;
            }
            let preshape = timed(&mut n[CLEAR], || {
                approach(
                    ctx.clearance,
                    &cf,
                    ctx.query,
                    &ctx.on_table,
                    ctx.cfg.penetration_tolerance,
                )
            })?;
            let preshape = match preshape {
                Ok(p) => p,
                Err(r) => {
                    n[CLEAR].reasons.add(r);
                    continue;
                }
            };
            // The taxels' skin is solid too (hand::skin): at the grasp and
            // the preshape no plate may reach into the table.
            let skin_in_table = timed(&mut n[CLEAR], || -> Result<bool> {
                for q in [&cf.joints, &preshape] {
                    if skin_below_table(hand, q, &cf.palm, &ctx.on_table)?.is_some() {
                        return Ok(true);
                    }
                }
                Ok(false)
            })?;
            if skin_in_table {
                n[CLEAR]
                    .reasons
                    .add("a taxel's skin would reach into the table");
                continue;
            }
            n[CLEAR].output += 1;
            n[FORCES].input += 1;
            let f = match &made {
                None => timed(&mut n[FORCES], || setting.forces_verdict(&cf))?,
                Some(m) => {
                    let mc: Vec<(Vector3<f64>, Vector3<f64>)> =
                        m.contacts.iter().map(|c| (c.point, c.normal)).collect();
                    let s = ctx.force_setting(&mc, cases, &torque_limits);
                    timed(&mut n[FORCES], || s.forces_verdict(&cf))?
                }
            };
            match f {
                Err(r) => n[FORCES].reasons.add(&r),
                Ok(outcome) => {
                    n[FORCES].output += 1;
                    let span = 0.5 * (ctx.cfg.max_normal_force - ctx.cfg.min_normal_force);
                    let base = made.as_ref().map_or(asg.terms, |m| m.terms);
                    let terms = ScoreTerms {
                        joints: jt,
                        force_margin: (outcome.margin() / span).clamp(0.0, 1.0),
                        ..base
                    };
                    found.push(Accepted {
                        preshape,
                        contacts: made.as_ref().map_or(tuple_contacts, |m| m.contacts),
                        config: cf,
                        forces: outcome,
                        terms,
                        collision_pairs: cs,
                    });
                    if !exhaustive {
                        n[CLEAR].not_tried += total - k - 1;
                        n[WORKSPACE].not_tried += total_poses - seen;
                        return Ok((n, found));
                    }
                }
            }
        }
    }
    Ok((n, found))
}
