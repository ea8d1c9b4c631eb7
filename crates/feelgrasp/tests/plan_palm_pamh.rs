//! The PAMH's palm pose is solved, not guessed: contacts made by forward
//! kinematics at a known palm pose (fingers 1 and 2 touching with the
//! middle of their digit-3 pads, the thumb upright) must be met by a pose
//! of the solved family equal to the true one, and closing the hand there
//! must touch them again.

use feelgrasp::hand::Pamh;
use feelgrasp::plan::palm_pamh::{palm_poses, touch_at};
use nalgebra::{Isometry3, Point3, Vector3};

#[test]
fn the_solved_family_holds_the_true_palm_pose() {
    let pamh = Pamh::builtin();
    let m = &pamh.model;
    let r = pamh.params.half_thickness;
    for (theta2, theta3, truth) in [
        (0.3, 0.4, Isometry3::identity()),
        (
            0.1,
            0.7,
            Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, -0.3, 1.1)),
        ),
        (
            0.5,
            0.1,
            Isometry3::new(Vector3::new(-0.05, 0.02, 0.0), Vector3::new(-1.0, 0.5, 0.2)),
        ),
    ] {
        // Thumb upright (its pad faces -x), fingers 1 and 2 alike and not
        // crossed (the middle of each digit-3 pad on its own side).
        let q = vec![0.0, 0.0, 0.0, theta2, theta3, theta2, theta3];
        let poses = m.link_poses(&q).unwrap();
        let pad = |finger: usize| {
            m.pads
                .iter()
                .position(|p| {
                    p.finger == finger && p.digit == 3 && !m.links[p.link].shapes.is_empty()
                })
                .unwrap()
        };
        let (mut points, mut normals) = ([Vector3::zeros(); 3], [Vector3::zeros(); 3]);
        for (k, finger) in [1usize, 2, 0].into_iter().enumerate() {
            let sp = m.pad_surface_point(pad(finger), 0.0, 0.0).unwrap();
            points[k] = (truth * poses[sp.link] * Point3::from(sp.local)).coords;
            normals[k] = truth.rotation * (poses[sp.link].rotation * sp.normal.into_inner());
        }
        let family = palm_poses(&pamh, &points, &normals, r);
        let best = family
            .iter()
            .map(|p| {
                (p.translation.vector - truth.translation.vector).norm()
                    + p.rotation.angle_to(&truth.rotation)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-9,
            "the nearest pose of the family is {best} off the truth"
        );
        // At the true pose the closed form touches all three contacts.
        let configs = touch_at(&pamh, &truth, &points, &normals).unwrap();
        assert!(!configs.is_empty());
        assert!(configs[0].position_error < 1e-6 && configs[0].normal_error < 1e-4);
    }
}
