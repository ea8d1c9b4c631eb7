//! Numeric inverse kinematics for any hand model: damped least squares
//! (Nakamura and Hanafusa 1986; Wampler 1986; Buss, "Introduction to inverse
//! kinematics with Jacobian transpose, pseudoinverse and damped least
//! squares methods", 2004), `dq = (J^T J + lambda^2 I)^-1 J^T e`, with the
//! step projected into the joint limits. The damping adapts as in
//! Levenberg-Marquardt (Marquardt 1963): halved after a step that lowers the
//! error, quadrupled after one that does not, so that near the solution the
//! step becomes the Gauss-Newton step and converges quadratically.
//!
//! A finger with fewer free joints than the target has coordinates (a
//! one-joint finger reaches a curve, a two-joint finger a surface) reaches
//! a target written with a few decimals only up to its rounding error. So
//! the solver never stops at the tolerance: it polishes until no step lowers
//! the error (a local minimum of the distance, or the target itself) and
//! then tells, with the joints and the residual, whether that point is
//! within the tolerance.

use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3};

use crate::hand::error::{HandError, Result};
use crate::hand::model::HandModel;

/// Default position tolerance of inverse kinematics (m). A target written
/// with 6 decimals in metres lies up to `sqrt(3) * 5e-7 = 8.7e-7` m from
/// the point it was rounded from, so a rounded forward-kinematics output is
/// accepted.
pub const IK_TOLERANCE: f64 = 1e-6;

/// Default normal tolerance of inverse kinematics (rad). A unit normal
/// written with 6 decimals is off by up to 8.7e-7 rad, but a finger that
/// cannot meet position and normal exactly balances the two: the
/// least-squares answer costs no more than the exact joints, so its normal
/// error is at most `sqrt(dp^2 + w^2 dn^2) / w` = 1.8e-5 rad for rounding
/// errors `dp` = 8.7e-7 m, `dn` = 8.7e-7 rad and the default weight `w` =
/// 0.05 m/rad. This tolerance accepts that with margin.
pub const IK_NORMAL_TOLERANCE: f64 = 1e-4;

/// Options of the damped-least-squares solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DlsOptions {
    /// Initial damping `lambda` (m); it adapts during the solve.
    pub damping: f64,
    /// Largest number of iterations.
    pub max_iterations: usize,
    /// Position tolerance (m): a solution whose point is this close to the
    /// target is converged. Default [`IK_TOLERANCE`].
    pub tolerance: f64,
    /// Weight of the normal error (m per rad) when a normal is wanted.
    pub normal_weight: f64,
    /// Normal tolerance (rad), used when a normal is wanted. Default
    /// [`IK_NORMAL_TOLERANCE`].
    pub normal_tolerance: f64,
}

impl Default for DlsOptions {
    fn default() -> Self {
        DlsOptions {
            damping: 1e-3,
            max_iterations: 200,
            tolerance: IK_TOLERANCE,
            normal_weight: 0.05,
            normal_tolerance: IK_NORMAL_TOLERANCE,
        }
    }
}

/// A target for a point fixed in a link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointTarget {
    /// Link that carries the point.
    pub link: usize,
    /// Point in the link frame.
    pub local: Vector3<f64>,
    /// Target in the palm frame.
    pub target: Vector3<f64>,
    /// Outward normal of the point in the link frame, and the wanted normal
    /// in the palm frame (both optional together).
    pub normal: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// The answer of the numeric solver: the closest joints it found, converged
/// or not.
#[derive(Debug, Clone, PartialEq)]
pub struct DlsSolution {
    /// Joint vector (within the limits).
    pub joints: Vec<f64>,
    /// Position of the point at `joints`, palm frame (m).
    pub position: Vector3<f64>,
    /// Distance from `position` to the target (m).
    pub residual: f64,
    /// Angle between the point's normal and the wanted one (rad); 0 if none wanted.
    pub normal_error: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether `residual` (and `normal_error`, if a normal is wanted) are
    /// within the tolerances.
    pub converged: bool,
}

/// Damping above which no step lowers the error any more: the point is a
/// local minimum of the (weighted) distance, within the limits.
const LAMBDA_MAX: f64 = 1e3;
/// Smallest damping (m): negligible against any Jacobian of a hand.
const LAMBDA_MIN: f64 = 1e-12;
/// Error (m) below which there is nothing left to polish in double precision.
const POLISHED: f64 = 1e-15;

/// The error of a joint vector: the stacked error `e` (position, then the
/// weighted rotation that turns the point's normal onto the wanted one),
/// the point's position, its distance to the target and the normal's angle.
#[derive(Clone)]
struct Eval {
    e: DVector<f64>,
    position: Vector3<f64>,
    residual: f64,
    normal_error: f64,
}

fn evaluate(
    poses: &[Isometry3<f64>],
    t: &PointTarget,
    normal: Option<&(Vector3<f64>, Vector3<f64>)>,
    w: f64,
) -> Eval {
    let frame = poses[t.link];
    let x = (frame * Point3::from(t.local)).coords;
    let ep = t.target - x;
    let (e, normal_error) = match normal {
        Some((l, want)) => {
            let n = frame.rotation * l;
            let axis = n.cross(want);
            let s = axis.norm();
            let angle = s.atan2(n.dot(want));
            let rot = if s > 1e-12 {
                axis * (angle / s)
            } else {
                Vector3::zeros()
            };
            let e = DVector::from_vec(vec![ep.x, ep.y, ep.z, w * rot.x, w * rot.y, w * rot.z]);
            (e, angle)
        }
        None => (DVector::from_vec(vec![ep.x, ep.y, ep.z]), 0.0),
    };
    Eval {
        e,
        position: x,
        residual: ep.norm(),
        normal_error,
    }
}

/// The angle between two vectors, accurate also when it is tiny (the
/// arccosine of the dot product loses half the digits there).
pub(crate) fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The damped least-squares step `(J^T J + lambda^2 I)^-1 J^T e`, solved in
/// the smaller of joint and task space (`J^T (J J^T + lambda^2 I)^-1 e` is
/// the same step): a finger with fewer joints than task rows has a singular
/// `J J^T`, and `lambda^2` alone would have to carry its null space.
fn damped_step(jac: &DMatrix<f64>, e: &DVector<f64>, lambda: f64) -> Option<DVector<f64>> {
    let l2 = lambda * lambda;
    if jac.ncols() <= jac.nrows() {
        let a = jac.transpose() * jac + DMatrix::identity(jac.ncols(), jac.ncols()) * l2;
        Some(a.cholesky()?.solve(&(jac.transpose() * e)))
    } else {
        let a = jac * jac.transpose() + DMatrix::identity(jac.nrows(), jac.nrows()) * l2;
        Some(jac.transpose() * a.cholesky()?.solve(e))
    }
}

impl HandModel {
    /// Damped-least-squares IK from `seed`; only the joints that move the
    /// link change. Always answers with the closest joints found (the
    /// target itself, or a local minimum of the distance within the limits),
    /// their residual and whether they are within the tolerances
    /// ([`DlsSolution::converged`]); errors only for bad input.
    pub fn ik_dls(&self, t: &PointTarget, seed: &[f64], opt: &DlsOptions) -> Result<DlsSolution> {
        self.check_joints(seed)?;
        if t.link >= self.links.len() {
            return Err(HandError::NotFound {
                kind: "link",
                name: t.link.to_string(),
            });
        }
        check_options(opt)?;
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        if !(finite(&t.local) && finite(&t.target)) {
            return Err(HandError::BadArgument("target not finite".into()));
        }
        let normal = match t.normal {
            Some((l, w)) => {
                if !(finite(&l) && finite(&w) && l.norm() > 1e-12 && w.norm() > 1e-12) {
                    return Err(HandError::BadArgument("bad normal".into()));
                }
                Some((l.normalize(), w.normalize()))
            }
            None => None,
        };
        let within = |ev: &Eval| {
            ev.residual <= opt.tolerance
                && (normal.is_none() || ev.normal_error <= opt.normal_tolerance)
        };
        let dofs = self.chain_dofs(t.link);
        let rows = if normal.is_some() { 6 } else { 3 };
        let w = opt.normal_weight;
        let mut q = seed.to_vec();
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        let mut cand_poses = poses.clone();
        self.link_poses_into(&q, &mut poses);
        let mut cur = evaluate(&poses, t, normal.as_ref(), w);
        // The last (so the most polished) iterate within the tolerances.
        let mut last_within: Option<(Vec<f64>, Eval)> = None;
        let mut lambda = opt.damping.clamp(LAMBDA_MIN, LAMBDA_MAX);
        let mut iterations = 0;
        while iterations < opt.max_iterations && !dofs.is_empty() && cur.e.norm() > POLISHED {
            iterations += 1;
            let full = self.jacobian_from_links(&poses, t.link, &t.local);
            let mut jac = DMatrix::zeros(rows, dofs.len());
            // The normal `n` turns with the part of the angular velocity
            // across it (`dn/dt = omega x n`): the rotation error changes by
            // `(I - n n^T) omega`, scaled by w. The part along `n` does not
            // move the normal; leaving it in would ask for no spin about the
            // normal, an equation the error does not have, and slow the
            // convergence to linear.
            let across = normal.map(|(l, _)| {
                let n = poses[t.link].rotation * l;
                nalgebra::Matrix3::identity() - n * n.transpose()
            });
            for (c, &d) in dofs.iter().enumerate() {
                for r in 0..3 {
                    jac[(r, c)] = full[(r, d)];
                }
                if let Some(p) = &across {
                    let omega = Vector3::new(full[(3, d)], full[(4, d)], full[(5, d)]);
                    let turn = p * omega * w;
                    for r in 0..3 {
                        jac[(r + 3, c)] = turn[r];
                    }
                }
            }
            // Active set: a joint at a limit that the step pushes outward is
            // held there and the step recomputed without it.
            let mut dq = DVector::zeros(dofs.len());
            let mut solved = true;
            for _pass in 0..=dofs.len() {
                match damped_step(&jac, &cur.e, lambda) {
                    Some(s) => dq = s,
                    None => {
                        solved = false;
                        break;
                    }
                }
                let mut changed = false;
                for (c, &d) in dofs.iter().enumerate() {
                    let j = &self.joints[self.free[d]];
                    let at_low = q[d] <= j.lower + 1e-12 && dq[c] < 0.0;
                    let at_high = q[d] >= j.upper - 1e-12 && dq[c] > 0.0;
                    if (at_low || at_high) && jac.column(c).iter().any(|v| *v != 0.0) {
                        jac.column_mut(c).fill(0.0);
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            if !solved {
                // Singular to working precision (a singular configuration
                // under tiny damping): damp more, as after a rejected step.
                lambda *= 4.0;
                if lambda > LAMBDA_MAX {
                    break;
                }
                continue;
            }
            let mut cand = q.clone();
            for (c, &d) in dofs.iter().enumerate() {
                let j = &self.joints[self.free[d]];
                cand[d] = (cand[d] + dq[c]).clamp(j.lower, j.upper);
            }
            self.link_poses_into(&cand, &mut cand_poses);
            let next = evaluate(&cand_poses, t, normal.as_ref(), w);
            if next.e.norm() < cur.e.norm() {
                q = cand;
                cur = next;
                std::mem::swap(&mut poses, &mut cand_poses);
                lambda = (lambda * 0.5).max(LAMBDA_MIN);
                if within(&cur) {
                    last_within = Some((q.clone(), cur.clone()));
                }
            } else {
                lambda *= 4.0;
                if lambda > LAMBDA_MAX {
                    break;
                }
            }
        }
        let converged_now = within(&cur);
        let (joints, ev, converged) = match last_within {
            Some(found) if !converged_now => (found.0, found.1, true),
            _ => (q, cur, converged_now),
        };
        Ok(DlsSolution {
            joints,
            position: ev.position,
            residual: ev.residual,
            normal_error: ev.normal_error,
            iterations,
            converged,
        })
    }
}

fn check_options(opt: &DlsOptions) -> Result<()> {
    let non_negative = |v: f64| v.is_finite() && v >= 0.0;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(non_negative(opt.tolerance) && non_negative(opt.normal_tolerance)) {
        return Err(HandError::BadArgument(format!(
            "IK tolerances must be finite and non-negative, got {} m and {} rad",
            opt.tolerance, opt.normal_tolerance
        )));
    }
    if !(positive(opt.damping) && positive(opt.normal_weight)) {
        return Err(HandError::BadArgument(format!(
            "IK damping and normal weight must be finite and positive, got {} and {}",
            opt.damping, opt.normal_weight
        )));
    }
    Ok(())
}

/// The `k`-th point of the Halton sequence in `dim` dimensions (bases 2, 3, 5, ...).
fn halton(k: usize, dim: usize) -> Vec<f64> {
    const PRIMES: [usize; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];
    (0..dim)
        .map(|d| {
            let b = PRIMES[d % PRIMES.len()];
            let (mut f, mut r, mut i) = (1.0, 0.0, k + 1);
            while i > 0 {
                f /= b as f64;
                r += f * (i % b) as f64;
                i /= b;
            }
            r
        })
        .collect()
}

impl HandModel {
    /// [`HandModel::ik_dls`] from the middle of the joint ranges and then
    /// from `starts - 1` further deterministic seeds over the joints that
    /// move the link (the corners of their box, then Halton points). Answers
    /// with the first converged solution; when none converges, with the
    /// closest one (smallest weighted error), whose residual is an upper
    /// bound on the distance from the target to the reach. `iterations`
    /// counts the iterations of all starts.
    pub fn ik_dls_restarts(
        &self,
        t: &PointTarget,
        starts: usize,
        opt: &DlsOptions,
    ) -> Result<DlsSolution> {
        if t.link >= self.links.len() {
            return Err(HandError::NotFound {
                kind: "link",
                name: t.link.to_string(),
            });
        }
        let dofs = self.chain_dofs(t.link);
        let cost = |s: &DlsSolution| s.residual.hypot(opt.normal_weight * s.normal_error);
        let mut best: Option<DlsSolution> = None;
        let mut iterations = 0;
        // Seeds: the middle, the corners of the joint box (up to 2^6), then Halton points.
        let corners = if dofs.len() <= 6 {
            1usize << dofs.len()
        } else {
            0
        };
        for s in 0..starts.max(1) {
            let mut seed = self.mid_joints();
            if s > 0 {
                let u: Vec<f64> = if s - 1 < corners {
                    (0..dofs.len()).map(|b| ((s - 1) >> b & 1) as f64).collect()
                } else {
                    halton(s - 1 - corners, dofs.len())
                };
                for (u, &d) in u.iter().zip(&dofs) {
                    let j = &self.joints[self.free[d]];
                    seed[d] = j.lower + u * (j.upper - j.lower);
                }
            }
            let sol = self.ik_dls(t, &seed, opt)?;
            iterations += sol.iterations;
            if sol.converged {
                return Ok(DlsSolution { iterations, ..sol });
            }
            match &best {
                Some(b) if cost(b) <= cost(&sol) => {}
                _ => best = Some(sol),
            }
        }
        // `starts.max(1)` runs at least one start.
        let best = best.ok_or_else(|| HandError::BadArgument("no IK start".into()))?;
        Ok(DlsSolution { iterations, ..best })
    }
}
