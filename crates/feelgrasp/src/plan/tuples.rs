//! Contact tuples, formed with pruning rather than blind enumeration: the
//! opposed pair first — two contacts nearly antipodal (the line between
//! them inside both friction cones, Nguyen's condition for two fingers,
//! IJRR 7(3), 1988) and no farther apart than the hand's span — then the
//! third contact, which pushes across that line toward it. For the PAMH the
//! pair is what the two opposed fingers take in their common plane and the
//! third is the thumb's; any other hand takes the same tuples.

use nalgebra::Vector3;

use super::candidates::Candidate;

/// A pair and a third contact, by index into the candidate list: `[a, b, c]`
/// with `(a, b)` the opposed pair.
pub type Tuple = [usize; 3];

/// What limits the tuples.
#[derive(Debug, Clone, Copy)]
pub struct TupleLimits {
    /// Half-angle of the antipodal test (rad).
    pub pair_angle: f64,
    /// Narrowest pair (m).
    pub min_width: f64,
    /// Widest pair (m): the hand's span.
    pub max_width: f64,
    /// Farthest the third contact may lie from the pair's line (m).
    pub third_reach: f64,
    /// Least distance of the third contact from either contact of the pair (m).
    pub third_spacing: f64,
    /// Most pairs kept.
    pub max_pairs: usize,
    /// Most third contacts per pair.
    pub thirds_per_pair: usize,
    /// Largest `|n . u|` of the third contact's normal `n` with the pair's
    /// line `u`: 0.7 for the PAMH, whose thumb pushes across the line; 1
    /// for hands whose third finger may stand beside one of the pair.
    pub max_across: f64,
}

/// The half-angle of the antipodal test for friction `mu`: the friction
/// cone's `atan(mu)`, at least 5 degrees (a tolerance for frictionless
/// contacts) and at most 40.
pub fn pair_angle(mu: f64) -> f64 {
    mu.atan().clamp(5f64.to_radians(), 40f64.to_radians())
}

/// The antipodal angle of a pair: the larger of the angles between each
/// inward normal and the line toward the other contact; `None` when the
/// points coincide.
pub fn antipodal_angle(a: &Candidate, b: &Candidate) -> Option<f64> {
    let d = b.point - a.point;
    let w = d.norm();
    if w < 1e-9 {
        return None;
    }
    let u = d / w;
    let ta = a.normal.dot(&u).clamp(-1.0, 1.0).acos();
    let tb = (-b.normal.dot(&u)).clamp(-1.0, 1.0).acos();
    Some(ta.max(tb))
}

/// Why a pair or a third contact was not formed, with counts.
#[derive(Debug, Default, Clone)]
pub struct TupleCounts {
    /// Pairs examined.
    pub pairs_examined: usize,
    /// Pairs whose line leaves a friction cone.
    pub not_antipodal: usize,
    /// Pairs wider than the span or narrower than the least width.
    pub bad_width: usize,
    /// Antipodal pairs beyond `max_pairs`.
    pub pairs_over_budget: usize,
    /// Pairs kept.
    pub pairs: usize,
    /// Pairs with no third contact.
    pub pairs_without_third: usize,
}

/// The tuples, best first, and the counts of what was pruned.
pub fn tuples(c: &[Candidate], lim: &TupleLimits) -> (Vec<Tuple>, TupleCounts) {
    let mut counts = TupleCounts::default();
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for a in 0..c.len() {
        for b in a + 1..c.len() {
            counts.pairs_examined += 1;
            let w = (c[b].point - c[a].point).norm();
            if w < lim.min_width || w > lim.max_width {
                counts.bad_width += 1;
                continue;
            }
            match antipodal_angle(&c[a], &c[b]) {
                Some(t) if t <= lim.pair_angle => {
                    let score = c[a].surface * c[b].surface * (1.0 - 0.5 * t / lim.pair_angle);
                    pairs.push((score, a, b));
                }
                _ => counts.not_antipodal += 1,
            }
        }
    }
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    // Keep pairs apart: a pair within 5 mm of a kept one at both ends is
    // a near copy.
    let mut kept: Vec<(usize, usize)> = Vec::new();
    for &(_, a, b) in &pairs {
        if kept.len() >= lim.max_pairs {
            counts.pairs_over_budget += 1;
            continue;
        }
        let copy = kept.iter().any(|&(ka, kb)| {
            let near = |i: usize, j: usize| (c[i].point - c[j].point).norm() < 0.005;
            (near(a, ka) && near(b, kb)) || (near(a, kb) && near(b, ka))
        });
        if copy {
            counts.pairs_over_budget += 1;
            continue;
        }
        kept.push((a, b));
    }
    counts.pairs = kept.len();
    let mut out = Vec::new();
    for &(a, b) in &kept {
        let thirds = thirds_for(c, a, b, lim);
        if thirds.is_empty() {
            counts.pairs_without_third += 1;
        }
        out.extend(thirds.into_iter().map(|k| [a, b, k]));
    }
    (out, counts)
}

/// The best third contacts for the pair `(a, b)`: within reach of the
/// pair's line, apart from both, pushing toward it (and across it, `|n .
/// u| <= max_across`); scored by surface, by how square
/// the push is to the line and by how near its line of action passes the
/// midpoint.
fn thirds_for(c: &[Candidate], a: usize, b: usize, lim: &TupleLimits) -> Vec<usize> {
    let mid = 0.5 * (c[a].point + c[b].point);
    let u = (c[b].point - c[a].point).normalize();
    let w = (c[b].point - c[a].point).norm().max(1e-3);
    let mut scored: Vec<(f64, usize)> = Vec::new();
    for (k, t) in c.iter().enumerate() {
        if k == a || k == b {
            continue;
        }
        let to_mid: Vector3<f64> = mid - t.point;
        // Distance from the pair's line.
        let dist = (to_mid - u * u.dot(&to_mid)).norm();
        if dist > lim.third_reach
            || (t.point - c[a].point).norm() < lim.third_spacing
            || (t.point - c[b].point).norm() < lim.third_spacing
        {
            continue;
        }
        let across = t.normal.dot(&u).abs();
        if across > lim.max_across || t.normal.dot(&to_mid) <= 0.0 {
            continue;
        }
        // Distance of the line of action from the midpoint.
        let miss = (to_mid - t.normal * t.normal.dot(&to_mid)).norm();
        // The PAMH's thumb pushes across the pair; a hand whose third
        // finger may stand beside one of the pair prefers it there.
        let square = if lim.max_across < 1.0 {
            1.0 - across / (lim.max_across + 0.5)
        } else {
            0.5 + 0.5 * across
        };
        let score = t.surface * square / (1.0 + miss / w) / (1.0 + dist / lim.third_reach);
        scored.push((score, k));
    }
    scored.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
    scored.truncate(lim.thirds_per_pair);
    scored.into_iter().map(|s| s.1).collect()
}
