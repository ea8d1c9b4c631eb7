//! Two ways to grow a [`Hull`]: nearest facet first, for the distance from
//! the origin to the boundary (the expanding polytope of GJK/EPA), and every
//! facet, for the whole hull.

use super::hull::Hull;
use super::support::Support;
use crate::error::QualityError;

/// The signed distance from the origin to the boundary of the set, expanding
/// `hull` nearest facet first: positive when the origin is interior, `<= 0`
/// when it is not (then only its sign is meaningful).
pub(crate) fn distance_to_boundary<S: Support>(
    set: &S,
    mut hull: Hull,
) -> Result<f64, QualityError> {
    let mut live = std::mem::take(&mut hull.work.live);
    live.clear();
    live.extend(0..hull.facets.len() as u32);
    let result = nearest_first(set, &mut hull, &mut live);
    hull.work.live = live;
    result
}

/// The live facet nearest the origin (smallest offset), dropping dead ones
/// from `live` on the way. A scan, not a heap: the polytopes here have tens
/// of facets and are expanded a few times, and most facets a heap would
/// hold die before they are popped.
fn nearest_live(hull: &Hull, live: &mut Vec<u32>) -> Option<usize> {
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

fn nearest_first<S: Support>(
    set: &S,
    hull: &mut Hull,
    live: &mut Vec<u32>,
) -> Result<f64, QualityError> {
    while let Some(f) = nearest_live(hull, live) {
        let offset = hull.facets[f].offset;
        let (q, h) = set.support(&hull.facets[f].normal);
        if h <= offset + hull.tol {
            // Planes of later facets come from their neighbours'; confirm the
            // answer with the plane recomputed from the vertices.
            let before = (hull.facets[f].normal, offset);
            hull.refresh_plane(f)?;
            let (n, d) = (hull.facets[f].normal, hull.facets[f].offset);
            let (q, h) = set.support(&n);
            if h <= d + hull.tol && (n - before.0).norm() < 1e-9 && (d - before.1).abs() < hull.tol
            {
                return Ok(d);
            }
            if h > d + hull.tol {
                live.extend(hull.expand(f, q)?.map(|id| id as u32));
            }
            continue;
        }
        live.extend(hull.expand(f, q)?.map(|id| id as u32));
    }
    Err(QualityError::Degenerate {
        what: "the hull lost all its facets",
    })
}

/// The whole hull of the set, grown from `hull` until no facet has a point
/// of the set beyond it.
pub(crate) fn full_hull<S: Support>(set: &S, mut hull: Hull) -> Result<Hull, QualityError> {
    let mut todo: Vec<usize> = (0..hull.facets.len()).collect();
    while let Some(f) = todo.pop() {
        if !hull.facets[f].alive {
            continue;
        }
        let (q, h) = set.support(&hull.facets[f].normal);
        if h > hull.facets[f].offset + hull.tol {
            todo.extend(hull.expand(f, q)?);
        }
    }
    Ok(hull)
}
