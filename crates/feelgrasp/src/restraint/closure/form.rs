//! First-order form closure of frictionless contacts.

use nalgebra::{DMatrix, DVector};

use super::force::{full_rank, ClosureTest};
use super::lp::strictly_positive_combination;
use super::Verdict;
use crate::restraint::grasp::Grasp;

/// First-order form closure: the contacts' line screws positively span all
/// wrenches, i.e. the screw matrix has **rank 6 and** a strictly positive
/// null combination (Lynch and Park, *Modern Robotics* 12.1.7). The rank test
/// is not optional: the LP alone says yes for rank-deficient sets such as
/// three normals meeting at a sphere's centre.
///
/// Friction is ignored whatever the grasp's model.
pub fn form_closure(grasp: &Grasp) -> ClosureTest {
    let screws: Vec<DVector<f64>> = grasp
        .contacts
        .iter()
        .map(|c| DVector::from_column_slice(grasp.wrench_of(&c.point, &c.normal).as_slice()))
        .collect();
    closure_of(&screws)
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
