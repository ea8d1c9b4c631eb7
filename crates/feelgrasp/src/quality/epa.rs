//! Two ways to grow a [`Hull`]: nearest facet first, for the distance from
//! the origin to the boundary (the expanding polytope of GJK/EPA), and every
//! facet, largest possible gain first, for the volume. Both stop at the
//! limits of a [`Budget`] with the bounds they have proven.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use nalgebra::Matrix6;

use super::hull::Hull;
use super::limits::Budget;
use super::support::Support;
use crate::error::QualityError;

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
        budget.check(hull.facets.len(), work, || {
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

/// What the volume method knows of one facet `f` of the polytope, seen from
/// the interior point `c`: the cone over it from `c` holds the simplex
/// `conv(c, f)` (its `inner` volume), and the part of the set in that cone
/// lies in the simplex scaled about `c` until its base reaches the support
/// plane `n . x = h(n)` (its `outer` volume, `inner * s^6` with
/// `s = (h - n . c) / (d - n . c)`). The cones of all facets tile `R^6`.
struct Cone {
    inner: f64,
    outer: f64,
}

/// The 6-volume of the set's convex hull, growing `hull` until no facet has
/// a point of the set beyond it, the facet with the largest gap
/// `outer - inner` first.
///
/// Stopped by `budget`, it returns [`QualityError::Stopped`] with the sum of
/// the inner volumes (the polytope's: a lower bound) and of the outer ones
/// (an upper bound, at most the volume `pi^3 R^6 / 6` of the ball of the
/// set's radius `R`).
pub(crate) fn volume<S: Support>(
    set: &S,
    mut hull: Hull,
    budget: &Budget,
) -> Result<f64, QualityError> {
    let cost = set.size() as u64;
    let mut work = 0u64;
    let mut cones: Vec<Cone> = Vec::new();
    // Facets with a point beyond them, by gap (the bits of a non-negative
    // double order as the double does).
    let mut queue: BinaryHeap<(u64, u32)> = BinaryHeap::new();
    for f in 0..hull.facets.len() {
        visit(set, &hull, f, &mut cones, &mut queue);
        work += cost;
    }
    while let Some((_, f)) = queue.pop() {
        let f = f as usize;
        if !hull.facets[f].alive {
            continue;
        }
        budget.check(hull.facets.len(), work, || {
            let (lower, upper) = bounds(&hull, &cones);
            let ball = std::f64::consts::PI.powi(3) / 6.0 * set.radius().powi(6);
            (lower, upper.min(ball))
        })?;
        let (q, h) = set.support(&hull.facets[f].normal);
        work += cost;
        if h > hull.facets[f].offset + hull.tol {
            for g in hull.expand(f, q)? {
                visit(set, &hull, g, &mut cones, &mut queue);
                work += cost;
            }
        }
    }
    Ok(bounds(&hull, &cones).0)
}

/// Records facet `f`'s [`Cone`] (cones are indexed as the facets) and
/// queues it when a point of the set lies beyond it.
fn visit<S: Support>(
    set: &S,
    hull: &Hull,
    f: usize,
    cones: &mut Vec<Cone>,
    queue: &mut BinaryHeap<(u64, u32)>,
) {
    let facet = &hull.facets[f];
    let c = hull.interior();
    let m = Matrix6::from_fn(|r, k| hull.verts[facet.v[k] as usize][r] - c[r]);
    let inner = m.determinant().abs() / 720.0;
    let (_, h) = set.support(&facet.normal);
    let depth = facet.offset - facet.normal.dot(c); // > 0: c is interior
    let s = ((h - facet.normal.dot(c)) / depth).max(1.0);
    let outer = if s.is_finite() {
        inner * s.powi(6)
    } else {
        f64::INFINITY
    };
    cones.resize_with(hull.facets.len(), || Cone {
        inner: 0.0,
        outer: 0.0,
    });
    cones[f] = Cone { inner, outer };
    if h > facet.offset + hull.tol {
        let gap = outer - inner;
        let gap = if gap.is_nan() {
            f64::INFINITY
        } else {
            gap.max(0.0)
        };
        queue.push((gap.to_bits(), f as u32));
    }
}

/// The sums of the inner and outer volumes over the live facets.
fn bounds(hull: &Hull, cones: &[Cone]) -> (f64, f64) {
    let (mut lower, mut upper) = (0.0, 0.0);
    for (facet, cone) in hull.facets.iter().zip(cones) {
        if facet.alive {
            lower += cone.inner;
            upper += cone.outer;
        }
    }
    (lower, upper)
}
