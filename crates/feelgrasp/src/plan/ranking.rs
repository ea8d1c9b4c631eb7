//! Ranking: a documented score per goal, the weighted mean of terms that
//! each lie in [0, 1], and a diverse choice of the best.
//!
//! | term | value |
//! | --- | --- |
//! | `epsilon` | `eps / (eps + 0.1)`, epsilon L1 of the contacts (DESIGN conventions) |
//! | `force_margin` | the force stage's smallest margin over `(f_max - f_min) / 2`, its largest possible value |
//! | `centre` | `exp(-(d / 0.25 L)^2)`, `d` the distance of the contacts' centroid from the nearest neck, or half that value for the centre of mass, whichever is larger |
//! | `surface` | the mean surface score of the contacts (planar 1, curved 0.6, less with curvature) |
//! | `joints` | the mean distance of the joints from their nearer limit over half their range |
//! | `novelty` | the share of contacts outside every felt region (1 without felt regions) |
//!
//! Default weights per goal: [`Weights::for_goal`].

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::config::{FeltRegion, Weights};
use crate::object::Analysis;

/// The terms of one grasp's score.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScoreTerms {
    /// Epsilon term.
    pub epsilon: f64,
    /// Force-margin term.
    pub force_margin: f64,
    /// Centre term.
    pub centre: f64,
    /// Surface term.
    pub surface: f64,
    /// Joint term.
    pub joints: f64,
    /// Novelty term.
    pub novelty: f64,
}

impl ScoreTerms {
    /// The weighted mean.
    pub fn score(&self, w: &Weights) -> f64 {
        let num = w.epsilon * self.epsilon
            + w.force_margin * self.force_margin
            + w.centre * self.centre
            + w.surface * self.surface
            + w.joints * self.joints
            + w.novelty * self.novelty;
        let den = w.epsilon + w.force_margin + w.centre + w.surface + w.joints + w.novelty;
        num / den
    }

    /// The score before the force stage, with its term at its best (1):
    /// the order the expensive stages run in.
    pub fn prescore(&self, w: &Weights) -> f64 {
        ScoreTerms {
            force_margin: 1.0,
            ..*self
        }
        .score(w)
    }
}

/// The epsilon term.
pub fn epsilon_term(eps: f64) -> f64 {
    if eps > 0.0 {
        eps / (eps + 0.1)
    } else {
        0.0
    }
}

/// The centre term of contacts at `points`.
pub fn centre_term(a: &Analysis, points: &[Vector3<f64>]) -> f64 {
    let c = points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64;
    let sigma = 0.25 * a.max_radius.max(1e-6);
    let near = |d: f64| (-(d / sigma).powi(2)).exp();
    let com = 0.5 * near((c - a.center_of_mass).norm());
    let neck = a
        .necks
        .iter()
        .map(|n| near((c - n.centre).norm()))
        .fold(0.0, f64::max);
    if a.necks.is_empty() {
        2.0 * com
    } else {
        neck.max(com)
    }
}

/// The novelty term.
pub fn novelty_term(felt: &[FeltRegion], points: &[Vector3<f64>]) -> f64 {
    if felt.is_empty() || points.is_empty() {
        return 1.0;
    }
    let outside = points
        .iter()
        .filter(|p| felt.iter().all(|f| (*p - f.centre).norm() > f.radius))
        .count();
    outside as f64 / points.len() as f64
}

/// Whether two grasps differ enough to be both returned: their contacts
/// (finger by finger) move by `distance` on average, or their palms turn
/// by `angle`.
pub fn distinct(
    a: (&[Vector3<f64>], &UnitQuaternion<f64>),
    b: (&[Vector3<f64>], &UnitQuaternion<f64>),
    distance: f64,
    angle: f64,
) -> bool {
    let n = a.0.len().min(b.0.len()).max(1);
    let moved: f64 = a.0.iter().zip(b.0).map(|(p, q)| (p - q).norm()).sum::<f64>() / n as f64;
    moved >= distance || a.1.angle_to(b.1) >= angle
}
