//! Whether two posed links penetrate each other beyond a tolerance: the
//! verdict the planner needs, found without measuring the distance when a
//! capsule's shrunk core settles it (see [`crate::hand::clearance`]).

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::Pose;

use crate::hand::collision::{guarded, pv, shape_separation, to_pose, LinkShape};
use crate::hand::error::Result;

/// Whether any shape of one link penetrates any shape of another by more
/// than `tol` (the verdict of [`link_separation`] against `-tol`): capsule
/// and ball pairs by their cores' distance; a capsule or ball of radius
/// `r > tol` against another shape by parry's intersection test with the
/// core's capsule of radius `r - tol` (the penetration depth exceeds `tol`
/// exactly when that capsule meets the solid); other pairs measured.
pub(crate) fn links_penetrate(
    wa: &Isometry3<f64>,
    a: &[LinkShape],
    wb: &Isometry3<f64>,
    b: &[LinkShape],
    tol: f64,
) -> Result<bool> {
    let shrunk = |w: &Isometry3<f64>, s: &LinkShape| {
        s.core.filter(|c| c.2 > tol).map(|(c0, c1, r)| {
            let p = |x: &Vector3<f64>| pv(&(w * Point3::from(*x)).coords);
            parry3d_f64::shape::Capsule::new(p(&c0), p(&c1), r - tol)
        })
    };
    for x in a {
        for y in b {
            let hit = match (
                x.core.is_some(),
                y.core.is_some(),
                shrunk(wa, x),
                shrunk(wb, y),
            ) {
                (true, true, _, _) => shape_separation(wa, x, wb, y)?.signed_distance < -tol,
                (true, false, Some(cap), _) => {
                    reaches_box(wa, x, wb, y, tol)
                        && intersects(&cap, &to_pose(&(wb * y.local)), y)?
                }
                (false, true, _, Some(cap)) => {
                    reaches_box(wb, y, wa, x, tol)
                        && intersects(&cap, &to_pose(&(wa * x.local)), x)?
                }
                _ => shape_separation(wa, x, wb, y)?.signed_distance < -tol,
            };
            if hit {
                return Ok(true);
            }
        }
    }
    Ok(false)
}

/// Whether the core of capsule `c` (at `wc`), grown by its radius less
/// `tol`, may reach shape `s` (at `ws`): not when both core ends lie
/// beyond one face of the shape's bounding box by more than that radius
/// (a separating axis). A cheap necessary condition for the shrunk
/// capsule to meet `s`, which spares parry's intersection test (a
/// support-point search over a hull's vertices) for the digits above the
/// palm plate.
fn reaches_box(
    wc: &Isometry3<f64>,
    c: &LinkShape,
    ws: &Isometry3<f64>,
    s: &LinkShape,
    tol: f64,
) -> bool {
    let Some((a, b, r)) = c.core else {
        return true;
    };
    let to_shape = (ws * s.local).inverse() * wc;
    let (pa, pb) = (to_shape * Point3::from(a), to_shape * Point3::from(b));
    let grow = r - tol;
    let (lo, hi) = &s.aabb;
    (0..3).all(|k| pa[k].min(pb[k]) <= hi[k] + grow && pa[k].max(pb[k]) >= lo[k] - grow)
}

/// Whether the capsule `cap` (world frame) meets shape `s` at `pose`.
fn intersects(cap: &parry3d_f64::shape::Capsule, pose: &Pose, s: &LinkShape) -> Result<bool> {
    guarded("link-link intersection", || {
        parry3d_f64::query::intersection_test(&Pose::IDENTITY, cap, pose, s.shape.0.as_ref())
            .ok()
            .map(|i| i.intersecting)
    })
}
