//! Resting poses merged up to symmetry and a small angle, pruned below a
//! probability floor: probabilities against the solid angles of the faces
//! seen from the centre of mass (Van Oosterom and Strackee 1983), which
//! sum to 4π.

use std::f64::consts::PI;

use feelgrasp::object::resting::merge::{resting_pose_classes, RestingOptions};
use feelgrasp::object::resting::{self, RestingPose};
use feelgrasp::object::{analyze, builtins, primitives, AnalyzeOptions};
use nalgebra::{Rotation3, Vector3};

/// Solid angle of a `a` x `b` rectangle seen from distance `d` above its
/// centre.
fn rectangle(a: f64, b: f64, d: f64) -> f64 {
    let (x, y) = (a / 2.0, b / 2.0);
    4.0 * (x * y / (d * (d * d + x * x + y * y).sqrt())).atan()
}

fn opts() -> AnalyzeOptions {
    AnalyzeOptions {
        density: 1.0,
        ..Default::default()
    }
}

fn total(p: &[RestingPose]) -> f64 {
    p.iter().map(|p| p.probability).sum()
}

#[test]
fn a_327680_face_sphere_rests_in_one_pose_and_its_json_is_small() {
    let s = primitives::icosphere(0.05, 7).unwrap();
    assert_eq!(s.faces.len(), 327_680);
    let p = resting_pose_classes(&s, &Vector3::zeros(), None, &RestingOptions::default()).unwrap();
    // Every facet is (marginally) stable; they chain into one pose.
    assert_eq!(p.stable_facets, 327_680);
    assert_eq!(p.poses.len(), 1);
    assert_eq!(p.poses[0].equivalent_facets, 327_680);
    assert!((p.poses[0].probability - 1.0).abs() < 1e-9);
    assert!((p.poses[0].solid_angle - 4.0 * PI).abs() < 1e-6);
    assert!((p.poses[0].com_height - 0.05).abs() < 1e-4);
    assert_eq!(p.dropped.count, 0);
    let json = serde_json::to_string_pretty(&p.poses).unwrap();
    assert!(json.len() < 2000, "{} bytes", json.len());
}

#[test]
fn a_cube_rests_in_one_pose_up_to_its_symmetry() {
    let c = primitives::box_mesh(Vector3::new(0.04, 0.04, 0.04), 1).unwrap();
    let r = *Rotation3::from_euler_angles(0.3, 1.1, -0.6).matrix();
    let c = c.transformed(&r, &Vector3::new(0.1, 0.0, -0.2));
    // Without symmetry: six faces, each 4π/6 of the directions.
    let com = Vector3::new(0.1, 0.0, -0.2);
    let plain = RestingOptions::default();
    let p = resting_pose_classes(&c, &com, None, &plain).unwrap();
    assert_eq!(p.poses.len(), 6);
    for pose in &p.poses {
        assert!((pose.probability - 1.0 / 6.0).abs() < 1e-9);
        assert_eq!(pose.equivalent_facets, 1);
    }
    // With the detected symmetry (4-fold about each face axis): one.
    let a = analyze(&c, &opts()).unwrap();
    assert_eq!(a.resting_poses.len(), 1, "{:?}", a.resting_poses);
    assert_eq!(a.resting_poses[0].equivalent_facets, 6);
    assert!((a.resting_poses[0].probability - 1.0).abs() < 1e-9);
    assert_eq!(a.default_pose, Some(0));
}

#[test]
fn a_3_2_1_box_rests_in_three_poses_largest_face_most_likely() {
    let (x, y, z) = (0.3, 0.2, 0.1);
    let b = primitives::box_mesh(Vector3::new(x, y, z), 2).unwrap();
    let a = analyze(&b, &opts()).unwrap();
    let p = &a.resting_poses;
    assert_eq!(p.len(), 3, "{p:?}");
    // On the 3 x 2 face (normal ±z), then 3 x 1 (±y), then 2 x 1 (±x);
    // each class holds the two opposite faces.
    let expected = [
        (Vector3::z(), 2.0 * rectangle(x, y, z / 2.0)),
        (Vector3::y(), 2.0 * rectangle(x, z, y / 2.0)),
        (Vector3::x(), 2.0 * rectangle(y, z, x / 2.0)),
    ];
    for (pose, (n, omega)) in p.iter().zip(expected) {
        assert!(pose.facet_normal.dot(&n).abs() > 1.0 - 1e-9, "{pose:?}");
        assert_eq!(pose.equivalent_facets, 2);
        assert!((pose.probability - omega / (4.0 * PI)).abs() < 1e-9);
    }
    assert!((total(p) - 1.0).abs() < 1e-12);
    assert_eq!(a.resting_poses_dropped.count, 0);
}

#[test]
fn the_floor_and_max_poses_drop_and_count_the_least_likely() {
    let (x, y, z) = (0.3, 0.2, 0.1);
    let b = primitives::box_mesh(Vector3::new(x, y, z), 2).unwrap();
    let p_x = 2.0 * rectangle(y, z, x / 2.0) / (4.0 * PI);
    let com = Vector3::zeros();
    // A floor just above the 2 x 1 faces' share drops that pair of faces.
    let floor = RestingOptions {
        probability_floor: p_x / 2.0 + 1e-6,
        ..Default::default()
    };
    let p = resting_pose_classes(&b, &com, None, &floor).unwrap();
    assert_eq!(p.poses.len(), 4);
    assert_eq!(p.dropped.count, 2);
    assert!((p.dropped.probability - p_x).abs() < 1e-9);
    assert!((total(&p.poses) - (1.0 - p.dropped.probability)).abs() < 1e-12);
    // At most two poses.
    let two = RestingOptions {
        max_poses: Some(2),
        ..Default::default()
    };
    let p = resting_pose_classes(&b, &com, None, &two).unwrap();
    assert_eq!(p.poses.len(), 2);
    assert_eq!(p.dropped.count, 4);
    assert!((total(&p.poses) + p.dropped.probability - 1.0).abs() < 1e-12);
    assert!(p.poses.iter().all(|q| q.facet_normal.z.abs() > 0.999));
    // The most likely pose stays whatever the floor.
    let high = RestingOptions {
        probability_floor: 0.9,
        ..Default::default()
    };
    assert_eq!(
        resting_pose_classes(&b, &com, None, &high)
            .unwrap()
            .poses
            .len(),
        1
    );
    let zero = RestingOptions {
        max_poses: Some(0),
        ..Default::default()
    };
    let err = resting_pose_classes(&b, &com, None, &zero).unwrap_err();
    assert!(err.to_string().contains("max poses"), "{err}");
}

#[test]
fn a_vase_stands_upright_or_lies_on_its_side() {
    let v = builtins::builtin("vase").unwrap();
    let a = analyze(&v, &AnalyzeOptions::default()).unwrap();
    let p = &a.resting_poses;
    let upright = p
        .iter()
        .find(|q| q.facet_normal.z < -0.999)
        .expect("upright");
    let side = p
        .iter()
        .find(|q| q.facet_normal.z.abs() < 0.5)
        .expect("on its side");
    // One class for all 48 ways round of lying on the side.
    assert!(side.equivalent_facets >= 48, "{side:?}");
    assert_eq!(upright.equivalent_facets, 1);
    // Upright gets at least the base's own solid angle: the base is a
    // 48-gon inside a 29 mm circle and around the circle of its apothem,
    // seen from the centre of mass's height. Lying down is more likely for
    // a body taller than wide.
    let h = upright.com_height;
    let disc = |r: f64| 2.0 * PI * (1.0 - h / (h * h + r * r).sqrt()) / (4.0 * PI);
    let apothem = 0.029 * (PI / 48.0).cos();
    assert!(upright.solid_angle > 4.0 * PI * disc(apothem));
    assert!(upright.solid_angle < 4.0 * PI * disc(0.029));
    assert!(upright.probability >= upright.solid_angle / (4.0 * PI) - 1e-12);
    assert!(side.probability > upright.probability);
    assert!(p.len() <= 4, "{p:?}");
    assert!((total(p) + a.resting_poses_dropped.probability - 1.0).abs() < 1e-9);
    // Unmerged, one pose per stable facet of the hull.
    let raw = resting::resting_poses(&v, &a.center_of_mass).unwrap();
    assert!(raw.len() >= 48);
}
