//! How a finger touches a contact: the link, the point on its surface and
//! the spot (a pad or the fingertip cap), and the configurations that
//! touch a whole tuple.

use nalgebra::{Isometry3, Vector3};

/// One finger touching one contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Touch {
    /// Finger index.
    pub finger: usize,
    /// The link that touches.
    pub link: usize,
    /// The touching point in the link's frame (m).
    pub local: Vector3<f64>,
    /// What touches: a pad's name, or `tip` for the fingertip cap.
    pub spot: String,
    /// The digit (the paper's `j`: 1, 2, 3 from the palm) that touches.
    pub digit: usize,
}

/// A palm pose and joint vector that touch every contact of a tuple.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// The palm (the hand's root link) in the object frame.
    pub palm: Isometry3<f64>,
    /// Joint vector (the model's order).
    pub joints: Vec<f64>,
    /// One touch per contact, in the tuple's contact order.
    pub touches: Vec<Touch>,
    /// Largest distance of a touching point from its contact (m).
    pub position_error: f64,
    /// Largest angle between a touching point's outward normal and the
    /// contact's inward normal (rad).
    pub normal_error: f64,
}

/// A joint term in [0, 1]: the mean over free joints of the distance to
/// the nearer limit over half the range (1 at mid-range, 0 at a limit).
pub fn joint_term(limits: &[(f64, f64)], q: &[f64]) -> f64 {
    if q.is_empty() {
        return 1.0;
    }
    let sum: f64 = q
        .iter()
        .zip(limits)
        .map(|(v, (lo, hi))| {
            let half = 0.5 * (hi - lo);
            if half <= 0.0 {
                1.0
            } else {
                ((v - lo).min(hi - v) / half).clamp(0.0, 1.0)
            }
        })
        .sum();
    sum / q.len() as f64
}
