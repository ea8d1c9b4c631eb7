//! The palm-pose optimiser of hands other than the PAMH against grasps
//! made by forward kinematics: contacts put at the Barrett-like hand's
//! distal pads at a known palm pose and joint vector must be met again,
//! each within 10 micrometres, with every joint within its limits.

use feelgrasp::hand::builtin::barrett_like;
use feelgrasp::plan::palm_fit::{fit, touchers};
use nalgebra::{Isometry3, Point3, Vector3};

#[test]
fn the_optimiser_recovers_grasps_made_by_forward_kinematics() {
    let hand = barrett_like();
    let pads = touchers(&hand);
    let limits = hand.limits();
    // The palm 15 cm above the table, facing down, turned about the vertical.
    let table = Isometry3::identity();
    let cases: [(f64, [f64; 4]); 4] = [
        (0.0, [0.3, 1.0, 1.0, 0.9]),
        (0.7, [1.0, 0.6, 0.6, 0.7]),
        (-1.2, [0.1, 0.9, 0.7, 1.1]),
        (2.0, [0.5, 1.2, 1.2, 0.8]),
    ];
    for (yaw, q) in cases {
        let palm = Isometry3::new(Vector3::new(0.01, -0.02, 0.15), Vector3::new(0.0, 0.0, yaw))
            * Isometry3::new(
                Vector3::zeros(),
                Vector3::new(std::f64::consts::PI, 0.0, 0.0),
            );
        let poses = hand.link_poses(&q).unwrap();
        let (mut points, mut normals) = (Vec::new(), Vec::new());
        for finger in pads.iter().take(3) {
            let t = &finger[0];
            let local = t.a + (t.b - t.a) * 0.5 + t.normal * t.radius;
            points.push((palm * poses[t.link] * Point3::from(local)).coords);
            normals.push(palm.rotation * (poses[t.link].rotation * t.normal));
        }
        let chosen: Vec<_> = pads.iter().take(3).map(|f| &f[0]).collect();
        let c = fit(&hand, &chosen, &points, &normals, &table).expect("the grasp is met");
        assert!(c.position_error <= 1e-5, "{yaw}: miss {}", c.position_error);
        for (v, (lo, hi)) in c.joints.iter().zip(&limits) {
            assert!(*v >= lo - 1e-12 && *v <= hi + 1e-12);
        }
        // Forward kinematics of the answer, independently of the fit.
        let found = hand.link_poses(&c.joints).unwrap();
        for (k, touch) in c.touches.iter().enumerate() {
            let x = c.palm * found[touch.link] * Point3::from(touch.local);
            assert!((x.coords - points[k]).norm() <= 1e-5);
        }
    }
}
