//! The hand's span: the widest pair of contacts two of its fingers can
//! squeeze between facing pads, from a grid over each finger's joints.
//! The object stage compares it with the object's least width and the
//! pair stage with each pair's width (the seed's "grasped part no wider
//! than the hand's reach").

use nalgebra::{Isometry3, Point3, Vector3};

use super::palm_fit::Toucher;
use crate::hand::model::HandModel;

/// Joint values per free joint of a finger's chain in the grid.
const GRID: usize = 6;

/// Feet and pad normals of finger `f`'s touchers over the joint grid (palm frame).
fn samples(hand: &HandModel, touch: &[Toucher], f: usize) -> Vec<(Vector3<f64>, Vector3<f64>, f64)> {
    let limits = hand.limits();
    let mut out = Vec::new();
    let Some(last) = touch.first() else { return out };
    let dofs = hand.chain_dofs(last.link);
    let total = GRID.pow(dofs.len() as u32);
    let mut poses = vec![Isometry3::identity(); hand.links.len()];
    for code in 0..total {
        let mut q = hand.mid_joints();
        let mut c = code;
        for &k in &dofs {
            let (lo, hi) = limits[k];
            q[k] = lo + (hi - lo) * (c % GRID) as f64 / (GRID - 1) as f64;
            c /= GRID;
        }
        hand.link_poses_into(&q, &mut poses);
        for t in touch.iter().filter(|t| t.finger == f) {
            for s in [t.s_range.0, 0.5 * (t.s_range.0 + t.s_range.1), t.s_range.1] {
                let x = (poses[t.link] * Point3::from(t.a + (t.b - t.a) * s)).coords;
                let n = poses[t.link].rotation * t.normal;
                out.push((x, n, t.radius));
            }
        }
    }
    out
}

/// The widest gap (m) between the pads of two fingers that face each
/// other (each pad normal within 60 degrees of the line to the other),
/// surface to surface, over every pair of fingers.
pub fn hand_span(hand: &HandModel, touch: &[Vec<Toucher>]) -> f64 {
    let per: Vec<Vec<(Vector3<f64>, Vector3<f64>, f64)>> = (0..hand.fingers.len())
        .map(|f| samples(hand, &touch[f], f))
        .collect();
    let mut best = 0.0f64;
    for i in 0..per.len() {
        for j in i + 1..per.len() {
            for (xa, na, ra) in &per[i] {
                for (xb, nb, rb) in &per[j] {
                    let d = xb - xa;
                    let w = d.norm();
                    if w <= ra + rb {
                        continue;
                    }
                    let u = d / w;
                    if na.dot(&u) >= 0.5 && -nb.dot(&u) >= 0.5 {
                        best = best.max(w - ra - rb);
                    }
                }
            }
        }
    }
    best
}
