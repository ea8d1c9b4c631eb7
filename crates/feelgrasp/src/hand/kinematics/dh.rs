//! Paul's A matrices (standard Denavit-Hartenberg), used for eqs. (10)-(13):
//! `A = Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha)`.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Paul's A matrix for one link: `Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha)`,
/// as a rigid transform. In matrix form
/// `[[c, -s ca, s sa, a c], [s, c ca, -c sa, a s], [0, sa, ca, d], [0, 0, 0, 1]]`.
///
/// ```
/// use feelgrasp::hand::dh::a_matrix;
/// let a = a_matrix(std::f64::consts::FRAC_PI_2, 0.0, 0.045, 0.0);
/// let p = a.translation.vector;
/// assert!((p.x).abs() < 1e-15 && (p.y - 0.045).abs() < 1e-15);
/// // theta = d = a = alpha = 0 is the identity.
/// assert_eq!(a_matrix(0.0, 0.0, 0.0, 0.0), nalgebra::Isometry3::identity());
/// ```
pub fn a_matrix(theta: f64, d: f64, a: f64, alpha: f64) -> Isometry3<f64> {
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta);
    let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
    let (s, c) = theta.sin_cos();
    Isometry3::from_parts(Translation3::new(a * c, a * s, d), rz * rx)
}

/// A pure rotation about z (the thumb's palm rotation `A_{0,0}`).
pub fn rot_z(angle: f64) -> Isometry3<f64> {
    a_matrix(angle, 0.0, 0.0, 0.0)
}
