//! Executing a grasp against the object's true mesh. From the preshape,
//! every finger closes along the straight joint path to its planned
//! angles, and on past them by up to `overshoot` of the way:
//!
//! 1. under position control, a guarded move by conservative advancement,
//!    in steps that move no point of the finger farther than its clearance,
//!    or `max_travel` when closer (so a part thicker than that cannot be
//!    tunnelled through), until one of the finger's links touches the
//!    object or one of its taxels reads a pressure; the touch is then found
//!    to a micrometre by bisection;
//! 2. under force control, on until the force its taxels read
//!    ([`super::taxels`]) reaches `target_force`, or the skin is pressed
//!    `max_depth` deep without it (the finger touches where no taxel is).
//!
//! Fingers stop on contact independently; links other than the planned
//! ones may touch (an enveloping grasp), and every touching link is
//! reported. Joints shared by several fingers (a spread joint) go straight
//! to their planned value.

use nalgebra::Isometry3;
use serde::Serialize;

use super::taxels::{
    finger_force, finger_force_and_clearance, read_finger_taxels, read_taxels, SkinModel,
    TaxelReading,
};
use crate::hand::collision::{prepare_links, LinkShape};
use crate::hand::error::{HandError, Result};
use crate::hand::link_object::{object_penetrates, object_separation};
use crate::hand::model::HandModel;
use crate::object::queries::MeshQuery;

/// How to execute.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExecuteOptions {
    /// Largest move of a finger's point in one guarded step (m).
    pub max_travel: f64,
    /// How far past the planned angles a finger may close, as a share of
    /// the way from the preshape.
    pub overshoot: f64,
    /// Normal force each finger closes to (N).
    pub target_force: f64,
    /// Deepest the skin may be pressed (m).
    pub max_depth: f64,
    /// The skin and its taxels.
    pub skin: SkinModel,
    /// Seed of the taxels' noise.
    pub seed: u64,
}

impl Default for ExecuteOptions {
    fn default() -> Self {
        ExecuteOptions {
            max_travel: 0.0005,
            overshoot: 0.5,
            target_force: 0.5,
            max_depth: 0.001,
            skin: SkinModel::default(),
            seed: 0,
        }
    }
}

/// How a finger's closing ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FingerOutcome {
    /// It touched and its taxels read the target force.
    Squeezing,
    /// It closed to the end of its path without touching.
    NoContact,
    /// It touched, but its taxels read less than the target force when the
    /// skin was pressed `max_depth` deep or the path ended: it touches
    /// where no taxel is, or only at a taxel's edge.
    OffTaxels,
    /// Its taxels read the target force, but one of its links touches the
    /// object where none of that link's taxels reads (a digit's round side
    /// or end, where the planar arrays do not reach): the force there is
    /// not felt, so the servo's torque is not the felt forces' (a rigid
    /// digit would be stopped there, or push the object).
    UnfeltTouch,
}

/// One finger's closing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FingerRun {
    /// The finger.
    pub finger: String,
    /// How it ended.
    pub outcome: FingerOutcome,
    /// Where on its path it stopped (0 the preshape, 1 the planned angles).
    pub path: f64,
    /// Where it first touched, if it did.
    pub touched_at: Option<f64>,
    /// The force its taxels read at the end (N).
    pub force: f64,
    /// Its links touching the object at the end.
    pub touching: Vec<String>,
    /// Those of them with no lit taxel of their own
    /// ([`FingerOutcome::UnfeltTouch`]).
    pub unfelt: Vec<String>,
}

/// An executed grasp.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Execution {
    /// The joint angles reached, joint-vector order.
    pub joints: Vec<f64>,
    /// Per finger.
    pub fingers: Vec<FingerRun>,
    /// Every taxel's reading at the end.
    pub taxels: Vec<TaxelReading>,
}

struct Runner<'a> {
    hand: &'a HandModel,
    shapes: Vec<Vec<LinkShape>>,
    palm: Isometry3<f64>,
    object: &'a MeshQuery,
    pre: &'a [f64],
    target: &'a [f64],
    owner: Vec<Option<usize>>,
    opts: &'a ExecuteOptions,
}

impl Runner<'_> {
    /// The joints with finger `f` at `s` on its path and the others at `at`.
    fn joints(&self, at: &[f64], f: usize, s: f64) -> Vec<f64> {
        let mut paths = at.to_vec();
        paths[f] = s;
        self.joints_at(&paths)
    }

    /// The joints with every finger at its point of `paths`.
    fn joints_at(&self, paths: &[f64]) -> Vec<f64> {
        let mut q: Vec<f64> = (0..self.pre.len())
            .map(|k| match self.owner[k] {
                Some(g) => self.pre[k] + paths[g] * (self.target[k] - self.pre[k]),
                None => self.target[k],
            })
            .collect();
        self.hand.clamp(&mut q);
        q
    }

    /// The deepest penetration of finger `f`'s links into the object (m,
    /// 0 when apart) and the links within a micrometre of it.
    fn depth(&self, q: &[f64], f: usize) -> Result<(f64, Vec<String>)> {
        let (deepest, _, touching) = self.gap(q, f)?;
        Ok((deepest, touching))
    }

    /// The deepest penetration, the smallest signed distance and the links
    /// within a micrometre, of finger `f`'s links against the object.
    fn gap(&self, q: &[f64], f: usize) -> Result<(f64, f64, Vec<String>)> {
        let poses = self.hand.link_poses(q)?;
        let mut deepest: f64 = 0.0;
        let mut smallest = f64::INFINITY;
        let mut touching = Vec::new();
        for l in self.hand.finger_links(f) {
            let w = self.palm * poses[l];
            let mut nearest = f64::INFINITY;
            for s in &self.shapes[l] {
                nearest = nearest.min(object_separation(&w, s, self.object)?.signed_distance);
            }
            deepest = deepest.max(-nearest);
            smallest = smallest.min(nearest);
            if nearest < 1e-6 {
                touching.push(self.hand.links[l].name.clone());
            }
        }
        Ok((deepest, smallest, touching))
    }

    /// Whether a link of finger `f` goes deeper than `depth` into the
    /// object at `q` (the clearance verdict's test: no distance measured).
    fn penetrates(&self, q: &[f64], f: usize, depth: f64) -> Result<bool> {
        let poses = self.hand.link_poses(q)?;
        for l in self.hand.finger_links(f) {
            let w = self.palm * poses[l];
            for s in &self.shapes[l] {
                if object_penetrates(&w, s, self.object, depth)? {
                    return Ok(true);
                }
            }
        }
        Ok(false)
    }

    /// Whether finger `f` touches the object at `q`: a link in it, or a
    /// taxel reading (the planar arrays stand a little off the round
    /// digits at their sides, so the skin can meet the object first).
    fn touches(&self, q: &[f64], f: usize) -> Result<bool> {
        if self.penetrates(q, f, 0.0)? {
            return Ok(true);
        }
        let o = self.opts;
        let force = finger_force(self.hand, q, &self.palm, self.object, &o.skin, o.seed, f)?;
        Ok(force > 0.0)
    }

    /// The force finger `f`'s taxels read at `q` (N).
    fn force(&self, q: &[f64], f: usize) -> Result<f64> {
        let o = self.opts;
        let r = read_finger_taxels(self.hand, q, &self.palm, self.object, &o.skin, o.seed, f)?;
        Ok(r.iter().map(|t| t.force).sum())
    }

    /// A bound on how fast a point of finger `f` moves along its path (m
    /// per unit of path): its joints' travel times the longest lever, the
    /// chain's joint offsets and tip plus how far its shapes and its
    /// taxels reach from their links' origins.
    fn speed(&self, f: usize) -> f64 {
        let hand = self.hand;
        let finger = &hand.fingers[f];
        let mut lever = finger.tip_point.norm();
        let mut link = finger.tip_link;
        while let Some(j) = hand.parent_joint[link] {
            lever += hand.joints[j].origin.translation.vector.norm();
            link = hand.joints[j].parent;
        }
        let links = hand.finger_links(f);
        let shapes = links
            .iter()
            .flat_map(|&l| hand.links[l].shapes.iter())
            .filter_map(|s| s.core())
            .map(|(a, b, r)| a.norm().max(b.norm()) + r);
        let taxels = hand
            .taxels
            .iter()
            .filter(|t| t.finger == f)
            .map(|t| t.position.norm() + 0.5 * (t.size[0].powi(2) + t.size[1].powi(2)).sqrt());
        let extent = shapes.chain(taxels).fold(0.0, f64::max);
        let turn: f64 = (0..self.pre.len())
            .filter(|&k| self.owner[k] == Some(f))
            .map(|k| (self.target[k] - self.pre[k]).abs())
            .sum();
        (lever + extent) * turn
    }

    fn close(&self, at: &[f64], f: usize) -> Result<FingerRun> {
        let end = 1.0 + self.opts.overshoot;
        let speed = self.speed(f).max(1e-12);
        let name = self.hand.fingers[f].name.clone();
        // 1. The guarded move, by conservative advancement (Mirtich, 1996):
        // each step moves no point farther than the finger's clearance (or
        // `max_travel` when closer), so no part of the object thicker than
        // `max_travel` is passed through.
        let mut free = 0.0;
        let mut hit = None;
        let mut s = 0.0;
        loop {
            let q = self.joints(at, f, s);
            let (deepest, smallest, _) = self.gap(&q, f)?;
            let o = self.opts;
            let (force, skin) = finger_force_and_clearance(
                self.hand,
                &q,
                &self.palm,
                self.object,
                &o.skin,
                o.seed,
                f,
            )?;
            if deepest > 0.0 || force > 0.0 {
                hit = Some(s);
                break;
            }
            free = s;
            if s >= end {
                break;
            }
            let travel = smallest.min(skin).max(self.opts.max_travel);
            s = (s + travel / speed).min(end);
        }
        let Some(mut inside) = hit else {
            return Ok(FingerRun {
                finger: name,
                outcome: FingerOutcome::NoContact,
                path: end,
                touched_at: None,
                force: 0.0,
                touching: Vec::new(),
                unfelt: Vec::new(),
            });
        };
        for _ in 0..40 {
            let mid = 0.5 * (free + inside);
            if self.touches(&self.joints(at, f, mid), f)? {
                inside = mid;
            } else {
                free = mid;
            }
            if (inside - free) * speed < 1e-6 {
                break;
            }
        }
        let touch = free;
        // 2. The force servo: the first path point that reads the target
        // force, or gives up at the depth limit or the path's end.
        let fine = self.opts.max_travel / speed / 8.0;
        let (mut lo, mut hi) = (touch, None);
        let mut s = touch;
        while s < end {
            s = (s + fine).min(end);
            let q = self.joints(at, f, s);
            if self.force(&q, f)? >= self.opts.target_force {
                hi = Some(s);
                break;
            }
            if self.penetrates(&q, f, self.opts.max_depth)? {
                break;
            }
            lo = s;
        }
        let (stop, outcome) = match hi {
            Some(mut hi) => {
                // The force grows about linearly with the path once the
                // skin is pressed (a Winkler skin): regula falsi (the
                // Illinois variant) to 1 % of the target.
                let goal = self.opts.target_force;
                let mut f_lo = self.force(&self.joints(at, f, lo), f)? - goal;
                let mut f_hi = self.force(&self.joints(at, f, hi), f)? - goal;
                let mut side = 0;
                for _ in 0..30 {
                    if f_hi.abs() <= 0.01 * goal || hi - lo < 1e-9 {
                        break;
                    }
                    let mid = if f_hi > f_lo {
                        (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
                    } else {
                        0.5 * (lo + hi)
                    };
                    let f_mid = self.force(&self.joints(at, f, mid), f)? - goal;
                    if f_mid >= 0.0 {
                        (hi, f_hi) = (mid, f_mid);
                        if side == 1 {
                            f_lo *= 0.5;
                        }
                        side = 1;
                    } else {
                        (lo, f_lo) = (mid, f_mid);
                        if side == -1 {
                            f_hi *= 0.5;
                        }
                        side = -1;
                    }
                }
                (hi, FingerOutcome::Squeezing)
            }
            None => (lo, FingerOutcome::OffTaxels),
        };
        let q = self.joints(at, f, stop);
        let o = self.opts;
        let read = read_finger_taxels(self.hand, &q, &self.palm, self.object, &o.skin, o.seed, f)?;
        let touching = self.depth(&q, f)?.1;
        // Every touching link must be felt by a lit taxel of its own.
        let felt = |link: &String| {
            self.hand
                .taxels
                .iter()
                .filter(|t| t.finger == f)
                .zip(&read)
                .any(|(t, r)| r.force > 0.0 && &self.hand.links[t.link].name == link)
        };
        let unfelt: Vec<String> = touching.iter().filter(|l| !felt(l)).cloned().collect();
        let outcome = match outcome {
            FingerOutcome::Squeezing if !unfelt.is_empty() => FingerOutcome::UnfeltTouch,
            other => other,
        };
        Ok(FingerRun {
            finger: name,
            outcome,
            path: stop,
            touched_at: Some(touch),
            force: read.iter().map(|t| t.force).sum(),
            touching,
            unfelt,
        })
    }
}

/// Executes the grasp from `preshape` to `target` (joint vectors) with the
/// palm at `palm` in the object frame, against `object` (built with
/// [`MeshQuery::new`]).
pub fn execute(
    hand: &HandModel,
    palm: &Isometry3<f64>,
    preshape: &[f64],
    target: &[f64],
    object: &MeshQuery,
    opts: &ExecuteOptions,
) -> Result<Execution> {
    let ok = opts.max_travel.is_finite()
        && opts.max_travel > 0.0
        && opts.overshoot.is_finite()
        && opts.overshoot >= 0.0
        && opts.target_force.is_finite()
        && opts.target_force > 0.0
        && opts.max_depth.is_finite()
        && opts.max_depth > 0.0;
    if !ok {
        return Err(HandError::BadArgument(format!(
            "bad execution options {opts:?}"
        )));
    }
    hand.check_joints(preshape)?;
    hand.check_joints(target)?;
    let runner = Runner {
        hand,
        shapes: prepare_links(hand)?,
        palm: *palm,
        object,
        pre: preshape,
        target,
        owner: hand.free_joint_fingers(),
        opts,
    };
    // Each finger closes with the others still open; then all together.
    let open = vec![0.0; hand.fingers.len()];
    let mut fingers = Vec::with_capacity(hand.fingers.len());
    for f in 0..hand.fingers.len() {
        fingers.push(runner.close(&open, f)?);
    }
    let paths: Vec<f64> = fingers.iter().map(|r| r.path).collect();
    let joints = runner.joints_at(&paths);
    let taxels = read_taxels(hand, &joints, palm, object, &opts.skin, opts.seed)?;
    Ok(Execution {
        joints,
        fingers,
        taxels,
    })
}
