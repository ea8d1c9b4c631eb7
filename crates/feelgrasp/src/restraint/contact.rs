//! Contacts and contact models.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::restraint::screw::{unit_direction, ScrewError};

/// Why [`Contact::new`] refused its arguments. Every variant names the
/// argument.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ContactError {
    /// The point or the normal has a NaN or infinite coordinate, or the
    /// friction coefficient is not finite.
    #[error("the contact {what} is not finite")]
    NonFinite {
        /// `point`, `normal` or `mu`.
        what: &'static str,
    },
    /// The normal is (numerically) zero: the contact has no direction.
    #[error("the contact normal has length {length:e}: a contact needs a direction")]
    ZeroNormal {
        /// The normal's length.
        length: f64,
    },
    /// A negative friction coefficient.
    #[error("the contact friction coefficient must not be negative (got {value})")]
    NegativeFriction {
        /// The value given.
        value: f64,
    },
}

/// A contact: a point on the object and the **inward** unit normal, the
/// direction of the force the finger applies (DESIGN conventions).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Contact point, object frame, metres.
    pub point: Vector3<f64>,
    /// Inward unit normal.
    pub normal: Vector3<f64>,
    /// Coulomb friction coefficient at this contact.
    pub mu: f64,
}

impl Contact {
    /// A contact; `normal` is normalised here. Errors when a coordinate or
    /// `mu` is not finite, the normal is shorter than
    /// [`MIN_DIRECTION_NORM`](crate::restraint::screw::MIN_DIRECTION_NORM), or `mu` is
    /// negative.
    ///
    /// ```
    /// use feelgrasp::Contact;
    /// use nalgebra::Vector3;
    /// let c = Contact::new(Vector3::x(), Vector3::new(-3.0, 0.0, 0.0), 0.5).unwrap();
    /// assert_eq!(c.normal, -Vector3::x());
    /// assert!(Contact::new(Vector3::x(), Vector3::zeros(), 0.5).is_err());
    /// assert!(Contact::new(Vector3::x(), Vector3::new(f64::NAN, 0.0, 1.0), 0.5).is_err());
    /// ```
    pub fn new(point: Vector3<f64>, normal: Vector3<f64>, mu: f64) -> Result<Self, ContactError> {
        if !point.iter().all(|x| x.is_finite()) {
            return Err(ContactError::NonFinite { what: "point" });
        }
        let normal = unit_direction(&normal, "normal").map_err(|e| match e {
            ScrewError::ZeroDirection { length, .. } => ContactError::ZeroNormal { length },
            _ => ContactError::NonFinite { what: "normal" },
        })?;
        if !mu.is_finite() {
            return Err(ContactError::NonFinite { what: "mu" });
        }
        if mu < 0.0 {
            return Err(ContactError::NegativeFriction { value: mu });
        }
        Ok(Contact { point, normal, mu })
    }

    /// A contact from values the caller has already validated: `normal` is
    /// normalised but not checked, so a zero or non-finite normal gives NaN.
    /// For internal use on checked data; prefer [`Contact::new`].
    pub fn new_unchecked(point: Vector3<f64>, normal: Vector3<f64>, mu: f64) -> Self {
        Contact {
            point,
            normal: normal.normalize(),
            mu,
        }
    }
}

/// How a contact transmits force (Murray, Li and Sastry, ch. 5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactModel {
    /// Only a normal push: the paper's model, a line screw per contact.
    Frictionless,
    /// Point contact with Coulomb friction: `|f_t| <= mu f_n`.
    Hard,
    /// Hard finger plus a torsional moment about the normal,
    /// `|tau_n| <= torsion * f_n`; `torsion` is a length in metres.
    Soft {
        /// Torsional friction coefficient (metres).
        torsion: f64,
    },
}

impl ContactModel {
    /// The model's name as used in JSON: `frictionless`, `hard` or `soft`.
    pub fn name(&self) -> &'static str {
        match self {
            ContactModel::Frictionless => "frictionless",
            ContactModel::Hard => "hard",
            ContactModel::Soft { .. } => "soft",
        }
    }
}
