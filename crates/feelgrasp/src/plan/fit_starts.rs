//! Where the palm-pose optimiser ([`super::palm_fit`]) starts: the palm
//! pose that best maps the pads onto the contacts — Kabsch's fit of
//! points with directions (Markley, J. Astronaut. Sci. 36(3), 1988) — and
//! the palm above the object facing down, turned about the vertical by the
//! same fit in the plane.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Vector3};

use super::palm_fit::{Problem, State};

/// The rotation `R` minimising `sum w |R a - b|^2` over point pairs
/// (centred) and direction pairs.
pub(crate) fn kabsch(
    a: &[Vector3<f64>],
    b: &[Vector3<f64>],
    da: &[Vector3<f64>],
    db: &[Vector3<f64>],
    scale: f64,
) -> (Rotation3<f64>, Vector3<f64>) {
    let ca = a.iter().sum::<Vector3<f64>>() / a.len() as f64;
    let cb = b.iter().sum::<Vector3<f64>>() / b.len() as f64;
    let mut h = Matrix3::zeros();
    for (p, q) in a.iter().zip(b) {
        h += (p - ca) * (q - cb).transpose();
    }
    for (p, q) in da.iter().zip(db) {
        h += p * q.transpose() * (scale * scale);
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return (Rotation3::identity(), cb - ca);
    };
    let v = vt.transpose();
    let mut d = Matrix3::identity();
    if (v * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = Rotation3::from_matrix_unchecked(v * d * u.transpose());
    (r, cb - r * ca)
}

/// The joints at `frac` of every range and the feet mid-pad; `poses` are
/// the links' poses there.
fn open_hand(
    prob: &Problem,
    frac: f64,
    limits: &[(f64, f64)],
    poses: &mut [Isometry3<f64>],
) -> (Vec<f64>, Vec<f64>) {
    let q0: Vec<f64> = limits
        .iter()
        .map(|(lo, hi)| lo + frac * (hi - lo))
        .collect();
    prob.hand.link_poses_into(&q0, poses);
    let s0 = prob
        .touch
        .iter()
        .map(|t| 0.5 * (t.s_range.0 + t.s_range.1))
        .collect();
    (q0, s0)
}

/// A start with the palm above the contacts facing down (the table's up
/// `up`, object frame), turned about the vertical so that the pads (at
/// `frac` of every joint range), seen from above, best match the contacts
/// (Kabsch's fit in the plane), 3 cm above the highest contact.
pub(crate) fn start_from_above(
    prob: &Problem,
    frac: f64,
    limits: &[(f64, f64)],
    up: &Vector3<f64>,
    poses: &mut [Isometry3<f64>],
) -> Option<State> {
    let (q0, s0) = open_hand(prob, frac, limits, poses);
    let (e1, e2) = super::candidates::perpendiculars(up);
    // Palm-frame pad places, mirrored (the palm's z points down, so its
    // x-y plane seen from above is mirrored), and the contacts in (e1, e2).
    let a: Vec<[f64; 2]> = prob
        .touch
        .iter()
        .zip(&s0)
        .map(|(t, s)| {
            let p = poses[t.link] * Point3::from(t.a + (t.b - t.a) * *s);
            [p.x, -p.y]
        })
        .collect();
    let b: Vec<[f64; 2]> = prob
        .points
        .iter()
        .map(|p| [p.dot(&e1), p.dot(&e2)])
        .collect();
    let n = a.len() as f64;
    let ca = a
        .iter()
        .fold([0.0, 0.0], |m, v| [m[0] + v[0] / n, m[1] + v[1] / n]);
    let cb = b
        .iter()
        .fold([0.0, 0.0], |m, v| [m[0] + v[0] / n, m[1] + v[1] / n]);
    let (mut sc, mut ss) = (0.0, 0.0);
    for (p, q) in a.iter().zip(&b) {
        let (u, v) = ([p[0] - ca[0], p[1] - ca[1]], [q[0] - cb[0], q[1] - cb[1]]);
        sc += u[0] * v[0] + u[1] * v[1];
        ss += u[0] * v[1] - u[1] * v[0];
    }
    let th = ss.atan2(sc);
    let (sn, cs) = th.sin_cos();
    let x = e1 * cs + e2 * sn;
    let z = -up;
    let y = z.cross(&x);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let t2 = [
        cb[0] - (cs * ca[0] - sn * ca[1]),
        cb[1] - (sn * ca[0] + cs * ca[1]),
    ];
    let top = prob
        .points
        .iter()
        .map(|p| p.dot(up))
        .fold(f64::NEG_INFINITY, f64::max);
    let pos = e1 * t2[0] + e2 * t2[1] + up * (top + 0.03);
    if !pos.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(State {
        rot,
        pos,
        q: q0,
        s: s0,
    })
}

/// The start at `frac` of every joint range: the joints there, the feet
/// mid-pad and the palm pose of Kabsch's fit of pads to contacts.
pub(crate) fn start(
    prob: &Problem,
    frac: f64,
    limits: &[(f64, f64)],
    poses: &mut [Isometry3<f64>],
) -> Option<State> {
    let (q0, s0) = open_hand(prob, frac, limits, poses);
    let pads: Vec<Vector3<f64>> = prob
        .touch
        .iter()
        .zip(&s0)
        .map(|(t, s)| (poses[t.link] * Point3::from(t.a + (t.b - t.a) * *s)).coords)
        .collect();
    let dirs: Vec<Vector3<f64>> = prob
        .touch
        .iter()
        .map(|t| poses[t.link].rotation * t.normal)
        .collect();
    let (rot, pos) = kabsch(&pads, &prob.feet, &dirs, &prob.normals, 0.03);
    Some(State {
        rot,
        pos,
        q: q0,
        s: s0,
    })
}
