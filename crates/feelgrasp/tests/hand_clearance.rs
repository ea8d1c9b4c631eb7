//! The posed hand against the object mesh, the table and itself, checked
//! against analytic answers, invariance under a rigid motion and a brute
//! force over dense samples of the link surfaces.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use feelgrasp::hand::clearance::{HandClearance, PairClass, SkipReason, PLANNER_TOLERANCE};
use feelgrasp::hand::collision::check_grasp_interference;
use feelgrasp::hand::{HandError, Pamh, Shape, Workspace};
use feelgrasp::object::primitives::torus;
use feelgrasp::object::queries::MeshQuery;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod clearance_common;
use clearance_common::{at, capsule_x, cube, one_link, scene};

#[test]
fn a_capsule_above_a_box_is_at_its_analytic_distance_and_depth() {
    let obj = cube();
    let hand = one_link(vec![capsule_x(0.02, 0.01)]);
    let c = HandClearance::new(&hand).unwrap();
    // Face z = 0.05; core height h: signed distance h - 0.05 - 0.01.
    for (h, want) in [
        (0.067, 0.007),  // apart
        (0.057, -0.003), // overlapping by 3 mm, core outside
        (0.045, -0.015), // core 5 mm inside: 5 + 10 mm to leave
        (0.0, -0.058),   // inside: the deepest core point 48 mm deep (y = -2 mm), + 10 mm
    ] {
        let r = c
            .check(&[], &scene(at(0.003, -0.002, h), Some(&obj), None), 0.0)
            .unwrap();
        let p = r.smallest(PairClass::HandObject).unwrap();
        assert!(
            (p.signed_distance() - want).abs() < 1e-9,
            "h {h}: {}",
            p.signed_distance()
        );
        assert_eq!(&*p.link, "palm");
        assert!((p.penetration() - (-want).max(0.0)).abs() < 1e-9);
        assert_eq!(r.is_clear(), want >= 0.0);
        if want > 0.0 {
            // Witness points: on the face and on the capsule's underside.
            assert!((p.separation.point_b.z - 0.05).abs() < 1e-9);
            assert!((p.separation.point_a.z - (h - 0.01)).abs() < 1e-9);
        }
    }
    // The same with a tilted capsule: its lower end 4 mm from the face.
    let tilt = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3),
    );
    let low_end = 0.02 * 0.3f64.sin();
    let pose = at(0.0, 0.0, 0.05 + 0.01 + 0.004 + low_end) * tilt;
    let r = c.check(&[], &scene(pose, Some(&obj), None), 0.0).unwrap();
    assert!((r.object[0].signed_distance() - 0.004).abs() < 1e-9);
}

#[test]
fn a_box_link_uses_the_general_path_with_exact_depths() {
    let obj = cube();
    let hand = one_link(vec![Shape::Cuboid {
        pose: Isometry3::identity(),
        half_extents: Vector3::new(0.01, 0.01, 0.01),
    }]);
    let c = HandClearance::new(&hand).unwrap();
    for (h, want, tol) in [
        (0.066, 0.006, 1e-9),
        (0.058, -0.002, 1e-6),
        // Wholly inside, x in [0, 20] mm: 30 mm to the x = 50 mm face plus
        // its 20 mm width.
        (0.0, -0.05, 1e-9),
    ] {
        let r = c
            .check(&[], &scene(at(0.01, 0.0, h), Some(&obj), None), 0.0)
            .unwrap();
        let d = r.object[0].signed_distance();
        assert!((d - want).abs() < tol, "h {h}: {d}");
    }
}

#[test]
fn the_hole_of_a_torus_is_free_where_its_convex_hull_is_not() {
    // Tube 15 mm around a 50 mm circle: the hole has radius 35 mm, 35 cos(pi/64)
    // mm to the inner edges of the 64-sided mesh.
    let m = torus(0.05, 0.015, 64, 32).unwrap();
    let obj = MeshQuery::new(&m).unwrap();
    let hand = one_link(vec![capsule_x(0.03, 0.01)]);
    let c = HandClearance::new(&hand).unwrap();
    // The capsule along the torus axis.
    let up = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
    );
    let r = c.check(&[], &scene(up, Some(&obj), None), 0.0).unwrap();
    let want = 0.035 * (PI / 64.0).cos() - 0.01;
    let d = r.object[0].signed_distance();
    assert!((d - want).abs() < 1e-9, "{d} vs {want}");
    assert!(r.is_clear());
    // The convex hull of the same mesh, asked through parry directly, says
    // the capsule collides.
    use parry3d_f64::math::{Pose, Vector};
    use parry3d_f64::shape::{Capsule, ConvexPolyhedron};
    let pts: Vec<Vector> = m
        .vertices
        .iter()
        .map(|v| Vector::new(v.x, v.y, v.z))
        .collect();
    let hull = ConvexPolyhedron::from_convex_hull(&pts).unwrap();
    let cap = Capsule::new(
        Vector::new(0.0, 0.0, -0.03),
        Vector::new(0.0, 0.0, 0.03),
        0.01,
    );
    assert!(
        parry3d_f64::query::intersection_test(&Pose::IDENTITY, &hull, &Pose::IDENTITY, &cap)
            .unwrap()
            .intersecting
    );
    // Moved onto the tube, it overlaps it by a known depth: the core 50 mm
    // out along x in the plane z = 0.022 above the tube's top at 15 mm...
    // a ball-like check instead: the core's nearest point 7 mm above the
    // tube top (z = 0.015 at radius 50 mm, a vertex ring) less the radius.
    let flat = at(0.05, 0.0, 0.015 + 0.007);
    let r = c.check(&[], &scene(flat, Some(&obj), None), 0.0).unwrap();
    let d = r.object[0].signed_distance();
    assert!(d < -0.0029 && d > -0.0031 - 1e-3, "{d}");
}

#[test]
fn the_table_plane_is_met_at_known_heights() {
    let c = HandClearance::new(&one_link(vec![capsule_x(0.02, 0.01)])).unwrap();
    // The object lies with its +y axis up, its origin 100 mm above the table.
    let rest = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.1),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
    );
    // Object y is the table's up: the capsule (along x) at table height
    // 0.1 + y, its lowest point 10 mm lower.
    for (y, want) in [(0.03, 0.12), (-0.105, -0.015), (-0.09, 0.0)] {
        let r = c
            .check(&[], &scene(at(0.0, y, 0.0), None, Some(rest)), 0.0)
            .unwrap();
        let t = r.smallest(PairClass::HandTable).unwrap();
        assert!(
            (t.signed_distance() - want).abs() < 1e-12,
            "{y}: {}",
            t.signed_distance()
        );
        assert!(r.object.is_empty());
    }
    // A cube of 20 mm turned 45 deg about the horizontal x axis: its lowest
    // edge 10 sqrt 2 mm below its centre, which stands at 0.1 + 0.2.
    let cube = one_link(vec![Shape::Cuboid {
        pose: Isometry3::rotation(Vector3::x() * FRAC_PI_4),
        half_extents: Vector3::new(0.01, 0.01, 0.01),
    }]);
    let c = HandClearance::new(&cube).unwrap();
    let r = c
        .check(&[], &scene(at(0.0, 0.2, 0.0), None, Some(rest)), 0.0)
        .unwrap();
    let want = 0.3 - 0.01 * 2f64.sqrt();
    assert!(
        (r.table[0].signed_distance() - want).abs() < 1e-12,
        "{}",
        r.table[0].signed_distance()
    );
    // The witness on the table is the foot of the lowest point.
    let foot = rest * Point3::from(r.table[0].separation.point_b);
    assert!(foot.z.abs() < 1e-12);
}

#[test]
fn crossing_fixed_digits_are_found_even_outside_the_collision_space() {
    let h = Pamh::builtin();
    let ws = Workspace::compute(&h.model, 0.004).unwrap();
    for (psi, finger) in [(FRAC_PI_2, 1), (-FRAC_PI_2, 2)] {
        let mut q = vec![0.0; 7];
        q[0] = psi;
        // Contacts far above the hand: in no workspace, so not in CS.
        let far = Vector3::new(0.0, 0.0, 1.0);
        let checks =
            check_grasp_interference(&h.model, &ws, &q, &[(0, far), (finger, far)]).unwrap();
        let pair = checks.iter().find(|c| c.fingers == (0, finger)).unwrap();
        assert!(!pair.in_collision_space);
        // Thumb base 45 mm out, the finger's 35 mm: cores 10 mm apart, two
        // 7 mm capsules overlap by 4 mm.
        assert!(
            (pair.distance - (0.010 - 0.014)).abs() < 1e-12,
            "{}",
            pair.distance
        );
        assert!(pair.collides());
        // The posed clearance names the two fixed digits.
        let c = HandClearance::new(&h.model).unwrap();
        let r = c
            .check(
                &q,
                &scene(Isometry3::identity(), None, None),
                PLANNER_TOLERANCE,
            )
            .unwrap();
        let w = r.worst().unwrap();
        assert_eq!(
            (&*w.link, &*w.other),
            ("f0_d1", format!("f{finger}_d1").as_str())
        );
        assert!((w.penetration() - 0.004).abs() < 1e-12);
        assert!(!r.is_clear());
    }
}

#[test]
fn a_finger_curled_into_the_palm_is_found() {
    let h = Pamh::builtin();
    let c = HandClearance::new(&h.model).unwrap();
    let straight = c
        .check(&[0.0; 7], &scene(Isometry3::identity(), None, None), 0.0)
        .unwrap();
    assert!(straight.is_clear(), "{:?}", straight.worst());
    // Finger 1 bent 90 deg at both joints: digit 2 across at 30 mm above the
    // palm, digit 3 straight down at y = -10 mm on the palm's straight edge
    // x = 0, its core ending 5 mm below the top face: leaving sideways (-x)
    // by the 7 mm radius is the shortest way out.
    let mut q = vec![0.0; 7];
    q[3] = FRAC_PI_2;
    q[4] = FRAC_PI_2;
    let r = c
        .check(
            &q,
            &scene(Isometry3::identity(), None, None),
            PLANNER_TOLERANCE,
        )
        .unwrap();
    let w = r.worst().unwrap();
    assert_eq!((&*w.link, &*w.other), ("palm", "f1_d3"));
    assert!(
        (w.signed_distance() + 0.007).abs() < 1e-6,
        "{}",
        w.signed_distance()
    );
    let d2 = r
        .hand
        .iter()
        .find(|p| &*p.link == "palm" && &*p.other == "f1_d2")
        .unwrap();
    assert!(
        (d2.signed_distance() - 0.023).abs() < 1e-6,
        "{}",
        d2.signed_distance()
    );
    assert!(!r.is_clear());
}

#[test]
fn the_skip_list_is_the_adjacent_pairs_and_the_allowed_ones() {
    let h = Pamh::builtin();
    let c = HandClearance::new(&h.model).unwrap();
    let r = c
        .check(&[0.0; 7], &scene(Isometry3::identity(), None, None), 0.0)
        .unwrap();
    // Ten links with geometry: 45 pairs, 9 adjacent (palm-d1 through the
    // geometry-free d0 carriages, d1-d2, d2-d3 per finger), 36 checked.
    assert_eq!(r.skipped.len(), 9);
    assert!(r.skipped.iter().all(|s| s.reason == SkipReason::Adjacent));
    assert!(r.skipped.iter().any(|s| s.a == "palm" && s.b == "f0_d1"));
    assert_eq!(r.hand.len(), 36);
    assert!(r
        .hand
        .iter()
        .any(|p| &*p.link == "palm" && &*p.other == "f2_d3"));
    assert_eq!(r.without_geometry.len(), 6);
    // Allowing the crossing digits silences them, and says so.
    let c = HandClearance::with_allowed(&h.model, &[("f1_d1", "f0_d1")]).unwrap();
    let mut q = vec![0.0; 7];
    q[0] = FRAC_PI_2;
    let r = c
        .check(&q, &scene(Isometry3::identity(), None, None), 0.0)
        .unwrap();
    assert_eq!(r.hand.len(), 35);
    assert!(!r
        .hand
        .iter()
        .any(|p| &*p.link == "f0_d1" && &*p.other == "f1_d1"));
    assert!(r
        .skipped
        .iter()
        .any(|s| s.a == "f0_d1" && s.b == "f1_d1" && s.reason == SkipReason::Allowed));
    assert!(matches!(
        HandClearance::with_allowed(&h.model, &[("f0_d1", "nope")]),
        Err(HandError::NotFound { .. })
    ));
}

fn random_pose(rng: &mut ChaCha8Rng, reach: f64) -> Isometry3<f64> {
    let t = Vector3::new(
        rng.gen_range(-reach..reach),
        rng.gen_range(-reach..reach),
        rng.gen_range(-reach..reach),
    );
    let axis = Vector3::new(
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
    );
    Isometry3::new(t, axis)
}

#[test]
fn moving_object_hand_and_table_together_changes_no_distance() {
    let h = Pamh::builtin();
    let c = HandClearance::new(&h.model).unwrap();
    let m = torus(0.05, 0.02, 48, 24).unwrap();
    let obj = MeshQuery::new(&m).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..10 {
        let mut q = h.model.mid_joints();
        for (v, (lo, hi)) in q.iter_mut().zip(h.model.limits()) {
            *v = rng.gen_range(lo..=hi);
        }
        let palm = random_pose(&mut rng, 0.08);
        let rest = random_pose(&mut rng, 0.05);
        let g = random_pose(&mut rng, 0.5);
        let moved = m.transformed(
            g.rotation.to_rotation_matrix().matrix(),
            &g.translation.vector,
        );
        let moved_obj = MeshQuery::new(&moved).unwrap();
        let a = c
            .check(&q, &scene(palm, Some(&obj), Some(rest)), 0.0)
            .unwrap();
        let b = c
            .check(
                &q,
                &scene(g * palm, Some(&moved_obj), Some(rest * g.inverse())),
                0.0,
            )
            .unwrap();
        let all = |r: &feelgrasp::hand::ClearanceReport| -> Vec<f64> {
            r.object
                .iter()
                .chain(&r.table)
                .chain(&r.hand)
                .map(|p| p.signed_distance())
                .collect()
        };
        let (da, db) = (all(&a), all(&b));
        assert_eq!(da.len(), db.len());
        for (x, y) in da.iter().zip(&db) {
            assert!((x - y).abs() < 1e-9, "{x} vs {y}");
        }
    }
}

/// Points filling a capsule's surface shell: every core sample plus the
/// radius in every direction of a Fibonacci sphere (all inside the
/// capsule), no surface point farther than `spacing` from one of them.
fn capsule_samples(a: &Vector3<f64>, b: &Vector3<f64>, r: f64) -> (Vec<Vector3<f64>>, f64) {
    let (n_core, n_dir) = (120, 1500);
    let golden = PI * (3.0 - 5f64.sqrt());
    let dirs: Vec<Vector3<f64>> = (0..n_dir)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n_dir as f64;
            let s = (1.0 - z * z).sqrt();
            let t = golden * k as f64;
            Vector3::new(s * t.cos(), s * t.sin(), z)
        })
        .collect();
    let mut out = Vec::new();
    for i in 0..=n_core {
        let c = a + (b - a) * (i as f64 / n_core as f64);
        out.extend(dirs.iter().map(|d| c + d * r));
    }
    // Fibonacci directions on the unit sphere lie within ~ 2 sqrt(pi / n)
    // of every direction; the core steps add half a step.
    let spacing = r * 2.0 * (PI / n_dir as f64).sqrt() + 0.5 * (b - a).norm() / n_core as f64;
    (out, spacing)
}

#[test]
fn random_capsules_against_a_torus_agree_with_dense_samples() {
    let m = torus(0.05, 0.02, 40, 20).unwrap();
    let obj = MeshQuery::new(&m).unwrap();
    let (half, r) = (0.015, 0.006);
    let hand = one_link(vec![capsule_x(half, r)]);
    let c = HandClearance::new(&hand).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (mut apart, mut overlapping) = (0, 0);
    for _ in 0..40 {
        let pose = random_pose(&mut rng, 0.07);
        let rep = c.check(&[], &scene(pose, Some(&obj), None), 0.0).unwrap();
        let d = rep.object[0].signed_distance();
        let a = (pose * Point3::new(-half, 0.0, 0.0)).coords;
        let b = (pose * Point3::new(half, 0.0, 0.0)).coords;
        let (pts, h) = capsule_samples(&a, &b, r);
        let sd: Vec<f64> = pts.iter().map(|p| obj.signed_distance(p)).collect();
        let min_sd = sd.iter().cloned().fold(f64::INFINITY, f64::min);
        if d > 0.0 {
            apart += 1;
            // No sample is nearer than the exact distance; the nearest is
            // within the sample spacing of it.
            assert!(min_sd >= d - 1e-9, "{min_sd} < {d}");
            assert!(min_sd <= d + h, "{min_sd} > {d} + {h}");
        } else {
            overlapping += 1;
            // A penetration deeper than the spacing leaves samples inside.
            if d < -h {
                assert!(min_sd < 0.0, "{d}: no sample inside");
            }
        }
        if min_sd < 0.0 {
            assert!(d < 0.0, "a sample is inside but the distance is {d}");
        }
    }
    assert!(
        apart >= 5 && overlapping >= 3,
        "{apart} apart, {overlapping} overlapping"
    );
}

#[test]
fn the_palm_alone_clears_the_table_by_its_analytic_lowest_point() {
    // The PAMH's palm plate is the half-disc of radius 50 mm on the palm's
    // +x side. With the palm's x pointing down and its normal along the
    // table's -y, the arc's lowest point is 50 mm below the palm origin,
    // whatever the joints: the test on the links fixed to the palm needs
    // none.
    let pamh = Pamh::builtin();
    let c = HandClearance::new(&pamh.model).unwrap();
    let rot = UnitQuaternion::from_basis_unchecked(&[-Vector3::z(), Vector3::x(), -Vector3::y()]);
    let table = Isometry3::identity();
    let palm = |h: f64| Isometry3::from_parts(Translation3::new(0.01, -0.02, h), rot);
    let radius = pamh.params.palm_radius;
    assert!(c
        .rigid_clear_of_table(&palm(radius + 5e-4), &table, 0.0)
        .unwrap());
    assert!(!c
        .rigid_clear_of_table(&palm(radius - 5e-4), &table, 0.0)
        .unwrap());
    // 0.5 mm in, within a 1 mm tolerance.
    assert!(c
        .rigid_clear_of_table(&palm(radius - 5e-4), &table, 1e-3)
        .unwrap());
    // The object frame turned and moved on the table: the same heights.
    let on_table = Isometry3::new(Vector3::new(0.1, 0.2, 0.03), Vector3::new(0.0, 0.0, 0.7));
    let moved = |h: f64| on_table.inverse() * palm(h);
    assert!(c
        .rigid_clear_of_table(&moved(radius + 5e-4), &on_table, 0.0)
        .unwrap());
    assert!(!c
        .rigid_clear_of_table(&moved(radius - 5e-4), &on_table, 0.0)
        .unwrap());
    // Where it fails, the full verdict fails on the table too, at any joints.
    let q = pamh.model.mid_joints();
    let s = feelgrasp::hand::clearance::Scene {
        palm_pose: palm(radius - 5e-4),
        object: None,
        resting_pose: Some(table),
    };
    assert_eq!(c.verdict(&q, &s, 0.0).unwrap(), Some(PairClass::HandTable));
}
