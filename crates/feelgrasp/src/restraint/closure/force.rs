//! Force closure with friction: the linearised cones as an LP, the exact
//! second-order cones as an SOCP.
//!
//! A grasp is force-closed when its contact forces, each inside its friction
//! cone, can balance any external wrench: `G(FC) = R^6`. Equivalently the
//! grasp matrix has rank 6 **and** some internal squeeze lies strictly
//! inside every cone (Murray, Li and Sastry, ch. 5).

use clarabel::solver::SupportedConeT;
use nalgebra::{DMatrix, DVector, Vector6};

use super::lp::{ConeProgram, MARGIN_TOL};
use super::spanning::{closure_of, full_rank};
use super::Verdict;
use crate::restraint::cone::tangent_basis;
use crate::restraint::contact::ContactModel;
use crate::restraint::grasp::Grasp;

pub use super::spanning::ClosureTest;

/// Force closure with linearised friction cones: the primitive wrenches
/// (cone edges, with torsion for soft fingers, or the normals when
/// frictionless) positively span `R^6`: rank 6 and a strictly positive null
/// combination (an LP).
pub fn force_closure_lp(grasp: &Grasp) -> ClosureTest {
    let w: Vec<DVector<f64>> = grasp
        .all_primitive_wrenches()
        .iter()
        .map(|v| DVector::from_column_slice(v.as_slice()))
        .collect();
    closure_of(&w)
}

/// One force variable of the SOCP: a unit wrench column and its contact.
struct Column {
    wrench: Vector6<f64>,
}

/// Force closure with the exact friction cones, as a second-order cone
/// program: maximise `d` subject to `G f = 0`, `f_n,i >= d`,
/// `sum f_n,i <= 1`, `|f_t,i| <= mu_i (f_n,i - d)` and, for soft fingers,
/// `|tau_i| <= torsion (f_n,i - d)`. Closed iff rank `G` = 6 and `d* > 0`.
///
/// A hard contact with `mu = 0` pushes only along its normal. Invariant
/// under rigid motions of contacts and centre together.
pub fn force_closure_socp(grasp: &Grasp) -> ClosureTest {
    if grasp.model == ContactModel::Frictionless || grasp.contacts.is_empty() {
        return super::form::form_closure(grasp);
    }
    let torsion = match grasp.model {
        ContactModel::Soft { torsion } if torsion > 0.0 => torsion,
        _ => 0.0,
    };
    // Variable layout per contact: f_n, [f_1, f_2 if mu > 0], [tau if torsion > 0]; then d.
    let mut columns: Vec<Column> = Vec::new();
    struct Vars {
        n: usize,
        t: Option<(usize, usize)>,
        tau: Option<usize>,
        mu: f64,
    }
    let mut vars = Vec::new();
    for c in &grasp.contacts {
        let (t1, t2) = tangent_basis(&c.normal);
        let n = columns.len();
        columns.push(Column {
            wrench: grasp.wrench_of(&c.point, &c.normal),
        });
        let t = (c.mu > 0.0).then(|| {
            let i = columns.len();
            columns.push(Column {
                wrench: grasp.wrench_of(&c.point, &t1),
            });
            columns.push(Column {
                wrench: grasp.wrench_of(&c.point, &t2),
            });
            (i, i + 1)
        });
        let tau = (torsion > 0.0).then(|| {
            let i = columns.len();
            let m = c.normal / grasp.torque_scale;
            columns.push(Column {
                wrench: Vector6::new(0.0, 0.0, 0.0, m.x, m.y, m.z),
            });
            i
        });
        vars.push(Vars {
            n,
            t,
            tau,
            mu: c.mu,
        });
    }
    let g = DMatrix::from_columns(
        &columns
            .iter()
            .map(|c| DVector::from_column_slice(c.wrench.as_slice()))
            .collect::<Vec<_>>(),
    );
    let r = match full_rank(&g) {
        Ok(r) => r,
        Err(answer) => return answer,
    };
    let d = columns.len();
    let mut prog = ConeProgram::new(d + 1);
    // G f = 0.
    let eq = (0..6)
        .map(|row| ((0..d).map(|j| (j, columns[j].wrench[row])).collect(), 0.0))
        .collect();
    prog.push(SupportedConeT::ZeroConeT(6), eq);
    // f_n >= d, sum f_n <= 1, torsion bounds.
    let mut ge: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    for v in &vars {
        ge.push((vec![(v.n, -1.0), (d, 1.0)], 0.0));
        if let Some(tau) = v.tau {
            // torsion (f_n - d) -+ tau >= 0
            ge.push((vec![(v.n, -torsion), (d, torsion), (tau, 1.0)], 0.0));
            ge.push((vec![(v.n, -torsion), (d, torsion), (tau, -1.0)], 0.0));
        }
    }
    ge.push((vars.iter().map(|v| (v.n, 1.0)).collect(), 1.0));
    let nge = ge.len();
    prog.push(SupportedConeT::NonnegativeConeT(nge), ge);
    // Friction cones: (mu (f_n - d), f_1, f_2) in SOC(3).
    for v in &vars {
        if let Some((a, b)) = v.t {
            let rows = vec![
                (vec![(v.n, -v.mu), (d, v.mu)], 0.0),
                (vec![(a, -1.0)], 0.0),
                (vec![(b, -1.0)], 0.0),
            ];
            prog.push(SupportedConeT::SecondOrderConeT(3), rows);
        }
    }
    let mut q = vec![0.0; d + 1];
    q[d] = -1.0;
    match prog.minimize(&q).x {
        Some(x) => ClosureTest {
            rank: r,
            verdict: (x[d] > MARGIN_TOL).into(),
            margin: x[d].max(0.0),
        },
        None => ClosureTest {
            rank: r,
            verdict: Verdict::Unknown,
            margin: f64::NAN,
        },
    }
}
