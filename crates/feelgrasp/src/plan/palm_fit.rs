//! The palm pose of any hand, found by an optimiser from several starts:
//! palm pose, joints and the touching points together, by damped least
//! squares (Levenberg-Marquardt; Nocedal and Wright, *Numerical
//! Optimization*, 2nd ed., sec. 10.3).
//!
//! Each finger touches with a pad laid on its link's capsule or cylinder
//! of radius `r` about a core segment `a b`: the surface touches the
//! contact `p` with outward normal equal to the inward normal `n` exactly
//! when the core passes through the foot `f = p - r n` (and, for a
//! cylinder's side, `n` is square to the axis). The unknowns are the palm
//! pose, the joints and the place `s` of each foot along its core (within
//! the pad); the residuals are, per contact, the foot's miss `X(s) - f`,
//! the cylinder's `axis . n`, and a weaker pull of the pad's own normal
//! toward `n`, so that the pad, not the back of the finger, faces the
//! object.
//!
//! The starts: the palm pose that best maps the pads (at a start
//! configuration) onto the feet and their normals onto the contacts'
//! (Kabsch's fit with directions, Markley, J. Astronaut. Sci. 36(3),
//! 1988), at the mid joints and at a quarter and three quarters of every
//! range.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::touch::{Configuration, Touch};
use crate::hand::model::{HandModel, Shape};

/// A finger's way of touching: a pad on a round link.
#[derive(Debug, Clone)]
pub struct Toucher {
    /// Finger.
    pub finger: usize,
    /// Pad name.
    pub pad: String,
    /// Digit of the pad.
    pub digit: usize,
    /// Link.
    pub link: usize,
    /// Core segment in the link frame.
    pub a: Vector3<f64>,
    /// Core segment's other end.
    pub b: Vector3<f64>,
    /// Radius.
    pub radius: f64,
    /// A cylinder (flat ends: the side only) rather than a capsule.
    pub cylinder: bool,
    /// The pad's outward normal in the link frame.
    pub normal: Vector3<f64>,
    /// The foot's range along the core (fractions of `a b`).
    pub s_range: (f64, f64),
}

/// The round-link pads of a hand, per finger, distal first.
pub fn touchers(hand: &HandModel) -> Vec<Vec<Toucher>> {
    let mut out: Vec<Vec<Toucher>> = hand.fingers.iter().map(|_| Vec::new()).collect();
    for pad in &hand.pads {
        for s in &hand.links[pad.link].shapes {
            let (cylinder, core) = match s {
                Shape::Capsule { .. } => (false, s.core()),
                Shape::Cylinder { pose, half_length, radius } => (
                    true,
                    Some((
                        (pose * Point3::new(0.0, 0.0, -half_length)).coords,
                        (pose * Point3::new(0.0, 0.0, *half_length)).coords,
                        *radius,
                    )),
                ),
                _ => (false, None),
            };
            let Some((a, b, radius)) = core else { continue };
            let len2 = (b - a).norm_squared();
            if len2 < 1e-12 {
                continue;
            }
            let along = pad.along.into_inner();
            let c = pad.center - pad.normal.into_inner() * radius;
            let s_of = |x: Vector3<f64>| (x - a).dot(&(b - a)) / len2;
            let s0 = s_of(c - along * pad.half_size[0]);
            let s1 = s_of(c + along * pad.half_size[0]);
            out[pad.finger].push(Toucher {
                finger: pad.finger,
                pad: pad.name.clone(),
                digit: pad.digit,
                link: pad.link,
                a,
                b,
                radius,
                cylinder,
                normal: pad.normal.into_inner(),
                s_range: (s0.min(s1).max(0.0), s0.max(s1).min(1.0)),
            });
            break;
        }
    }
    for list in &mut out {
        list.sort_by(|x, y| y.digit.cmp(&x.digit).then(x.pad.cmp(&y.pad)));
    }
    out
}

/// Weight of the pad-normal residual (m per unit of normal error).
const FACE_WEIGHT: f64 = 0.004;
/// Weight of a cylinder's `axis . n` residual (m).
const AXIS_WEIGHT: f64 = 0.02;
/// Position residual accepted (m).
pub const FIT_TOLERANCE: f64 = 1e-5;

struct Problem<'a> {
    hand: &'a HandModel,
    touch: Vec<&'a Toucher>,
    feet: Vec<Vector3<f64>>,
    normals: Vec<Vector3<f64>>,
    limits: Vec<(f64, f64)>,
}

/// The state: palm rotation and position, joints, foot places.
#[derive(Clone)]
struct State {
    rot: Rotation3<f64>,
    pos: Vector3<f64>,
    q: Vec<f64>,
    s: Vec<f64>,
}

impl Problem<'_> {
    fn residuals(&self, x: &State, poses: &mut [Isometry3<f64>], out: &mut Vec<f64>) {
        out.clear();
        self.hand.link_poses_into(&x.q, poses);
        for (k, t) in self.touch.iter().enumerate() {
            let lp = poses[t.link];
            let foot = t.a + (t.b - t.a) * x.s[k];
            let world = x.rot * (lp * Point3::from(foot)).coords + x.pos;
            let miss = world - self.feet[k];
            out.extend_from_slice(&[miss.x, miss.y, miss.z]);
            let rot = x.rot * lp.rotation;
            let axis = (rot * (t.b - t.a)).normalize();
            let n = self.normals[k];
            out.push(if t.cylinder { AXIS_WEIGHT * axis.dot(&n) } else { 0.0 });
            let m = rot * t.normal;
            // The pad normal's miss, square to the core (turning about the
            // core is free for a round link).
            let mut e = m - n;
            e -= axis * axis.dot(&e);
            out.extend_from_slice(&[FACE_WEIGHT * e.x, FACE_WEIGHT * e.y, FACE_WEIGHT * e.z]);
        }
    }

    fn step(&self, x: &State, d: &DVector<f64>) -> State {
        let mut y = x.clone();
        y.rot = Rotation3::new(Vector3::new(d[0], d[1], d[2])) * x.rot;
        y.pos = x.pos + Vector3::new(d[3], d[4], d[5]);
        for (j, v) in y.q.iter_mut().enumerate() {
            let (lo, hi) = self.limits[j];
            *v = (*v + d[6 + j]).clamp(lo, hi);
        }
        let nq = y.q.len();
        for (k, v) in y.s.iter_mut().enumerate() {
            let (lo, hi) = self.touch[k].s_range;
            *v = (*v + d[6 + nq + k]).clamp(lo, hi);
        }
        y
    }
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// The rotation `R` minimising `sum w |R a - b|^2` over point pairs
/// (centred) and direction pairs.
pub(crate) fn kabsch(a: &[Vector3<f64>], b: &[Vector3<f64>], da: &[Vector3<f64>], db: &[Vector3<f64>], scale: f64) -> (Rotation3<f64>, Vector3<f64>) {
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

/// Fits palm pose and joints so that each finger's toucher touches its
/// contact (object frame, inward normals). `None` when no start reaches the
/// tolerance.
pub fn fit(
    hand: &HandModel,
    touch: &[&Toucher],
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
) -> Option<Configuration> {
    let limits = hand.limits();
    let feet: Vec<Vector3<f64>> = touch
        .iter()
        .zip(points.iter().zip(normals))
        .map(|(t, (p, n))| p - n * t.radius)
        .collect();
    let prob = Problem {
        hand,
        touch: touch.to_vec(),
        feet,
        normals: normals.to_vec(),
        limits: limits.clone(),
    };
    let mut poses = vec![Isometry3::identity(); hand.links.len()];
    let starts: [f64; 3] = [0.5, 0.25, 0.75];
    for frac in starts {
        let q0: Vec<f64> = limits.iter().map(|(lo, hi)| lo + frac * (hi - lo)).collect();
        hand.link_poses_into(&q0, &mut poses);
        let s0: Vec<f64> = touch.iter().map(|t| 0.5 * (t.s_range.0 + t.s_range.1)).collect();
        let pads: Vec<Vector3<f64>> = touch
            .iter()
            .zip(&s0)
            .map(|(t, s)| (poses[t.link] * Point3::from(t.a + (t.b - t.a) * *s)).coords)
            .collect();
        let dirs: Vec<Vector3<f64>> = touch.iter().map(|t| poses[t.link].rotation * t.normal).collect();
        let (rot, pos) = kabsch(&pads, &prob.feet, &dirs, normals, 0.03);
        let x0 = State { rot, pos, q: q0, s: s0 };
        if let Some(x) = solve(&prob, x0, &mut poses) {
            return Some(configuration(&prob, &x, &mut poses));
        }
    }
    None
}

fn solve(prob: &Problem, mut x: State, poses: &mut [Isometry3<f64>]) -> Option<State> {
    let n = 6 + x.q.len() + x.s.len();
    let mut r = Vec::new();
    let mut r2 = Vec::new();
    prob.residuals(&x, poses, &mut r);
    let mut c = cost(&r);
    let mut lambda = 1e-3;
    let h = 1e-7;
    for _ in 0..80 {
        let m = r.len();
        let mut jac = DMatrix::zeros(m, n);
        for k in 0..n {
            let mut d = DVector::zeros(n);
            d[k] = h;
            let y = prob.step(&x, &d);
            prob.residuals(&y, poses, &mut r2);
            for i in 0..m {
                jac[(i, k)] = (r2[i] - r[i]) / h;
            }
        }
        let rv = DVector::from_column_slice(&r);
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * rv;
        let mut improved = false;
        for _ in 0..8 {
            let mut a = jtj.clone();
            for k in 0..n {
                a[(k, k)] += lambda * (jtj[(k, k)] + 1e-9);
            }
            let Some(chol) = a.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let d = -chol.solve(&g);
            let y = prob.step(&x, &d);
            prob.residuals(&y, poses, &mut r2);
            let c2 = cost(&r2);
            if c2 < c {
                x = y;
                std::mem::swap(&mut r, &mut r2);
                c = c2;
                lambda = (lambda * 0.3).max(1e-9);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if position_miss(&r, prob.touch.len()) < FIT_TOLERANCE * 0.1 {
            break;
        }
        if !improved {
            break;
        }
    }
    (position_miss(&r, prob.touch.len()) <= FIT_TOLERANCE).then_some(x)
}

/// The largest foot miss in the residuals (7 per contact, the first 3 the miss).
fn position_miss(r: &[f64], contacts: usize) -> f64 {
    (0..contacts)
        .map(|k| Vector3::new(r[7 * k], r[7 * k + 1], r[7 * k + 2]).norm())
        .fold(0.0, f64::max)
}

fn configuration(prob: &Problem, x: &State, poses: &mut [Isometry3<f64>]) -> Configuration {
    prob.hand.link_poses_into(&x.q, poses);
    let mut touches = Vec::new();
    let (mut pe, mut ne) = (0.0f64, 0.0f64);
    for (k, t) in prob.touch.iter().enumerate() {
        let lp = poses[t.link];
        let foot = t.a + (t.b - t.a) * x.s[k];
        let n_link = lp.rotation.inverse() * (x.rot.inverse() * prob.normals[k]);
        let local = foot + n_link * t.radius;
        let world_foot = x.rot * (lp * Point3::from(foot)).coords + x.pos;
        pe = pe.max((world_foot - prob.feet[k]).norm());
        if t.cylinder {
            let axis = (t.b - t.a).normalize();
            ne = ne.max(axis.dot(&n_link).abs().asin());
        }
        touches.push(Touch {
            finger: t.finger,
            link: t.link,
            local,
            spot: t.pad.clone(),
            digit: t.digit,
        });
    }
    Configuration {
        palm: Isometry3::from_parts(
            Translation3::from(x.pos),
            UnitQuaternion::from_rotation_matrix(&x.rot),
        ),
        joints: x.q.clone(),
        touches,
        position_error: pe,
        normal_error: ne,
    }
}
