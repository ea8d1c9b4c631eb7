//! The pipeline: the front stages (object, candidates, pairs, thirds,
//! restraint, assignment) run on everything; the hand stages run best
//! first in [`super::search`]; the chosen grasps are written out in
//! [`super::build`].

use std::time::Instant;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;

use super::build::build_grasp;
use super::candidates::{candidates, Candidate, CandidateInput};
use super::closing::ClosingHand;
use super::config::PlanConfig;
use super::error::{bad, PlanError, Result};
use super::palm_fit::touchers;
use super::ranking::{centre_term, distinct, epsilon_term, novelty_term, ScoreTerms};
use super::report::{PlanReport, StageTally};
use super::restraint_stage::{plan_restraint_test, RestraintVerdict};
use super::schema::{arr, Plan, PlanHand, PlanObject, Pose, PLAN_SCHEMA_VERSION};
use super::search::{search, Assignment, SearchContext};
use super::span::hand_span;
use super::tuples::{pair_angle, tuples, TupleLimits};
use super::Gripper;
use crate::hand::clearance::HandClearance;
use crate::object::queries::MeshQuery;
use crate::object::resting::convex_hull;
use crate::object::Analysis;
use crate::restraint::contact::Contact;

/// Scores closer than this rank as equal (then by the search's order).
const SCORE_RESOLUTION: f64 = 1e-9;

/// The object frame in the table frame for resting pose `index`.
fn pose_on_table(a: &Analysis, index: usize) -> Isometry3<f64> {
    let rp = &a.resting_poses[index];
    let r: Matrix3<f64> = rp.rotation_matrix();
    Isometry3::from_parts(
        Translation3::from(rp.translation),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&r)),
    )
}

/// Facet normals tried by [`least_width`].
const WIDTH_DIRECTIONS: usize = 512;

/// The least width of a convex hull: the smallest extent along a facet
/// normal (the least width of a polytope is attained at a facet normal or
/// between two edges; this is an upper bound within the edge case). On a
/// large hull the [`WIDTH_DIRECTIONS`] largest facets are tried.
fn least_width(hull: &crate::object::Mesh) -> f64 {
    let mut faces: Vec<usize> = (0..hull.faces.len()).collect();
    if faces.len() > WIDTH_DIRECTIONS {
        faces.sort_by(|&i, &j| {
            hull.face_area(j)
                .total_cmp(&hull.face_area(i))
                .then(i.cmp(&j))
        });
        faces.truncate(WIDTH_DIRECTIONS);
    }
    faces
        .into_iter()
        .map(|f| {
            let n = hull.face_normal(f);
            let (lo, hi) =
                hull.vertices
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        let t = v.dot(&n);
                        (lo.min(t), hi.max(t))
                    });
            hi - lo
        })
        .fold(f64::INFINITY, f64::min)
}

/// How far from the pair's line the third contact may lie: for the PAMH
/// the thumb's track radius plus what its digits lean out (30 degrees
/// over `L2 + L3`) and a digit radius; for other hands the span.
fn third_reach(gripper: Gripper, span: f64) -> f64 {
    match gripper {
        Gripper::Pamh(p) => {
            let q = &p.params;
            q.thumb_track_radius
                + 0.5 * (q.digit_lengths[1] + q.digit_lengths[2])
                + q.half_thickness
        }
        Gripper::Model(_) => span.max(0.05),
    }
}

/// Plans grasps of the analysed object `a` with `gripper` (see the module
/// [`super`] for the stages). An object that cannot be grasped gets an
/// empty plan whose report says why; errors are for bad settings.
pub fn plan(a: &Analysis, gripper: Gripper, cfg: &PlanConfig) -> Result<Plan> {
    cfg.validate()?;
    let start = Instant::now();
    let hand = gripper.model();
    if hand.fingers.len() < 3 {
        return Err(bad(
            "hand",
            format!(
                "the planner needs three fingers; {} has {}",
                hand.name,
                hand.fingers.len()
            ),
        ));
    }
    let pose_index = match cfg.rest {
        Some(i) if i >= a.resting_poses.len() => {
            return Err(PlanError::NoSuchPose {
                index: i,
                count: a.resting_poses.len(),
            })
        }
        Some(i) => i,
        None => a.default_pose.ok_or(PlanError::NoRestingPose)?,
    };
    let on_table = pose_on_table(a, pose_index);
    if matches!(cfg.keep_free, Some(super::FreeRegion::Handle)) && a.holes.is_empty() {
        return Err(PlanError::NoHandle);
    }
    let touch = touchers(hand);
    if touch.iter().take(3).any(|t| t.is_empty()) {
        return Err(bad(
            "hand",
            format!(
                "every finger of {} needs a pad on a capsule or cylinder link",
                hand.name
            ),
        ));
    }
    let radius = touch.iter().flatten().map(|t| t.radius).fold(0.0, f64::max);
    let span = hand_span(hand, &touch);
    let max_width = cfg.max_width.unwrap_or(span);
    let hull = convex_hull(&a.mesh)?;
    // The palm-pose stage's quick test needs only a sample of the hull.
    let stride = hull.vertices.len().div_ceil(64).max(1);
    let hull_points: Vec<Vector3<f64>> = hull.vertices.iter().step_by(stride).copied().collect();
    let mut stages = Vec::new();

    // 1. The object.
    let mut st = StageTally::start("object", "objects");
    st.take(1);
    let width = least_width(&hull);
    if a.mass > cfg.payload {
        st.reject(
            format!(
                "weighs {:.3} kg, more than the arm's payload of {:.3} kg",
                a.mass, cfg.payload
            ),
            1,
        );
    } else if width > max_width {
        st.reject(
            format!(
                "its least width {:.3} m exceeds the hand's span {:.3} m",
                width, max_width
            ),
            1,
        );
    } else {
        st.pass(1);
    }
    let object_ok = st.finish();
    let go_on = object_ok.output == 1;
    stages.push(object_ok);

    // 2. Candidates.
    let query = MeshQuery::new(&a.mesh)?;
    let mut st = StageTally::start("candidates", "contacts");
    let mut cands: Vec<Candidate> = Vec::new();
    if go_on {
        let input = CandidateInput {
            analysis: a,
            query: &query,
            on_table,
            min_height: radius + 0.001,
            pad_radius: 0.0075,
            keep_free: cfg.keep_free.as_ref(),
        };
        let (kept, total, dropped) = candidates(&input, cfg.max_candidates)?;
        st.take(total);
        for (r, n) in dropped {
            st.reject(r, n);
        }
        st.pass(kept.len());
        cands = kept;
    }
    stages.push(st.finish());

    // 3. Pairs and thirds.
    let limits = TupleLimits {
        pair_angle: match gripper {
            Gripper::Pamh(_) => pair_angle(cfg.mu),
            // A hand without opposed fingers grasps round objects as a
            // tripod: no pair is antipodal, each pair's line lies 30
            // degrees off the normals (the restraint stage then decides).
            Gripper::Model(_) => pair_angle(cfg.mu).max(50f64.to_radians()),
        },
        min_width: 0.002,
        max_width,
        third_reach: third_reach(gripper, span),
        third_spacing: 0.015,
        max_pairs: cfg.max_pairs,
        thirds_per_pair: cfg.thirds_per_pair,
        max_across: match gripper {
            Gripper::Pamh(_) => 0.7,
            Gripper::Model(_) => 1.0,
        },
    };
    let mut st = StageTally::start("pairs", "contact pairs");
    let (tuple_list, counts) = tuples(&cands, &limits);
    st.take(counts.pairs_examined);
    st.reject(
        "the line between them leaves a friction cone (not antipodal)",
        counts.not_antipodal,
    );
    st.reject("wider than the hand's span", counts.bad_width);
    st.reject(
        "a near copy of a better pair, or beyond max_pairs",
        counts.pairs_over_budget,
    );
    st.pass(counts.pairs);
    stages.push(st.finish());
    let mut st = StageTally::start("thirds", "pairs");
    st.take(counts.pairs);
    st.reject(
        "no third contact pushes across the pair within reach",
        counts.pairs_without_third,
    );
    st.pass(counts.pairs - counts.pairs_without_third);
    st.note(format!("{} tuples formed", tuple_list.len()));
    stages.push(st.finish());

    // 4. Restraint.
    let mut st = StageTally::start("restraint", "tuples");
    st.take(tuple_list.len());
    let contact = |k: usize| Contact::new_unchecked(cands[k].point, cands[k].normal, cfg.mu);
    let verdicts: Vec<RestraintVerdict> = tuple_list
        .par_iter()
        .map(|t| {
            let cs: Vec<Contact> = t.iter().map(|&k| contact(k)).collect();
            plan_restraint_test(cfg, a, &cs)
        })
        .collect();
    let weights = cfg.weights();
    let mut passed: Vec<(usize, f64, ScoreTerms)> = Vec::new();
    for (i, v) in verdicts.iter().enumerate() {
        match v {
            RestraintVerdict::Fail(r) => st.reject(*r, 1),
            RestraintVerdict::Pass { epsilon } => {
                let t = tuple_list[i];
                let pts: Vec<Vector3<f64>> = t.iter().map(|&k| cands[k].point).collect();
                let terms = ScoreTerms {
                    epsilon: epsilon_term(*epsilon),
                    force_margin: 1.0,
                    centre: centre_term(a, &pts),
                    surface: t.iter().map(|&k| cands[k].surface).sum::<f64>() / 3.0,
                    joints: 1.0,
                    novelty: novelty_term(&cfg.felt, &pts),
                };
                passed.push((i, *epsilon, terms));
            }
        }
    }
    st.pass(passed.len());
    stages.push(st.finish());
    passed.sort_by(|x, y| {
        y.2.prescore(&weights)
            .total_cmp(&x.2.prescore(&weights))
            .then(x.0.cmp(&y.0))
    });

    // 5. Assignment.
    let mut st = StageTally::start("assignment", "tuples");
    st.take(passed.len());
    let mut assignments: Vec<Assignment> = Vec::new();
    let mut assigned = 0;
    for (i, eps, terms) in &passed {
        let t = tuple_list[*i];
        let list = super::search::assignments(gripper);
        if list.is_empty() {
            st.reject("no finger order faces the contacts", 1);
        } else {
            assigned += 1;
        }
        for fingers in list {
            assignments.push(Assignment {
                tuple: t,
                fingers,
                epsilon: *eps,
                terms: *terms,
            });
        }
    }
    st.pass(assigned);
    st.note(format!(
        "{} assignments of contacts to fingers",
        assignments.len()
    ));
    stages.push(st.finish());

    // 6-10. The hand stages, best first.
    let workspace = super::workspace_cache::workspace_for(hand, cfg.workspace_resolution)?;
    let allowed = super::self_collision::built_in_contacts(hand, cfg.seed)?;
    let pairs: Vec<(&str, &str)> = allowed
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    // The search tests the palm against the table on every palm pose,
    // before the inverse kinematics, at the strictest height the later
    // stages ask for (plan::search): they leave the palm out.
    let clearance = HandClearance::with_allowed(hand, &pairs)?.with_rigid_links_on_table_checked();
    let closing = match gripper {
        Gripper::Pamh(_) => None,
        Gripper::Model(h) => Some(ClosingHand::new(h, a, &on_table)?),
    };

    let ctx = SearchContext {
        gripper,
        cfg,
        analysis: a,
        candidates: &cands,
        touch: &touch,
        hull: &hull_points,
        query: &query,
        on_table,
        workspace: &workspace,
        clearance: &clearance,
        radius,
        closing: closing.as_ref(),
    };
    let (accepted, hand_stages) = search(&ctx, &assignments)?;
    stages.extend(hand_stages);

    // 11. Ranking.
    let mut st = StageTally::start("ranking", "grasps");
    st.take(accepted.len());
    // Scores equal to SCORE_RESOLUTION rank by the order the search found
    // them, so that round-off (a moved or turned mesh) cannot swap grasps
    // that tie, such as mirror images on a symmetric object.
    let key = |i: usize| (accepted[i].score(&weights) / SCORE_RESOLUTION).round() as i64;
    let mut order: Vec<usize> = (0..accepted.len()).collect();
    order.sort_by(|&i, &j| key(j).cmp(&key(i)).then(i.cmp(&j)));
    let mut chosen: Vec<usize> = Vec::new();
    for i in order {
        if chosen.len() >= cfg.top {
            st.reject("beyond top", 1);
            continue;
        }
        let g = &accepted[i];
        let pts = g.points();
        let ok = chosen.iter().all(|&k| {
            let h = &accepted[k];
            distinct(
                (&pts, &g.config.palm.rotation),
                (&h.points(), &h.config.palm.rotation),
                cfg.diversity_distance,
                cfg.diversity_angle,
            )
        });
        if ok {
            chosen.push(i);
        } else {
            st.reject("a near copy of a better grasp", 1);
        }
    }
    st.pass(chosen.len());
    stages.push(st.finish());

    let mut grasps = Vec::with_capacity(chosen.len());
    for (rank, &i) in chosen.iter().enumerate() {
        grasps.push(build_grasp(&ctx, &accepted[i], rank + 1)?);
    }
    let rp = &a.resting_poses[pose_index];
    let mut report = PlanReport {
        empty_because: if grasps.is_empty() {
            PlanReport::explain_empty(&stages)
        } else {
            None
        },
        stages,
        seconds: Some(start.elapsed().as_secs_f64()),
    };
    if !cfg.timings {
        report.seconds = None;
        for s in &mut report.stages {
            s.seconds = None;
        }
    }
    Ok(Plan {
        schema: "feelgrasp-plan",
        version: PLAN_SCHEMA_VERSION,
        object: PlanObject {
            source: a.name.clone(),
            mesh_file: None,
            mass: a.mass,
            center_of_mass: arr(&a.center_of_mass),
            max_radius: a.max_radius,
            mu: cfg.mu,
            resting_pose: pose_index,
            resting_pose_probability: rp.probability,
            pose_on_table: Pose::of(&on_table),
        },
        hand: PlanHand {
            name: hand.name.clone(),
            urdf_file: None,
            root_link: hand.links[0].name.clone(),
            joints: hand.free_joints().map(|j| j.name.clone()).collect(),
            allowed_contacts: allowed,
        },
        goal: cfg.goal,
        settings: cfg.clone(),
        grasps,
        report,
    })
}
