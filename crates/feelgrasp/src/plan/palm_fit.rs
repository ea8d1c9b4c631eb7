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

use nalgebra::{
    DMatrix, DVector, Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

use super::fit_starts::{start, start_from_above};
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
                Shape::Cylinder {
                    pose,
                    half_length,
                    radius,
                } => (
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
const AXIS_WEIGHT: f64 = 0.005;
/// Least height of a link's surface above the table in the fit (m).
const TABLE_MARGIN: f64 = 0.002;
/// Position residual accepted (m).
pub const FIT_TOLERANCE: f64 = 1e-5;

pub(crate) struct Problem<'a> {
    pub(crate) hand: &'a HandModel,
    /// Weight of the pad-normal pull: on while finding the basin, off to
    /// meet the contacts exactly.
    pub(crate) face: f64,
    /// Weight of a cylinder's `axis . n` pull (on, then off, as `face`).
    pub(crate) axis: f64,
    /// The contact points.
    pub(crate) points: Vec<Vector3<f64>>,
    /// Object frame to table frame.
    pub(crate) table: Isometry3<f64>,
    /// Core ends and radii of every link's round shapes (link frame), for
    /// the table term.
    pub(crate) cores: Vec<(usize, Vector3<f64>, f64)>,
    pub(crate) touch: Vec<&'a Toucher>,
    pub(crate) feet: Vec<Vector3<f64>>,
    pub(crate) normals: Vec<Vector3<f64>>,
    pub(crate) limits: Vec<(f64, f64)>,
}

/// The state: palm rotation and position, joints, foot places.
#[derive(Clone)]
pub(crate) struct State {
    pub(crate) rot: Rotation3<f64>,
    pub(crate) pos: Vector3<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) s: Vec<f64>,
}

impl Problem<'_> {
    fn residuals(&self, x: &State, poses: &mut [Isometry3<f64>], out: &mut Vec<f64>) {
        out.clear();
        self.hand.link_poses_into(&x.q, poses);
        for (k, t) in self.touch.iter().enumerate() {
            let lp = poses[t.link];
            let foot = t.a + (t.b - t.a) * x.s[k];
            let rot = x.rot * lp.rotation;
            let axis = (rot * (t.b - t.a)).normalize();
            let n = self.normals[k];
            let m = surface_normal(t, &axis, &n);
            let world = x.rot * (lp * Point3::from(foot)).coords + x.pos + m * t.radius;
            let miss = world - self.points[k];
            out.extend_from_slice(&[miss.x, miss.y, miss.z]);
            out.push(if t.cylinder {
                self.axis * axis.dot(&n)
            } else {
                0.0
            });
            let pad = rot * t.normal;
            // The pad normal's miss, square to the core (turning about the
            // core is free for a round link).
            let mut e = pad - n;
            e -= axis * axis.dot(&e);
            out.extend_from_slice(&[self.face * e.x, self.face * e.y, self.face * e.z]);
        }
        // Every core end at least its radius (and 2 mm) above the table.
        for &(link, p, r) in &self.cores {
            let world = x.rot * (poses[link] * Point3::from(p)).coords + x.pos;
            let h = (self.table * Point3::from(world)).z - r - TABLE_MARGIN;
            out.push(h.min(0.0));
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

/// Fits palm pose and joints so that each finger's toucher touches its
/// contact (object frame, inward normals). `None` when no start reaches the
/// tolerance.
pub fn fit(
    hand: &HandModel,
    touch: &[&Toucher],
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    on_table: &Isometry3<f64>,
) -> Option<Configuration> {
    let limits = hand.limits();
    let feet: Vec<Vector3<f64>> = touch
        .iter()
        .zip(points.iter().zip(normals))
        .map(|(t, (p, n))| p - n * t.radius)
        .collect();
    let mut prob = Problem {
        hand,
        face: FACE_WEIGHT,
        axis: AXIS_WEIGHT,
        points: points.to_vec(),
        touch: touch.to_vec(),
        feet,
        normals: normals.to_vec(),
        limits: limits.clone(),
        table: *on_table,
        cores: link_cores(hand),
    };
    let mut poses = vec![Isometry3::identity(); hand.links.len()];
    let starts: [f64; 3] = [0.5, 0.25, 0.75];
    let up = on_table.rotation.inverse() * Vector3::z();
    let tries: Vec<(f64, bool)> = [(0.2, true), (0.35, true)]
        .into_iter()
        .chain(starts.iter().map(|&f| (f, false)))
        .collect();
    for (frac, above) in tries {
        let x0 = if above {
            start_from_above(&prob, frac, &limits, &up, &mut poses)
        } else {
            start(&prob, frac, &limits, &mut poses)
        };
        let Some(x0) = x0 else {
            continue;
        };
        // First with the pads pulled toward the normals (the basin), then
        // without (the contacts met exactly, the pads as close as found).
        (prob.face, prob.axis) = (FACE_WEIGHT, AXIS_WEIGHT);
        let Some(x1) = solve(&prob, x0, &mut poses, f64::INFINITY, 60) else {
            continue;
        };
        prob.face = 0.0;
        let x = match solve(&prob, x1.clone(), &mut poses, FIT_TOLERANCE, 150) {
            Some(x) => x,
            None => {
                // A cylinder that cannot stand square to its normal: meet
                // the contacts exactly and let the tilt be judged.
                prob.axis = 0.0;
                let x = solve(&prob, x1, &mut poses, FIT_TOLERANCE, 150);
                prob.axis = AXIS_WEIGHT;
                match x {
                    Some(x) => x,
                    None => continue,
                }
            }
        };
        let conf = configuration(&prob, &x, &mut poses);
        if faces(&prob, &x, &mut poses)
            && conf.normal_error <= super::search::GENERIC_NORMAL_TOLERANCE
        {
            return Some(conf);
        }
    }
    // The rims: each cylinder touching with the edge of its free end.
    if touch.iter().any(|t| t.cylinder) {
        let rims: Vec<Toucher> = touch
            .iter()
            .map(|t| Toucher {
                s_range: if t.cylinder { (1.0, 1.0) } else { t.s_range },
                ..(*t).clone()
            })
            .collect();
        let refs: Vec<&Toucher> = rims.iter().collect();
        let mut rim = Problem {
            touch: refs,
            face: FACE_WEIGHT,
            axis: 0.0,
            ..prob
        };
        for frac in starts {
            let Some(x1) = start(&rim, frac, &limits, &mut poses)
                .and_then(|x0| solve(&rim, x0, &mut poses, f64::INFINITY, 60))
            else {
                continue;
            };
            rim.face = 0.0;
            if let Some(x) = solve(&rim, x1, &mut poses, FIT_TOLERANCE, 150) {
                let conf = configuration(&rim, &x, &mut poses);
                if faces(&rim, &x, &mut poses)
                    && conf.normal_error <= super::search::GENERIC_NORMAL_TOLERANCE
                {
                    return Some(conf);
                }
            }
            rim.face = FACE_WEIGHT;
        }
    }
    None
}

/// The outward normal of a toucher's surface where it meets a contact of
/// inward normal `n` (`axis` the core's direction): `n` itself on a
/// capsule; on a cylinder's side the nearest normal it has, `n` made
/// square to the axis.
fn surface_normal(t: &Toucher, axis: &Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    if !t.cylinder {
        return *n;
    }
    (n - axis * axis.dot(n)).try_normalize(1e-9).unwrap_or(*n)
}

/// The ends of every capsule, ball and cylinder core of the hand, with
/// the radius (a cylinder's side counts; its flat ends are approximated
/// by the rounded ones).
fn link_cores(hand: &HandModel) -> Vec<(usize, Vector3<f64>, f64)> {
    let mut out = Vec::new();
    for (l, link) in hand.links.iter().enumerate() {
        for s in &link.shapes {
            if let Some((a, b, r)) = match s {
                Shape::Capsule { .. } | Shape::Sphere { .. } | Shape::Cylinder { .. } => s.core(),
                _ => None,
            } {
                out.push((l, a, r));
                if (b - a).norm() > 1e-9 {
                    out.push((l, b, r));
                }
            }
        }
    }
    out
}

/// Whether every pad faces its contact: its outward normal, square to the
/// core, within 60 degrees of the contact normal's part square to the core.
fn faces(prob: &Problem, x: &State, poses: &mut [Isometry3<f64>]) -> bool {
    prob.hand.link_poses_into(&x.q, poses);
    prob.touch.iter().enumerate().all(|(k, t)| {
        let rot = x.rot * poses[t.link].rotation;
        let axis = (rot * (t.b - t.a)).normalize();
        let flat = |v: Vector3<f64>| {
            let w = v - axis * axis.dot(&v);
            w.try_normalize(1e-9)
        };
        match (flat(rot * t.normal), flat(prob.normals[k])) {
            (Some(m), Some(n)) => m.dot(&n) >= 0.5,
            _ => true,
        }
    })
}

/// Damped least squares from `x`; `None` unless the feet's miss ends
/// within `accept` (m).
fn solve(
    prob: &Problem,
    mut x: State,
    poses: &mut [Isometry3<f64>],
    accept: f64,
    iterations: usize,
) -> Option<State> {
    let n = 6 + x.q.len() + x.s.len();
    let mut r = Vec::new();
    let mut r2 = Vec::new();
    prob.residuals(&x, poses, &mut r);
    let mut c = cost(&r);
    let mut lambda = 1e-3;
    let h = 1e-7;
    for _ in 0..iterations {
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
    (position_miss(&r, prob.touch.len()) <= accept).then_some(x)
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
        let rot = x.rot * lp.rotation;
        let axis = (rot * (t.b - t.a)).normalize();
        let m = surface_normal(t, &axis, &prob.normals[k]);
        let local = foot + rot.inverse() * m * t.radius;
        let world = x.rot * (lp * Point3::from(local)).coords + x.pos;
        pe = pe.max((world - prob.points[k]).norm());
        let n = prob.normals[k];
        // At the rim of a cylinder's end every normal between the side's
        // and the end face's supports the surface: an edge contact.
        let rim = t.cylinder && x.s[k] >= 1.0 - 1e-6 && axis.dot(&n) >= 0.0;
        if !rim {
            ne = ne.max(m.dot(&n).clamp(-1.0, 1.0).acos());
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
