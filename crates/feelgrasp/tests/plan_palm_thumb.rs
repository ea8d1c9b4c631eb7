//! The PAMH's palm-pose family is solved for the thumb too
//! (`plan::palm_thumb`): its cheap planar tests must agree with the
//! closed-form inverse kinematics, which is independent of them.
//!
//! - Every pose the family proposes is one at which the closed forms touch
//!   all three contacts (the planar tests pass nothing the closed form
//!   refuses), on contacts round a sphere, on a box and on a cylinder.
//! - Contacts made by forward kinematics, with the thumb turned on its
//!   track and touching with the side of its pad (its normal out of the
//!   thumb's plane) or with its fingertip cap, are met by a pose of the
//!   family at which the closed forms touch them.

use feelgrasp::hand::Pamh;
use feelgrasp::plan::palm_pamh::{palm_poses, touch_at};
use nalgebra::{Isometry3, Point3, Vector3};

/// A small deterministic generator (64-bit LCG, Knuth's constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Checks every pose of the family for contacts `(points, normals)` in
/// both orders of the pair; returns how many poses were proposed.
fn every_pose_touches(pamh: &Pamh, points: [Vector3<f64>; 3], normals: [Vector3<f64>; 3]) -> usize {
    let r = pamh.params.half_thickness;
    let mut proposed = 0;
    for order in [[0usize, 1, 2], [1, 0, 2]] {
        let p = order.map(|k| points[k]);
        let n = order.map(|k| normals[k]);
        for palm in palm_poses(pamh, &p, &n, r) {
            proposed += 1;
            let configs = touch_at(pamh, &palm, &p, &n).unwrap();
            assert!(
                !configs.is_empty(),
                "a proposed palm pose at which a digit cannot touch: {points:?} {normals:?}"
            );
            for c in &configs {
                assert!(c.position_error < 1e-6, "{}", c.position_error);
            }
        }
    }
    proposed
}

#[test]
fn every_proposed_pose_is_one_the_closed_forms_touch() {
    let pamh = Pamh::builtin();
    let mut rng = Lcg(7);
    let unit = |rng: &mut Lcg| loop {
        let v = Vector3::new(rng.next(), rng.next(), rng.next()) * 2.0 - Vector3::repeat(1.0);
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return v.normalize();
        }
    };
    let mut proposed = 0;
    // Round a sphere of radius 35 mm: the pair nearly opposed, the thumb
    // anywhere; normals point inward.
    for _ in 0..60 {
        let a = unit(&mut rng);
        let b = (-a + unit(&mut rng) * 0.3).normalize();
        let c = unit(&mut rng);
        let pts = [a, b, c].map(|u| u * 0.035);
        proposed += every_pose_touches(&pamh, pts, [-a, -b, -c]);
    }
    // A 50 x 40 x 60 mm box: the pair on opposite faces, the thumb on a
    // third face.
    let half = Vector3::new(0.025, 0.02, 0.03);
    for _ in 0..60 {
        let axis = (rng.next() * 3.0) as usize % 3;
        let third = (axis + 1 + (rng.next() * 2.0) as usize % 2) % 3;
        let spot = |k: usize, sign: f64, rng: &mut Lcg| {
            let mut p = Vector3::new(
                (rng.next() - 0.5) * 1.6 * half.x,
                (rng.next() - 0.5) * 1.6 * half.y,
                (rng.next() - 0.5) * 1.6 * half.z,
            );
            p[k] = sign * half[k];
            let mut n = Vector3::zeros();
            n[k] = -sign;
            (p, n)
        };
        let s = if rng.next() < 0.5 { 1.0 } else { -1.0 };
        let (p0, n0) = spot(axis, 1.0, &mut rng);
        let (p1, n1) = spot(axis, -1.0, &mut rng);
        let (p2, n2) = spot(third, s, &mut rng);
        proposed += every_pose_touches(&pamh, [p0, p1, p2], [n0, n1, n2]);
    }
    // A cylinder of radius 25 mm about z: the pair across it, the thumb
    // on its side or its top.
    for _ in 0..60 {
        let t = rng.next() * std::f64::consts::TAU;
        let side = |t: f64, z: f64| {
            let u = Vector3::new(t.cos(), t.sin(), 0.0);
            (u * 0.025 + Vector3::z() * z, -u)
        };
        let (p0, n0) = side(t, (rng.next() - 0.5) * 0.04);
        let (p1, n1) = side(
            t + std::f64::consts::PI + (rng.next() - 0.5) * 0.4,
            (rng.next() - 0.5) * 0.04,
        );
        let (p2, n2) = if rng.next() < 0.5 {
            side(
                rng.next() * std::f64::consts::TAU,
                (rng.next() - 0.5) * 0.04,
            )
        } else {
            (
                Vector3::new((rng.next() - 0.5) * 0.03, (rng.next() - 0.5) * 0.03, 0.03),
                -Vector3::z(),
            )
        };
        proposed += every_pose_touches(&pamh, [p0, p1, p2], [n0, n1, n2]);
    }
    // The test means something only if the family proposes poses.
    assert!(proposed > 1000, "only {proposed} poses proposed");
}

/// The contacts of fingers 1, 2 and the thumb (in that order) at joints
/// `q` and palm pose `truth`, each at `(pad digit, u, v)` or the cap.
fn contacts_by_fk(
    pamh: &Pamh,
    q: &[f64],
    truth: &Isometry3<f64>,
    spots: [Option<(usize, f64, f64)>; 3],
) -> ([Vector3<f64>; 3], [Vector3<f64>; 3]) {
    let m = &pamh.model;
    let poses = m.link_poses(q).unwrap();
    let (mut points, mut normals) = ([Vector3::zeros(); 3], [Vector3::zeros(); 3]);
    for (k, finger) in [1usize, 2, 0].into_iter().enumerate() {
        let (link, local, normal) = match spots[k] {
            Some((digit, u, v)) => {
                let pad = m
                    .pads
                    .iter()
                    .position(|p| {
                        p.finger == finger && p.digit == digit && !m.links[p.link].shapes.is_empty()
                    })
                    .unwrap();
                let sp = m.pad_surface_point(pad, u, v).unwrap();
                (sp.link, sp.local, sp.normal.into_inner())
            }
            None => {
                // The cap: digit 3's end, pushing along the digit and 0.4
                // rad across it.
                let link = m
                    .pads
                    .iter()
                    .find(|p| p.finger == finger && p.digit == 3)
                    .unwrap()
                    .link;
                let [_, _, l3] = pamh.params.digit_lengths;
                let r = pamh.params.half_thickness;
                let dir = Vector3::new(0.4f64.cos(), 0.4f64.sin(), 0.0);
                (link, Vector3::new(l3, 0.0, 0.0) + dir * r, dir)
            }
        };
        points[k] = (truth * poses[link] * Point3::from(local)).coords;
        normals[k] = truth.rotation * (poses[link].rotation * normal);
    }
    (points, normals)
}

#[test]
fn a_turned_thumb_touching_with_its_side_or_cap_is_met_by_the_family() {
    let pamh = Pamh::builtin();
    let r = pamh.params.half_thickness;
    let truth = Isometry3::new(
        Vector3::new(0.01, -0.02, 0.12),
        Vector3::new(0.3, -1.2, 0.4),
    );
    for (q, spots) in [
        // The thumb turned by 0.3 rad, its pad's side (v = 0.4) touching.
        (
            [0.3, 0.1, 0.6, 0.2, 0.7, 0.25, 0.6],
            [
                Some((3, 0.0, 0.0)),
                Some((3, 0.2, 0.0)),
                Some((3, 0.1, 0.4)),
            ],
        ),
        // The thumb turned the other way, its pad's other side.
        (
            [-0.4, 0.0, 0.8, 0.3, 0.5, 0.3, 0.5],
            [
                Some((3, -0.3, 0.0)),
                Some((3, 0.0, 0.1)),
                Some((3, 0.0, -0.5)),
            ],
        ),
        // The thumb's fingertip cap, a finger's digit-2 pad.
        (
            [0.2, 0.3, 0.9, 0.4, 0.2, 0.1, 0.9],
            [Some((2, 0.0, 0.0)), Some((3, 0.0, 0.0)), None],
        ),
    ] {
        let (points, normals) = contacts_by_fk(&pamh, &q, &truth, spots);
        let family = palm_poses(&pamh, &points, &normals, r);
        let touched = family
            .iter()
            .filter(|palm| !touch_at(&pamh, palm, &points, &normals).unwrap().is_empty())
            .count();
        assert!(touched > 0, "no pose of {} touches {spots:?}", family.len());
    }
}
