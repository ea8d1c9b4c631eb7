//! Surface contacts: IK that touches a contact with the fingertip cap or a
//! pad point. Every solution is checked from the links' collision capsules
//! (not from the solver): FK puts the touching surface point on the
//! contact, its outward normal along the inward contact normal, and the
//! digit's capsule outside a plane and a sphere tangent at the contact.
#![allow(clippy::needless_range_loop)]

use feelgrasp::hand::{
    DlsOptions, HandError, HandModel, IkAnswer, IkRequest, Pamh, Shape, SurfaceAnswer,
    SurfaceRequest, SurfaceSolution, SurfaceSpot,
};
use nalgebra::{Isometry3, Point3, Vector3};

/// Seeded generator (splitmix64), uniform in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn joints(&mut self, m: &HandModel) -> Vec<f64> {
        m.limits()
            .iter()
            .map(|&(lo, hi)| self.range(lo, hi))
            .collect()
    }
    fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            if v.norm() > 0.1 && v.norm() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// The capsule of a link in its own frame.
fn capsule(m: &HandModel, link: usize) -> (Vector3<f64>, Vector3<f64>, f64) {
    match m.links[link].shapes[0] {
        Shape::Capsule { a, b, radius } => (a, b, radius),
        ref s => panic!("link {} is not a capsule: {s:?}", m.links[link].name),
    }
}

fn palm(pose: &Isometry3<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    (pose * Point3::from(*p)).coords
}

fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// Signed distance of the capsule `(a, b, r)` (palm frame) from the
/// half-space object `(x - c) . n >= 0` (n inward).
fn plane_clearance(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    r: f64,
    c: &Vector3<f64>,
    n: &Vector3<f64>,
) -> f64 {
    (c - a).dot(n).min((c - b).dot(n)) - r
}

/// Signed distance of the capsule from the ball of radius `big` tangent at
/// `c` (centre `c + big n`).
fn sphere_clearance(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    r: f64,
    c: &Vector3<f64>,
    n: &Vector3<f64>,
    big: f64,
) -> f64 {
    segment_distance(&(c + n * big), a, b) - big - r
}

/// The outward normal of the capsule's surface at a surface point `x`.
fn capsule_normal(a: &Vector3<f64>, b: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    let ab = b - a;
    let t = ((x - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (x - (a + ab * t)).normalize()
}

/// Checks one solution: the capsule of `link` at the solution's joints
/// touches `c` at `x_local` (a point of the link frame computed by the
/// test) with outward normal `n`, and stays outside a plane and two balls
/// tangent at `c`.
fn check_touch(
    m: &HandModel,
    s: &SurfaceSolution,
    link: usize,
    x_local: &Vector3<f64>,
    c: &Vector3<f64>,
    n: &Vector3<f64>,
) {
    let poses = m.link_poses(&s.joints).unwrap();
    let (a, b, r) = capsule(m, link);
    let (pa, pb) = (palm(&poses[link], &a), palm(&poses[link], &b));
    let x = palm(&poses[link], x_local);
    assert!(
        (segment_distance(&x, &pa, &pb) - r).abs() < 1e-12,
        "point off the capsule"
    );
    assert!(
        (x - c).norm() <= 1e-6,
        "touching point {x} misses the contact {c} by {}",
        (x - c).norm()
    );
    let nx = capsule_normal(&pa, &pb, &x);
    let ang = nx.cross(n).norm().atan2(nx.dot(n));
    assert!(
        ang <= 1e-4,
        "outward normal off the contact normal by {ang} rad"
    );
    assert!(
        plane_clearance(&pa, &pb, r, c, n) >= -1e-6,
        "capsule inside the plane"
    );
    for big in [0.01, 0.1] {
        assert!(
            sphere_clearance(&pa, &pb, r, c, n, big) >= -1e-6,
            "capsule inside the ball {big}"
        );
    }
}

fn reached(a: SurfaceAnswer) -> Vec<SurfaceSolution> {
    match a {
        SurfaceAnswer::Reached(s) => s,
        other => panic!("not reached: {other:?}"),
    }
}

fn same(a: &[f64], b: &[f64], idx: &[usize]) -> bool {
    idx.iter().all(|&k| (a[k] - b[k]).abs() < 1e-7)
}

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

/// The pad point `(u, v)` computed by the test from the pad and its link's
/// capsule: `u` along the core, `v` as an arc around it (toward
/// `normal x along`); for the fingertip pad, on the cap of digit 3.
fn pad_point(m: &HandModel, pad: usize, u: f64, v: f64) -> (usize, Vector3<f64>, Vector3<f64>) {
    let p = &m.pads[pad];
    let (n, al) = (p.normal.into_inner(), p.along.into_inner());
    let ac = n.cross(&al);
    let f = &m.fingers[p.finger];
    if p.link == f.tip_link {
        let d3 = f.digits[2];
        let (_, b, r) = capsule(m, d3);
        let (al_a, be) = (u * p.half_size[0] / r, v * p.half_size[1] / r);
        let d = (n * al_a.cos() + al * al_a.sin()) * be.cos() + ac * be.sin();
        // The fingertip link has the digit's orientation (a fixed translation).
        return (d3, b + d * r, d);
    }
    let (a, _, r) = capsule(m, p.link);
    let phi = v * p.half_size[1] / r;
    let radial = n * phi.cos() + ac * phi.sin();
    let x = a + al * ((p.center - a).dot(&al) + u * p.half_size[0]);
    (p.link, x + radial * r, radial)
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
