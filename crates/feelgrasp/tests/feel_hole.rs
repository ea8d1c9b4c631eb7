//! The hole rule of `feel::learn` on analytic contact clouds: a convex
//! bottle (a cylinder with a conical shoulder and a neck) has no hole, and
//! neither does it with two contacts under a lip facing away from each
//! other (the evidence that once fitted the built-in bottle a 402 mm ring);
//! a torus felt all round, or only on part of its inner rim, has one and is
//! learnt as a ring; a ring wider than the contacts, or felt on its inner
//! side from one direction only, is refused as evidence.

use feelgrasp::feel::learn::ring::{implausible, Ring};
use feelgrasp::feel::learn::{learn, LearnOptions};
use nalgebra::Vector3;

type Contacts = Vec<([f64; 3], [f64; 3])>;

fn push(c: &mut Contacts, p: Vector3<f64>, inward: Vector3<f64>) {
    let n = inward.normalize();
    c.push(([p.x, p.y, p.z], [n.x, n.y, n.z]));
}

/// A convex bottle about z: a cylinder of radius 35 mm from z = 0 to 120
/// mm, a cone up to a neck of radius 12 mm at z = 160 mm, the neck to
/// z = 190 mm; contacts all round on each part, the base and the top.
fn convex_bottle() -> Contacts {
    let mut c = Contacts::new();
    let (r, neck, z0, z1, z2) = (0.035, 0.012, 0.12, 0.16, 0.19);
    // The cone's outward normal: radial and up, by its slope.
    let slope = (r - neck) / (z1 - z0);
    for i in 0..12 {
        let a = i as f64 * std::f64::consts::TAU / 12.0;
        let radial = Vector3::new(a.cos(), a.sin(), 0.0);
        for z in [0.02, 0.06, 0.1] {
            push(&mut c, radial * r + Vector3::z() * z, -radial);
        }
        let t: f64 = 0.5;
        let cone = radial * (r - t * (r - neck)) + Vector3::z() * (z0 + t * (z1 - z0));
        push(&mut c, cone, -(radial + Vector3::z() * slope));
        push(&mut c, radial * neck + Vector3::z() * 0.175, -radial);
    }
    for (x, y) in [(0.0, 0.0), (0.015, 0.0), (-0.015, 0.0), (0.0, 0.015)] {
        push(&mut c, Vector3::new(x, y, 0.0), Vector3::z());
    }
    push(&mut c, Vector3::new(0.0, 0.0, z2), -Vector3::z());
    c
}

/// Contacts on a torus about z (R = 40 mm, r = 12 mm) at `u` steps round
/// the axis and `v` steps round the tube.
fn torus(us: &[f64], vs: &[f64]) -> Contacts {
    let (big, small) = (0.04, 0.012);
    let mut c = Contacts::new();
    for &u in us {
        for &v in vs {
            let out = Vector3::new(v.cos() * u.cos(), v.cos() * u.sin(), v.sin());
            let p = Vector3::new(big * u.cos(), big * u.sin(), 0.0) + out * small;
            push(&mut c, p, -out);
        }
    }
    c
}

fn steps(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| i as f64 * std::f64::consts::TAU / n as f64)
        .collect()
}

#[test]
fn a_convex_bottle_has_no_hole() {
    let est = learn(&convex_bottle(), None, &LearnOptions::default()).unwrap();
    assert!(!est.hole.found, "{:?}", est.hole);
    assert_eq!(est.hole.facing_away, 0, "{:?}", est.hole);
    assert_eq!(est.solid, "superquadric");
}

#[test]
fn two_contacts_facing_away_from_each_other_make_no_hole() {
    // Under a lip round the neck, on opposite sides: each inward normal
    // points up and out, away from the centre and from the other.
    let mut c = convex_bottle();
    for side in [1.0, -1.0] {
        let p = Vector3::new(side * 0.016, 0.0, 0.182);
        push(&mut c, p, Vector3::new(side, 0.0, 1.2));
    }
    let est = learn(&c, None, &LearnOptions::default()).unwrap();
    assert!(est.hole.facing_away >= 2, "{:?}", est.hole);
    assert!(!est.hole.facing_away_agree, "{:?}", est.hole);
    assert!(!est.hole.found, "{:?}", est.hole);
    assert_eq!(est.solid, "superquadric", "{:?}", est.ring);
}

#[test]
fn a_torus_felt_all_round_has_a_hole_and_is_a_ring() {
    let est = learn(
        &torus(&steps(16), &steps(6)),
        None,
        &LearnOptions::default(),
    )
    .unwrap();
    assert!(est.hole.found, "{:?}", est.hole);
    assert_eq!(est.solid, "ring");
    assert!(est.hole.ring_refused.is_none(), "{:?}", est.hole);
    let r = &est.ring.as_ref().unwrap().shape;
    assert!((r.major - 0.04).abs() < 1e-3 && (r.minor - 0.012).abs() < 1e-3);
}

#[test]
fn a_torus_felt_in_part_has_a_hole() {
    // Eight positions round the axis, the outer side, top and bottom and the
    // inner rim of the tube, as a hand's grasps give them.
    let v = [0.0, 1.2, std::f64::consts::PI, -1.2];
    let est = learn(&torus(&steps(8), &v), None, &LearnOptions::default()).unwrap();
    assert!(est.hole.found, "{:?}", est.hole);
    assert_eq!(est.solid, "ring", "{:?}", est.hole);
}

#[test]
fn implausible_rings_are_refused() {
    let cloud: Vec<Vector3<f64>> = torus(&steps(16), &steps(6))
        .iter()
        .map(|(p, _)| Vector3::from(*p))
        .collect();
    let ring = Ring {
        centre: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        major: 0.04,
        minor: 0.012,
    };
    assert_eq!(implausible(&ring, &cloud, 2), None);
    // 402 mm across the bottle's 200 mm of contacts.
    let wide = Ring {
        major: 0.402,
        ..ring.clone()
    };
    let why = implausible(&wide, &cloud, 2).unwrap();
    assert!(why.contains("wider than the contacts"), "{why}");
    // The outer rim felt all round, the inner rim from one side only (two
    // contacts 0.3 rad apart about the axis).
    let outer = torus(&steps(16), &[0.0]);
    let inner = torus(&[0.0, 0.3], &[std::f64::consts::PI]);
    let one_side: Vec<Vector3<f64>> = outer
        .iter()
        .chain(&inner)
        .map(|(p, _)| Vector3::from(*p))
        .collect();
    let why = implausible(&ring, &one_side, 2).unwrap();
    assert!(why.contains("inner side"), "{why}");
    // From across the hole, it is a ring.
    let across = torus(&[0.0, std::f64::consts::PI], &[std::f64::consts::PI]);
    let both: Vec<Vector3<f64>> = outer
        .iter()
        .chain(&across)
        .map(|(p, _)| Vector3::from(*p))
        .collect();
    assert_eq!(implausible(&ring, &both, 2), None);
}
