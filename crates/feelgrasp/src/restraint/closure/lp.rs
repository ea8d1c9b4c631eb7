//! Linear and second-order cone programs through the `clarabel` solver.
//!
//! Clarabel solves `min 1/2 x'Px + q'x` subject to `A x + s = b`, `s` in a
//! product of cones. Any status other than `Solved` is reported as
//! [`Verdict::Unknown`], never as yes.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DVector;

use super::Verdict;

/// Margins at or below this count as zero.
pub const MARGIN_TOL: f64 = 1e-7;

/// A dense constraint system `A x + s = b`, `s` in `cones`, built row by row.
pub(crate) struct ConeProgram {
    pub nvar: usize,
    pub rows: Vec<(Vec<(usize, f64)>, f64)>,
    pub cones: Vec<SupportedConeT<f64>>,
}

/// The solver's answer: `Some(x)` when solved, else `None` (unknown), with
/// the status for diagnostics.
pub(crate) struct ConeSolution {
    pub x: Option<Vec<f64>>,
    #[allow(dead_code)]
    pub status: SolverStatus,
}

impl ConeProgram {
    pub fn new(nvar: usize) -> Self {
        ConeProgram {
            nvar,
            rows: Vec::new(),
            cones: Vec::new(),
        }
    }

    /// Appends the rows of one cone.
    pub fn push(&mut self, cone: SupportedConeT<f64>, rows: Vec<(Vec<(usize, f64)>, f64)>) {
        self.rows.extend(rows);
        self.cones.push(cone);
    }

    /// Minimises `q . x` over the cones.
    pub fn minimize(&self, q: &[f64]) -> ConeSolution {
        let m = self.rows.len();
        let n = self.nvar;
        // Column-compressed A.
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for (r, (entries, _)) in self.rows.iter().enumerate() {
            for &(c, v) in entries {
                if v != 0.0 {
                    cols[c].push((r, v));
                }
            }
        }
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for col in &mut cols {
            col.sort_by_key(|e| e.0);
            for &(r, v) in col.iter() {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let p = CscMatrix::zeros((n, n));
        let b: Vec<f64> = self.rows.iter().map(|r| r.1).collect();
        let Ok(settings) = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(200)
            .build()
        else {
            return ConeSolution {
                x: None,
                status: SolverStatus::Unsolved,
            };
        };
        let Ok(mut solver) = DefaultSolver::new(&p, q, &a, &b, &self.cones, settings) else {
            return ConeSolution {
                x: None,
                status: SolverStatus::Unsolved,
            };
        };
        solver.solve();
        let status = solver.solution.status;
        ConeSolution {
            x: (status == SolverStatus::Solved).then(|| solver.solution.x.clone()),
            status,
        }
    }
}

/// Result of [`strictly_positive_combination`].
#[derive(Clone, Debug, PartialEq)]
pub struct PositiveCombination {
    /// Whether `sum l_i v_i = 0` has a solution with every `l_i > 0`.
    pub verdict: Verdict,
    /// The largest `min_i l_i` with `sum l_i = 1` (0 when refuted, NaN when
    /// unknown).
    pub margin: f64,
    /// The weights that attain it, when solved.
    pub weights: Option<Vec<f64>>,
}

/// Does `sum l_i v_i = 0` have a strictly positive solution? Solves
/// Prattichizzo and Trinkle's LP1, `max t  s.t.  sum l_i v_i = 0,
/// l_i >= t, t >= 0, sum l_i <= 1`, which is always feasible and bounded, so
/// a finished solve always answers. A strictly positive solution is an
/// equilibrium that squeezes every contact. It says nothing about rank: the
/// closure tests check rank separately.
pub fn strictly_positive_combination(vectors: &[DVector<f64>]) -> PositiveCombination {
    let k = vectors.len();
    let dim = vectors.first().map_or(0, |v| v.len());
    if k == 0 {
        return PositiveCombination {
            verdict: Verdict::No,
            margin: 0.0,
            weights: None,
        };
    }
    let t = k;
    let mut prog = ConeProgram::new(k + 1);
    let eq = (0..dim)
        .map(|r| ((0..k).map(|i| (i, vectors[i][r])).collect(), 0.0))
        .collect();
    prog.push(SupportedConeT::ZeroConeT(dim), eq);
    let mut ge: Vec<(Vec<(usize, f64)>, f64)> =
        (0..k).map(|i| (vec![(i, -1.0), (t, 1.0)], 0.0)).collect();
    ge.push((vec![(t, -1.0)], 0.0));
    ge.push(((0..k).map(|i| (i, 1.0)).collect(), 1.0));
    prog.push(SupportedConeT::NonnegativeConeT(k + 2), ge);
    let mut q = vec![0.0; k + 1];
    q[t] = -1.0;
    match prog.minimize(&q).x {
        Some(x) => {
            let margin = x[t];
            PositiveCombination {
                verdict: (margin > MARGIN_TOL).into(),
                margin: margin.max(0.0),
                weights: Some(x[..k].to_vec()),
            }
        }
        None => PositiveCombination {
            verdict: Verdict::Unknown,
            margin: f64::NAN,
            weights: None,
        },
    }
}
