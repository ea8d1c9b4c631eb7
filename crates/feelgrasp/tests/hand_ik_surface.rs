//! Surface contacts: IK that touches a contact with the fingertip cap or a
//! pad point. Every solution is checked from the links' collision capsules
//! (not from the solver): FK puts the touching surface point on the
//! contact, its outward normal along the inward contact normal, and the
//! digit's capsule outside a plane and a sphere tangent at the contact.
#![allow(clippy::needless_range_loop)]

use feelgrasp::hand::{
    DlsOptions, HandError, IkAnswer, IkRequest, Pamh, SurfaceAnswer, SurfaceRequest, SurfaceSpot,
};
use nalgebra::Vector3;

mod surface_common;
use surface_common::*;

#[test]
fn fingertip_cap_touches_from_outside() {
    let h = Pamh::builtin();
    let m = &h.model;
    let mut rng = Rng(9);
    for i in 0..3 {
        let d3 = m.fingers[i].digits[2];
        let (a, b, r) = capsule(m, d3);
        let axis = (b - a).normalize();
        for _ in 0..200 {
            let q = rng.joints(m);
            // A direction on the cap's hemisphere and its surface point.
            let mut d = rng.unit();
            if d.dot(&axis) < 0.0 {
                d -= axis * (2.0 * d.dot(&axis));
            }
            let pose = m.link_poses(&q).unwrap()[d3];
            let c = palm(&pose, &(b + d * r));
            let n = pose.rotation * d;
            let req = SurfaceRequest::new(i, SurfaceSpot::Tip, c, n);
            let sols = reached(h.ik_surface(&req, &[0.0; 7]).unwrap());
            let dofs = m.chain_dofs(d3);
            assert!(
                sols.iter().any(|s| same(&s.joints, &q, &dofs)),
                "q not recovered"
            );
            for s in &sols {
                // The support point of the capsule in direction n.
                let poses = m.link_poses(&s.joints).unwrap();
                let rot = poses[d3].rotation;
                let local_n = rot.inverse() * n;
                let end = if local_n.dot(&a) > local_n.dot(&b) {
                    a
                } else {
                    b
                };
                check_touch(m, s, d3, &(end + local_n * r), &c, &n);
            }
        }
    }
}

#[test]
fn core_end_on_the_contact_drives_the_tip_into_the_object() {
    // The old target: the core end on the contact. Every such solution has
    // the capsule a full radius inside a plane tangent at the contact; the
    // surface target touches it from outside.
    let h = Pamh::builtin();
    let m = &h.model;
    let mut rng = Rng(3);
    for i in 0..3 {
        let d3 = m.fingers[i].digits[2];
        let (a, b, r) = capsule(m, d3);
        let mut penetrating = 0;
        for _ in 0..50 {
            let q = rng.joints(m);
            let pose = m.link_poses(&q).unwrap()[d3];
            let n = pose.rotation * Vector3::x();
            let c = palm(&pose, &(b + Vector3::x() * r));
            let IkAnswer::Reached(old) = h.ik(&IkRequest::tip(i, c), &[0.0; 7]).unwrap() else {
                continue;
            };
            for s in &old {
                let p = m.link_poses(&s.joints).unwrap()[d3];
                let clear = plane_clearance(&palm(&p, &a), &palm(&p, &b), r, &c, &n);
                assert!(
                    clear < -0.5 * r,
                    "core-end target does not penetrate: {clear}"
                );
                penetrating += 1;
            }
            let new = reached(
                h.ik_surface(&SurfaceRequest::new(i, SurfaceSpot::Tip, c, n), &[0.0; 7])
                    .unwrap(),
            );
            for s in &new {
                check_touch(m, s, d3, &(b + Vector3::x() * r), &c, &n);
            }
        }
        assert!(
            penetrating >= 10,
            "finger {i}: only {penetrating} old solutions"
        );
    }
}

#[test]
fn pad_points_anywhere_on_the_face() {
    let h = Pamh::builtin();
    let m = &h.model;
    let mut rng = Rng(17);
    for pad in 0..m.pads.len() {
        let i = m.pads[pad].finger;
        for _ in 0..120 {
            let q = rng.joints(m);
            let (u, v) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let (link, x, d) = pad_point(m, pad, u, v);
            let pose = m.link_poses(&q).unwrap()[link];
            let c = palm(&pose, &x);
            let n = pose.rotation * d;
            let req = SurfaceRequest::new(i, SurfaceSpot::Pad { pad, u, v }, c, n);
            let sols = reached(h.ik_surface(&req, &[0.0; 7]).unwrap());
            let dofs = m.chain_dofs(link);
            assert!(
                sols.iter().any(|s| same(&s.joints, &q, &dofs)),
                "pad {} ({u}, {v}): q not recovered",
                m.pads[pad].name
            );
            for s in &sols {
                check_touch(m, s, link, &x, &c, &n);
            }
        }
    }
}

#[test]
fn a_pad_point_off_the_plane_fixes_the_thumb() {
    // Thumb pad point (0.3, 0.8) of digit 3: its height off the finger plane
    // picks psi (two roots), position and normal keep one branch per root
    // at most; every branch reported touches.
    let h = Pamh::builtin();
    let m = &h.model;
    let pad = m.pads.iter().position(|p| p.name == "f0_d3_pad").unwrap();
    let q = vec![0.4, 0.3, 0.9, 0.0, 0.0, 0.0, 0.0];
    let (link, x, d) = pad_point(m, pad, 0.3, 0.8);
    let pose = m.link_poses(&q).unwrap()[link];
    let (c, n) = (palm(&pose, &x), pose.rotation * d);
    let sols = reached(
        h.ik_surface(
            &SurfaceRequest::new(
                0,
                SurfaceSpot::Pad {
                    pad,
                    u: 0.3,
                    v: 0.8,
                },
                c,
                n,
            ),
            &[0.0; 7],
        )
        .unwrap(),
    );
    assert!(sols.iter().any(|s| same(&s.joints, &q, &[0, 1, 2])));
    for s in &sols {
        check_touch(m, s, link, &x, &c, &n);
    }
    // The same contact with the normal turned off the plane by 0.1 rad: no branch.
    let tilted =
        nalgebra::UnitQuaternion::from_axis_angle(&(pose.rotation * Vector3::x_axis()), 0.1) * n;
    match h
        .ik_surface(
            &SurfaceRequest::new(
                0,
                SurfaceSpot::Pad {
                    pad,
                    u: 0.3,
                    v: 0.8,
                },
                c,
                tilted,
            ),
            &[0.0; 7],
        )
        .unwrap()
    {
        SurfaceAnswer::NormalNotMet { best_angle, .. } => assert!(best_angle > 0.05),
        other => panic!("expected a normal miss, got {other:?}"),
    }
}

#[test]
fn tip_cap_refuses_a_normal_behind_it() {
    // The core end can reach p - r n, but with n pointing back along the
    // digit the capsule's side would be in the object.
    let h = Pamh::builtin();
    let m = &h.model;
    let q = vec![0.0, 0.0, 0.0, 0.2, 0.5, 0.0, 0.0];
    let d3 = m.fingers[1].digits[2];
    let (_, b, r) = capsule(m, d3);
    let pose = m.link_poses(&q).unwrap()[d3];
    let back = pose.rotation * Vector3::new(-1.0, 0.3, 0.0).normalize();
    let c = palm(&pose, &b) + back * r;
    match h
        .ik_surface(
            &SurfaceRequest::new(1, SurfaceSpot::Tip, c, back),
            &[0.0; 7],
        )
        .unwrap()
    {
        SurfaceAnswer::NormalNotMet {
            best_angle,
            solutions,
        } => {
            assert!(!solutions.is_empty());
            let expect = (Vector3::new(-1.0f64, 0.3, 0.0).normalize().x).acos()
                - std::f64::consts::FRAC_PI_2;
            assert!(
                (best_angle - expect).abs() < 0.2,
                "{best_angle} vs {expect}"
            );
        }
        other => panic!("expected a refused cap, got {other:?}"),
    }
}

#[test]
fn damped_least_squares_touches_with_the_surface() {
    // The numeric route, on the PAMH's general model: same checks.
    let h = Pamh::builtin();
    let m = &h.model;
    let mut rng = Rng(23);
    let opt = DlsOptions::default();
    for i in 0..3 {
        let d3 = m.fingers[i].digits[2];
        let (_, b, r) = capsule(m, d3);
        let pad = m
            .pads
            .iter()
            .position(|p| p.finger == i && p.name.ends_with("d3_pad"))
            .unwrap();
        for _ in 0..10 {
            let q = rng.joints(m);
            let pose = m.link_poses(&q).unwrap()[d3];
            let d = Vector3::new(1.0, rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)).normalize();
            let (c, n) = (palm(&pose, &(b + d * r)), pose.rotation * d);
            let sols = reached(
                m.ik_surface_dls(&SurfaceRequest::new(i, SurfaceSpot::Tip, c, n), 16, &opt)
                    .unwrap(),
            );
            for s in &sols {
                let local_n = m.link_poses(&s.joints).unwrap()[d3].rotation.inverse() * n;
                check_touch(m, s, d3, &(b + local_n * r), &c, &n);
            }
            let (u, v) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let (link, x, dn) = pad_point(m, pad, u, v);
            let (c, n) = (palm(&pose, &x), pose.rotation * dn);
            let sols = reached(
                m.ik_surface_dls(
                    &SurfaceRequest::new(i, SurfaceSpot::Pad { pad, u, v }, c, n),
                    16,
                    &opt,
                )
                .unwrap(),
            );
            for s in &sols {
                check_touch(m, s, link, &x, &c, &n);
            }
        }
    }
}

#[test]
fn bad_surface_requests_are_refused() {
    let h = Pamh::builtin();
    let c = Vector3::new(0.0, 0.03, 0.1);
    let z = Vector3::z();
    let pad_f0 = h.model.pads.iter().position(|p| p.finger == 0).unwrap();
    let cases = [
        SurfaceRequest::new(
            1,
            SurfaceSpot::Pad {
                pad: pad_f0,
                u: 0.0,
                v: 0.0,
            },
            c,
            z,
        ),
        SurfaceRequest::new(
            1,
            SurfaceSpot::Pad {
                pad: 3,
                u: 1.5,
                v: 0.0,
            },
            c,
            z,
        ),
        SurfaceRequest::new(
            1,
            SurfaceSpot::Pad {
                pad: 99,
                u: 0.0,
                v: 0.0,
            },
            c,
            z,
        ),
        SurfaceRequest::new(1, SurfaceSpot::Tip, c, Vector3::zeros()),
        SurfaceRequest::new(1, SurfaceSpot::Tip, Vector3::new(f64::NAN, 0.0, 0.0), z),
        SurfaceRequest::new(5, SurfaceSpot::Tip, c, z),
    ];
    for r in cases {
        let e = h.ik_surface(&r, &[0.0; 7]).unwrap_err();
        assert!(
            matches!(e, HandError::BadArgument(_) | HandError::NotFound { .. }),
            "{e:?}"
        );
    }
}
