//! The reciprocal product and the contact screw (paper eqs. 1-2).

use nalgebra::Vector3;

use super::{finite, unit_direction, Screw, ScrewError};

/// The reciprocal product `g(A, B) = a . b0 + b . a0` (paper eq. 2).
///
/// For a wrench `W = (f; m)` and a twist `T = (w; v)` about the same point it
/// is the power `f . v + m . w`. For two unit lines it is
/// `(p2 - p1) . (n2 x n1)`: zero when they meet or are parallel.
///
/// ```
/// use feelgrasp::screw::{reciprocal_product, Screw};
/// use nalgebra::Vector3;
/// // The z axis and the line along +x through (0, 1, 0): g = -1 (contrary).
/// let z_axis = Screw::line(Vector3::zeros(), Vector3::z()).unwrap();
/// let x_line = Screw::line(Vector3::new(0.0, 1.0, 0.0), Vector3::x()).unwrap();
/// assert_eq!(reciprocal_product(&z_axis, &x_line), -1.0);
/// ```
pub fn reciprocal_product(a: &Screw, b: &Screw) -> f64 {
    a.s.dot(&b.s0) + b.s.dot(&a.s0)
}

/// The line screw of a normal force of magnitude `magnitude` applied at
/// `point` along the inward normal `normal` (normalised here):
/// `N = F (n; p x n)`, paper eq. (1). Moments are about the origin of the
/// coordinates given.
///
/// `g(N, T)` is then `F` times the normal velocity `n . v_p` of the contact
/// point under the twist `T`: positive when the contact breaks.
///
/// Errors when the point, the normal or the magnitude is not finite, or the
/// normal is (numerically) zero: such inputs would otherwise turn into NaN.
///
/// ```
/// use feelgrasp::screw::contact_screw;
/// use nalgebra::Vector3;
/// let n = contact_screw(&Vector3::x(), &Vector3::new(0.0, 0.0, 2.0), 1.0).unwrap();
/// assert_eq!(n.s, Vector3::z());
/// assert!(contact_screw(&Vector3::x(), &Vector3::zeros(), 1.0).is_err());
/// assert!(contact_screw(&Vector3::x(), &Vector3::z(), f64::NAN).is_err());
/// ```
pub fn contact_screw(
    point: &Vector3<f64>,
    normal: &Vector3<f64>,
    magnitude: f64,
) -> Result<Screw, ScrewError> {
    let point = finite(point, "point")?;
    let normal = unit_direction(normal, "normal")?;
    if !magnitude.is_finite() {
        return Err(ScrewError::NonFinite { what: "magnitude" });
    }
    Ok(Screw::line_unchecked(point, normal) * magnitude)
}

impl std::ops::Mul<f64> for Screw {
    type Output = Screw;
    fn mul(self, k: f64) -> Screw {
        Screw {
            s: self.s * k,
            s0: self.s0 * k,
        }
    }
}

impl std::ops::Add for Screw {
    type Output = Screw;
    fn add(self, o: Screw) -> Screw {
        Screw {
            s: self.s + o.s,
            s0: self.s0 + o.s0,
        }
    }
}

impl std::ops::Neg for Screw {
    type Output = Screw;
    fn neg(self) -> Screw {
        Screw {
            s: -self.s,
            s0: -self.s0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    #[test]
    fn power_of_a_force_on_a_translation() {
        // T9: N = (z; 0): translating along +z breaks the contact, rotating
        // about x keeps it.
        let n = contact_screw(&Vector3::zeros(), &Vector3::z(), 1.0).unwrap();
        assert_eq!(
            reciprocal_product(&n, &Screw::translation(Vector3::z())),
            1.0
        );
        let rot_x = Screw::rotation_about(Vector3::zeros(), Vector3::x());
        assert_eq!(reciprocal_product(&n, &rot_x), 0.0);
    }

    #[test]
    fn reciprocal_product_is_frame_independent() {
        let a = Screw::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(1.0, 0.5, -0.2));
        let b = Screw::new(Vector3::new(-0.7, 0.1, 0.4), Vector3::new(0.0, 2.0, 1.5));
        let pose = Isometry3::from_parts(
            Translation3::new(1.0, -2.0, 0.5),
            UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0),
        );
        let g = reciprocal_product(&a, &b);
        let g2 = reciprocal_product(&a.transformed(&pose), &b.transformed(&pose));
        assert!((g - g2).abs() < 1e-12);
        let q = Vector3::new(0.4, 0.2, -3.0);
        let g3 = reciprocal_product(&a.about_point(&q), &b.about_point(&q));
        assert!((g - g3).abs() < 1e-12);
    }

    #[test]
    fn line_product_matches_the_mutual_moment() {
        // g = (p2 - p1) . (n2 x n1) for unit lines.
        let (p1, n1) = (
            Vector3::new(0.1, 0.2, 0.3),
            Vector3::new(1.0, 2.0, 2.0) / 3.0,
        );
        let (p2, n2) = (Vector3::new(-1.0, 0.5, 0.0), Vector3::new(0.0, 0.6, 0.8));
        let g = reciprocal_product(
            &Screw::line_unchecked(p1, n1),
            &Screw::line_unchecked(p2, n2),
        );
        assert!((g - (p2 - p1).dot(&n2.cross(&n1))).abs() < 1e-14);
    }

    #[test]
    fn about_point_moves_the_moment() {
        // A unit force along x at the origin has moment +z about (0, 1, 0).
        let w = Screw::wrench(Vector3::x(), Vector3::zeros());
        let moved = w.about_point(&Vector3::new(0.0, 1.0, 0.0));
        assert_eq!(moved.s0, Vector3::new(0.0, 0.0, 1.0));
    }
}
