//! The posed clearance on degenerate input (typed errors or documented
//! answers, never a panic), unloaded meshes, and the closed-form
//! segment-triangle distance against dense samples.

use feelgrasp::hand::clearance::HandClearance;
use feelgrasp::hand::{HandError, HandModel, Link, Shape};
use feelgrasp::object::primitives::box_mesh;
use feelgrasp::object::queries::MeshQuery;
use feelgrasp::object::Mesh;
use nalgebra::{Isometry3, Vector3};

mod clearance_common;
use clearance_common::{at, capsule_x, cube, one_link, scene};

#[test]
fn degenerate_input_gives_errors_or_documented_answers() {
    let obj = cube();
    // A zero-length capsule is a ball.
    let ball = one_link(vec![Shape::Capsule {
        a: Vector3::zeros(),
        b: Vector3::zeros(),
        radius: 0.01,
    }]);
    let c = HandClearance::new(&ball).unwrap();
    let r = c
        .check(&[], &scene(at(0.0, 0.0, 0.07), Some(&obj), None), 0.0)
        .unwrap();
    assert!((r.object[0].signed_distance() - 0.01).abs() < 1e-9);
    // A zero radius, a NaN end, a flat hull: errors naming the link.
    for s in [
        capsule_x(0.01, 0.0),
        Shape::Capsule {
            a: Vector3::new(f64::NAN, 0.0, 0.0),
            b: Vector3::zeros(),
            radius: 0.01,
        },
        Shape::Hull {
            vertices: vec![
                Vector3::zeros(),
                Vector3::x(),
                Vector3::y(),
                Vector3::new(1.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [1, 3, 2]],
        },
        Shape::Cuboid {
            pose: Isometry3::identity(),
            half_extents: Vector3::new(0.01, 0.0, 0.01),
        },
    ] {
        match HandClearance::new(&one_link(vec![s])) {
            Err(HandError::Geometry(m)) => assert!(m.contains("palm"), "{m}"),
            other => panic!("{other:?}"),
        }
    }
    // A mesh that was never loaded is unsupported, not skipped.
    let unloaded = one_link(vec![Shape::Mesh {
        pose: Isometry3::identity(),
        filename: "hand.dae".into(),
        scale: Vector3::repeat(1.0),
    }]);
    match HandClearance::new(&unloaded) {
        Err(HandError::Unsupported(m)) => {
            assert!(m.contains("palm") && m.contains("hand.dae"), "{m}")
        }
        other => panic!("{other:?}"),
    }
    // A link with no geometry: nothing to measure, and the report says so.
    let empty = one_link(vec![]);
    let r = HandClearance::new(&empty)
        .unwrap()
        .check(
            &[],
            &scene(
                Isometry3::identity(),
                Some(&obj),
                Some(Isometry3::identity()),
            ),
            0.0,
        )
        .unwrap();
    assert!(r.object.is_empty() && r.table.is_empty() && r.hand.is_empty());
    assert_eq!(r.without_geometry, ["palm"]);
    assert!(r.is_clear() && r.worst().is_none());
    // An empty object mesh cannot be prepared for queries.
    let none = Mesh {
        vertices: vec![],
        faces: vec![],
        name: "empty".into(),
    };
    assert!(MeshQuery::new(&none).is_err());
    // Bad tolerance, an unsigned object query, a non-finite pose.
    let c = HandClearance::new(&one_link(vec![capsule_x(0.01, 0.01)])).unwrap();
    let s = scene(at(0.0, 0.0, 0.2), Some(&obj), None);
    for tol in [f64::NAN, -1e-3, f64::INFINITY] {
        assert!(matches!(
            c.check(&[], &s, tol),
            Err(HandError::BadArgument(_))
        ));
    }
    let unsigned = MeshQuery::unsigned(&box_mesh(Vector3::repeat(0.1), 1).unwrap()).unwrap();
    assert!(matches!(
        c.check(&[], &scene(at(0.0, 0.0, 0.2), Some(&unsigned), None), 0.0),
        Err(HandError::BadArgument(_))
    ));
    assert!(c
        .check(&[], &scene(at(f64::NAN, 0.0, 0.0), Some(&obj), None), 0.0)
        .is_err());
    assert!(c.check(&[0.0], &s, 0.0).is_err());
}

proptest::proptest! {
    #[test]
    fn segment_triangle_distance_matches_dense_sampling(
        p in proptest::array::uniform3(-1.0f64..1.0), q in proptest::array::uniform3(-1.0f64..1.0),
        a in proptest::array::uniform3(-1.0f64..1.0), b in proptest::array::uniform3(-1.0f64..1.0),
        c in proptest::array::uniform3(-1.0f64..1.0),
    ) {
        use feelgrasp::hand::segment_mesh::segment_triangle_closest;
        let v = |x: [f64; 3]| Vector3::from(x);
        let (p, q, a, b, c) = (v(p), v(q), v(a), v(b), v(c));
        proptest::prop_assume!((b - a).cross(&(c - a)).norm() > 1e-3);
        let (s, t) = segment_triangle_closest(&p, &q, &a, &b, &c);
        let exact = (s - t).norm();
        // parry's point-triangle distance over dense samples of the segment.
        let tri = Mesh::new("tri", vec![a, b, c], vec![[0, 1, 2]]).unwrap();
        let mq = MeshQuery::unsigned(&tri).unwrap();
        let n = 2000;
        let sampled = (0..=n)
            .map(|k| mq.distance(&(p + (q - p) * (k as f64 / n as f64))))
            .fold(f64::INFINITY, f64::min);
        proptest::prop_assert!(exact <= sampled + 1e-9, "{exact} > {sampled}");
        proptest::prop_assert!(sampled - exact <= (q - p).norm() / n as f64 + 1e-9);
        // The witness points lie on the segment and on the triangle.
        proptest::prop_assert!(mq.distance(&t) < 1e-9);
        proptest::prop_assert!(feelgrasp::hand::workspace::segment_distance(&s, &p, &q) < 1e-9);
    }
}

#[test]
fn a_finger_with_an_unloaded_mesh_is_an_error_not_infinitely_far() {
    use feelgrasp::hand::{Finger, Joint, JointKind};
    // Two one-digit fingers on a bare palm; finger b's digit is a mesh that
    // was never loaded. Its distance used to be skipped (infinity).
    let digit = |name: &str, shapes| Link {
        name: name.into(),
        shapes,
    };
    let links = vec![
        digit("palm", vec![]),
        digit("a", vec![capsule_x(0.01, 0.005)]),
        digit(
            "b",
            vec![Shape::Mesh {
                pose: Isometry3::identity(),
                filename: "b.dae".into(),
                scale: Vector3::repeat(1.0),
            }],
        ),
    ];
    let joint = |name: &str, child, y: f64| Joint {
        name: name.into(),
        kind: JointKind::Fixed,
        parent: 0,
        child,
        origin: at(0.0, y, 0.0),
        axis: Vector3::z_axis(),
        lower: 0.0,
        upper: 0.0,
        mimic: None,
        actuator: feelgrasp::hand::Actuator::direct(0.0),
    };
    let finger = |name: &str, l| Finger {
        name: name.into(),
        digits: vec![l],
        tip_link: l,
        tip_point: Vector3::zeros(),
        tip_normal: Vector3::x_axis(),
    };
    let h = HandModel::new(
        "m",
        links,
        vec![joint("ja", 1, 0.0), joint("jb", 2, 0.05)],
        vec![finger("fa", 1), finger("fb", 2)],
        vec![],
    )
    .unwrap();
    match h.finger_distance(&[], 0, 1) {
        Err(HandError::Unsupported(m)) => assert!(m.contains("b.dae"), "{m}"),
        other => panic!("{other:?}"),
    }
}
