//! A PAMH pad touching a contact anywhere on its face (closed form), and
//! pads on the Barrett-like hand's cylinders (damped least squares); every
//! answer checked from the collision geometry.
#![allow(clippy::needless_range_loop)]

use feelgrasp::hand::{DlsOptions, Pamh, Shape, SurfaceAnswer, SurfaceRequest, SurfaceSpot};
use nalgebra::Vector3;

mod surface_common;
use surface_common::*;

#[test]
fn pad_face_finds_the_touching_point_and_joints() {
    // The contact of a random pad point; the face search finds (u, v) with
    // the joints, and every answer is checked at its own (u, v).
    let h = Pamh::builtin();
    let m = &h.model;
    let mut rng = Rng(41);
    let mut found = 0;
    for pad in 0..m.pads.len() {
        let i = m.pads[pad].finger;
        for _ in 0..100 {
            let q = rng.joints(m);
            let (u, v) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let (link, x, d) = pad_point(m, pad, u, v);
            let pose = m.link_poses(&q).unwrap()[link];
            let (c, n) = (palm(&pose, &x), pose.rotation * d);
            let req = SurfaceRequest::new(i, SurfaceSpot::Tip, c, n);
            let sols = reached(h.ik_pad_face(&req, pad, &[0.0; 7]).unwrap());
            let dofs = m.chain_dofs(link);
            assert!(
                sols.iter().any(|s| {
                    let [su, sv] = s.uv.unwrap();
                    same(&s.joints, &q, &dofs) && (su - u).abs() < 1e-6 && (sv - v).abs() < 1e-6
                }),
                "pad {} ({u}, {v}) not recovered",
                m.pads[pad].name
            );
            for s in &sols {
                let [su, sv] = s.uv.unwrap();
                assert!(su.abs() <= 1.0 && sv.abs() <= 1.0);
                let (link2, x2, _) = pad_point(m, pad, su, sv);
                assert_eq!(link2, link);
                check_touch(m, s, link, &x2, &c, &n);
                found += 1;
            }
        }
    }
    assert!(found >= 900);
}

#[test]
fn pad_face_refuses_a_normal_too_far_off_the_plane() {
    // Finger 1's digit-3 pad spans +-1.07 rad around the digit: a normal
    // 1.3 rad off the finger's plane has no point on it.
    let h = Pamh::builtin();
    let m = &h.model;
    let pad = m.pads.iter().position(|p| p.name == "f1_d3_pad").unwrap();
    let q = vec![0.0, 0.0, 0.0, 0.3, 0.6, 0.0, 0.0];
    let pose = m.link_poses(&q).unwrap()[m.pads[pad].link];
    let d = Vector3::new(0.0, 1.3f64.cos(), 1.3f64.sin());
    let (_, b, r) = capsule(m, m.pads[pad].link);
    let x = b * 0.5 + d * r;
    let (c, n) = (palm(&pose, &x), pose.rotation * d);
    let a = h
        .ik_pad_face(
            &SurfaceRequest::new(1, SurfaceSpot::Tip, c, n),
            pad,
            &[0.0; 7],
        )
        .unwrap();
    assert_eq!(a, SurfaceAnswer::NoPadPoint);
    // The same point at 1.0 rad lies on the face.
    let d = Vector3::new(0.0, 1.0f64.cos(), 1.0f64.sin());
    let x = b * 0.5 + d * r;
    let (c, n) = (palm(&pose, &x), pose.rotation * d);
    let sols = reached(
        h.ik_pad_face(
            &SurfaceRequest::new(1, SurfaceSpot::Tip, c, n),
            pad,
            &[0.0; 7],
        )
        .unwrap(),
    );
    let [u, v] = sols[0].uv.unwrap();
    assert!(u.abs() < 1e-9, "{u}");
    // across = normal x along = -z: +z is v < 0, v = -1.0 r / 7.5 mm.
    assert!((v + 0.007 / 0.0075).abs() < 1e-9, "{v}");
}

#[test]
fn barrett_like_pads_touch_by_damped_least_squares() {
    // Cylinder digits: the pad laid on the cylinder's side. Checked from
    // the cylinder: the point on the contact, at the radius from the axis
    // with the radial normal along the contact normal, both end discs
    // outside a plane tangent at the contact.
    let m = feelgrasp::hand::builtin::barrett_like();
    let mut rng = Rng(5);
    let opt = DlsOptions::default();
    let mut reached_count = 0;
    for pad in 0..m.pads.len() {
        let p = &m.pads[pad];
        let Shape::Cylinder {
            pose: cyl,
            half_length,
            radius,
        } = m.links[p.link].shapes[0]
        else {
            panic!("not a cylinder")
        };
        let axis = cyl.rotation * Vector3::z();
        let a = cyl.translation.vector - axis * half_length;
        let (n, al) = (p.normal.into_inner(), p.along.into_inner());
        for _ in 0..8 {
            let q = rng.joints(&m);
            let (u, v) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let phi = v * p.half_size[1] / radius;
            let radial = n * phi.cos() + n.cross(&al) * phi.sin();
            let s = ((p.center - a).dot(&axis) + u * p.half_size[0]).clamp(0.0, 2.0 * half_length);
            let x = a + axis * s + radial * radius;
            let pose = m.link_poses(&q).unwrap()[p.link];
            let (c, nc) = (palm(&pose, &x), pose.rotation * radial);
            let req = SurfaceRequest::new(p.finger, SurfaceSpot::Pad { pad, u, v }, c, nc);
            let SurfaceAnswer::Reached(sols) = m.ik_surface_dls(&req, 16, &opt).unwrap() else {
                continue;
            };
            reached_count += 1;
            for s in &sols {
                let pl = m.link_poses(&s.joints).unwrap()[p.link];
                let xp = palm(&pl, &x);
                assert!((xp - c).norm() <= 1e-6, "pad point off the contact");
                let (ax, a0) = (pl.rotation * axis, palm(&pl, &a));
                let foot = a0 + ax * (xp - a0).dot(&ax);
                assert!(((xp - foot).norm() - radius).abs() < 1e-12);
                let nr = (xp - foot).normalize();
                assert!(nr.cross(&nc).norm().atan2(nr.dot(&nc)) <= 1e-4);
                for e in [a0, a0 + ax * (2.0 * half_length)] {
                    let lateral = (1.0 - ax.dot(&nc).powi(2)).max(0.0).sqrt();
                    let clear = (c - e).dot(&nc) - radius * lateral;
                    assert!(clear >= -1e-6, "cylinder inside the plane by {clear}");
                }
            }
        }
    }
    assert!(reached_count == 48, "only {reached_count} of 48 reached");
}
