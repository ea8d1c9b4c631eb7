//! The taxels' skin as solid plates: each taxel the outer face of a box
//! [`SKIN_PLATE`] thick under it (in the frame of
//! [`crate::hand::model::Taxel::frame`]), as the MuJoCo scenes of executed
//! grasps model it (`export::mjcf_hand::skin_geoms`). The PAMH's planar
//! arrays stand off its round digits at their sides by up to 2.1 mm, so a
//! plate can reach into the table where the digit's own solid does not.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::hand::error::Result;
use crate::hand::model::{HandModel, Taxel};

/// Thickness of a skin plate (m): it reaches into the digit under the
/// middle column; only its outer face, the taxel, matters.
pub const SKIN_PLATE: f64 = 0.002;

/// The eight corners of `t`'s plate in its link's frame.
pub fn plate_corners(t: &Taxel) -> [Vector3<f64>; 8] {
    let f = t.frame();
    let (a, b, n) = (f.column(0), f.column(1), f.column(2));
    std::array::from_fn(|k| {
        let (su, sv, sn) = (k & 1, (k >> 1) & 1, k >> 2);
        t.position + a * ((su as f64 - 0.5) * t.size[0]) + b * ((sv as f64 - 0.5) * t.size[1])
            - n * (sn as f64 * SKIN_PLATE)
    })
}

/// The deepest a skin plate reaches below the table at joints `q`, with
/// its taxel's index, or `None` when every plate is on or above it;
/// `palm` is the hand's root in the object frame, `on_table` the object
/// frame in the table frame (the table the plane z = 0, +z up).
pub fn skin_below_table(
    hand: &HandModel,
    q: &[f64],
    palm: &Isometry3<f64>,
    on_table: &Isometry3<f64>,
) -> Result<Option<(usize, f64)>> {
    let poses = hand.link_poses(q)?;
    let mut worst: Option<(usize, f64)> = None;
    for (k, t) in hand.taxels.iter().enumerate() {
        let to_table = on_table * palm * poses[t.link];
        for corner in plate_corners(t) {
            let z = (to_table * Point3::from(corner)).z;
            if z < 0.0 && worst.is_none_or(|w| -z > w.1) {
                worst = Some((k, -z));
            }
        }
    }
    Ok(worst)
}
