//! First-order form closure of frictionless contacts.

use nalgebra::DVector;

use super::spanning::{closure_of, ClosureTest};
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
