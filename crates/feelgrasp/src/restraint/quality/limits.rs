//! Bounds on the work of the exact hull methods, so that no input runs
//! without end or fills the memory.
//!
//! The exact figures grow a polytope inside the wrench set
//! ([`super::hull`]). Epsilon needs only the part near the origin and stays
//! cheap, but the Linf set (a Minkowski sum with up to `(m + 1)^k` vertices)
//! and the whole hull behind the volume grow fast with the number of
//! contacts. Three limits stop them:
//!
//! - **facets** created by the hull (each about 150 bytes with its scratch):
//!   the memory bound;
//! - **support evaluations**, the dot products of a direction with a point
//!   of the set (each support query scans every point): the work bound,
//!   deterministic, so the same input gives the same answer on any machine;
//! - an optional **time limit** (wall clock), checked between hull steps;
//! - and, fixed, the 20 000 vertices a hull can hold.
//!
//! A stopped method returns [`QualityError::Stopped`] with the bounds it had
//! reached (docs/quality.md, "Limits").

use std::fmt;
use std::time::{Duration, Instant};

use super::hull::MAX_VERTICES;
use crate::restraint::error::QualityError;

/// Default most facets a hull may create: about 150 MB at most.
pub const DEFAULT_MAX_FACETS: usize = 1_000_000;
/// Default most support evaluations per figure: about a second.
pub const DEFAULT_MAX_WORK: u64 = 400_000_000;

/// What the caller allows one figure (the time limit: the whole analysis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Most facets a hull may create.
    pub max_facets: usize,
    /// Most support evaluations (direction . point products) per figure.
    pub max_work: u64,
    /// Wall-clock limit, from [`Budget::start`]; `None`: no time limit.
    pub time_limit: Option<Duration>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_facets: DEFAULT_MAX_FACETS,
            max_work: DEFAULT_MAX_WORK,
            time_limit: None,
        }
    }
}

/// Which limit stopped a method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// The facet limit.
    Facets(usize),
    /// The support-evaluation limit.
    Work(u64),
    /// The most vertices a hull can hold (fixed: its ridge keys pack four
    /// vertex indices into 64 bits).
    Vertices(usize),
    /// The time limit.
    Time(Duration),
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Limit::Facets(n) => write!(f, "the limit of {n} hull facets"),
            Limit::Work(n) => write!(f, "the limit of {n} support evaluations"),
            Limit::Vertices(n) => write!(f, "the limit of {n} hull vertices"),
            Limit::Time(t) => write!(f, "the time limit of {} s", t.as_secs_f64()),
        }
    }
}

/// [`Limits`] with the clock started: one budget can serve several figures,
/// which then share its deadline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    limits: Limits,
    deadline: Option<Instant>,
}

impl Default for Budget {
    fn default() -> Self {
        Budget::start(Limits::default())
    }
}

impl Budget {
    /// Starts the clock of `limits` now.
    pub fn start(limits: Limits) -> Self {
        Budget {
            limits,
            deadline: limits
                .time_limit
                .and_then(|t| Instant::now().checked_add(t)),
        }
    }

    /// The limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The limit that `facets` created, `vertices` held and `work` support
    /// evaluations (or the clock) have reached, if any.
    pub(crate) fn exceeded(&self, facets: usize, vertices: usize, work: u64) -> Option<Limit> {
        if vertices >= MAX_VERTICES {
            return Some(Limit::Vertices(MAX_VERTICES));
        }
        if facets > self.limits.max_facets {
            return Some(Limit::Facets(self.limits.max_facets));
        }
        if work > self.limits.max_work {
            return Some(Limit::Work(self.limits.max_work));
        }
        match (self.deadline, self.limits.time_limit) {
            (Some(at), Some(t)) if Instant::now() >= at => Some(Limit::Time(t)),
            // A limit too long to add to the clock never runs out.
            _ => None,
        }
    }

    /// [`QualityError::Stopped`] if a limit is reached.
    pub(crate) fn check(
        &self,
        facets: usize,
        vertices: usize,
        work: u64,
        bounds: impl FnOnce() -> (f64, f64),
    ) -> Result<(), QualityError> {
        match self.exceeded(facets, vertices, work) {
            None => Ok(()),
            Some(limit) => {
                let (lower, upper) = bounds();
                Err(QualityError::Stopped {
                    limit,
                    lower,
                    upper,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_limit_is_named_when_reached() {
        let budget = Budget::start(Limits {
            max_facets: 10,
            max_work: 100,
            time_limit: None,
        });
        assert_eq!(budget.exceeded(10, 7, 100), None);
        assert_eq!(budget.exceeded(11, 7, 0), Some(Limit::Facets(10)));
        assert_eq!(budget.exceeded(0, 7, 101), Some(Limit::Work(100)));
        assert_eq!(
            budget.exceeded(0, MAX_VERTICES, 0),
            Some(Limit::Vertices(MAX_VERTICES))
        );
        let now = Budget::start(Limits {
            time_limit: Some(Duration::ZERO),
            ..Limits::default()
        });
        assert_eq!(now.exceeded(0, 7, 0), Some(Limit::Time(Duration::ZERO)));
        // A limit past the clock's range never runs out.
        let never = Budget::start(Limits {
            time_limit: Some(Duration::MAX),
            ..Limits::default()
        });
        assert_eq!(never.exceeded(0, 7, 0), None);
    }
}
