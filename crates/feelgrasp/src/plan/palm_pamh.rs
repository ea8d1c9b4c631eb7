//! The PAMH's palm pose, solved from the contacts (the paper's hand).
//!
//! The two opposed fingers move in one plane of the palm, `x = b_x` (their
//! joint axes are the palm's `x`; `b` their bases). A digit of radius `r`
//! touches the contact `p` with inward normal `n` exactly when its core
//! passes through the foot `f = p - r n` with the surface normal there
//! equal to `n`; so both feet `f1, f2` of the pair lie in the plane, and
//! the palm's `x` axis is perpendicular to the line `f1 - f2`. The thumb
//! pushes toward `-x` (it flexes toward the fingers' plane), so the first
//! `x` is the thumb's normal reversed and made perpendicular to the line;
//! the family is searched round it: `x` turned about the line by 0 and
//! +-20 degrees, and the palm turned in the fingers' plane (its `y` from
//! the line) by 0, +-15 and +-30 degrees.
//!
//! With the axes fixed, the palm's place along `x` is the fingers' plane,
//! and its place in the plane comes two ways, both sifted by the same
//! cheap planar tests of all three digits ([`super::palm_thumb`]):
//!
//! - solved for the thumb's pads: the thumb's plane gives the place along
//!   `y` (for each tilt of the normal about the digit's core), and each
//!   digit's touch a height ([`super::palm_thumb::thumb_pad_places`]);
//! - solved for the opposed pair, the thumb's cap left free (a cap touches
//!   at any tilt): the two fingers' circles (`pair_places`).
//!
//! At each pose each finger's touch is then solved in closed form (which
//! also checks the joint limits): [`Pamh::ik_pad_face`] (a pad anywhere on
//! its face) and [`Pamh::ik_surface`] (the fingertip cap).

use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};

use super::palm_thumb::{thumb_pad_places, DigitTest, PalmAxes, PAD_PLACES};
use super::touch::{Configuration, Touch};
use crate::hand::contact_point::SurfaceSpot;
use crate::hand::ik_surface::{SurfaceAnswer, SurfaceRequest, SurfaceSolution};
use crate::hand::pamh::{finger_joint_range, Pamh};
use crate::hand::Result;

/// The PAMH's finger indices: the thumb, finger 1 and finger 2.
pub const THUMB: usize = 0;

/// Turns of `x` about the pair's line (rad).
const X_TURNS: [f64; 3] = [0.0, 0.35, -0.35];
/// Turns of the palm in the fingers' plane (rad).
const PLANE_TURNS: [f64; 5] = [0.0, 0.26, -0.26, 0.52, -0.52];
/// The two points where circles of radius `rad` about `a` and `b` (2-D
/// coordinates) meet.
fn circles_meet(a: [f64; 2], b: [f64; 2], rad: f64) -> Vec<[f64; 2]> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if len < 1e-9 || len > 2.0 * rad {
        return Vec::new();
    }
    let h = (rad * rad - 0.25 * len * len).max(0.0).sqrt();
    let m = [a[0] + 0.5 * d[0], a[1] + 0.5 * d[1]];
    let u = [-d[1] / len, d[0] / len];
    vec![
        [m[0] + h * u[0], m[1] + h * u[1]],
        [m[0] - h * u[0], m[1] - h * u[1]],
    ]
}

/// The palm's places `[o_y, o_z]` at which the opposed pair (contacts 0
/// and 1) touches, the thumb left free: a digit-3 pad touching at `s`
/// along the digit fixes the digit's direction `e` (square to the normal
/// in the plane, `e = n x z_f` with `z_f` the finger's joint axis), so
/// joint 3 is at `f - s e`, and joint 2, at `P + c` for palm origin `P`
/// (`c` = the base plus `L1` along the palm normal), must lie at `L2` from
/// it: `P` is on the circle of radius `L2` about `f - s e - c`, and the two
/// fingers' circles meet in at most two points. The feet are tried at a
/// quarter, half and three quarters of each pad, and with the fingertip
/// caps pushing along their digits; a digit-2 pad touching at `s` puts
/// joint 2 at `f - s e` at once. These are the places for a thumb touching
/// with its cap, which leaves the place along `y` free
/// ([`super::palm_thumb`] solves the thumb's pads).
fn pair_places(
    pamh: &Pamh,
    axes: &PalmAxes,
    feet: &[Vector3<f64>; 3],
    normals: &[Vector3<f64>; 3],
) -> Vec<[f64; 2]> {
    let prm = &pamh.params;
    let [l1, l2, l3] = prm.digit_lengths;
    let PalmAxes { x, y, z, .. } = axes;
    let plane = |v: &Vector3<f64>| [v.dot(y), v.dot(z)];
    let c = prm.finger_bases.map(|b| y * b[1] + z * (b[2] + l1));
    let axis = [*x, -x];
    let dir = |k: usize, pad: bool| {
        let mut n = normals[k] - x * x.dot(&normals[k]);
        if n.norm() < 1e-6 {
            n = *z;
        }
        let n = n.normalize();
        if pad {
            n.cross(&axis[k])
        } else {
            n
        }
    };
    let mut modes: Vec<[(Vector3<f64>, f64); 2]> = Vec::new();
    for &s1 in &PAD_PLACES {
        for &s2 in &PAD_PLACES {
            modes.push([(dir(0, true), s1 * l3), (dir(1, true), s2 * l3)]);
        }
    }
    modes.push([(dir(0, false), l3), (dir(1, false), l3)]);
    let mut places = Vec::new();
    for m in modes {
        let centre = |k: usize| plane(&(feet[k] - m[k].0 * m[k].1 - c[k]));
        places.extend(circles_meet(centre(0), centre(1), l2));
    }
    for k in 0..2 {
        for &s in &PAD_PLACES {
            places.push(plane(&(feet[k] - dir(k, true) * (s * l2) - c[k])));
        }
    }
    places
}

/// The palm poses of the family for contacts touched by finger 1, finger 2
/// and the thumb (object frame, inward normals), palm poses in the object
/// frame. The search drops those whose palm plate would hold a vertex of
/// the object's hull ([`palm_holds_vertex`]) after the cheaper workspace
/// test.
pub fn palm_poses(
    pamh: &Pamh,
    points: &[Vector3<f64>; 3],
    normals: &[Vector3<f64>; 3],
    r: f64,
) -> Vec<Isometry3<f64>> {
    let prm = &pamh.params;
    let feet: [Vector3<f64>; 3] = std::array::from_fn(|k| points[k] - normals[k] * r);
    let d = feet[0] - feet[1];
    let w = d.norm();
    if w < 1e-9 {
        return Vec::new();
    }
    let y0 = d / w;
    let mut x0 = -(normals[2] - y0 * y0.dot(&normals[2]));
    if x0.norm() < 0.2 {
        // The thumb pushes along the pair's line: no preferred x.
        x0 = super::candidates::perpendiculars(&y0).0;
    }
    let x0 = x0.normalize();
    let bases = prm.finger_bases.map(Vector3::from);
    let plane_x = 0.5 * (bases[0].x + bases[1].x);
    let mut out = Vec::new();
    for &gx in &X_TURNS {
        let x = Rotation3::from_axis_angle(&Unit::new_normalize(y0), gx) * x0;
        for &gy in &PLANE_TURNS {
            let y = Rotation3::from_axis_angle(&Unit::new_normalize(x), gy) * y0;
            let z = x.cross(&y);
            let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                Matrix3::from_columns(&[x, y, z]),
            ));
            let o_x = feet[0].dot(&x) - plane_x;
            let axes = PalmAxes { x, y, z, o_x };
            let test = DigitTest::new(pamh, &axes, &feet, normals);
            let mut places = thumb_pad_places(&test);
            places.extend(
                pair_places(pamh, &axes, &feet, normals)
                    .into_iter()
                    .filter(|&pq| test.passes(pq)),
            );
            for pq in places {
                let o = y * pq[0] + z * pq[1] + x * o_x;
                out.push(Isometry3::from_parts(Translation3::from(o), rot));
            }
        }
    }
    out
}

/// Whether a hull vertex lies inside the palm plate at `palm` (a cheap
/// necessary test; the clearance stage checks the true mesh).
pub fn palm_holds_vertex(pamh: &Pamh, palm: &Isometry3<f64>, hull: &[Vector3<f64>]) -> bool {
    let inv = palm.inverse();
    // The rotation as a matrix: nine products per vertex.
    let (r, t) = (inv.rotation.to_rotation_matrix(), inv.translation.vector);
    let rad = pamh.params.palm_radius;
    hull.iter().any(|v| {
        let l = r * v + t;
        l.z < -1e-4 && l.x >= 0.0 && l.x * l.x + l.y * l.y < rad * rad
    })
}

/// Whether the fingertip cap's centre can be put at `e` (palm frame) at
/// all: in the finger's plane and within `L2 + L3` of its joint 2 (a cheap
/// test before the closed form, which also finds the nearest reach when
/// it fails).
fn cap_may_reach(pamh: &Pamh, finger: usize, e: &Vector3<f64>) -> bool {
    let p = &pamh.params;
    let [l1, l2, l3] = p.digit_lengths;
    let j2 = if finger == THUMB {
        let psi = e.y.atan2(e.x);
        // Either root of psi: the nearer joint 2 decides.
        let r = p.thumb_track_radius;
        let a = Vector3::new(r * psi.cos(), r * psi.sin(), l1);
        let b = -Vector3::new(a.x, a.y, -l1);
        return (e - a).norm().min((e - b).norm()) <= l2 + l3;
    } else {
        let b = Vector3::from(p.finger_bases[finger - 1]);
        if (e.x - b.x).abs() > 1e-6 {
            return false;
        }
        b + Vector3::new(0.0, 0.0, l1)
    };
    (e - j2).norm() <= l2 + l3
}

/// Up to two best ways for one finger to touch `(p, n)` (palm frame): each
/// pad anywhere on its face, and the fingertip cap. Ranked by how central
/// the touching point is on its pad (the cap counts as a pad's rim).
fn finger_touches<'a>(
    pamh: &'a Pamh,
    finger: usize,
    p: &Vector3<f64>,
    n: &Vector3<f64>,
    rest: &[f64],
) -> Result<Vec<(f64, SurfaceSolution, &'a str, usize)>> {
    let m = &pamh.model;
    let req = SurfaceRequest::new(finger, SurfaceSpot::Tip, *p, *n);
    let mut found = Vec::new();
    for (k, pad) in m.pads.iter().enumerate() {
        if pad.finger != finger || m.links[pad.link].shapes.is_empty() {
            continue;
        }
        if let SurfaceAnswer::Reached(sols) = pamh.ik_pad_face(&req, k, rest)? {
            for s in sols {
                let [u, v] = s.uv.unwrap_or([0.0, 0.0]);
                found.push((u.abs() + v.abs(), s, pad.name.as_str(), pad.digit));
            }
        }
    }
    if cap_may_reach(pamh, finger, &(p - n * pamh.params.half_thickness)) {
        if let SurfaceAnswer::Reached(sols) = pamh.ik_surface_with(&req, rest, false)? {
            for s in sols {
                found.push((1.5, s, "tip", 3));
            }
        }
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    found.truncate(2);
    Ok(found)
}

/// The configurations (at most four, best first) at palm pose `palm` in
/// which finger 1, finger 2 and the thumb touch `points[0..3]` with normals
/// `normals` (object frame); the contacts' order in the touches is that of
/// `order` (`order[k]` the tuple index of the contact finger k touches).
pub fn touch_at(
    pamh: &Pamh,
    palm: &Isometry3<f64>,
    points: &[Vector3<f64>; 3],
    normals: &[Vector3<f64>; 3],
) -> Result<Vec<Configuration>> {
    let m = &pamh.model;
    let inv = palm.inverse();
    let rest = m.mid_joints();
    // Finger 1, finger 2, thumb.
    let fingers = [1usize, 2, THUMB];
    let mut per: Vec<Vec<(f64, SurfaceSolution, &str, usize)>> = vec![Vec::new(); 3];
    // The thumb first: it is the likeliest to fail.
    for k in [2, 0, 1] {
        let p = (inv * Point3::from(points[k])).coords;
        let n = inv.rotation * normals[k];
        let t = finger_touches(pamh, fingers[k], &p, &n, &rest)?;
        if t.is_empty() {
            return Ok(Vec::new());
        }
        per[k] = t;
    }
    let mut combos = Vec::new();
    for a in &per[0] {
        for b in &per[1] {
            for c in &per[2] {
                combos.push((a.0 + b.0 + c.0, [a, b, c]));
            }
        }
    }
    combos.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    for (_, parts) in combos.into_iter().take(4) {
        let mut q = rest.clone();
        let mut touches = Vec::with_capacity(3);
        let (mut pe, mut ne) = (0.0f64, 0.0f64);
        for (k, (_, s, spot, digit)) in parts.iter().enumerate() {
            for j in finger_joint_range(fingers[k]) {
                q[j] = s.joints[j];
            }
            pe = pe.max(s.position_error);
            ne = ne.max(s.normal_error);
            touches.push(Touch {
                finger: fingers[k],
                link: s.point.link,
                local: s.point.local,
                spot: spot.to_string(),
                digit: *digit,
            });
        }
        out.push(Configuration {
            palm: *palm,
            joints: q,
            touches,
            position_error: pe,
            normal_error: ne,
        });
    }
    Ok(out)
}
