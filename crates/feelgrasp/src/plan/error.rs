//! The planner's error type: bad settings or inputs the planner refuses.
//! An object that simply cannot be grasped is not an error: it gets an
//! empty [`Plan`](super::Plan) whose report names the stage that
//! eliminated the last candidates.

use thiserror::Error;

use crate::hand::HandError;
use crate::object::ObjectError;

/// What can go wrong when planning.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A setting out of its range; `field` is the setting's name as in
    /// [`PlanConfig`](super::PlanConfig) (and, with dashes, the CLI flag).
    #[error("{field}: {reason}")]
    BadSetting {
        /// The setting.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The resting-pose index is not one of the object's poses.
    #[error("resting pose {index} does not exist: the object has {count} resting poses (0..{count})")]
    NoSuchPose {
        /// The index asked for.
        index: usize,
        /// How many poses the object has.
        count: usize,
    },
    /// The object has no resting pose (it cannot stand on the table).
    #[error("the object has no stable resting pose on the table")]
    NoRestingPose,
    /// `keep_free: handle` on an object without a hole.
    #[error("the free region `handle` needs an object with a hole (a handle); this object has none")]
    NoHandle,
    /// The object or its mesh was refused.
    #[error(transparent)]
    Object(#[from] ObjectError),
    /// The hand failed a query (a bug in a hand model or an unsupported shape).
    #[error(transparent)]
    Hand(#[from] HandError),
}

/// Result with [`PlanError`].
pub type Result<T> = std::result::Result<T, PlanError>;

/// A setting error.
pub(crate) fn bad(field: &'static str, reason: impl Into<String>) -> PlanError {
    PlanError::BadSetting {
        field,
        reason: reason.into(),
    }
}
