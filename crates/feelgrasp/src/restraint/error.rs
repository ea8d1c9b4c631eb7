//! Typed errors of the restraint engine: why a grasp description or a
//! quality figure was refused.

use thiserror::Error;

/// Why a grasp description was refused. Every variant names the field.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum GraspError {
    /// The contact list is empty.
    #[error("field `contacts` is empty: a grasp needs at least one contact")]
    NoContacts,
    /// A number is NaN or infinite.
    #[error("field `{field}` is not a finite number")]
    NonFinite {
        /// The offending field, e.g. `contacts[2].point`.
        field: String,
    },
    /// A normal of (numerically) zero length.
    #[error("field `{field}` is a zero vector: a contact normal needs a direction")]
    ZeroNormal {
        /// The offending field.
        field: String,
    },
    /// A coefficient that must not be negative.
    #[error("field `{field}` must not be negative (got {value})")]
    Negative {
        /// The offending field.
        field: String,
        /// Its value.
        value: f64,
    },
    /// A value that must be strictly positive.
    #[error("field `{field}` must be positive (got {value})")]
    NotPositive {
        /// The offending field.
        field: String,
        /// Its value.
        value: f64,
    },
    /// A number of friction-cone edges that is not a whole number in
    /// `3..=MAX_EDGES`.
    #[error("field `edges` must be a whole number from 3 to {max} (got {value})", max = crate::restraint::grasp::MAX_EDGES)]
    BadEdges {
        /// The value given.
        value: f64,
    },
    /// A number beyond what the analysis can take without overflow or
    /// loss of meaning.
    #[error("field `{field}` {reason}")]
    OutOfRange {
        /// The offending field, e.g. `contacts[1].point`.
        field: String,
        /// What is wrong and what is accepted.
        reason: String,
    },
    /// More primitive wrenches than the quality analysis accepts.
    #[error("fields `contacts` and `edges`: {contacts} contacts with {per_contact} primitive wrenches each make {count}, more than the {limit} the analysis accepts (its hulls and programs grow much faster than the count); use fewer cone edges or fewer contacts")]
    TooManyWrenches {
        /// Contacts in the grasp.
        contacts: usize,
        /// Primitive wrenches per contact (1 frictionless, `edges` hard,
        /// `2 edges` soft with torsion).
        per_contact: usize,
        /// Their product.
        count: usize,
        /// The limit, [`crate::restraint::grasp::MAX_PRIMITIVE_WRENCHES`].
        limit: usize,
    },
    /// Unknown contact model name.
    #[error("field `model` must be \"frictionless\", \"hard\" or \"soft\" (got {value:?})")]
    UnknownModel {
        /// The value given.
        value: String,
    },
}

/// Why a quality figure could not be computed.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum QualityError {
    /// The wrench set is so nearly degenerate that the hull cannot be built
    /// reliably in double precision.
    #[error("the wrench hull is numerically degenerate ({what}); no reliable value exists in double precision")]
    Degenerate {
        /// What failed.
        what: &'static str,
    },
    /// An iteration limit was hit; the answer is unknown.
    #[error("{method} did not converge within {iterations} iterations")]
    NotConverged {
        /// The method.
        method: &'static str,
        /// The limit.
        iterations: usize,
    },
    /// Too many points or contacts for an exhaustive method.
    #[error("{what}: {count} is more than the supported {limit}")]
    TooLarge {
        /// What was too large.
        what: &'static str,
        /// Its size.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// A facet, work or time limit stopped the exact method before it
    /// finished; the true value lies in `[lower, upper]`.
    #[error("stopped at {limit}; the value lies in [{lower}, {upper}]")]
    Stopped {
        /// The limit reached.
        limit: crate::restraint::quality::Limit,
        /// A proven lower bound of the value.
        lower: f64,
        /// A proven upper bound of the value.
        upper: f64,
    },
    /// A singular value decomposition refused a non-finite matrix or did
    /// not converge.
    #[error("{0}")]
    Decomposition(#[from] crate::restraint::linalg::LinalgError),
}
