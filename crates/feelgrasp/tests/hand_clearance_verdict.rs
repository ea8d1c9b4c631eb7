//! The clearance verdict (`HandClearance::verdict`, which the planner
//! runs on every configuration) against the full check (`check`, which
//! measures every distance): the same answer on random configurations and
//! palm poses about a sphere and about the mug, non-convex, on its table;
//! and the verdict on some links only (`verdict_of_links`, which the
//! planner's approach runs on the links the closing moves) against the
//! full check's figures for those links.

use feelgrasp::hand::clearance::{HandClearance, Scene, PLANNER_TOLERANCE};
use feelgrasp::hand::Pamh;
use feelgrasp::object::queries::MeshQuery;
use feelgrasp::object::{builtins, primitives, Mesh};
use nalgebra::{Isometry3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn agree(mesh: &Mesh, centre: Vector3<f64>, seed: u64) {
    let pamh = Pamh::builtin();
    let hand = &pamh.model;
    let clear = HandClearance::new(hand).unwrap();
    let query = MeshQuery::new(mesh).unwrap();
    let rest = Isometry3::translation(0.0, 0.0, 0.04);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut mask_rng = ChaCha8Rng::seed_from_u64(seed + 100);
    let limits = hand.limits();
    let (mut clear_n, mut blocked_n) = (0, 0);
    for _ in 0..300 {
        let q: Vec<f64> = limits
            .iter()
            .map(|(lo, hi)| rng.gen_range(*lo..=*hi))
            .collect();
        let axis = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let at = centre
            + Vector3::new(
                rng.gen_range(-0.08..0.08),
                rng.gen_range(-0.08..0.08),
                rng.gen_range(0.0..0.12),
            );
        let palm = Isometry3::new(at, axis * 2.0);
        let scene = Scene {
            palm_pose: palm,
            object: Some(&query),
            resting_pose: Some(rest),
        };
        let full = clear.check(&q, &scene, PLANNER_TOLERANCE).unwrap();
        let verdict = clear.verdict(&q, &scene, PLANNER_TOLERANCE).unwrap();
        // Some links only: blocked exactly when a figure of a marked link
        // (its table and object, or a pair with it) is past the tolerance.
        let mask: Vec<bool> = (0..hand.links.len())
            .map(|_| mask_rng.gen_bool(0.5))
            .collect();
        let marked = |name: &str| {
            hand.links
                .iter()
                .position(|l| l.name == name)
                .is_some_and(|k| mask[k])
        };
        let relevant: Vec<f64> = full
            .table
            .iter()
            .chain(&full.object)
            .filter(|p| marked(&p.link))
            .chain(
                full.hand
                    .iter()
                    .filter(|p| marked(&p.link) || marked(&p.other)),
            )
            .map(|p| p.signed_distance())
            .collect();
        if relevant
            .iter()
            .all(|d| (d + PLANNER_TOLERANCE).abs() > 1e-6)
        {
            let some = clear
                .verdict_of_links(&q, &scene, PLANNER_TOLERANCE, &mask)
                .unwrap();
            let blocked = relevant.iter().any(|d| *d < -PLANNER_TOLERANCE);
            assert_eq!(some.is_some(), blocked, "{mask:?} {relevant:?}");
            let all = vec![true; mask.len()];
            let every = clear
                .verdict_of_links(&q, &scene, PLANNER_TOLERANCE, &all)
                .unwrap();
            assert_eq!(every, verdict);
        }
        let worst = full
            .worst()
            .map(|w| w.signed_distance())
            .unwrap_or(f64::INFINITY);
        if (worst + PLANNER_TOLERANCE).abs() < 1e-6 {
            continue; // on the threshold: either answer is right
        }
        assert_eq!(
            verdict.is_none(),
            full.is_clear(),
            "worst {worst} verdict {verdict:?}"
        );
        if let Some(class) = verdict {
            // The class named has a penetration beyond the tolerance.
            let s = full.smallest(class).unwrap().signed_distance();
            assert!(s < -PLANNER_TOLERANCE, "{class:?} at {s}");
            blocked_n += 1;
        } else {
            clear_n += 1;
        }
    }
    // Both answers occur, so the comparison means something.
    assert!(
        clear_n > 10 && blocked_n > 10,
        "clear {clear_n}, blocked {blocked_n}"
    );
}

#[test]
fn the_verdict_agrees_with_the_full_check_about_a_sphere() {
    agree(
        &primitives::icosphere(0.04, 3).unwrap(),
        Vector3::zeros(),
        1,
    );
}

#[test]
fn the_verdict_agrees_with_the_full_check_about_the_mug() {
    let mug = builtins::builtin("mug").unwrap();
    agree(&mug, Vector3::new(0.0, 0.0, 0.045), 2);
}

#[test]
fn a_link_mask_of_the_wrong_length_is_an_error() {
    let pamh = Pamh::builtin();
    let clear = HandClearance::new(&pamh.model).unwrap();
    let scene = Scene {
        palm_pose: Isometry3::identity(),
        object: None,
        resting_pose: None,
    };
    let q = pamh.model.mid_joints();
    assert!(clear
        .verdict_of_links(&q, &scene, PLANNER_TOLERANCE, &[true; 3])
        .is_err());
}
