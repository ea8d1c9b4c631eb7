//! Shared checks of the surface-contact tests: a seeded generator and the
//! links' capsules, from the model's collision geometry (not the solver).
#![allow(dead_code)]

use feelgrasp::hand::{HandModel, Shape, SurfaceAnswer, SurfaceSolution};
use nalgebra::{Isometry3, Point3, Vector3};

/// Seeded generator (splitmix64), uniform in [0, 1).
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    pub fn joints(&mut self, m: &HandModel) -> Vec<f64> {
        m.limits()
            .iter()
            .map(|&(lo, hi)| self.range(lo, hi))
            .collect()
    }
    pub fn unit(&mut self) -> Vector3<f64> {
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
pub fn capsule(m: &HandModel, link: usize) -> (Vector3<f64>, Vector3<f64>, f64) {
    match m.links[link].shapes[0] {
        Shape::Capsule { a, b, radius } => (a, b, radius),
        ref s => panic!("link {} is not a capsule: {s:?}", m.links[link].name),
    }
}

pub fn palm(pose: &Isometry3<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    (pose * Point3::from(*p)).coords
}

pub fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// Signed distance of the capsule `(a, b, r)` (palm frame) from the
/// half-space object `(x - c) . n >= 0` (n inward).
pub fn plane_clearance(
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
pub fn sphere_clearance(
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
pub fn capsule_normal(a: &Vector3<f64>, b: &Vector3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    let ab = b - a;
    let t = ((x - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (x - (a + ab * t)).normalize()
}

/// Checks one solution: the capsule of `link` at the solution's joints
/// touches `c` at `x_local` (a point of the link frame computed by the
/// test) with outward normal `n`, and stays outside a plane and two balls
/// tangent at `c`.
pub fn check_touch(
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

pub fn reached(a: SurfaceAnswer) -> Vec<SurfaceSolution> {
    match a {
        SurfaceAnswer::Reached(s) => s,
        other => panic!("not reached: {other:?}"),
    }
}

pub fn same(a: &[f64], b: &[f64], idx: &[usize]) -> bool {
    idx.iter().all(|&k| (a[k] - b[k]).abs() < 1e-7)
}

/// The pad point `(u, v)` computed by the test from the pad and its link's
/// capsule: `u` along the core, `v` as an arc around it (toward
/// `normal x along`); for the fingertip pad, on the cap of digit 3.
pub fn pad_point(m: &HandModel, pad: usize, u: f64, v: f64) -> (usize, Vector3<f64>, Vector3<f64>) {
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
