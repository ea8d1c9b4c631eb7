//! Two ways to grow a [`Hull`]: nearest facet first, for the distance from
//! the origin to the boundary (the expanding polytope of GJK/EPA), and every
//! facet, the deepest point first, for the volume. Both stop at the
//! limits of a [`Budget`] with the bounds they have proven.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use nalgebra::Matrix6;

use super::hull::Hull;
use super::limits::Budget;
use super::support::Support;
use crate::restraint::error::QualityError;

/// The signed distance from the origin to the boundary of the set, expanding
/// `hull` nearest facet first: positive when the origin is interior, `<= 0`
/// when it is not (then only its sign is meaningful).
///
/// Stopped by `budget`, it returns [`QualityError::Stopped`] with bounds of
/// the distance (clamped at 0): the polytope lies inside the set, so its
/// nearest facet is a lower bound, and every support value `h(n)` of a unit
/// normal `n` bounds it from above.
pub(crate) fn distance_to_boundary<S: Support>(
    set: &S,
    mut hull: Hull,
    budget: &Budget,
) -> Result<f64, QualityError> {
    let mut live = std::mem::take(&mut hull.work.live);
    live.clear();
    live.extend(0..hull.facets.len() as u32);
    let mut frontier = Frontier {
        live,
        heap: BinaryHeap::new(),
    };
    let result = nearest_first(set, &mut hull, &mut frontier, budget);
    hull.work.live = frontier.live;
    result
}

/// Most live facets kept in a list and scanned; beyond, a heap.
const SCAN_FACETS: usize = 512;

/// A facet's offset and index, ordered by offset, then index.
#[derive(Clone, Copy, PartialEq)]
struct Key(f64, u32);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// The facets that may still be nearest. Small polytopes (tens of facets,
/// a few expansions, most facets dying before they are looked at) keep a
/// list and scan it; past [`SCAN_FACETS`] live facets (many contacts, the
/// Linf sum) a heap takes over, so that each step does not scan them all.
/// Both give the facet of least offset, ties to the lower index.
struct Frontier {
    live: Vec<u32>,
    heap: BinaryHeap<Reverse<Key>>,
}

impl Frontier {
    fn add(&mut self, hull: &Hull, ids: std::ops::Range<usize>) {
        if self.heap.is_empty() {
            self.live.extend(ids.map(|id| id as u32));
            if self.live.len() > SCAN_FACETS {
                for f in self.live.drain(..) {
                    let facet = &hull.facets[f as usize];
                    if facet.alive {
                        self.heap.push(Reverse(Key(facet.offset, f)));
                    }
                }
            }
        } else {
            for id in ids {
                self.heap
                    .push(Reverse(Key(hull.facets[id].offset, id as u32)));
            }
        }
    }

    /// Facet `f`'s plane was recomputed.
    fn moved(&mut self, hull: &Hull, f: usize) {
        if !self.heap.is_empty() {
            self.heap
                .push(Reverse(Key(hull.facets[f].offset, f as u32)));
        }
    }

    /// The live facet nearest the origin (smallest offset), dropping dead
    /// ones (and, in the heap, entries of an older plane) on the way.
    fn nearest(&mut self, hull: &Hull) -> Option<usize> {
        while let Some(Reverse(Key(offset, f))) = self.heap.peek().copied() {
            let facet = &hull.facets[f as usize];
            if facet.alive && facet.offset.to_bits() == offset.to_bits() {
                return Some(f as usize);
            }
            self.heap.pop();
        }
        let live = &mut self.live;
        let (mut best, mut best_offset) = (None, f64::INFINITY);
        let mut i = 0;
        while i < live.len() {
            let f = live[i] as usize;
            let facet = &hull.facets[f];
            if !facet.alive {
                live.swap_remove(i);
                continue;
            }
            // Ties go to the lower index, whatever the order of `live`.
            if facet.offset < best_offset || (facet.offset == best_offset && Some(f) < best) {
                best_offset = facet.offset;
                best = Some(f);
            }
            i += 1;
        }
        best
    }
}

fn nearest_first<S: Support>(
    set: &S,
    hull: &mut Hull,
    frontier: &mut Frontier,
    budget: &Budget,
) -> Result<f64, QualityError> {
    let cost = set.size() as u64;
    let mut work = 0u64;
    // The smallest support value met: an upper bound of the distance (the
    // set's radius before any).
    let mut upper = set.radius();
    while let Some(f) = frontier.nearest(hull) {
        let offset = hull.facets[f].offset;
        budget.check(hull.facets.len(), hull.verts.len(), work, || {
            (offset.max(0.0), upper.max(0.0))
        })?;
        let (q, h) = set.support(&hull.facets[f].normal);
        work += cost;
        upper = upper.min(h);
        if h <= offset + hull.tol {
            // Planes of later facets come from their neighbours'; confirm the
            // answer with the plane recomputed from the vertices.
            let before = (hull.facets[f].normal, offset);
            hull.refresh_plane(f)?;
            let (n, d) = (hull.facets[f].normal, hull.facets[f].offset);
            let (q, h) = set.support(&n);
            work += cost;
            upper = upper.min(h);
            if h <= d + hull.tol && (n - before.0).norm() < 1e-9 && (d - before.1).abs() < hull.tol
            {
                return Ok(d);
            }
            if h > d + hull.tol {
                let new = hull.expand(f, q)?;
                frontier.add(hull, new);
            } else {
                frontier.moved(hull, f);
            }
            continue;
        }
        let new = hull.expand(f, q)?;
        frontier.add(hull, new);
    }
    Err(QualityError::Degenerate {
        what: "the hull lost all its facets",
    })
}

/// The 6-volume of the set's convex hull, growing `hull` until no facet has
/// a point of the set beyond it, the facet whose farthest point lies
/// farthest beyond it (relative to its distance from the interior point)
/// first.
///
/// Stopped by `budget`, it returns [`QualityError::Stopped`] with the
/// bounds of [`cone_bounds`].
pub(crate) fn volume<S: Support>(
    set: &S,
    mut hull: Hull,
    budget: &Budget,
) -> Result<f64, QualityError> {
    let cost = set.size() as u64;
    let mut work = 0u64;
    // The support value of each facet's normal, indexed as the facets.
    let mut support: Vec<f64> = Vec::new();
    // Facets with a point beyond them, by relative depth (the bits of a
    // non-negative double order as the double does).
    let mut queue: BinaryHeap<(u64, u32)> = BinaryHeap::new();
    for f in 0..hull.facets.len() {
        visit(set, &hull, f, &mut support, &mut queue);
        work += cost;
    }
    while let Some((_, f)) = queue.pop() {
        let f = f as usize;
        if !hull.facets[f].alive {
            continue;
        }
        budget.check(hull.facets.len(), hull.verts.len(), work, || {
            let (lower, upper) = cone_bounds(&hull, &support);
            let ball = std::f64::consts::PI.powi(3) / 6.0 * set.radius().powi(6);
            (lower, upper.min(ball))
        })?;
        let (q, h) = set.support(&hull.facets[f].normal);
        work += cost;
        if h > hull.facets[f].offset + hull.tol {
            for g in hull.expand(f, q)? {
                visit(set, &hull, g, &mut support, &mut queue);
                work += cost;
            }
        }
    }
    Ok(cone_bounds(&hull, &support).0)
}

/// Records the support value of facet `f`'s normal and queues the facet
/// when a point of the set lies beyond it.
fn visit<S: Support>(
    set: &S,
    hull: &Hull,
    f: usize,
    support: &mut Vec<f64>,
    queue: &mut BinaryHeap<(u64, u32)>,
) {
    let facet = &hull.facets[f];
    let (_, h) = set.support(&facet.normal);
    support.resize(hull.facets.len(), 0.0);
    support[f] = h;
    if h > facet.offset + hull.tol {
        let depth = facet.offset - facet.normal.dot(hull.interior()); // > 0
        let key = (h - facet.offset) / depth;
        let key = if key.is_nan() {
            f64::INFINITY
        } else {
            key.max(0.0)
        };
        queue.push((key.to_bits(), f as u32));
    }
}

/// Bounds of the set's volume from the live facets of the polytope and
/// their support values `h`. From the interior point `c` the cones over the
/// facets tile `R^6`. In the cone of facet `f` (plane `n . x = d`) the
/// polytope is the simplex `conv(c, f)` (its `inner` volume), and the set
/// lies in that simplex scaled about `c` until its base reaches the support
/// plane `n . x = h`: `inner * s^6`, `s = (h - n . c) / (d - n . c)`. The
/// sums are the lower bound (the polytope's volume, exact when no point
/// lies beyond any facet) and the upper bound.
fn cone_bounds(hull: &Hull, support: &[f64]) -> (f64, f64) {
    let c = hull.interior();
    let (mut lower, mut upper) = (0.0, 0.0);
    for (facet, &h) in hull.facets.iter().zip(support) {
        if !facet.alive {
            continue;
        }
        let m = Matrix6::from_fn(|r, k| hull.verts[facet.v[k] as usize][r] - c[r]);
        let inner = m.determinant().abs() / 720.0;
        let height = facet.offset - facet.normal.dot(c);
        let s = ((h - facet.normal.dot(c)) / height).max(1.0);
        lower += inner;
        upper += if s.is_finite() {
            inner * s.powi(6)
        } else {
            f64::INFINITY
        };
    }
    (lower, upper)
}
