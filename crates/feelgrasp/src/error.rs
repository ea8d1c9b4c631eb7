//! Typed errors of the library.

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
    /// Too few friction-cone edges.
    #[error("field `edges` must be an integer of at least 3 (got {value})")]
    TooFewEdges {
        /// The value given.
        value: f64,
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
    /// A singular value decomposition refused a non-finite matrix or did
    /// not converge.
    #[error("{0}")]
    Decomposition(#[from] crate::linalg::LinalgError),
}
