//! Executing planned `feel` grasps against the mesh: on a sphere every
//! finger closes to the planned force, touches no later than the plan says
//! (at the planned angles, path 1) with the planned links, and its lit
//! taxels imply points on the sphere; with the object taken away no finger
//! touches; the same seed gives the same execution.

use feelgrasp::feel::{execute, ExecuteOptions, FingerOutcome};
use feelgrasp::goal::Goal;
use feelgrasp::hand::Pamh;
use feelgrasp::object::primitives::icosphere;
use feelgrasp::object::queries::MeshQuery;
use feelgrasp::object::{analyze, AnalyzeOptions};
use feelgrasp::plan::{plan, Gripper, PlanConfig};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

const RADIUS: f64 = 0.035;

/// A planned grasp: palm pose, preshape, planned joints, touching links.
type Planned = (Isometry3<f64>, Vec<f64>, Vec<f64>, Vec<String>);

struct Case {
    pamh: Pamh,
    mesh: feelgrasp::object::Mesh,
    grasps: Vec<Planned>,
}

fn sphere_feel() -> Case {
    let mesh = icosphere(RADIUS, 4).unwrap();
    let a = analyze(&mesh, &AnalyzeOptions::default()).unwrap();
    let pamh = Pamh::builtin();
    let mut cfg = PlanConfig::new(Goal::Feel);
    cfg.timings = false;
    cfg.top = 3;
    let p = plan(&a, Gripper::Pamh(&pamh), &cfg).unwrap();
    assert!(!p.grasps.is_empty());
    let names: Vec<String> = pamh.model.free_joints().map(|j| j.name.clone()).collect();
    let grasps = p
        .grasps
        .iter()
        .map(|g| {
            let q = g.palm_pose.quaternion;
            let palm = Isometry3::from_parts(
                Translation3::from(Vector3::from(g.palm_pose.position)),
                UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
            );
            let pre = names.iter().map(|n| g.preshape[n]).collect();
            let at = names.iter().map(|n| g.joint_angles[n]).collect();
            let links = g.contacts.iter().map(|c| c.link.clone()).collect();
            (palm, pre, at, links)
        })
        .collect();
    Case {
        pamh,
        mesh: a.mesh.clone(),
        grasps,
    }
}

#[test]
fn planned_grasps_close_onto_the_sphere_where_the_plan_says() {
    let case = sphere_feel();
    let hand = &case.pamh.model;
    let query = MeshQuery::new(&case.mesh).unwrap();
    let opts = ExecuteOptions::default();
    for (palm, pre, at, links) in &case.grasps {
        let e = execute(hand, palm, pre, at, &query, &opts).unwrap();
        for f in &e.fingers {
            assert_eq!(f.outcome, FingerOutcome::Squeezing, "{f:?}");
            assert!(f.force >= opts.target_force, "{f:?}");
            // Touches no later than at the planned angles (path 1), where
            // the plan's forward kinematics puts its contacts; the planar
            // taxel arrays stand off the round digits at their sides by
            // up to 2.1 mm (docs/feel.md), so the skin may touch a little
            // before: within 0.06 rad of the planned angles (2.1 mm at
            // digit 3's length), however short the closing path is.
            let t = f.touched_at.unwrap();
            let i = ["thumb", "finger1", "finger2"]
                .iter()
                .position(|n| *n == f.finger)
                .unwrap();
            let range = feelgrasp::hand::pamh::finger_joint_range(i);
            let path: f64 = range.map(|j| (at[j] - pre[j]).powi(2)).sum::<f64>().sqrt();
            assert!(t < 1.0 + 0.03, "{} touched at {t}", f.finger);
            assert!(
                (1.0 - t) * path < 0.06,
                "{} touched at {t}, {} rad before the planned angles",
                f.finger,
                (1.0 - t) * path
            );
        }
        // Every planned link touches, by its surface or its taxels.
        let link_of = |name: &str| {
            let t = hand.taxels.iter().find(|t| t.name == name).unwrap();
            hand.links[t.link].name.clone()
        };
        for l in links {
            let by_taxel = e
                .taxels
                .iter()
                .any(|t| t.pressure > 0.0 && &link_of(&t.name) == l);
            assert!(
                by_taxel || e.fingers.iter().any(|f| f.touching.contains(l)),
                "planned link {l} not touching: {:?}",
                e.fingers
            );
        }
        let lit: Vec<_> = e.taxels.iter().filter(|t| t.pressure > 0.0).collect();
        assert!(lit.len() >= 3);
        for t in lit {
            // On the sphere (its centre is the origin of the object frame)
            // within the taxel pitch; the normal points into it.
            let p = Vector3::from(t.point_object.unwrap());
            assert!(
                (p.norm() - RADIUS).abs() < case.pamh.params.taxel_pitch_across,
                "{}: {} from the centre",
                t.name,
                p.norm()
            );
            let n = Vector3::from(t.normal_object.unwrap());
            assert!(n.dot(&(-p.normalize())) > 0.8, "{}", t.name);
        }
    }
}

#[test]
fn with_the_object_away_no_finger_touches() {
    let case = sphere_feel();
    let hand = &case.pamh.model;
    let mut far = case.mesh.clone();
    for v in &mut far.vertices {
        *v += Vector3::new(1.0, 0.0, 0.0);
    }
    let query = MeshQuery::new(&far).unwrap();
    let (palm, pre, at, _) = &case.grasps[0];
    let e = execute(hand, palm, pre, at, &query, &ExecuteOptions::default()).unwrap();
    for f in &e.fingers {
        assert_eq!(f.outcome, FingerOutcome::NoContact);
        assert!(f.touching.is_empty());
    }
    assert!(e.taxels.iter().all(|t| t.pressure == 0.0));
}

#[test]
fn the_same_seed_gives_the_same_execution() {
    let case = sphere_feel();
    let hand = &case.pamh.model;
    let query = MeshQuery::new(&case.mesh).unwrap();
    let (palm, pre, at, _) = &case.grasps[0];
    let opts = ExecuteOptions {
        seed: 11,
        ..ExecuteOptions::default()
    };
    let a = execute(hand, palm, pre, at, &query, &opts).unwrap();
    let b = execute(hand, palm, pre, at, &query, &opts).unwrap();
    assert_eq!(a, b);
    let bad = ExecuteOptions {
        max_travel: 0.0,
        ..ExecuteOptions::default()
    };
    assert!(execute(hand, palm, pre, at, &query, &bad).is_err());
}
