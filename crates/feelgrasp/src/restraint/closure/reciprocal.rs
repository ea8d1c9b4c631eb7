//! Pairwise reciprocal products of contact screws and how a twist meets each
//! contact (paper eqs. 2-4).
//!
//! **Zero tests.** Whether a product counts as zero must not depend on where
//! the origin of the coordinates is or on the size of the grasp. Between two
//! unit lines, `g = (p2 - p1) . (n2 x n1)` is a length; between a contact and
//! a twist `T = (w; v)`, `g` is the normal speed of the contact point. So
//! every test is made in the coordinates of a [`ScrewScale`]: moments about
//! the reference point `c` divided by the length `L` (the grasp's torque
//! scale) for screws, and `(L w; v_c)` for twists, with `v_c` the velocity
//! of the body point at `c`. In these coordinates the product is unchanged
//! for a contact and a twist and divided by `L` between two screws, every
//! coordinate is of order one, and a product counts as zero when
//! `|g'| <= ZERO_TOL |A'| |B'|`. With `c` and `L` moving and scaling with the
//! grasp, the verdicts are invariant under translation and uniform scaling.

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use serde::Serialize;

use crate::restraint::grasp::{default_torque_scale, Grasp};
use crate::restraint::screw::{finite, reciprocal_product, Screw, ScrewError, Twist};

/// Products with `|g'| <= ZERO_TOL |A'| |B'|` in the scaled coordinates of a
/// [`ScrewScale`] count as zero (reciprocal).
pub const ZERO_TOL: f64 = 1e-9;

/// The reference point `c` and the length `L` the zero tests are made in
/// (see the module notes): the grasp's centre and torque scale, or the
/// centroid of the contact points and their largest distance from it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ScrewScale {
    center: Vector3<f64>,
    length: f64,
}

impl ScrewScale {
    /// A reference point and a length; errors unless `center` is finite and
    /// `length` finite and positive.
    pub fn new(center: Vector3<f64>, length: f64) -> Result<Self, ScrewError> {
        let center = finite(&center, "reference point")?;
        if !(length.is_finite() && length > 0.0) {
            return Err(ScrewError::NotPositive {
                what: "reference length",
                value: length,
            });
        }
        Ok(ScrewScale { center, length })
    }

    /// The grasp's centre and torque scale `L` (DESIGN's wrench scaling).
    /// A grasp built by hand with an unusable `L` gets the default one, the
    /// largest distance from the centre to a contact.
    pub fn of_grasp(grasp: &Grasp) -> Self {
        let center = if grasp.center.iter().all(|x| x.is_finite()) {
            grasp.center
        } else {
            centroid(grasp.contacts.iter().map(|c| c.point))
        };
        let length = if grasp.torque_scale.is_finite() && grasp.torque_scale > 0.0 {
            grasp.torque_scale
        } else {
            default_torque_scale(&grasp.contacts, &center)
        };
        ScrewScale { center, length }
    }

    /// The centroid of `points` and their largest distance from it (1 when
    /// there are no points or all coincide, the one case that has no size).
    /// Non-finite points are skipped.
    pub fn of_points(points: &[Vector3<f64>]) -> Self {
        let finite_points = || {
            points
                .iter()
                .copied()
                .filter(|p| p.iter().all(|x| x.is_finite()))
        };
        let center = centroid(finite_points());
        let length = finite_points()
            .map(|p| (p - center).norm())
            .fold(0.0, f64::max);
        let length = if length > 0.0 && length.is_finite() {
            length
        } else {
            1.0
        };
        ScrewScale { center, length }
    }

    /// The reference point `c`.
    pub fn center(&self) -> Vector3<f64> {
        self.center
    }

    /// The length `L`.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// A screw (wrench, contact line) in scaled coordinates:
    /// `(s; (s0 - c x s) / L)`.
    pub fn scaled_screw(&self, a: &Screw) -> Vector6<f64> {
        let s0 = (a.s0 - self.center.cross(&a.s)) / self.length;
        Vector6::new(a.s.x, a.s.y, a.s.z, s0.x, s0.y, s0.z)
    }

    /// A twist in scaled coordinates: `(L w; v - c x w)`, the second part the
    /// velocity of the body point at `c`.
    pub fn scaled_twist(&self, t: &Twist) -> Vector6<f64> {
        let w = t.s * self.length;
        let v = t.s0 - self.center.cross(&t.s);
        Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
    }

    /// The twist about the origin whose scaled coordinates are `z`
    /// (the inverse of [`ScrewScale::scaled_twist`]).
    pub fn twist_from_scaled(&self, z: &DVector<f64>) -> Twist {
        let w = Vector3::new(z[0], z[1], z[2]) / self.length;
        let v = Vector3::new(z[3], z[4], z[5]) + self.center.cross(&w);
        Screw::twist(w, v)
    }
}

fn centroid(points: impl Iterator<Item = Vector3<f64>>) -> Vector3<f64> {
    let (sum, n) = points.fold((Vector3::zeros(), 0usize), |(s, n), p| (s + p, n + 1));
    if n == 0 {
        Vector3::zeros()
    } else {
        sum / n as f64
    }
}

/// `g(a, b)` of two screws in scaled coordinates (`g / L`), with the zero
/// tolerance `ZERO_TOL |a'| |b'|`.
fn scaled_pair(a: &Vector6<f64>, b: &Vector6<f64>) -> (f64, f64) {
    let g = a.fixed_rows::<3>(0).dot(&b.fixed_rows::<3>(3))
        + b.fixed_rows::<3>(0).dot(&a.fixed_rows::<3>(3));
    (g, ZERO_TOL * a.norm() * b.norm())
}

/// The symmetric matrix of pairwise reciprocal products `g(N_i, N_j)`; the
/// diagonal holds `g(N_i, N_i) = 2 s . s0`, zero for lines. Raw values,
/// lengths for unit lines; no tolerance is applied.
pub fn reciprocal_matrix(screws: &[Screw]) -> DMatrix<f64> {
    let k = screws.len();
    DMatrix::from_fn(k, k, |i, j| reciprocal_product(&screws[i], &screws[j]))
}

/// The pairs `(i, j)`, `i < j`, whose screws are contrary: `g(N_i, N_j) < 0`
/// beyond the tolerance, `g / L < -ZERO_TOL |N_i'| |N_j'|` in the scaled
/// coordinates of `scale`.
pub fn contrary_pairs(screws: &[Screw], scale: &ScrewScale) -> Vec<(usize, usize)> {
    let scaled: Vec<Vector6<f64>> = screws.iter().map(|s| scale.scaled_screw(s)).collect();
    let mut out = Vec::new();
    for i in 0..scaled.len() {
        for j in i + 1..scaled.len() {
            let (g, tol) = scaled_pair(&scaled[i], &scaled[j]);
            if g < -tol {
                out.push((i, j));
            }
        }
    }
    out
}

/// Paper eq. (4): every pair of the contact screws is contrary,
/// `g(N_i, N_j) < 0` for all `i != j` (for three contacts: the pairs 1-2,
/// 2-3, 3-1), with the zero test of [`contrary_pairs`]. False for fewer than
/// two screws.
pub fn mutually_contrary(screws: &[Screw], scale: &ScrewScale) -> bool {
    // Pair by pair, stopping at the first pair that is not contrary: no list
    // of pairs is built, so any number of contacts fits in memory.
    let scaled: Vec<Vector6<f64>> = screws.iter().map(|s| scale.scaled_screw(s)).collect();
    scaled.len() >= 2
        && (0..scaled.len()).all(|i| {
            scaled[i + 1..].iter().all(|b| {
                let (g, tol) = scaled_pair(&scaled[i], b);
                g < -tol
            })
        })
}

/// How a twist meets one contact (Ohwovoriole and Roth's classes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TwistRelation {
    /// `g(N, T) > 0`: the contact breaks.
    Repelling,
    /// `g(N, T) = 0`: the contact is kept to first order.
    Reciprocal,
    /// `g(N, T) < 0`: the twist would push into the object.
    Contrary,
}

/// Classifies `twist` (about the origin, like the screws) against each
/// contact screw, paper eqs. (2)-(3): the twist is compatible with the grasp
/// when no contact is contrary. `g(N, T)` is a speed; it counts as zero when
/// `|g| <= ZERO_TOL |N'| |T'|`, where `|T'| = sqrt(L^2 |w|^2 + |v_c|^2)` is
/// the speed scale of the twist over the grasp.
///
/// ```
/// use feelgrasp::closure::{classify_twist, ScrewScale, TwistRelation};
/// use feelgrasp::screw::{contact_screw, Screw};
/// use nalgebra::Vector3;
/// let n = contact_screw(&Vector3::zeros(), &Vector3::z(), 1.0).unwrap();
/// let up = Screw::translation(Vector3::z());
/// let scale = ScrewScale::of_points(&[Vector3::zeros()]);
/// assert_eq!(classify_twist(&[n], &up, &scale), vec![TwistRelation::Repelling]);
/// ```
pub fn classify_twist(screws: &[Screw], twist: &Twist, scale: &ScrewScale) -> Vec<TwistRelation> {
    let t = scale.scaled_twist(twist);
    screws
        .iter()
        .map(|n| {
            let (g, tol) = scaled_pair(&scale.scaled_screw(n), &t);
            if g > tol {
                TwistRelation::Repelling
            } else if g < -tol {
                TwistRelation::Contrary
            } else {
                TwistRelation::Reciprocal
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_coordinates_round_trip_and_keep_the_product() {
        let scale = ScrewScale::new(Vector3::new(3.0, -1.0, 2.0), 0.25).unwrap();
        let n = Screw::new(Vector3::new(0.0, 0.6, 0.8), Vector3::new(1.0, -2.0, 0.5));
        let t = Screw::twist(Vector3::new(0.3, 0.1, -0.2), Vector3::new(2.0, 0.0, 1.0));
        let z = scale.scaled_twist(&t);
        let back = scale.twist_from_scaled(&DVector::from_column_slice(z.as_slice()));
        assert!((back.to_vector() - t.to_vector()).norm() < 1e-14);
        let (g, _) = scaled_pair(&scale.scaled_screw(&n), &z);
        assert!((g - reciprocal_product(&n, &t)).abs() < 1e-13);
        // Between two screws the scaled product is g / L.
        let m = Screw::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.4, -1.0));
        let (g2, _) = scaled_pair(&scale.scaled_screw(&n), &scale.scaled_screw(&m));
        assert!((g2 - reciprocal_product(&n, &m) / 0.25).abs() < 1e-13);
    }

    #[test]
    fn a_scale_needs_a_finite_positive_length() {
        assert!(ScrewScale::new(Vector3::zeros(), 0.0).is_err());
        assert!(ScrewScale::new(Vector3::zeros(), f64::NAN).is_err());
        assert!(ScrewScale::new(Vector3::new(f64::INFINITY, 0.0, 0.0), 1.0).is_err());
        let s = ScrewScale::of_points(&[Vector3::x(), -Vector3::x()]);
        assert_eq!((s.center(), s.length()), (Vector3::zeros(), 1.0));
    }
}
