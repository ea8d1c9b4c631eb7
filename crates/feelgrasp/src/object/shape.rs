//! Gross volumetric class from the principal second moments, after Zingg's
//! classification of pebbles (Zingg, "Beitrag zur Schotteranalyse",
//! Schweiz. Min. Petrogr. Mitt. 15, 1935).
//!
//! The covariance eigenvalues `λ1 >= λ2 >= λ3` give the semi-axes of the
//! ellipsoid with the same second moments, `a_i = sqrt(5 λ_i / V)`. With
//! `p = a2/a1` and `q = a3/a2` and Zingg's threshold 2/3:
//! round (p > 2/3, q > 2/3), flat (p > 2/3, q <= 2/3),
//! elongated (p <= 2/3, q > 2/3), bladed (both <= 2/3).
//!
//! The paper describes an object by three gross categories only, round,
//! elongated and flat (Bajcsy, McCarthy and Trinkle, "Feeling by
//! Grasping", 1984): [`GrossShape`] maps Zingg's four classes onto them.
//! Zingg's round, elongated and flat keep their names; a bladed object
//! (long, middle and short extents all distinct) is **flat**, because its
//! short extent is distinctly shorter than its middle one (`q <= 2/3`): it
//! has two broad faces and is taken across its thickness, like a disc. Only
//! a compact cross-section (`q > 2/3`) makes a long object elongated. A
//! domino (48 x 24 x 7 mm: p = 0.5, q = 0.29) and a Jenga block
//! (75 x 25 x 15 mm: p = 0.33, q = 0.6) are flat; a pencil (q = 1) is
//! elongated. Comparing the two ratios instead (flat when `q < p`) would
//! call the Jenga block elongated.

use serde::Serialize;

use super::mass::MassProperties;

/// Zingg's threshold on the axis ratios.
pub const ZINGG_THRESHOLD: f64 = 2.0 / 3.0;

/// A gross shape class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeClass {
    /// All three extents alike (Zingg's equant).
    Round,
    /// One long extent (Zingg's prolate, rods).
    Elongated,
    /// One short extent (Zingg's oblate, discs).
    Flat,
    /// Long, middle and short extents all distinct.
    Bladed,
}

/// The paper's gross category (Bajcsy, McCarthy and Trinkle 1984).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GrossShape {
    /// All three extents alike.
    Round,
    /// One long extent over a compact cross-section (`q > 2/3 >= p`).
    Elongated,
    /// A distinctly short extent (`q <= 2/3`): discs and blades.
    Flat,
}

impl GrossShape {
    /// The category of a Zingg class (see the module's documentation).
    pub fn of(class: ShapeClass) -> GrossShape {
        match class {
            ShapeClass::Round => GrossShape::Round,
            ShapeClass::Elongated => GrossShape::Elongated,
            ShapeClass::Flat | ShapeClass::Bladed => GrossShape::Flat,
        }
    }
}

/// The class and the figures it came from.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ShapeDescription {
    /// Zingg's class.
    pub class: ShapeClass,
    /// The paper's gross category: round, elongated or flat.
    pub category: GrossShape,
    /// Equivalent-ellipsoid semi-axes `a1 >= a2 >= a3` (m), along the
    /// principal axes `e1, e2, e3`.
    pub semi_axes: [f64; 3],
    /// `a2 / a1`.
    pub p: f64,
    /// `a3 / a2`.
    pub q: f64,
}

/// Classifies from mass properties.
///
/// ```
/// use feelgrasp::object::{mass, primitives, shape};
/// let rod = primitives::box_mesh(nalgebra::Vector3::new(3.0, 1.0, 1.0), 1).unwrap();
/// let m = mass::mass_properties(&rod, 1.0).unwrap();
/// assert_eq!(shape::classify(&m).class, shape::ShapeClass::Elongated);
/// ```
pub fn classify(m: &MassProperties) -> ShapeDescription {
    let a = m
        .covariance_eigenvalues
        .map(|l| (5.0 * l.max(0.0) / m.volume).sqrt());
    let p = if a[0] > 0.0 { a[1] / a[0] } else { 1.0 };
    let q = if a[1] > 0.0 { a[2] / a[1] } else { 1.0 };
    let t = ZINGG_THRESHOLD;
    let class = match (p > t, q > t) {
        (true, true) => ShapeClass::Round,
        (true, false) => ShapeClass::Flat,
        (false, true) => ShapeClass::Elongated,
        (false, false) => ShapeClass::Bladed,
    };
    ShapeDescription {
        class,
        category: GrossShape::of(class),
        semi_axes: a,
        p,
        q,
    }
}
