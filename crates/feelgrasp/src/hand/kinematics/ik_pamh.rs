//! Analytic inverse kinematics of PAMH. After the thumb's palm rotation
//! every finger is planar: its joints 2 and 3 turn about parallel axes (the
//! `z` of `Pamh_{i,1}`), so a point of digit 3 follows the two-link law
//! `p = R(theta2) [(L2, 0) + R(theta3) (a, b)]` in the plane of
//! `Pamh_{i,1}`, solved in closed form (both elbow branches); the thumb's
//! `psi` comes from putting the target into the finger's plane (two
//! branches), so the thumb has up to four solutions, fingers 1 and 2 two.
//!
//! A target within the request's `tolerance` of the finger's reach is
//! reached: a target off the finger's plane (or off the circle a point of
//! digit 2 sweeps) by a rounding error is solved for its projection, and a
//! target just beyond a joint limit for the nearest reachable point; each
//! solution reports its own position error.

use nalgebra::{Point3, Vector3};

use crate::hand::error::{HandError, Result};
use crate::hand::ik_dls::{angle_between, IK_TOLERANCE};
use crate::hand::pamh::{finger_joint_range, Pamh};

/// A point of a finger that is to touch a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DigitPoint {
    /// The fingertip (the origin of `Pamh_{i,3}`), normal along its `x`.
    Tip,
    /// A point of digit 2 or 3 given in that digit's link frame (`f{i}_d{j}`,
    /// origin on the joint axis, `x` along the digit), with its outward normal
    /// in the same frame.
    OnDigit {
        /// Digit, 2 or 3.
        digit: usize,
        /// Point in the digit's link frame.
        local: Vector3<f64>,
        /// Outward normal in the digit's link frame.
        normal: Vector3<f64>,
    },
}

/// One inverse-kinematics request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkRequest {
    /// Finger (0 thumb, 1, 2).
    pub finger: usize,
    /// The finger's point.
    pub point: DigitPoint,
    /// Target in the palm frame (m).
    pub target: Vector3<f64>,
    /// Wanted outward normal of the point, palm frame, and the tolerance on
    /// its angle (rad).
    pub normal: Option<(Vector3<f64>, f64)>,
    /// Position tolerance (m): a solution whose point lands this close to
    /// the target reaches it ([`IK_TOLERANCE`] accepts a target written
    /// with 6 decimals).
    pub tolerance: f64,
}

impl IkRequest {
    /// The fingertip of `finger` at `target`, no normal wanted, the default
    /// position tolerance [`IK_TOLERANCE`].
    pub fn tip(finger: usize, target: Vector3<f64>) -> Self {
        IkRequest {
            finger,
            point: DigitPoint::Tip,
            target,
            normal: None,
            tolerance: IK_TOLERANCE,
        }
    }
}

/// A closed-form branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkBranch {
    /// (psi, theta2, theta3); psi = 0 for fingers 1 and 2.
    pub angles: [f64; 3],
    /// 0 or 1: which psi root (thumb only).
    pub psi_branch: u8,
    /// +1 or -1: the sign of the elbow angle.
    pub elbow: i8,
    /// Whether all angles are within limits.
    pub within_limits: bool,
}

/// Up to four closed-form branches, without allocation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Branches {
    items: [Option<IkBranch>; 4],
    len: usize,
}

impl Branches {
    fn push(&mut self, b: IkBranch) {
        if self.len < 4 {
            self.items[self.len] = Some(b);
            self.len += 1;
        }
    }
    /// The branches found.
    pub fn iter(&self) -> impl Iterator<Item = &IkBranch> {
        self.items[..self.len].iter().flatten()
    }
    /// Number of branches.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// A solution within limits and tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// The full joint vector (other fingers as given in `rest`).
    pub joints: Vec<f64>,
    /// The branch.
    pub branch: IkBranch,
    /// Position error after FK (m).
    pub position_error: f64,
    /// Angle between the point's normal and the wanted one (rad), 0 if none wanted.
    pub normal_error: f64,
}

/// The answer of analytic IK.
#[derive(Debug, Clone, PartialEq)]
pub enum IkAnswer {
    /// Every branch within limits, position tolerance (and normal tolerance).
    Reached(Vec<IkSolution>),
    /// No branch within limits comes within the tolerance of the target.
    Unreachable {
        /// Distance from the target to the set the point can reach (m).
        distance: f64,
        /// The nearest reachable position of the point.
        closest: Vector3<f64>,
        /// Joint vector that puts the point there.
        joints: Vec<f64>,
    },
    /// The position is reached but no branch meets the normal tolerance.
    NormalNotMet {
        /// The smallest normal angle over the reaching branches (rad).
        best_angle: f64,
        /// The reaching branches.
        solutions: Vec<IkSolution>,
    },
}

const EPS: f64 = 1e-9;

/// `a` wrapped into `(-pi, pi]`.
pub(super) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = a.rem_euclid(t);
    if x > std::f64::consts::PI {
        x -= t;
    }
    x
}

/// `v` within the range `r`, up to `EPS`.
pub(super) fn within(v: f64, r: [f64; 2]) -> bool {
    v >= r[0] - EPS && v <= r[1] + EPS
}

impl Pamh {
    /// Digit, point (in the digit's link frame) and outward normal of a [`DigitPoint`].
    pub fn resolve_point(&self, p: &DigitPoint) -> Result<(usize, Vector3<f64>, Vector3<f64>)> {
        match *p {
            DigitPoint::Tip => Ok((
                3,
                Vector3::new(self.params.digit_lengths[2], 0.0, 0.0),
                Vector3::x(),
            )),
            DigitPoint::OnDigit {
                digit,
                local,
                normal,
            } => {
                if !(digit == 2 || digit == 3) {
                    return Err(HandError::BadArgument(format!(
                        "digit must be 2 or 3, got {digit}"
                    )));
                }
                if !(local.iter().chain(normal.iter()).all(|v| v.is_finite()))
                    || normal.norm() < 1e-12
                {
                    return Err(HandError::BadArgument(
                        "digit point or normal not finite or zero".into(),
                    ));
                }
                Ok((digit, local, normal.normalize()))
            }
        }
    }

    /// All closed-form branches (also those outside the limits) that put the
    /// point (`digit`, `local`) of finger `i` at `target`. For a point of
    /// digit 2, theta3 does not matter and is set to the value in its range
    /// nearest 0.
    pub fn ik_branches(
        &self,
        i: usize,
        digit: usize,
        local: &Vector3<f64>,
        target: &Vector3<f64>,
    ) -> Branches {
        self.ik_branches_near(i, digit, local, target, EPS)
    }

    /// [`Pamh::ik_branches`] for a target that may miss the finger's reach
    /// by up to `slack` (m): off the finger's plane (solved for its
    /// projection onto the plane), off the circle a point of digit 2 sweeps,
    /// or just beyond the two-link reach (solved for the nearest point).
    pub fn ik_branches_near(
        &self,
        i: usize,
        digit: usize,
        local: &Vector3<f64>,
        target: &Vector3<f64>,
        slack: f64,
    ) -> Branches {
        let slack = slack.max(EPS);
        let mut out = Branches::default();
        let p = &self.params;
        let c = local.z;
        let psis: [(f64, u8); 2];
        let npsi;
        if i == 0 {
            let rho = target.x.hypot(target.y);
            if rho < EPS {
                if c.abs() > slack {
                    return out;
                }
                psis = [(0.0, 0), (0.0, 0)];
                npsi = 1;
            } else {
                // The plane of the thumb passes |c| from the palm's z axis:
                // a target nearer the axis misses every plane by |c| - rho.
                if c.abs() - rho > slack {
                    return out;
                }
                let s = (c / rho).clamp(-1.0, 1.0);
                let phi = target.y.atan2(target.x);
                let asn = s.asin();
                psis = [
                    (wrap(phi + asn), 0),
                    (wrap(phi + std::f64::consts::PI - asn), 1),
                ];
                npsi = if (s.abs() - 1.0).abs() < 1e-15 { 1 } else { 2 };
            }
        } else {
            psis = [(0.0, 0), (0.0, 0)];
            npsi = 1;
        }
        let l2 = p.digit_lengths[1];
        for &(psi, pb) in &psis[..npsi] {
            let f = self.plane_frame(i, psi);
            let pf = f.inverse_transform_point(&Point3::from(*target));
            if (pf.z - c).abs() > slack {
                continue;
            }
            let (x, y) = (pf.x, pf.y);
            let psi_ok = i != 0 || within(psi, p.thumb_range);
            if digit == 2 {
                let ell = local.x.hypot(local.y);
                if ((x.hypot(y)) - ell).abs() > slack || ell < EPS {
                    continue;
                }
                let t2 = wrap(y.atan2(x) - local.y.atan2(local.x));
                let t3 = 0.0f64.clamp(p.theta3_range[0], p.theta3_range[1]);
                out.push(IkBranch {
                    angles: [psi, t2, t3],
                    psi_branch: pb,
                    elbow: 1,
                    within_limits: psi_ok && within(t2, p.theta2_range),
                });
                continue;
            }
            // Digit 3: two-link law with the second link (a, b).
            let (a, b) = (local.x, local.y);
            let ell = a.hypot(b);
            let beta = b.atan2(a);
            let r2 = x * x + y * y;
            if ell < EPS {
                if (r2.sqrt() - l2).abs() > slack {
                    continue;
                }
                let t2 = wrap(y.atan2(x));
                let t3 = 0.0f64.clamp(p.theta3_range[0], p.theta3_range[1]);
                out.push(IkBranch {
                    angles: [psi, t2, t3],
                    psi_branch: pb,
                    elbow: 1,
                    within_limits: psi_ok && within(t2, p.theta2_range),
                });
                continue;
            }
            // Reachable distances from joint 2: [|L2 - ell|, L2 + ell].
            let r = r2.sqrt();
            if r > l2 + ell + slack || r < (l2 - ell).abs() - slack {
                continue;
            }
            let d = ((r2 - l2 * l2 - ell * ell) / (2.0 * l2 * ell)).clamp(-1.0, 1.0);
            let g = d.acos();
            let elbows: &[(f64, i8)] =
                if g.abs() < 1e-15 || (g - std::f64::consts::PI).abs() < 1e-15 {
                    &[(1.0, 1)]
                } else {
                    &[(1.0, 1), (-1.0, -1)]
                };
            for &(sgn, e) in elbows {
                let t3p = sgn * g;
                let t2 = wrap(y.atan2(x) - (ell * t3p.sin()).atan2(l2 + ell * t3p.cos()));
                let t3 = wrap(t3p - beta);
                out.push(IkBranch {
                    angles: [psi, t2, t3],
                    psi_branch: pb,
                    elbow: e,
                    within_limits: psi_ok
                        && within(t2, p.theta2_range)
                        && within(t3, p.theta3_range),
                });
            }
        }
        out
    }

    /// Position and outward normal (palm frame) of a point of digit `digit`
    /// of finger `i` at its angles.
    pub fn digit_point(
        &self,
        i: usize,
        angles: [f64; 3],
        digit: usize,
        local: &Vector3<f64>,
        normal: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let f1 = self.plane_frame(i, angles[0]);
        let rot2 = crate::hand::dh::rot_z(angles[1]);
        let frame = if digit == 2 {
            f1 * rot2
        } else {
            f1 * rot2
                * nalgebra::Isometry3::translation(self.params.digit_lengths[1], 0.0, 0.0)
                * crate::hand::dh::rot_z(angles[2])
        };
        (
            (frame * Point3::from(*local)).coords,
            frame.rotation * normal,
        )
    }

    /// Analytic IK: every branch within limits that puts the point within
    /// `req.tolerance` of the target (and, if asked, its normal within
    /// tolerance of the wanted one); otherwise a typed "unreachable" answer
    /// with the distance to what the point can reach and the joints that
    /// reach the nearest point. `rest` gives the other fingers' joints.
    pub fn ik(&self, req: &IkRequest, rest: &[f64]) -> Result<IkAnswer> {
        self.ik_with(req, rest, true)
    }

    /// [`Pamh::ik`]; without `nearest` an unreachable target is answered at
    /// once, with an infinite distance, the target as `closest` and `rest`
    /// as the joints (the search for the nearest reach is what costs: the
    /// planner, which only needs to know, skips it).
    pub(crate) fn ik_with(&self, req: &IkRequest, rest: &[f64], nearest: bool) -> Result<IkAnswer> {
        if req.finger > 2 {
            return Err(HandError::NotFound {
                kind: "finger",
                name: req.finger.to_string(),
            });
        }
        self.model.check_joints(rest)?;
        if !req.target.iter().all(|v| v.is_finite()) {
            return Err(HandError::BadArgument("target not finite".into()));
        }
        if !(req.tolerance.is_finite() && req.tolerance >= 0.0) {
            return Err(HandError::BadArgument(format!(
                "IK tolerance must be finite and non-negative, got {} m",
                req.tolerance
            )));
        }
        let wanted = match req.normal {
            Some((n, tol)) => {
                if !(n.iter().all(|v| v.is_finite())
                    && n.norm() > 1e-12
                    && tol.is_finite()
                    && tol >= 0.0)
                {
                    return Err(HandError::BadArgument("bad normal or tolerance".into()));
                }
                Some((n.normalize(), tol))
            }
            None => None,
        };
        let (digit, local, nloc) = self.resolve_point(&req.point)?;
        let range = finger_joint_range(req.finger);
        let mut sols = Vec::new();
        for b in self
            .ik_branches_near(req.finger, digit, &local, &req.target, req.tolerance)
            .iter()
            .filter(|b| b.within_limits)
        {
            let mut q = rest.to_vec();
            let a = b.angles;
            let vals: &[f64] = if req.finger == 0 { &a } else { &a[1..] };
            for (k, v) in range.clone().zip(vals) {
                let (lo, hi) = (
                    self.model.joints[self.model.free[k]].lower,
                    self.model.joints[self.model.free[k]].upper,
                );
                q[k] = v.clamp(lo, hi);
            }
            let ang = Pamh::finger_angles(&q, req.finger);
            let (pos, n) = self.digit_point(req.finger, ang, digit, &local, &nloc);
            let normal_error = wanted.map(|(w, _)| angle_between(&n, &w)).unwrap_or(0.0);
            let position_error = (pos - req.target).norm();
            if position_error <= req.tolerance.max(EPS) {
                sols.push(IkSolution {
                    joints: q,
                    branch: *b,
                    position_error,
                    normal_error,
                });
            }
        }
        if sols.is_empty() && !nearest {
            return Ok(IkAnswer::Unreachable {
                distance: f64::INFINITY,
                closest: req.target,
                joints: rest.to_vec(),
            });
        }
        if sols.is_empty() {
            let (distance, closest, joints) =
                self.nearest_reach(req.finger, digit, &local, &req.target, rest);
            if distance > req.tolerance {
                return Ok(IkAnswer::Unreachable {
                    distance,
                    closest,
                    joints,
                });
            }
            // A near miss at a joint limit: the nearest point is the solution.
            let ang = Pamh::finger_angles(&joints, req.finger);
            let (_, n) = self.digit_point(req.finger, ang, digit, &local, &nloc);
            sols.push(IkSolution {
                branch: self.branch_of(req.finger, digit, ang, &local, &req.target),
                joints,
                position_error: distance,
                normal_error: wanted.map(|(w, _)| angle_between(&n, &w)).unwrap_or(0.0),
            });
        }
        if let Some((_, tol)) = wanted {
            let best = sols
                .iter()
                .map(|s| s.normal_error)
                .fold(f64::INFINITY, f64::min);
            let ok: Vec<IkSolution> = sols
                .iter()
                .filter(|s| s.normal_error <= tol)
                .cloned()
                .collect();
            if ok.is_empty() {
                return Ok(IkAnswer::NormalNotMet {
                    best_angle: best,
                    solutions: sols,
                });
            }
            return Ok(IkAnswer::Reached(ok));
        }
        Ok(IkAnswer::Reached(sols))
    }

    /// The branch labels of finger angles (within limits) that put a point
    /// near `target`: the thumb's psi root (`psi - phi` is `asin(s)` for
    /// root 0, `pi - asin(s)` for root 1, with `phi` the target's azimuth)
    /// and, for a point of digit 3, the sign of the elbow angle between
    /// digit 2 and the point.
    fn branch_of(
        &self,
        i: usize,
        digit: usize,
        angles: [f64; 3],
        local: &Vector3<f64>,
        target: &Vector3<f64>,
    ) -> IkBranch {
        let psi_branch = if i == 0 && (angles[0] - target.y.atan2(target.x)).cos() < 0.0 {
            1
        } else {
            0
        };
        let elbow = if digit == 3 && wrap(angles[2] + local.y.atan2(local.x)) < 0.0 {
            -1
        } else {
            1
        };
        IkBranch {
            angles,
            psi_branch,
            elbow,
            within_limits: true,
        }
    }

    /// The point of the finger's reach (within limits) nearest the target:
    /// a grid over the finger's joints refined by projected Gauss-Newton.
    fn nearest_reach(
        &self,
        i: usize,
        digit: usize,
        local: &Vector3<f64>,
        target: &Vector3<f64>,
        rest: &[f64],
    ) -> (f64, Vector3<f64>, Vec<f64>) {
        let p = &self.params;
        let ranges = [
            if i == 0 { p.thumb_range } else { [0.0, 0.0] },
            p.theta2_range,
            p.theta3_range,
        ];
        let n = 12usize;
        let steps = |r: [f64; 2]| -> Vec<f64> {
            if r[1] - r[0] <= 0.0 {
                vec![r[0]]
            } else {
                (0..=n)
                    .map(|k| r[0] + (r[1] - r[0]) * k as f64 / n as f64)
                    .collect()
            }
        };
        let zero = Vector3::zeros();
        let dist = |a: [f64; 3]| (self.digit_point(i, a, digit, local, &zero).0 - target).norm();
        let mut best = [ranges[0][0], ranges[1][0], ranges[2][0]];
        let mut best_d = f64::INFINITY;
        for &a0 in &steps(ranges[0]) {
            for &a1 in &steps(ranges[1]) {
                for &a2 in &steps(ranges[2]) {
                    let d = dist([a0, a1, a2]);
                    if d < best_d {
                        best_d = d;
                        best = [a0, a1, a2];
                    }
                }
            }
        }
        // Projected Levenberg-Marquardt with a central-difference Jacobian
        // (error O(h^2), so the minimum is found to about 1e-12 rad).
        let h = 1e-6;
        let mut lambda = 1e-6;
        let mut iterations = 0;
        while iterations < 200 && lambda < 1e6 {
            iterations += 1;
            let (x, _) = self.digit_point(i, best, digit, local, &zero);
            let e = target - x;
            let mut jac = nalgebra::Matrix3::zeros();
            for k in 0..3 {
                if ranges[k][1] - ranges[k][0] <= 0.0 {
                    continue;
                }
                let (mut ap, mut am) = (best, best);
                ap[k] += h;
                am[k] -= h;
                let (xp, _) = self.digit_point(i, ap, digit, local, &zero);
                let (xm, _) = self.digit_point(i, am, digit, local, &zero);
                jac.set_column(k, &((xp - xm) / (2.0 * h)));
            }
            // Active set: joints at a limit that the step pushes outward stay there.
            let mut dq = Vector3::zeros();
            for _pass in 0..4 {
                let jtj = jac.transpose() * jac + nalgebra::Matrix3::identity() * lambda;
                let Some(inv) = jtj.try_inverse() else { break };
                dq = inv * jac.transpose() * e;
                let mut changed = false;
                for k in 0..3 {
                    let out = (best[k] <= ranges[k][0] + 1e-12 && dq[k] < 0.0)
                        || (best[k] >= ranges[k][1] - 1e-12 && dq[k] > 0.0);
                    if out && jac.column(k).iter().any(|v| *v != 0.0) {
                        jac.set_column(k, &Vector3::zeros());
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            let mut cand = best;
            for k in 0..3 {
                cand[k] = (cand[k] + dq[k]).clamp(ranges[k][0], ranges[k][1]);
            }
            let d = dist(cand);
            if d < best_d - 1e-16 {
                best_d = d;
                best = cand;
                lambda = (lambda * 0.3).max(1e-12);
            } else {
                lambda *= 10.0;
            }
        }
        let mut q = rest.to_vec();
        let range = finger_joint_range(i);
        let vals: &[f64] = if i == 0 { &best } else { &best[1..] };
        for (k, v) in range.zip(vals) {
            q[k] = *v;
        }
        let closest = self.digit_point(i, best, digit, local, &zero).0;
        (best_d, closest, q)
    }
}
