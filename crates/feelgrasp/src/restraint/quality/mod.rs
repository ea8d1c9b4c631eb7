//! Grasp quality: the Ferrari–Canny epsilon (L1 and Linf), the L1 hull
//! volume, and grasp-matrix singular values — by an exact method for small
//! 6-D wrench sets, without a general convex-hull library.
//!
//! - [`inside`]: is the origin strictly inside the L1 hull? (Wolfe's
//!   nearest-point method, stopping at the first separating direction.)
//! - [`hull`]: an incremental 6-D hull grown by beneath-beyond steps, expanded
//!   nearest facet first (EPA) or fully (volume);
//! - [`simplex`]: starting simplices and the plane algebra of facets.
//! - [`support`]: support maps of the L1 set and of the Linf Minkowski sum.
//! - [`limits`]: the facet, work and time limits that bound every figure;
//!   the `_within` forms take a [`Budget`], the others the default limits.
//!
//! Epsilon L1 is the distance from the origin to the boundary of the convex
//! hull of all primitive wrenches (each with normal force 1): the largest
//! disturbance, in every direction, that unit total normal force can resist.
//! Epsilon Linf is the same for the Minkowski sum over contacts of
//! `hull({0} ∪ W_i)` (each normal force at most 1). Both are 0 when the
//! origin is not strictly inside (Ferrari and Canny, ICRA 1992; DESIGN.md).

mod epa;
pub mod hull;
pub mod inside;
pub mod limits;
pub mod simplex;
pub mod support;

use crate::restraint::closure::{three_contact_closure, three_contact_refutes, ThreeContact};
use crate::restraint::contact::ContactModel;
use crate::restraint::error::QualityError;
use crate::restraint::grasp::Grasp;
use crate::restraint::linalg::singular_values;
use epa::distance_to_boundary;
use hull::Hull;
use inside::{origin_inside, Inside};
pub use limits::{Budget, Limit, Limits};
use simplex::{spanning_simplex, Simplex};
use support::{MinkowskiOfHulls, PointHull, Support, V6};

/// Epsilon values at or below this (relative to the wrench radius) are zero:
/// the origin is on the boundary, not strictly inside.
pub const EPSILON_ZERO: f64 = 1e-10;

/// Signed distance from the origin to the boundary of `set`, seeded with a
/// simplex known to hold the origin (when the inside test found one).
fn signed_distance<S: Support>(
    set: &S,
    seed: Option<&Simplex>,
    budget: &Budget,
) -> Result<f64, QualityError> {
    let radius = set.radius();
    let spanning;
    let simplex = match seed {
        Some(s) => s,
        None => match spanning_simplex(set) {
            Some(s) => {
                spanning = s;
                &spanning
            }
            None => return Ok(0.0), // lower-dimensional: no interior at all
        },
    };
    let zero = EPSILON_ZERO * radius.max(1.0);
    let hull = Hull::simplex(simplex, radius);
    match distance_to_boundary(set, hull, budget) {
        Ok(d) => Ok(if d > zero { d } else { 0.0 }),
        // Bounds within the zero margin: zero is the answer.
        Err(QualityError::Stopped { upper, .. }) if upper <= zero => Ok(0.0),
        Err(QualityError::Stopped {
            limit,
            lower,
            upper,
        }) => Err(QualityError::Stopped {
            limit,
            lower: if lower > zero { lower } else { 0.0 },
            upper,
        }),
        Err(e) => Err(e),
    }
}

/// Epsilon L1 of a set of wrenches (see the module docs).
// Not inlined: inlined into the grasp-level callers it measured about a
// fifth slower on force-closed grasps (criterion, this machine).
#[inline(never)]
pub fn epsilon_l1_of(points: &[V6]) -> Result<f64, QualityError> {
    epsilon_l1_within(points, &Budget::default())
}

/// [`epsilon_l1_of`] within `budget`: stopped, [`QualityError::Stopped`]
/// with bounds of epsilon.
pub fn epsilon_l1_within(points: &[V6], budget: &Budget) -> Result<f64, QualityError> {
    if points.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(QualityError::Degenerate {
            what: "a wrench with a non-finite coordinate",
        });
    }
    let set = PointHull { points };
    match origin_inside(points) {
        Inside::Outside => Ok(0.0),
        Inside::Interior(s) => signed_distance(&set, Some(&s), budget),
        Inside::Undecided => signed_distance(&set, None, budget),
    }
}

/// Is the origin strictly inside the hull of `points`? The fast verdict:
/// Wolfe's test, with the exact hull only when it cannot decide.
pub fn origin_strictly_inside(points: &[V6]) -> Result<bool, QualityError> {
    match origin_inside(points) {
        Inside::Outside => Ok(false),
        Inside::Interior(_) => Ok(true),
        Inside::Undecided => {
            Ok(signed_distance(&PointHull { points }, None, &Budget::default())? > 0.0)
        }
    }
}

/// Three hard-finger contacts: the grasps the contact-plane test
/// ([`crate::restraint::closure::three_contact`]) is for.
pub(crate) fn three_hard_fingers(grasp: &Grasp) -> bool {
    grasp.model == ContactModel::Hard && grasp.contacts.len() == 3
}

/// The answer of the contact-plane test for three hard fingers
/// ([`three_contact_closure`]), when it has one.
fn three_contact_verdict(grasp: &Grasp) -> Option<bool> {
    if !three_hard_fingers(grasp) {
        return None;
    }
    match three_contact_closure(&grasp.contacts, grasp.edges, grasp.torque_scale) {
        ThreeContact::Closed { .. } => Some(true),
        ThreeContact::PlaneMissesCone { .. } | ThreeContact::NoInternalForce => Some(false),
        ThreeContact::Undecided => None,
    }
}

/// Force closure with linearised cones, decided geometrically: the origin is
/// strictly inside the hull of the primitive wrenches (equivalently,
/// epsilon L1 `> 0`). Three hard fingers are decided in the plane of the
/// contacts when that test is clear, without building the wrenches. Agrees
/// with [`crate::restraint::closure::force_closure_lp`], much faster.
pub fn force_closure(grasp: &Grasp) -> Result<bool, QualityError> {
    match three_contact_verdict(grasp) {
        Some(verdict) => Ok(verdict),
        None => origin_strictly_inside(&grasp.all_primitive_wrenches()),
    }
}

/// Epsilon L1 of a grasp from its primitive wrenches `points`: zero at once
/// when the plane of three hard fingers refutes closure
/// ([`three_contact_refutes`]), else the exact method on the wrenches.
fn grasp_epsilon_l1(grasp: &Grasp, points: &[V6], budget: &Budget) -> Result<f64, QualityError> {
    if three_hard_fingers(grasp) && three_contact_refutes(&grasp.contacts, grasp.edges) {
        return Ok(0.0);
    }
    epsilon_l1_within(points, budget)
}

/// The Ferrari–Canny epsilon, L1 form.
pub fn epsilon_l1(grasp: &Grasp) -> Result<f64, QualityError> {
    grasp_epsilon_l1(grasp, &grasp.all_primitive_wrenches(), &Budget::default())
}

/// A grasp with its primitive wrenches, built once for several measures.
pub struct GraspWrenches<'g> {
    grasp: &'g Grasp,
    points: Vec<V6>,
}

impl<'g> GraspWrenches<'g> {
    /// The grasp's primitive wrenches ([`Grasp::all_primitive_wrenches`]).
    pub fn new(grasp: &'g Grasp) -> Self {
        GraspWrenches {
            grasp,
            points: grasp.all_primitive_wrenches(),
        }
    }

    /// The grasp.
    pub fn grasp(&self) -> &'g Grasp {
        self.grasp
    }

    /// The wrenches.
    pub fn points(&self) -> &[V6] {
        &self.points
    }

    /// [`force_closure`] of the grasp.
    pub fn force_closure(&self) -> Result<bool, QualityError> {
        match three_contact_verdict(self.grasp) {
            Some(verdict) => Ok(verdict),
            None => origin_strictly_inside(&self.points),
        }
    }

    /// [`epsilon_l1`] of the grasp: zero at once when the contact-plane
    /// test refutes closure, else the exact method on the wrenches.
    pub fn epsilon_l1(&self) -> Result<f64, QualityError> {
        self.epsilon_l1_within(&Budget::default())
    }

    /// [`GraspWrenches::epsilon_l1`] within `budget`.
    pub fn epsilon_l1_within(&self, budget: &Budget) -> Result<f64, QualityError> {
        grasp_epsilon_l1(self.grasp, &self.points, budget)
    }

    /// [`volume_l1`] of the grasp.
    pub fn volume_l1(&self) -> Result<f64, QualityError> {
        volume_within(&self.points, &Budget::default())
    }

    /// [`GraspWrenches::volume_l1`] within `budget`.
    pub fn volume_l1_within(&self, budget: &Budget) -> Result<f64, QualityError> {
        volume_within(&self.points, budget)
    }
}

/// The Ferrari–Canny epsilon, Linf form: distance from the origin to the
/// boundary of the Minkowski sum of the per-contact hulls of `{0} ∪ W_i`.
pub fn epsilon_linf(grasp: &Grasp) -> Result<f64, QualityError> {
    epsilon_linf_within(grasp, &Budget::default())
}

/// [`epsilon_linf`] within `budget`: stopped, [`QualityError::Stopped`]
/// with bounds of epsilon.
pub fn epsilon_linf_within(grasp: &Grasp, budget: &Budget) -> Result<f64, QualityError> {
    let groups = grasp.primitive_wrenches();
    let all: Vec<V6> = groups.iter().flatten().copied().collect();
    let set = MinkowskiOfHulls { groups: &groups };
    // The origin is interior to the Minkowski sum iff it is interior to the
    // L1 hull (both positively span the same cone), and every primitive
    // wrench is a point of the sum, so the L1 simplex seeds it.
    match origin_inside(&all) {
        Inside::Outside => Ok(0.0),
        Inside::Interior(s) => signed_distance(&set, Some(&s), budget),
        Inside::Undecided => signed_distance(&set, None, budget),
    }
}

/// The 6-volume of the L1 wrench hull (0 when it is not 6-dimensional).
pub fn volume_l1(grasp: &Grasp) -> Result<f64, QualityError> {
    volume_of(&grasp.all_primitive_wrenches())
}

/// The 6-volume of the convex hull of `points`.
pub fn volume_of(points: &[V6]) -> Result<f64, QualityError> {
    volume_within(points, &Budget::default())
}

/// [`volume_of`] within `budget`: stopped, [`QualityError::Stopped`] with
/// bounds of the volume (docs/quality.md, "Limits").
pub fn volume_within(points: &[V6], budget: &Budget) -> Result<f64, QualityError> {
    if points.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(QualityError::Degenerate {
            what: "a wrench with a non-finite coordinate",
        });
    }
    let set = PointHull { points };
    let Some(simplex) = spanning_simplex(&set) else {
        return Ok(0.0);
    };
    epa::volume(&set, Hull::simplex(&simplex, set.radius()), budget)
}

/// Singular values of the grasp matrix, largest first (six of them, zeros
/// included when it has fewer columns or lower rank). Errors when the
/// matrix is not finite or the decomposition does not converge.
pub fn grasp_singular_values(grasp: &Grasp) -> Result<Vec<f64>, QualityError> {
    let mut s = singular_values(&grasp.grasp_matrix())?;
    s.resize(6, 0.0);
    Ok(s)
}
