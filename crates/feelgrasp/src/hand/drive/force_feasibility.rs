//! Can the hand hold the object? The grasp-force program of
//! [`crate::restraint::closure::grasp_forces`] with the joints in it: the torques
//! `tau = sum_i J_i^T f_i` that hold contact forces `f_i` (the hand pushes
//! on the object with `f_i`, so its joints must supply `J^T f_i`; Murray, Li
//! and Sastry, ch. 5, eq. 5.14) must stay within what each drive can give,
//! `|tau_k| <= tau_max,k`, the joint torque limit the motor gives through
//! the cam and lead screw ([`Actuator::joint_torque_limit`]). Within the
//! margin `t` of the grasp-force program the limits tighten to
//! `tau_max,k (1 - t / f_max)`.
//!
//! [`Actuator::joint_torque_limit`]: crate::hand::actuation::Actuator::joint_torque_limit

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, Point3, Vector3, Vector6};
use serde::Serialize;

use crate::hand::error::{HandError, Result};
use crate::hand::model::HandModel;
use crate::restraint::closure::grasp_forces::{
    solve, ConeProgram, ContactForce, ForceContact, ForceError, ForceProblem, ForceVerdict,
    JointCoupling, Layout, SmallSocp, MARGIN_TOL,
};

/// A contact made by the hand: the contact, in the palm frame, and the
/// Jacobian of the finger point that makes it (3 rows, the point's linear
/// velocity, or 6 rows with the link's angular velocity, which soft-finger
/// torsion loads; one column per joint of the joint vector).
#[derive(Clone, Debug, PartialEq)]
pub struct HandContact {
    /// Point, inward normal, friction and torsion, palm frame.
    pub contact: ForceContact,
    /// `3 x dof` or `6 x dof`.
    pub jacobian: DMatrix<f64>,
}

/// Contact forces to find with the hand: [`ForceProblem`]'s fields, all in
/// the palm frame, and the joints' torque limits.
#[derive(Clone, Debug, PartialEq)]
pub struct HandForceProblem {
    /// The contacts with their Jacobians.
    pub contacts: Vec<HandContact>,
    /// Point about which the external moment is given (palm frame).
    pub reference: Vector3<f64>,
    /// External wrench on the object `(force; moment about reference)`.
    pub external: Vector6<f64>,
    /// Smallest normal force (N).
    pub min_normal: f64,
    /// Largest normal force (N).
    pub max_normal: f64,
    /// `tau_max,k` of each joint (N m), joint vector order.
    pub torque_limits: Vec<f64>,
}

/// The answer of [`hand_grasp_forces`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HandForces {
    /// Feasible (with the margin of the grasp-force program), infeasible
    /// or unknown.
    #[serde(flatten)]
    pub verdict: ForceVerdict,
    /// The contact forces; empty unless feasible.
    pub forces: Vec<ContactForce>,
    /// The joint torques `sum J_i^T f_i` (N m); empty unless feasible.
    pub torques: Vec<f64>,
    /// `min_k (tau_max,k - |tau_k|)` (N m); NaN unless feasible.
    pub torque_margin: f64,
    /// The joint attaining it (0 unless feasible).
    pub critical_joint: usize,
}

/// Finds contact forces the hand can hold: balanced, in their cones, with
/// normal forces in the limits and joint torques within the drives' limits,
/// maximising the margin of [`crate::restraint::closure::grasp_forces`].
pub fn hand_grasp_forces(p: &HandForceProblem) -> std::result::Result<HandForces, ForceError> {
    let object = ForceProblem {
        contacts: p.contacts.iter().map(|c| c.contact).collect(),
        reference: p.reference,
        external: p.external,
        min_normal: p.min_normal,
        max_normal: p.max_normal,
    };
    let jacobians: Vec<DMatrix<f64>> = p.contacts.iter().map(|c| c.jacobian.clone()).collect();
    let s = solve(
        &object,
        Some(JointCoupling {
            jacobians: &jacobians,
            limits: &p.torque_limits,
        }),
    )?;
    let (torque_margin, critical_joint) = torque_margin(&s.torques, &p.torque_limits);
    Ok(HandForces {
        verdict: s.answer.verdict,
        forces: s.answer.forces,
        torques: s.torques,
        torque_margin,
        critical_joint,
    })
}

/// `min_k (tau_max,k - |tau_k|)` and the joint attaining it; NaN and 0
/// when there are no torques.
fn torque_margin(torques: &[f64], limits: &[f64]) -> (f64, usize) {
    let (mut margin, mut joint) = (f64::INFINITY, 0);
    for (k, (tau, lim)) in torques.iter().zip(limits).enumerate() {
        let m = lim - tau.abs();
        if m < margin {
            (margin, joint) = (m, k);
        }
    }
    if torques.is_empty() {
        margin = f64::NAN;
    }
    (margin, joint)
}

/// [`hand_grasp_forces`] for several load cases on the same contacts, all
/// decided in ONE program: `p.external` is ignored, case `k` loads the
/// object with `externals[k]`.
///
/// Each case `k` has its own contact forces, its own equilibrium, cones,
/// normal-force bounds and joint-torque limits, written with its own
/// margin `t_k` exactly as [`hand_grasp_forces`] writes them; one shared
/// margin `t <= t_k` for every `k`; maximise `t + sum_k t_k`. The cases
/// share no variable but `t`, so for any fixed `t` the program splits into
/// the per-case programs, each with `t_k >= t` added; setting every `t_k`
/// to its own case's optimum `t_k*` is then optimal for every block at
/// once, and `t` can rise to `min_k t_k*` and no further. So the optimum
/// has `t = min_k t_k*`, the smallest per-case margin, and every `t_k =
/// t_k*`, each case's own margin (which the `sum_k t_k` term keeps; with
/// `t` alone the non-binding cases could stop anywhere above `t`).
///
/// One answer per case, judged as [`hand_grasp_forces`] judges its one:
/// a case whose wrench no forces balance is infeasible (and left out of
/// the program); any clarabel status but `Solved` makes every other case
/// unknown; a case whose solved `t_k < -MARGIN_TOL` is infeasible; any
/// other's forces are feasible only when re-checked from first principles
/// (balance, cones, normal forces and joint torques) with a margin `> 0`.
pub fn hand_grasp_forces_cases(
    p: &HandForceProblem,
    externals: &[Vector6<f64>],
) -> std::result::Result<Vec<HandForces>, ForceError> {
    let mut object = ForceProblem {
        contacts: p.contacts.iter().map(|c| c.contact).collect(),
        reference: p.reference,
        external: Vector6::zeros(),
        min_normal: p.min_normal,
        max_normal: p.max_normal,
    };
    let jacobians: Vec<DMatrix<f64>> = p.contacts.iter().map(|c| c.jacobian.clone()).collect();
    let joints = Some(JointCoupling {
        jacobians: &jacobians,
        limits: &p.torque_limits,
    });
    let layout = Layout::new(&object, &joints)?;
    let answer = |verdict| HandForces {
        verdict,
        forces: Vec::new(),
        torques: Vec::new(),
        torque_margin: f64::NAN,
        critical_joint: 0,
    };
    let mut out: Vec<HandForces> = Vec::with_capacity(externals.len());
    // The cases some forces balance, with their right-hand sides.
    let mut balanced = Vec::new();
    for (k, w) in externals.iter().enumerate() {
        if !w.iter().all(|v| v.is_finite()) {
            return Err(ForceError::NonFinite {
                field: format!("externals[{k}]"),
            });
        }
        match layout.rhs(w) {
            Some(rhs) => {
                balanced.push((k, rhs));
                out.push(answer(ForceVerdict::Unknown));
            }
            None => out.push(answer(ForceVerdict::Infeasible)),
        }
    }
    if balanced.is_empty() {
        return Ok(out);
    }
    // Case b's forces at b (nf + 1), its margin t_b after them; t last.
    let block = layout.nf + 1;
    let shared = balanced.len() * block;
    let mut prog = ConeProgram::new(shared + 1);
    for (b, (_, rhs)) in balanced.iter().enumerate() {
        layout.push_case(&mut prog, &object, rhs, b * block, b * block + layout.nf);
    }
    let below = (0..balanced.len())
        .map(|b| (vec![(shared, 1.0), (b * block + layout.nf, -1.0)], 0.0))
        .collect();
    prog.push(SupportedConeT::NonnegativeConeT(balanced.len()), below);
    let mut q = vec![0.0; shared + 1];
    for b in 0..balanced.len() {
        q[b * block + layout.nf] = -1.0;
    }
    q[shared] = -1.0;
    let Some(x) = prog.minimize(&q).x else {
        return Ok(out);
    };
    for (b, (k, rhs)) in balanced.iter().enumerate() {
        if x[b * block + layout.nf] < -MARGIN_TOL {
            out[*k] = answer(ForceVerdict::Infeasible);
            continue;
        }
        object.external = externals[*k];
        let case = layout.confirm(&object, &joints, rhs, &x[b * block..b * block + layout.nf]);
        if let Some(t) = case.margin.filter(|t| *t > 0.0) {
            let (torque_margin, critical_joint) = torque_margin(&case.torques, &p.torque_limits);
            out[*k] = HandForces {
                verdict: ForceVerdict::Feasible { margin: t },
                forces: case.forces,
                torques: case.torques,
                torque_margin,
                critical_joint,
            };
        }
    }
    Ok(out)
}

/// [`hand_grasp_forces`] for several load cases on the same contacts, one
/// after another, stopping after the first case that is not feasible (so
/// fewer answers than `externals` then); `p.external` is ignored.
///
/// The cases' programs differ only in the equilibrium's right-hand side,
/// so their solvers are set up once: the small dense solver
/// (`SmallSocp`: equalities eliminated, the null space and the reduced
/// matrix built for the first case), and clarabel, when the small solver
/// gives no answer, set up (equilibration, ordering, symbolic
/// factorisation) the first time and for later cases only given the new
/// `b` (`update_b`), without iterative refinement (clarabel still stops
/// only when its true residuals meet its tolerances). Each case is the
/// program [`hand_grasp_forces`] solves, judged in the same way (no answer
/// is unknown; feasible forces are confirmed from first principles). The
/// margins agree with clarabel's to its tolerance (1e-9 on the sphere's
/// plan; tests in `restraint::closure::small_socp`).
pub fn hand_grasp_forces_each(
    p: &HandForceProblem,
    externals: &[Vector6<f64>],
) -> std::result::Result<Vec<HandForces>, ForceError> {
    let mut object = ForceProblem {
        contacts: p.contacts.iter().map(|c| c.contact).collect(),
        reference: p.reference,
        external: Vector6::zeros(),
        min_normal: p.min_normal,
        max_normal: p.max_normal,
    };
    let jacobians: Vec<DMatrix<f64>> = p.contacts.iter().map(|c| c.jacobian.clone()).collect();
    let joints = Some(JointCoupling {
        jacobians: &jacobians,
        limits: &p.torque_limits,
    });
    let layout = Layout::new(&object, &joints)?;
    let nf = layout.nf;
    let answer = |verdict| HandForces {
        verdict,
        forces: Vec::new(),
        torques: Vec::new(),
        torque_margin: f64::NAN,
        critical_joint: 0,
    };
    let mut solvers: Option<CaseSolvers> = None;
    let mut out = Vec::with_capacity(externals.len());
    for (k, w) in externals.iter().enumerate() {
        if !w.iter().all(|v| v.is_finite()) {
            return Err(ForceError::NonFinite {
                field: format!("externals[{k}]"),
            });
        }
        object.external = *w;
        let Some(rhs) = layout.rhs(w) else {
            out.push(answer(ForceVerdict::Infeasible));
            break;
        };
        let cases = match &mut solvers {
            Some(cases) => {
                // The equilibrium's six rows come first (`push_case`).
                cases.b[..6].copy_from_slice(rhs.as_slice());
                cases
            }
            None => {
                let mut prog = ConeProgram::new(nf + 1);
                layout.push_case(&mut prog, &object, &rhs, 0, nf);
                let mut q = vec![0.0; nf + 1];
                q[nf] = -1.0;
                solvers.insert(CaseSolvers::new(prog, q))
            }
        };
        let x = cases.solve();
        let verdict = match x {
            None => answer(ForceVerdict::Unknown),
            Some(x) if x[nf] < -MARGIN_TOL => answer(ForceVerdict::Infeasible),
            Some(x) => {
                let case = layout.confirm(&object, &joints, &rhs, &x[..nf]);
                match case.margin.filter(|t| *t > 0.0) {
                    Some(t) => {
                        let (torque_margin, critical_joint) =
                            torque_margin(&case.torques, &p.torque_limits);
                        HandForces {
                            verdict: ForceVerdict::Feasible { margin: t },
                            forces: case.forces,
                            torques: case.torques,
                            torque_margin,
                            critical_joint,
                        }
                    }
                    None => answer(ForceVerdict::Unknown),
                }
            }
        };
        let stop = !verdict.verdict.is_feasible();
        out.push(verdict);
        if stop {
            break;
        }
    }
    Ok(out)
}

/// The solvers of [`hand_grasp_forces_each`]'s load cases: the small
/// dense solver ([`SmallSocp`], set up once), and clarabel, set up the
/// first time the small solver gives no answer and kept for later cases.
struct CaseSolvers {
    prog: ConeProgram,
    q: Vec<f64>,
    /// The right-hand side of the current case.
    b: Vec<f64>,
    small: Option<SmallSocp>,
    clarabel: Option<DefaultSolver<f64>>,
    /// Clarabel could not be set up: every case it would answer is unknown.
    clarabel_failed: bool,
}

impl CaseSolvers {
    fn new(prog: ConeProgram, q: Vec<f64>) -> Self {
        let b = prog.rows.iter().map(|r| r.1).collect();
        let small = SmallSocp::new(&prog, &q);
        CaseSolvers {
            prog,
            q,
            b,
            small,
            clarabel: None,
            clarabel_failed: false,
        }
    }

    /// The current case's minimiser, `None` when unknown.
    fn solve(&mut self) -> Option<Vec<f64>> {
        if let Some(x) = self.small.as_ref().and_then(|s| s.solve(&self.b)) {
            return Some(x);
        }
        if self.clarabel_failed {
            return None;
        }
        if self.clarabel.is_none() {
            self.clarabel = new_solver(&self.prog, &self.q);
            self.clarabel_failed = self.clarabel.is_none();
        }
        let solver = self.clarabel.as_mut()?;
        solver.update_b(&self.b).ok()?;
        solved(solver)
    }
}

/// A clarabel solver for `min q . x` over `prog`, kept to solve again with
/// another `b`: the matrix and settings of `ConeProgram::minimize`
/// (restraint/closure/lp.rs) but for iterative refinement, off.
fn new_solver(prog: &ConeProgram, q: &[f64]) -> Option<DefaultSolver<f64>> {
    let (m, n) = (prog.rows.len(), prog.nvar);
    let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for (r, (entries, _)) in prog.rows.iter().enumerate() {
        for &(c, v) in entries {
            if v != 0.0 {
                cols[c].push((r, v));
            }
        }
    }
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for col in &mut cols {
        col.sort_by_key(|e| e.0);
        for &(r, v) in col.iter() {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, n, colptr, rowval, nzval);
    let pm = CscMatrix::zeros((n, n));
    let b: Vec<f64> = prog.rows.iter().map(|r| r.1).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .iterative_refinement_enable(false)
        .build()
        .ok()?;
    DefaultSolver::new(&pm, q, &a, &b, &prog.cones, settings).ok()
}

/// Solves; the solution when `Solved`, else `None` (unknown).
fn solved(solver: &mut DefaultSolver<f64>) -> Option<Vec<f64>> {
    solver.solve();
    (solver.solution.status == SolverStatus::Solved).then(|| solver.solution.x.clone())
}

impl HandModel {
    /// The joint torque limit of each free joint's drive (N m), joint
    /// vector order: the torques [`hand_grasp_forces`] allows.
    pub fn drive_torque_limits(&self) -> Vec<f64> {
        self.free_joints()
            .map(|j| j.actuator.joint_torque_limit)
            .collect()
    }

    /// The contact a finger makes at `point` (coordinates in `link`'s
    /// frame) with the palm-frame inward `normal` of the object there: the
    /// point in the palm frame and its 6-row Jacobian at joint vector `q`.
    pub fn hand_contact(
        &self,
        q: &[f64],
        link: usize,
        point: &Vector3<f64>,
        normal: &Vector3<f64>,
        mu: f64,
        torsion: f64,
    ) -> Result<HandContact> {
        let jacobian = self.jacobian(q, link, point)?;
        if !normal.iter().all(|v| v.is_finite()) || normal.norm() < 1e-12 {
            return Err(HandError::BadArgument(
                "contact normal must be finite and non-zero".into(),
            ));
        }
        let poses = self.link_poses(q)?;
        let palm = (poses[link] * Point3::from(*point)).coords;
        Ok(HandContact {
            contact: ForceContact {
                point: palm,
                normal: normal.normalize(),
                mu,
                torsion,
            },
            jacobian,
        })
    }
}
