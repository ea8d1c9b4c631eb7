//! The taxels' readings. Each taxel is a rectangle of the skin (its
//! centre, outward normal and side lengths in [`crate::hand::Taxel`]),
//! carried into the palm frame by the kinematic chain, eq. (15),
//! `S^p = A_{i,0} ... A_{i,j} S^{i,j}`. The skin is a linear elastic layer
//! on a rigid digit (a Winkler foundation; Johnson, *Contact Mechanics*,
//! 1985, sec. 5.8): where the object reaches a depth `d` into the
//! undeformed skin, the skin presses on it with `p = k d`, `k = E / h` for
//! a layer of modulus `E` and thickness `h`. A taxel reads the mean of `p`
//! over its area (sampled on a grid), plus Gaussian noise, and nothing
//! below its threshold.
//!
//! A lit taxel implies a contact: the object's surface lies at its mean
//! depth back along its normal, `c - n d` (the skin there is pressed flat
//! against the object), and the object's inward normal there is the
//! taxel's outward normal `n` (DESIGN conventions: contact normals point
//! into the object).

use nalgebra::{Isometry3, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::hand::error::{HandError, Result};
use crate::hand::model::HandModel;
use crate::hand::segment_mesh::segment_mesh_within;
use crate::object::queries::MeshQuery;

/// The skin over the taxels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SkinModel {
    /// Pressure per depth, `E / h` (Pa/m): a 1 MPa silicone layer 2 mm
    /// thick by default.
    pub stiffness: f64,
    /// Readings below this are zero (Pa).
    pub threshold: f64,
    /// Standard deviation of the additive noise (Pa).
    pub noise: f64,
    /// Sample points per side of a taxel.
    pub samples: usize,
}

impl Default for SkinModel {
    fn default() -> Self {
        SkinModel {
            stiffness: 1.0e6 / 0.002,
            threshold: 2000.0,
            noise: 200.0,
            samples: 5,
        }
    }
}

impl SkinModel {
    fn check(&self) -> Result<()> {
        let ok = self.stiffness.is_finite()
            && self.stiffness > 0.0
            && self.threshold.is_finite()
            && self.threshold >= 0.0
            && self.noise.is_finite()
            && self.noise >= 0.0
            && (1..=64).contains(&self.samples);
        if ok {
            Ok(())
        } else {
            Err(HandError::BadArgument(format!("bad skin model {self:?}")))
        }
    }
}

/// One taxel's reading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaxelReading {
    /// Name, e.g. `f1_d2_r0_c2`.
    pub name: String,
    /// Finger index.
    pub finger: usize,
    /// Digit number.
    pub digit: usize,
    /// Row along the digit (the fingertip's is 3).
    pub row: usize,
    /// Column across the digit.
    pub col: usize,
    /// Pressure read (Pa), 0 below the threshold.
    pub pressure: f64,
    /// The normal force on the taxel, pressure times area (N).
    pub force: f64,
    /// The taxel's centre in the palm frame, eq. (15).
    pub centre: [f64; 3],
    /// Its outward normal in the palm frame.
    pub normal: [f64; 3],
    /// The contact it implies, palm frame (`None` when not lit).
    pub point: Option<[f64; 3]>,
    /// The same in the object frame.
    pub point_object: Option<[f64; 3]>,
    /// The object's inward normal there, object frame.
    pub normal_object: Option<[f64; 3]>,
}

/// A standard normal draw (Box-Muller), so that the readings need only the
/// seeded generator.
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.gen_range(f64::EPSILON..1.0);
    let v: f64 = rng.gen_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// The readings of every taxel of `hand` at joints `q`, the palm at `palm`
/// in the object frame, against `object` (built with [`MeshQuery::new`],
/// for signed distances); noise from `seed`.
pub fn read_taxels(
    hand: &HandModel,
    q: &[f64],
    palm: &Isometry3<f64>,
    object: &MeshQuery,
    skin: &SkinModel,
    seed: u64,
) -> Result<Vec<TaxelReading>> {
    read_some(hand, q, palm, object, skin, seed, |_| true)
}

/// The readings of the taxels of finger `finger` only (the same values as
/// [`read_taxels`] gives them, noise included).
pub fn read_finger_taxels(
    hand: &HandModel,
    q: &[f64],
    palm: &Isometry3<f64>,
    object: &MeshQuery,
    skin: &SkinModel,
    seed: u64,
    finger: usize,
) -> Result<Vec<TaxelReading>> {
    read_some(hand, q, palm, object, skin, seed, |t| t.finger == finger)
}

/// The total force finger `finger`'s taxels read (N, as [`read_taxels`]
/// gives it) and the skin's clearance: the smallest distance from the
/// object of any of its taxels' areas, a lower bound (0 when touching).
pub fn finger_force_and_clearance(
    hand: &HandModel,
    q: &[f64],
    palm: &Isometry3<f64>,
    object: &MeshQuery,
    skin: &SkinModel,
    seed: u64,
    finger: usize,
) -> Result<(f64, f64)> {
    let links = hand.link_poses(q)?;
    let mut clearance = f64::INFINITY;
    for t in hand.taxels.iter().filter(|t| t.finger == finger) {
        let centre = palm * (links[t.link] * Point3::from(t.position));
        let half_diagonal = 0.5 * (t.size[0].powi(2) + t.size[1].powi(2)).sqrt();
        clearance = clearance.min(object.signed_distance(&centre.coords) - half_diagonal);
    }
    if clearance > 0.0 {
        return Ok((0.0, clearance));
    }
    let r = read_finger_taxels(hand, q, palm, object, skin, seed, finger)?;
    Ok((r.iter().map(|t| t.force).sum(), 0.0))
}

/// The force of [`finger_force_and_clearance`] alone (N): zero when every
/// taxel of the finger is clear of the object by its half diagonal (found
/// without measuring distances), else the readings' sum.
pub fn finger_force(
    hand: &HandModel,
    q: &[f64],
    palm: &Isometry3<f64>,
    object: &MeshQuery,
    skin: &SkinModel,
    seed: u64,
    finger: usize,
) -> Result<f64> {
    let links = hand.link_poses(q)?;
    let all_clear = hand.taxels.iter().filter(|t| t.finger == finger).all(|t| {
        let c = (palm * (links[t.link] * Point3::from(t.position))).coords;
        let half_diagonal = 0.5 * (t.size[0].powi(2) + t.size[1].powi(2)).sqrt();
        !segment_mesh_within(object, &c, &c, half_diagonal) && !object.contains(&c)
    });
    if all_clear {
        return Ok(0.0);
    }
    let r = read_finger_taxels(hand, q, palm, object, skin, seed, finger)?;
    Ok(r.iter().map(|t| t.force).sum())
}

fn read_some(
    hand: &HandModel,
    q: &[f64],
    palm: &Isometry3<f64>,
    object: &MeshQuery,
    skin: &SkinModel,
    seed: u64,
    keep: impl Fn(&crate::hand::model::Taxel) -> bool,
) -> Result<Vec<TaxelReading>> {
    skin.check()?;
    if !object.is_oriented() {
        return Err(HandError::BadArgument(
            "the object's query must be oriented (MeshQuery::new) for depths".into(),
        ));
    }
    let links = hand.link_poses(q)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = skin.samples;
    let mut out = Vec::with_capacity(hand.taxels.len());
    for t in &hand.taxels {
        // One draw per taxel whether it is read or not, so that a taxel's
        // noise does not depend on which are read.
        let draw = if skin.noise > 0.0 {
            skin.noise * gaussian(&mut rng)
        } else {
            0.0
        };
        if !keep(t) {
            continue;
        }
        let link = links[t.link];
        let frame = t.frame();
        let local_n = t.normal.into_inner();
        let (local_a, local_b) = (frame.column(0).into_owned(), frame.column(1).into_owned());
        let centre = link * Point3::from(t.position);
        let normal = link.rotation * local_n;
        // Depths over the taxel's area, in the object frame. The signed
        // distance is 1-Lipschitz: a centre farther from the object than
        // the taxel's half diagonal has every sample outside.
        let (mut sum, mut lit) = (0.0, 0.0);
        let half_diagonal = 0.5 * (t.size[0].powi(2) + t.size[1].powi(2)).sqrt();
        // (No surface within the half diagonal, found by a pruned descent,
        // and the centre outside.)
        let c = (palm * centre).coords;
        let clear = !segment_mesh_within(object, &c, &c, half_diagonal) && !object.contains(&c);
        for i in 0..if clear { 0 } else { n } {
            for j in 0..n {
                let u = ((i as f64 + 0.5) / n as f64 - 0.5) * t.size[0];
                let v = ((j as f64 + 0.5) / n as f64 - 0.5) * t.size[1];
                let s = t.position + local_a * u + local_b * v;
                let in_object = palm * (link * Point3::from(s));
                // A sample outside has no depth (found without a distance).
                let depth = if object.contains(&in_object.coords) {
                    (-object.signed_distance(&in_object.coords)).max(0.0)
                } else {
                    0.0
                };
                sum += depth;
                if depth > 0.0 {
                    lit += 1.0;
                }
            }
        }
        let mean_depth = sum / (n * n) as f64;
        let raw = skin.stiffness * mean_depth + draw;
        let pressure = if raw >= skin.threshold { raw } else { 0.0 };
        let area = t.size[0] * t.size[1];
        let (point, point_object, normal_object) = if pressure > 0.0 && lit > 0.0 {
            // The depth where the object is, not over the whole area.
            let depth = sum / lit;
            let p = centre - normal * depth;
            let po = palm * p;
            let no = palm.rotation * normal;
            (
                Some([p.x, p.y, p.z]),
                Some([po.x, po.y, po.z]),
                Some([no.x, no.y, no.z]),
            )
        } else {
            (None, None, None)
        };
        out.push(TaxelReading {
            name: t.name.clone(),
            finger: t.finger,
            digit: t.digit,
            row: t.row,
            col: t.col,
            pressure,
            force: pressure * area,
            centre: [centre.x, centre.y, centre.z],
            normal: [normal.x, normal.y, normal.z],
            point,
            point_object,
            normal_object,
        });
    }
    Ok(out)
}
