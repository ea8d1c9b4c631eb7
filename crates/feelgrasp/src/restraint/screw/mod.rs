//! Screws: twists, wrenches and lines in axis coordinates `(s; s0)`.
//!
//! The paper ("Feeling by Grasping", after Ball's theory of screws) reduces a
//! force system to a **wrench** `(f; m)`, the resultant force and its moment
//! about the reference point, and the velocity field of a rigid body to a
//! **twist** `(w; v)`, the angular velocity and the velocity of the body point
//! at the reference point. Both are [`Screw`]s; [`Twist`] and [`Wrench`] are
//! names for the role a screw plays.
//!
//! The **reciprocal product** `g(A, B) = a . b0 + b . a0` (see
//! [`reciprocal_product`]) is the power of a wrench on a twist, and between two
//! lines it measures how they cross. The line screw of a frictionless contact
//! is `N = F (n; p x n)`, paper eq. (1) ([`contact_screw`]).

mod ops;

pub use ops::{contact_screw, reciprocal_product};

use nalgebra::{Isometry3, Vector3, Vector6};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Directions (normals, line directions) shorter than this are refused as
/// zero. Directions are dimensionless, so the bound is absolute.
pub const MIN_DIRECTION_NORM: f64 = 1e-12;

/// Why a line or contact screw could not be built. Every variant names the
/// argument.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ScrewError {
    /// A coordinate or magnitude is NaN or infinite.
    #[error("the {what} is not finite")]
    NonFinite {
        /// The argument: `point`, `direction`, `normal`, `magnitude`.
        what: &'static str,
    },
    /// A direction of (numerically) zero length.
    #[error("the {what} has length {length:e}: a line needs a direction")]
    ZeroDirection {
        /// The argument.
        what: &'static str,
        /// Its length.
        length: f64,
    },
    /// A length that must be finite and strictly positive.
    #[error("the {what} must be finite and positive (got {value})")]
    NotPositive {
        /// The argument.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// `v` as a finite vector, or the error naming `what`.
pub(crate) fn finite(v: &Vector3<f64>, what: &'static str) -> Result<Vector3<f64>, ScrewError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(*v)
    } else {
        Err(ScrewError::NonFinite { what })
    }
}

/// The unit vector along `v`, refusing non-finite and (near-)zero vectors.
/// Robust to huge components: `v` is divided by its largest entry first, so
/// the norm cannot overflow.
pub fn unit_direction(v: &Vector3<f64>, what: &'static str) -> Result<Vector3<f64>, ScrewError> {
    let v = finite(v, what)?;
    let big = v.amax();
    let length = v.norm();
    if big == 0.0 || (length.is_finite() && length <= MIN_DIRECTION_NORM) {
        return Err(ScrewError::ZeroDirection { what, length });
    }
    let w = v / big;
    Ok(w / w.norm())
}

/// A screw in axis coordinates: the primary part `s` and the moment part `s0`,
/// both taken about the same reference point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Screw {
    /// Primary part: the force of a wrench, the angular velocity of a twist,
    /// the direction of a line.
    pub s: Vector3<f64>,
    /// Moment part about the reference point: the moment of a wrench, the
    /// velocity of the body point at the reference point for a twist, `p x s`
    /// for a line through `p`.
    pub s0: Vector3<f64>,
}

/// A twist `(w; v)`: angular velocity and the velocity of the body point at the
/// reference point.
pub type Twist = Screw;

/// A wrench `(f; m)`: resultant force and its moment about the reference point.
pub type Wrench = Screw;

impl Screw {
    /// A screw from its two parts (plain coordinates, not checked).
    pub fn new(s: Vector3<f64>, s0: Vector3<f64>) -> Self {
        Screw { s, s0 }
    }

    /// The line through `point` with direction `direction` (not normalised):
    /// `(d; p x d)`. Errors when the point or the direction is not finite or
    /// the direction is shorter than [`MIN_DIRECTION_NORM`].
    ///
    /// ```
    /// use feelgrasp::screw::Screw;
    /// use nalgebra::Vector3;
    /// let line = Screw::line(Vector3::new(0.0, 1.0, 0.0), Vector3::x()).unwrap();
    /// assert_eq!(line.s0, Vector3::new(0.0, 0.0, -1.0));
    /// assert!(Screw::line(Vector3::zeros(), Vector3::zeros()).is_err());
    /// ```
    pub fn line(point: Vector3<f64>, direction: Vector3<f64>) -> Result<Self, ScrewError> {
        let point = finite(&point, "point")?;
        unit_direction(&direction, "direction")?;
        Ok(Screw::line_unchecked(point, direction))
    }

    /// [`Screw::line`] without the checks, for directions and points already
    /// validated (a zero or non-finite input gives a zero or NaN screw).
    pub fn line_unchecked(point: Vector3<f64>, direction: Vector3<f64>) -> Self {
        Screw {
            s: direction,
            s0: point.cross(&direction),
        }
    }

    /// A twist from angular velocity `w` and the velocity `v` of the body point
    /// at the reference point.
    pub fn twist(w: Vector3<f64>, v: Vector3<f64>) -> Twist {
        Screw { s: w, s0: v }
    }

    /// A wrench from force `f` and moment `m` about the reference point.
    pub fn wrench(f: Vector3<f64>, m: Vector3<f64>) -> Wrench {
        Screw { s: f, s0: m }
    }

    /// A pure translation with velocity `v`: the twist `(0; v)`.
    pub fn translation(v: Vector3<f64>) -> Twist {
        Screw {
            s: Vector3::zeros(),
            s0: v,
        }
    }

    /// A pure rotation with angular velocity `w` about the axis through `point`
    /// (`w = 0` gives the zero twist). Like [`Screw::new`], a plain
    /// coordinate constructor: it does not check finiteness.
    pub fn rotation_about(point: Vector3<f64>, w: Vector3<f64>) -> Twist {
        Screw::line_unchecked(point, w)
    }

    /// The six coordinates `[s; s0]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.s.x, self.s.y, self.s.z, self.s0.x, self.s0.y, self.s0.z,
        )
    }

    /// The screw with coordinates `[s; s0]`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Screw {
            s: Vector3::new(v[0], v[1], v[2]),
            s0: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// The same screw with its moment part taken about `point` instead of the
    /// current reference point: `s0' = s0 - point x s`.
    ///
    /// For a wrench this is the moment about `point`; for a twist the velocity
    /// of the body point at `point`.
    pub fn about_point(&self, point: &Vector3<f64>) -> Self {
        Screw {
            s: self.s,
            s0: self.s0 - point.cross(&self.s),
        }
    }

    /// The screw expressed in another frame: `pose` maps coordinates of the
    /// current frame into the new one (the adjoint of a rigid motion).
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        let s = pose.rotation * self.s;
        let s0 = pose.rotation * self.s0 + pose.translation.vector.cross(&s);
        Screw { s, s0 }
    }

    /// The pitch `s . s0 / s . s`, or `None` for a pure translation.
    pub fn pitch(&self) -> Option<f64> {
        let ss = self.s.norm_squared();
        (ss > 0.0).then(|| self.s.dot(&self.s0) / ss)
    }

    /// The reciprocal product with `other`, see [`reciprocal_product`].
    pub fn reciprocal(&self, other: &Screw) -> f64 {
        reciprocal_product(self, other)
    }
}
