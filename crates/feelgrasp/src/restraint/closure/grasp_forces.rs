//! Grasp forces: contact forces that hold an object against an external
//! wrench, or squeeze it (internal forces), each inside its exact friction
//! cone, as a second-order cone program (Buss, Hashimoto and Moore, IEEE TRA
//! 12(3), 1996, for the cones; Boyd and Wegbreit, IEEE T-RO 23(6), 2007, for
//! grasp-force optimisation as an SOCP; the grasp map of Murray, Li and
//! Sastry, ch. 5). docs/quality.md, "Grasp forces", states the program.
//!
//! Variables, per contact `i` (frame `(t1, t2, n)` of DESIGN conventions):
//! the normal force `f_n`, the tangential `f_1, f_2` (when `mu > 0`), the
//! torsional moment `tau` about the normal (soft fingers); and a margin `t`
//! in newtons. Maximise `t` subject to
//!
//! - `sum_i (f_i; (p_i - c) x f_i + tau_i n_i) + (f_ext; m_ext) = 0`;
//! - `f_min <= f_n,i - t` and `f_n,i + t <= f_max`;
//! - `|(f_1, f_2)| <= mu_i (f_n,i - t)` (a second-order cone);
//! - `|tau_i| <= gamma_i (f_n,i - t)`;
//! - with a hand, `|tau_k| <= tau_max,k (1 - t / f_max)` for every joint,
//!   `tau = sum_i J_i^T (f_i; tau_i n_i)`.
//!
//! So `t` is how far every normal force could fall and still meet its
//! minimum, its friction cone and its torsion limit, and rise and stay
//! under its maximum (the joint limits counted in the same share of
//! `f_max`). Every inequality loosens as `t` falls, so the program is
//! feasible whenever some contact forces balance the wrench at all, and
//! bounded by `t <= (f_max - f_min) / 2`.

use clarabel::solver::SupportedConeT;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub(crate) use super::lp::{ConeProgram, MARGIN_TOL};
pub(crate) use super::small_socp::SmallSocp;
use crate::restraint::cone::tangent_basis;
use crate::restraint::contact::{Contact, ContactModel};

/// One contact of the grasp-force problem.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceContact {
    /// Contact point (m), in the frame of the problem.
    pub point: Vector3<f64>,
    /// Inward normal (normalised by the solver; must not be zero).
    pub normal: Vector3<f64>,
    /// Coulomb friction coefficient, `>= 0` (0: no tangential force).
    pub mu: f64,
    /// Torsional friction coefficient `gamma` (m) of a soft finger,
    /// `|tau_n| <= gamma f_n`; 0 for a hard finger.
    pub torsion: f64,
}

impl ForceContact {
    /// A contact under a contact model: frictionless drops the friction,
    /// soft fingers carry their torsion.
    pub fn of(contact: &Contact, model: ContactModel) -> Self {
        let (mu, torsion) = match model {
            ContactModel::Frictionless => (0.0, 0.0),
            ContactModel::Hard => (contact.mu, 0.0),
            ContactModel::Soft { torsion } => (contact.mu, torsion),
        };
        ForceContact {
            point: contact.point,
            normal: contact.normal,
            mu,
            torsion,
        }
    }
}

/// Contact forces to find: hold the object against `external`, each
/// normal force in `[min_normal, max_normal]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceProblem {
    /// The contacts.
    pub contacts: Vec<ForceContact>,
    /// Point about which `external`'s moment is given (the centre of mass
    /// for gravity).
    pub reference: Vector3<f64>,
    /// External wrench on the object, `(force; moment about reference)`
    /// (N, N m), e.g. `(m g; 0)` for its weight about the centre of mass.
    pub external: Vector6<f64>,
    /// Smallest normal force (N), `>= 0`.
    pub min_normal: f64,
    /// Largest normal force (N), finite and above `min_normal`; it bounds
    /// the margin, which otherwise grows with the squeeze.
    pub max_normal: f64,
}

impl ForceProblem {
    /// Internal forces: no external wrench, every contact squeezed with at
    /// least `min_normal` (and at most `max_normal`).
    pub fn squeeze(contacts: Vec<ForceContact>, min_normal: f64, max_normal: f64) -> Self {
        ForceProblem {
            contacts,
            reference: Vector3::zeros(),
            external: Vector6::zeros(),
            min_normal,
            max_normal,
        }
    }
}

/// Bad input to the grasp-force problem.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ForceError {
    /// No contacts.
    #[error("the grasp-force problem has no contacts")]
    NoContacts,
    /// A value that must be finite is not.
    #[error("{field} is not finite")]
    NonFinite {
        /// The field, e.g. `contacts[2].point`.
        field: String,
    },
    /// A contact with a zero normal or a negative friction coefficient.
    #[error("contacts[{index}]: {reason}")]
    BadContact {
        /// Contact index.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// Normal-force limits out of order.
    #[error("normal-force limits need 0 <= min_normal < max_normal, got {min} and {max}")]
    BadLimits {
        /// `min_normal`.
        min: f64,
        /// `max_normal`.
        max: f64,
    },
    /// A contact's Jacobian of the wrong shape.
    #[error(
        "contacts[{index}]: Jacobian is {rows} x {cols}, expected 3 or 6 rows and {joints} columns"
    )]
    BadJacobian {
        /// Contact index.
        index: usize,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// Number of joints (torque limits).
        joints: usize,
    },
    /// A joint torque limit that is not positive and finite.
    #[error("torque_limits[{joint}] = {limit} must be positive and finite")]
    BadTorqueLimit {
        /// Joint index.
        joint: usize,
        /// The limit.
        limit: f64,
    },
}

/// Whether the forces exist. In JSON `{"verdict":"feasible","margin":t}`,
/// `{"verdict":"infeasible"}` or `{"verdict":"unknown"}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum ForceVerdict {
    /// Forces found and confirmed from first principles, with this margin
    /// `t > 0` (N; see the module docs).
    Feasible {
        /// The confirmed margin (N).
        margin: f64,
    },
    /// No forces exist: the wrench is outside the span of the contact
    /// wrenches, or the solved program's best margin is negative.
    Infeasible,
    /// The solver did not finish (any clarabel status but `Solved`), or the
    /// best margin is zero within tolerance, or its forces were not confirmed.
    Unknown,
}

impl ForceVerdict {
    /// True only for [`ForceVerdict::Feasible`].
    pub fn is_feasible(&self) -> bool {
        matches!(self, ForceVerdict::Feasible { .. })
    }
}

/// The force one contact applies to the object.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ContactForce {
    /// Force on the object (N), frame of the problem.
    pub force: Vector3<f64>,
    /// Its normal component `f . n` (N).
    pub normal: f64,
    /// Torsional moment about the normal (N m); 0 for hard fingers.
    pub torsion: f64,
}

/// The answer of [`grasp_forces`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraspForces {
    /// Feasible (with the margin), infeasible or unknown.
    #[serde(flatten)]
    pub verdict: ForceVerdict,
    /// The contact forces, in contact order; empty unless feasible.
    pub forces: Vec<ContactForce>,
}

/// Joints that carry the contact forces: each contact's Jacobian (3 or 6
/// rows by one column per joint) and each joint's torque limit.
pub(crate) struct JointCoupling<'a> {
    pub jacobians: &'a [DMatrix<f64>],
    pub limits: &'a [f64],
}

/// What [`solve`] finds: the answer and, when feasible, the joint torques.
pub(crate) struct Solution {
    pub answer: GraspForces,
    pub torques: Vec<f64>,
}

/// Finds contact forces for `problem` (see the module docs); typed errors
/// for bad input, [`ForceVerdict::Unknown`] when the solver does not finish.
pub fn grasp_forces(problem: &ForceProblem) -> Result<GraspForces, ForceError> {
    solve(problem, None).map(|s| s.answer)
}

/// Variable indices of one contact, and its frame.
struct Vars {
    n: usize,
    tangent: Option<(usize, usize)>,
    torsion: Option<usize>,
    frame: [Vector3<f64>; 3], // t1, t2, n
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn validate(p: &ForceProblem, joints: &Option<JointCoupling>) -> Result<(), ForceError> {
    if p.contacts.is_empty() {
        return Err(ForceError::NoContacts);
    }
    let non_finite = |field: String| Err(ForceError::NonFinite { field });
    for (i, c) in p.contacts.iter().enumerate() {
        for (name, ok) in [
            ("point", finite(c.point.as_slice())),
            ("normal", finite(c.normal.as_slice())),
            ("mu", c.mu.is_finite()),
            ("torsion", c.torsion.is_finite()),
        ] {
            if !ok {
                return non_finite(format!("contacts[{i}].{name}"));
            }
        }
        let bad = |reason: &str| {
            Err(ForceError::BadContact {
                index: i,
                reason: reason.into(),
            })
        };
        if c.normal.norm() < 1e-12 {
            return bad("the normal is zero");
        }
        if c.mu < 0.0 || c.torsion < 0.0 {
            return bad("friction and torsion coefficients must be >= 0");
        }
    }
    if !finite(p.reference.as_slice()) {
        return non_finite("reference".into());
    }
    if !finite(p.external.as_slice()) {
        return non_finite("external".into());
    }
    let (min, max) = (p.min_normal, p.max_normal);
    if !(min >= 0.0 && max > min && max.is_finite()) {
        return Err(ForceError::BadLimits { min, max });
    }
    if let Some(j) = joints {
        let dof = j.limits.len();
        for (k, &limit) in j.limits.iter().enumerate() {
            if !(limit.is_finite() && limit > 0.0) {
                return Err(ForceError::BadTorqueLimit { joint: k, limit });
            }
        }
        for (i, jac) in j.jacobians.iter().enumerate() {
            if !((jac.nrows() == 3 || jac.nrows() == 6) && jac.ncols() == dof) {
                return Err(ForceError::BadJacobian {
                    index: i,
                    rows: jac.nrows(),
                    cols: jac.ncols(),
                    joints: dof,
                });
            }
            if !finite(jac.as_slice()) {
                return non_finite(format!("contacts[{i}].jacobian"));
            }
        }
    }
    Ok(())
}

/// The parts of the program that depend on the contacts and joints only,
/// not on the external wrench: the variables, the scaled grasp map `G` and
/// its least-norm solver, and the joint coupling. Load cases on the same
/// contacts share one layout.
pub(crate) struct Layout {
    vars: Vec<Vars>,
    /// Force variables per case (the margin comes after them).
    pub nf: usize,
    ls: LeastNorm,
    coupling: Option<(DMatrix<f64>, Vec<f64>)>,
    f_max: f64,
    reach: f64,
}

/// What one load case's block of a program yields, once confirmed.
pub(crate) struct CaseForces {
    pub forces: Vec<ContactForce>,
    pub torques: Vec<f64>,
    /// The confirmed margin ([`confirmed_margin`]), `None` if unconfirmed.
    pub margin: Option<f64>,
}

impl Layout {
    /// Validates `p` and `joints` and lays out the variables.
    pub(crate) fn new(
        p: &ForceProblem,
        joints: &Option<JointCoupling>,
    ) -> Result<Self, ForceError> {
        validate(p, joints)?;
        // Scaled units: forces over f_max, moments also over the reach L.
        let f_max = p.max_normal;
        let reach = reach(p);
        // Columns of the scaled grasp map, one per force variable.
        let mut columns: Vec<Vector6<f64>> = Vec::new();
        let mut vars = Vec::new();
        for c in &p.contacts {
            let n = c.normal.normalize();
            let (t1, t2) = tangent_basis(&n);
            let r = c.point - p.reference;
            let push = |columns: &mut Vec<Vector6<f64>>, d: &Vector3<f64>| {
                let m = r.cross(d) / reach;
                columns.push(Vector6::new(d.x, d.y, d.z, m.x, m.y, m.z));
                columns.len() - 1
            };
            let vn = push(&mut columns, &n);
            let tangent = (c.mu > 0.0).then(|| (push(&mut columns, &t1), push(&mut columns, &t2)));
            let torsion = (c.torsion > 0.0).then(|| {
                let m = n / reach;
                columns.push(Vector6::new(0.0, 0.0, 0.0, m.x, m.y, m.z));
                columns.len() - 1
            });
            vars.push(Vars {
                n: vn,
                tangent,
                torsion,
                frame: [t1, t2, n],
            });
        }
        let nf = columns.len();
        let g = DMatrix::from_fn(6, nf, |r, j| columns[j][r]);
        // Joint torques per scaled variable: coupling[k][j].
        let coupling = joints.as_ref().map(|jc| {
            let dof = jc.limits.len();
            let mut c = DMatrix::zeros(dof, nf);
            for (v, jac) in vars.iter().zip(jc.jacobians) {
                let lin = jac.rows(0, 3);
                let mut put = |col: usize, d: &Vector3<f64>, angular: bool| {
                    if angular && jac.nrows() < 6 {
                        return;
                    }
                    let block = if angular { jac.rows(3, 3) } else { lin };
                    let tau = block.transpose() * d;
                    c.column_mut(col).copy_from(&tau);
                };
                put(v.n, &v.frame[2], false);
                if let Some((a, b)) = v.tangent {
                    put(a, &v.frame[0], false);
                    put(b, &v.frame[1], false);
                }
                if let Some(tau) = v.torsion {
                    put(tau, &v.frame[2], true);
                }
            }
            (c, jc.limits.iter().map(|l| l / f_max).collect())
        });
        Ok(Layout {
            vars,
            nf,
            ls: LeastNorm::of(g),
            coupling,
            f_max,
            reach,
        })
    }

    /// The scaled equality right-hand side `-w` of `external`, or `None`
    /// when no contact forces balance it at all (least squares on `G`).
    pub(crate) fn rhs(&self, external: &Vector6<f64>) -> Option<DVector<f64>> {
        let (f_max, reach) = (self.f_max, self.reach);
        let rhs = -DVector::from_fn(6, |r, _| {
            if r < 3 {
                external[r] / f_max
            } else {
                external[r] / (f_max * reach)
            }
        });
        let x_ls = self.ls.solve(&rhs);
        let residual = (&self.ls.g * &x_ls - &rhs).norm();
        (residual <= 1e-9 * rhs.norm().max(1.0)).then_some(rhs)
    }

    /// Appends one case's block to `prog`: its force variables start at
    /// `offset`, its margin is variable `margin`.
    pub(crate) fn push_case(
        &self,
        prog: &mut ConeProgram,
        p: &ForceProblem,
        rhs: &DVector<f64>,
        offset: usize,
        margin: usize,
    ) {
        let (g, nf) = (&self.ls.g, self.nf);
        let eq = (0..6)
            .map(|r| ((0..nf).map(|j| (offset + j, g[(r, j)])).collect(), rhs[r]))
            .collect();
        prog.push(SupportedConeT::ZeroConeT(6), eq);
        let fmin = p.min_normal / self.f_max;
        let mut ge: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
        for (v, c) in self.vars.iter().zip(&p.contacts) {
            let vn = offset + v.n;
            ge.push((vec![(vn, -1.0), (margin, 1.0)], -fmin));
            ge.push((vec![(vn, 1.0), (margin, 1.0)], 1.0));
            if let Some(tau) = v.torsion {
                let gamma = c.torsion;
                for s in [1.0, -1.0] {
                    ge.push((vec![(vn, -gamma), (margin, gamma), (offset + tau, s)], 0.0));
                }
            }
        }
        if let Some((c, limits)) = &self.coupling {
            for (k, &lim) in limits.iter().enumerate() {
                for s in [1.0, -1.0] {
                    let mut row: Vec<(usize, f64)> =
                        (0..nf).map(|j| (offset + j, s * c[(k, j)])).collect();
                    row.push((margin, lim));
                    ge.push((row, lim));
                }
            }
        }
        let nge = ge.len();
        prog.push(SupportedConeT::NonnegativeConeT(nge), ge);
        for (v, c) in self.vars.iter().zip(&p.contacts) {
            if let Some((a, b)) = v.tangent {
                let rows = vec![
                    (vec![(offset + v.n, -c.mu), (margin, c.mu)], 0.0),
                    (vec![(offset + a, -1.0)], 0.0),
                    (vec![(offset + b, -1.0)], 0.0),
                ];
                prog.push(SupportedConeT::SecondOrderConeT(3), rows);
            }
        }
    }

    /// The forces of one case's solved block `x` (its `nf` force
    /// variables), the solver's equality residual removed (the least-norm
    /// correction), and their margin confirmed from first principles.
    pub(crate) fn confirm(
        &self,
        p: &ForceProblem,
        joints: &Option<JointCoupling>,
        rhs: &DVector<f64>,
        x: &[f64],
    ) -> CaseForces {
        let f_max = self.f_max;
        let mut xf = DVector::from_column_slice(x);
        xf -= self.ls.solve(&(&self.ls.g * &xf - rhs));
        let forces: Vec<ContactForce> = self
            .vars
            .iter()
            .map(|v| {
                let comp = |i: Option<usize>| i.map_or(0.0, |i| xf[i] * f_max);
                let (a, b) = v.tangent.unzip();
                let normal = xf[v.n] * f_max;
                ContactForce {
                    force: v.frame[2] * normal + v.frame[0] * comp(a) + v.frame[1] * comp(b),
                    normal,
                    torsion: comp(v.torsion),
                }
            })
            .collect();
        let torques = match joints {
            Some(jc) => joint_torques(p, jc, &forces),
            None => Vec::new(),
        };
        let limits = joints.as_ref().map_or(&[][..], |j| j.limits);
        let margin = confirmed_margin(p, &forces, &torques, limits);
        CaseForces {
            forces,
            torques,
            margin,
        }
    }
}

/// The SOCP of the module docs, solved; forces returned only when
/// confirmed. With `joints`, `joints.jacobians[i]` belongs to contact `i`.
pub(crate) fn solve(
    p: &ForceProblem,
    joints: Option<JointCoupling>,
) -> Result<Solution, ForceError> {
    let layout = Layout::new(p, &joints)?;
    let empty = |verdict| Solution {
        answer: GraspForces {
            verdict,
            forces: Vec::new(),
        },
        torques: Vec::new(),
    };
    let Some(rhs) = layout.rhs(&p.external) else {
        return Ok(empty(ForceVerdict::Infeasible));
    };
    let nf = layout.nf;
    let margin = nf;
    let mut prog = ConeProgram::new(nf + 1);
    layout.push_case(&mut prog, p, &rhs, 0, margin);
    let mut q = vec![0.0; nf + 1];
    q[margin] = -1.0;
    let b: Vec<f64> = prog.rows.iter().map(|r| r.1).collect();
    let small = SmallSocp::new(&prog, &q).and_then(|s| s.solve(&b));
    let Some(x) = small.or_else(|| prog.minimize(&q).x) else {
        return Ok(empty(ForceVerdict::Unknown));
    };
    if x[margin] < -MARGIN_TOL {
        return Ok(empty(ForceVerdict::Infeasible));
    }
    let case = layout.confirm(p, &joints, &rhs, &x[..nf]);
    match case.margin {
        Some(t) if t > 0.0 => Ok(Solution {
            answer: GraspForces {
                verdict: ForceVerdict::Feasible { margin: t },
                forces: case.forces,
            },
            torques: case.torques,
        }),
        _ => Ok(empty(ForceVerdict::Unknown)),
    }
}

/// Least-norm solutions of `G x = r` for a wide `6 x k` matrix `G`:
/// `x = G^T (G G^T)^+ r`, the pseudo-inverse of the small symmetric
/// `G G^T` from its eigen-decomposition (eigenvalues below `1e-12` of the
/// largest dropped, so a rank-deficient `G` gives the least-squares answer).
struct LeastNorm {
    g: DMatrix<f64>,
    /// `(G G^T)^+`.
    inverse: DMatrix<f64>,
}

impl LeastNorm {
    fn of(g: DMatrix<f64>) -> Self {
        let eig = (&g * g.transpose()).symmetric_eigen();
        let top = eig.eigenvalues.amax();
        let inv = eig
            .eigenvalues
            .map(|l| if l > 1e-12 * top { 1.0 / l } else { 0.0 });
        let v = &eig.eigenvectors;
        let inverse = v * DMatrix::from_diagonal(&inv) * v.transpose();
        LeastNorm { g, inverse }
    }

    fn solve(&self, r: &DVector<f64>) -> DVector<f64> {
        self.g.transpose() * (&self.inverse * r)
    }
}

/// The largest distance `L` from the reference to a contact (1 when every
/// contact sits on it): moments are compared over `L`.
fn reach(p: &ForceProblem) -> f64 {
    let l = p
        .contacts
        .iter()
        .map(|c| (c.point - p.reference).norm())
        .fold(0.0, f64::max);
    if l > 0.0 {
        l
    } else {
        1.0
    }
}

/// `tau = sum_i J_i^T (f_i; tau_i n_i)` (the angular rows only when given).
fn joint_torques(p: &ForceProblem, jc: &JointCoupling, forces: &[ContactForce]) -> Vec<f64> {
    let mut tau = DVector::zeros(jc.limits.len());
    for ((c, f), jac) in p.contacts.iter().zip(forces).zip(jc.jacobians) {
        tau += jac.rows(0, 3).transpose() * f.force;
        if jac.nrows() == 6 {
            tau += jac.rows(3, 3).transpose() * (c.normal.normalize() * f.torsion);
        }
    }
    tau.iter().copied().collect()
}

/// The margin of the module docs, recomputed from the forces themselves:
/// `None` unless they balance the external wrench (net force within
/// `1e-9 f_max`, net moment within `1e-9 f_max L`); else the smallest of
/// `f_n - f_min`, `f_max - f_n`, `f_n - |f_t| / mu`, `f_n - |tau| / gamma`
/// and `(tau_max,k - |tau_k|) f_max / tau_max,k`. A contact without
/// friction must have no tangential force, one without torsion no torsion.
fn confirmed_margin(
    p: &ForceProblem,
    forces: &[ContactForce],
    torques: &[f64],
    limits: &[f64],
) -> Option<f64> {
    let f_max = p.max_normal;
    let reach = reach(p);
    let mut net_f: Vector3<f64> = p.external.fixed_rows::<3>(0).into();
    let mut net_m: Vector3<f64> = p.external.fixed_rows::<3>(3).into();
    let mut t = f64::INFINITY;
    for (c, f) in p.contacts.iter().zip(forces) {
        let n = c.normal.normalize();
        net_f += f.force;
        net_m += (c.point - p.reference).cross(&f.force) + n * f.torsion;
        let f_n = f.force.dot(&n);
        let f_t = (f.force - n * f_n).norm();
        t = t.min(f_n - p.min_normal).min(f_max - f_n);
        if c.mu > 0.0 {
            t = t.min(f_n - f_t / c.mu);
        } else if f_t > 1e-12 * f_max {
            return None;
        }
        if c.torsion > 0.0 {
            t = t.min(f_n - f.torsion.abs() / c.torsion);
        } else if f.torsion != 0.0 {
            return None;
        }
    }
    for (tau, lim) in torques.iter().zip(limits) {
        t = t.min((lim - tau.abs()) * f_max / lim);
    }
    let balanced = net_f.norm() <= 1e-9 * f_max && net_m.norm() <= 1e-9 * f_max * reach;
    (balanced && t.is_finite()).then_some(t)
}
