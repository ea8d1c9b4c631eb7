//! The executed grasps in the plan's schema (`feel::executed`): an
//! exploration of the sphere written as `executed.json` reads back through
//! `export::PlanFile` with the reached angles, the contacts made and the
//! servo's torques; forward kinematics of those angles puts every contact's
//! link point on the contact and on the sphere, and its taxel's skin there;
//! the torques are `J^T f` of the contact forces; a step without a grasp
//! or with a finger that never touched is left out with its reason.

use feelgrasp::export::PlanFile;
use feelgrasp::feel::executed::{executed_grasp, ExecutedError};
use feelgrasp::feel::{executed_plan, explore, ExploreOptions, FingerOutcome};
use feelgrasp::goal::Goal;
use feelgrasp::hand::Pamh;
use feelgrasp::object::primitives::icosphere;
use feelgrasp::object::queries::MeshQuery;
use feelgrasp::object::{analyze, AnalyzeOptions};
use feelgrasp::plan::{plan, Gripper, PlanConfig};
use nalgebra::{Point3, Vector3};

#[test]
fn executed_grasps_read_back_and_agree_with_forward_kinematics() {
    let mesh = icosphere(0.035, 4).unwrap();
    let a = analyze(&mesh, &AnalyzeOptions::default()).unwrap();
    let pamh = Pamh::builtin();
    let hand = &pamh.model;
    let mut cfg = PlanConfig::new(Goal::Feel);
    cfg.timings = false;
    let opts = ExploreOptions {
        grasps: 3,
        ..ExploreOptions::default()
    };
    let steps = explore(&a, Gripper::Pamh(&pamh), &cfg, &opts).unwrap();
    let header = plan(&a, Gripper::Pamh(&pamh), &cfg).unwrap();
    let ex = executed_plan(&header, hand, &steps, &opts.execute).unwrap();
    assert_eq!(ex.grasps.len() + ex.left_out.len(), 3);
    assert!(!ex.grasps.is_empty(), "{:?}", ex.left_out);
    let text = serde_json::to_string(&ex).unwrap();
    let back = PlanFile::parse(&text).unwrap();
    assert_eq!(back.goal, Goal::Feel);
    assert!(back.hand.taxel_skin);
    assert_eq!(back.grasps.len(), ex.grasps.len());
    let names: Vec<String> = hand.free_joints().map(|j| j.name.clone()).collect();
    let query = MeshQuery::new(&a.mesh).unwrap();
    for (g, b) in ex.grasps.iter().zip(&back.grasps) {
        let step = &steps[g.rank - 1];
        let e = step.execution.as_ref().unwrap();
        // The reached angles, the planned palm and preshape.
        let q: Vec<f64> = names.iter().map(|n| b.joint_angles[n]).collect();
        assert_eq!(q, e.joints);
        let planned = step.planned.as_ref().unwrap();
        assert_eq!(b.preshape, planned.preshape);
        let palm = b.palm_pose.isometry().unwrap();
        assert!(
            (palm.translation.vector - planned.palm_pose.isometry().translation.vector).norm()
                < 1e-12
        );
        // Every finger squeezed and made a contact.
        assert!(e
            .fingers
            .iter()
            .all(|f| f.outcome == FingerOutcome::Squeezing));
        let fingers: std::collections::BTreeSet<&str> =
            b.contacts.iter().map(|c| c.finger.as_str()).collect();
        assert_eq!(fingers.len(), hand.fingers.len());
        let poses = hand.link_poses(&q).unwrap();
        let mut tau = vec![0.0; names.len()];
        for (c, x) in b.contacts.iter().zip(&g.contacts) {
            let l = hand.links.iter().position(|l| l.name == c.link).unwrap();
            // FK of the reached angles puts the link point on the contact,
            let w = palm * poses[l] * Point3::from(c.link_point);
            let p = Vector3::from(c.point);
            assert!((w.coords - p).norm() < 1e-9, "{}: {:?} vs {p:?}", c.link, w);
            // the contact on the sphere (its surface within 1 mm),
            let d = query.signed_distance(&p);
            assert!(d.abs() < 1e-3, "{}: {d} m off the sphere", c.link);
            assert!((p.norm() - 0.035).abs() < 1e-3);
            // and a lit taxel of that link's skin within 1 mm of it.
            let near = hand
                .taxels
                .iter()
                .filter(|t| x.taxels.contains(&t.name))
                .map(|t| {
                    assert_eq!(t.link, l);
                    let centre = palm * poses[l] * Point3::from(t.position);
                    let n = palm.rotation * (poses[l].rotation * t.normal.into_inner());
                    let off = p - centre.coords;
                    let across = (off - n * n.dot(&off)).norm();
                    let half = 0.5 * t.size[0].hypot(t.size[1]);
                    (n.dot(&off).abs(), across <= half + 1e-9)
                })
                .fold((f64::INFINITY, false), |acc, (d, inside)| {
                    (acc.0.min(d), acc.1 || inside)
                });
            assert!(near.0 < 1e-3 && near.1, "{}: skin {near:?}", c.link);
            // The force is along the inward normal, about the target force.
            let f = Vector3::from(x.force);
            assert!(f.normalize().dot(&Vector3::from(c.normal)) > 0.999);
            // J^T f at the link point (one point per contact, so close to,
            // not equal to, the sum over its taxels).
            let local = poses[l].inverse() * (palm.inverse() * Point3::from(c.point));
            let jac = hand.jacobian(&q, l, &local.coords).unwrap();
            let jt = jac.rows(0, 3).transpose() * (palm.rotation.inverse() * f);
            for (k, v) in jt.iter().enumerate() {
                tau[k] += v;
            }
        }
        let total: f64 = g
            .contacts
            .iter()
            .map(|c| Vector3::from(c.force).norm())
            .sum();
        let target = opts.execute.target_force * hand.fingers.len() as f64;
        assert!((total - target).abs() < 0.05 * target, "{total} N");
        let squeeze = b.squeeze.as_ref().unwrap();
        assert_eq!(squeeze.feel_scale, 1.0);
        for (k, n) in names.iter().enumerate() {
            let t = squeeze.joint_torques[n];
            assert_eq!(t, b.joint_torques[n]);
            assert!((t - tau[k]).abs() < 2e-3, "{n}: {t} vs {}", tau[k]);
        }
    }
}

#[test]
fn failed_steps_are_left_out_with_their_reason() {
    let mesh = icosphere(0.035, 3).unwrap();
    let a = analyze(&mesh, &AnalyzeOptions::default()).unwrap();
    let pamh = Pamh::builtin();
    let mut cfg = PlanConfig::new(Goal::Feel);
    cfg.timings = false;
    let opts = ExploreOptions {
        grasps: 1,
        ..ExploreOptions::default()
    };
    let steps = explore(&a, Gripper::Pamh(&pamh), &cfg, &opts).unwrap();
    let com = a.center_of_mass;
    let on_table = nalgebra::Isometry3::translation(0.0, 0.0, 1.0);
    // No planned grasp.
    let mut none = steps[0].clone();
    none.planned = None;
    none.execution = None;
    none.reason = Some("nothing fits".into());
    let e = executed_grasp(&pamh.model, &none, &com, &on_table).unwrap_err();
    assert!(e.is_left_out());
    assert_eq!(e.kind(), "not_planned");
    assert!(e.to_string().contains("nothing fits"));
    // A finger that never touched.
    let mut missed = steps[0].clone();
    let run = &mut missed.execution.as_mut().unwrap().fingers[1];
    run.outcome = FingerOutcome::NoContact;
    let e = executed_grasp(&pamh.model, &missed, &com, &on_table).unwrap_err();
    assert_eq!(
        e,
        ExecutedError::NoContact {
            finger: "finger1".into()
        }
    );
    // The table through the hand: a skin plate below it.
    let sunk = nalgebra::Isometry3::translation(0.0, 0.0, -1.0);
    let e = executed_grasp(&pamh.model, &steps[0], &com, &sunk).unwrap_err();
    assert_eq!(e.kind(), "skin_in_table", "{e}");
    // High above the table, the step converts.
    assert!(executed_grasp(&pamh.model, &steps[0], &com, &on_table).is_ok());
}
