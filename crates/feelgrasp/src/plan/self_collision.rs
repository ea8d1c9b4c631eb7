//! Pairs of links a hand model puts in contact by construction — a joint
//! housing that overlaps the palm, say — found the way MoveIt's setup
//! assistant builds its allowed-collision matrix (Sucan and Chitta,
//! *MoveIt!*, 2013): sample configurations and let the pairs that
//! interpenetrate at the mid configuration and in most samples touch. The
//! PAMH has none; the Barrett-like hand's proximal links meet its palm at
//! any flexion.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hand::clearance::{HandClearance, Scene, PLANNER_TOLERANCE};
use crate::hand::model::HandModel;
use crate::hand::Result;
use nalgebra::Isometry3;

/// Samples drawn.
const SAMPLES: usize = 64;
/// Share of the samples a pair must collide in.
const SHARE: f64 = 0.5;

/// The pairs of links (names) that collide at the mid configuration and in
/// at least half of `SAMPLES` uniform samples of the joints (seed `seed`).
pub fn built_in_contacts(hand: &HandModel, seed: u64) -> Result<Vec<(String, String)>> {
    let clear = HandClearance::new(hand)?;
    let scene = Scene {
        palm_pose: Isometry3::identity(),
        object: None,
        resting_pose: None,
    };
    let colliding = |q: &[f64]| -> Result<Vec<(String, String)>> {
        let r = clear.check(q, &scene, PLANNER_TOLERANCE)?;
        Ok(r.hand
            .iter()
            .filter(|p| p.signed_distance() < -PLANNER_TOLERANCE)
            .map(|p| (p.link.to_string(), p.other.to_string()))
            .collect())
    };
    let at_mid = colliding(&hand.mid_joints())?;
    if at_mid.is_empty() {
        return Ok(Vec::new());
    }
    let mut counts = vec![0usize; at_mid.len()];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let limits = hand.limits();
    for _ in 0..SAMPLES {
        let q: Vec<f64> = limits
            .iter()
            .map(|(lo, hi)| rng.gen_range(*lo..=*hi))
            .collect();
        let now = colliding(&q)?;
        for (k, pair) in at_mid.iter().enumerate() {
            if now.contains(pair) {
                counts[k] += 1;
            }
        }
    }
    Ok(at_mid
        .into_iter()
        .zip(counts)
        .filter(|(_, c)| *c as f64 >= SHARE * SAMPLES as f64)
        .map(|(p, _)| p)
        .collect())
}
