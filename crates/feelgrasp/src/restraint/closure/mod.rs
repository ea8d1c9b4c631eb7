//! Restraint: the paper's frictionless screw analysis, form closure, and force
//! closure with friction.
//!
//! - [`reciprocal`]: pairwise reciprocal products, contrary pairs, the
//!   mutual-contrariness condition of eq. (4), and how a twist meets each
//!   contact, eqs. (2)-(3).
//! - [`twist_cone`]: the cone of compatible twists `{T : g(N_i, T) >= 0}`,
//!   its reciprocal subspace and extreme repelling rays, and equilibrium.
//! - [`form`]: first-order form closure of frictionless contacts.
//! - [`force`]: force closure with linearised cones (an LP) and the exact
//!   second-order cones (an SOCP).
//! - [`friction`]: the tangent basis and the linearised cone (the module
//!   [`crate::restraint::cone`], here under its old name).
//! - [`three_contact`]: force closure of three hard fingers, decided in the
//!   plane of the contacts (fast, and says why a grasp fails).

pub mod force;
pub mod form;
pub use crate::restraint::cone as friction;
pub mod grasp_forces;
mod lp;
pub mod reciprocal;
mod small_socp;
mod spanning;
pub mod three_contact;
pub mod twist_cone;

pub use force::{force_closure_lp, force_closure_socp, ClosureTest};
pub use form::form_closure;
pub use friction::{cone_edges, tangent_basis};
pub use lp::strictly_positive_combination;
pub use reciprocal::{
    classify_twist, contrary_pairs, mutually_contrary, reciprocal_matrix, ScrewScale, TwistRelation,
};
pub use three_contact::{
    three_contact_closure, three_contact_internal_forces, three_contact_refutes, ThreeContact,
};
pub use twist_cone::{compatible_twists, equilibrium, CompatibleTwists};

use serde::Serialize;

/// A yes/no answer that may be unknown (a solver that did not finish). An
/// unknown is never read as yes. In JSON: `true`, `false` or `null`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Established.
    Yes,
    /// Refuted.
    No,
    /// Not established either way.
    Unknown,
}

impl Verdict {
    /// `Some(true)`, `Some(false)` or `None`.
    pub fn as_option(self) -> Option<bool> {
        match self {
            Verdict::Yes => Some(true),
            Verdict::No => Some(false),
            Verdict::Unknown => None,
        }
    }

    /// True only for [`Verdict::Yes`].
    pub fn is_yes(self) -> bool {
        self == Verdict::Yes
    }
}

impl From<bool> for Verdict {
    fn from(b: bool) -> Self {
        if b {
            Verdict::Yes
        } else {
            Verdict::No
        }
    }
}

impl Serialize for Verdict {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.as_option().serialize(s)
    }
}
