//! The test form and force closure share: a set of wrenches positively
//! spans `R^6` when their matrix has rank 6 and some strictly positive
//! combination of them vanishes (Lynch and Park, *Modern Robotics* 12.1.7).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::lp::strictly_positive_combination;
use super::Verdict;
use crate::restraint::linalg::rank;

/// The answer of a closure test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClosureTest {
    /// Rank of the wrench matrix the verdict used.
    pub rank: usize,
    /// Closed, not closed, or unknown (solver did not finish).
    pub verdict: Verdict,
    /// The LP's or SOCP's optimal margin (0 when refuted).
    pub margin: f64,
}

/// The rank test every closure test opens with: the rank when it is 6, else
/// the answer — unknown when the rank cannot be computed (non-finite wrenches
/// or a decomposition that did not converge), not closed below rank 6.
pub(crate) fn full_rank(m: &DMatrix<f64>) -> Result<usize, ClosureTest> {
    match rank(m) {
        Err(_) => Err(ClosureTest {
            rank: 0,
            verdict: Verdict::Unknown,
            margin: f64::NAN,
        }),
        Ok(r) if r < 6 => Err(ClosureTest {
            rank: r,
            verdict: Verdict::No,
            margin: 0.0,
        }),
        Ok(r) => Ok(r),
    }
}

/// Rank and strictly-positive-combination test of a set of 6-vectors;
/// unknown when the rank cannot be computed.
pub(crate) fn closure_of(vectors: &[DVector<f64>]) -> ClosureTest {
    if vectors.is_empty() {
        return ClosureTest {
            rank: 0,
            verdict: Verdict::No,
            margin: 0.0,
        };
    }
    let m = DMatrix::from_columns(vectors);
    let r = match full_rank(&m) {
        Ok(r) => r,
        Err(answer) => return answer,
    };
    let pc = strictly_positive_combination(vectors);
    ClosureTest {
        rank: r,
        verdict: pc.verdict,
        margin: pc.margin,
    }
}
