//! Support maps of 6-D wrench sets: the farthest point in a direction.
//!
//! The exact methods of this module touch a wrench set only through its
//! support map, so the L1 set (the hull of all primitive wrenches) and the
//! Linf set (the Minkowski sum of the per-contact hulls of `{0} ∪ W_i`,
//! which has `(m + 1)^k` candidate vertices) cost the same to query.

use nalgebra::Vector6;

/// A 6-D vector.
pub type V6 = Vector6<f64>;

/// A compact convex set in `R^6` known through its support map.
pub trait Support {
    /// A point of the set maximising `d . x`, and that maximum.
    fn support(&self, d: &V6) -> (V6, f64);
    /// An upper bound of the norm of the set's points (for tolerances).
    fn radius(&self) -> f64;
    /// The points one support query scans (its cost, for the work limit).
    fn size(&self) -> usize;
}

/// The convex hull of a finite point set.
pub struct PointHull<'a> {
    /// The points.
    pub points: &'a [V6],
}

impl Support for PointHull<'_> {
    fn support(&self, d: &V6) -> (V6, f64) {
        if self.points.is_empty() {
            return (V6::zeros(), f64::NEG_INFINITY);
        }
        let mut best = 0;
        let mut best_h = f64::NEG_INFINITY;
        for (i, p) in self.points.iter().enumerate() {
            let h = d.dot(p);
            if h > best_h {
                best_h = h;
                best = i;
            }
        }
        (self.points[best], best_h)
    }

    fn radius(&self) -> f64 {
        self.points.iter().map(|p| p.norm()).fold(0.0, f64::max)
    }

    fn size(&self) -> usize {
        self.points.len()
    }
}

/// The Minkowski sum over contacts of `hull({0} ∪ W_i)`: the wrenches the
/// contacts exert when each normal force is at most 1 (the Linf ball).
pub struct MinkowskiOfHulls<'a> {
    /// The primitive wrenches of each contact.
    pub groups: &'a [Vec<V6>],
}

impl Support for MinkowskiOfHulls<'_> {
    fn support(&self, d: &V6) -> (V6, f64) {
        let mut point = V6::zeros();
        let mut h = 0.0;
        for group in self.groups {
            let mut best: Option<&V6> = None;
            let mut best_h = 0.0;
            for w in group {
                let hw = d.dot(w);
                if hw > best_h {
                    best_h = hw;
                    best = Some(w);
                }
            }
            if let Some(w) = best {
                point += w;
                h += best_h;
            }
        }
        (point, h)
    }

    fn radius(&self) -> f64 {
        self.groups
            .iter()
            .map(|g| g.iter().map(|p| p.norm()).fold(0.0, f64::max))
            .sum()
    }

    fn size(&self) -> usize {
        self.groups.iter().map(Vec::len).sum()
    }
}
