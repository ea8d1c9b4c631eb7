//! The exact distance from a segment (a capsule's core) to a triangle mesh,
//! with witness points: a best-first descent of the mesh's bounding-volume
//! tree (parry's), each triangle measured in closed form. parry's general
//! shape-against-mesh distance gives the same answer but its time varies
//! by three orders of magnitude with the pose; this one is steady.

use nalgebra::Vector3;
use parry3d_f64::partitioning::{BvhLeafCost, BvhNode, TraversalAction};

use crate::hand::collision::{nv, segment_segment_closest};
use crate::object::queries::MeshQuery;

/// The closest point of triangle `a b c` to `p` (Ericson, Real-Time
/// Collision Detection, 5.1.5).
pub fn closest_point_on_triangle(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> Vector3<f64> {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Where segment `p q` crosses triangle `a b c`, if it does.
fn segment_crosses_triangle(
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let n = (b - a).cross(&(c - a));
    let (sp, sq) = (n.dot(&(p - a)), n.dot(&(q - a)));
    if sp * sq > 0.0 || sp == sq {
        return None;
    }
    let x = p + (q - p) * (sp / (sp - sq));
    let inside = |u: &Vector3<f64>, v: &Vector3<f64>| n.dot(&(v - u).cross(&(x - u))) >= 0.0;
    (inside(a, b) && inside(b, c) && inside(c, a)).then_some(x)
}

/// Closest points of segment `p q` and triangle `a b c`: on the segment,
/// on the triangle.
pub fn segment_triangle_closest(
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    if let Some(x) = segment_crosses_triangle(p, q, a, b, c) {
        return (x, x);
    }
    // Otherwise the closest pair has an end of the segment over the
    // triangle, or a point of one of its edges.
    let mut best = (*p, closest_point_on_triangle(p, a, b, c));
    let mut consider = |s: Vector3<f64>, t: Vector3<f64>| {
        if (s - t).norm_squared() < (best.0 - best.1).norm_squared() {
            best = (s, t);
        }
    };
    consider(*q, closest_point_on_triangle(q, a, b, c));
    for (u, v) in [(a, b), (b, c), (c, a)] {
        let (s, t) = segment_segment_closest(p, q, u, v);
        consider(s, t);
    }
    best
}

struct Pair {
    distance: f64,
    on_segment: Vector3<f64>,
    on_mesh: Vector3<f64>,
}

impl BvhLeafCost for Pair {
    fn cost(&self) -> f64 {
        self.distance
    }
}

/// A lower bound on the distance from segment `p q` (its box `lo hi`) to a
/// node's box: the larger of the gap between the two boxes and the
/// distance from the node's centre less its half diagonal.
fn node_bound(
    node: &BvhNode,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    lo: &Vector3<f64>,
    hi: &Vector3<f64>,
) -> f64 {
    let (mn, mx) = (nv(node.mins()), nv(node.maxs()));
    let gap = (mn - hi).sup(&(lo - mx)).sup(&Vector3::zeros());
    let centre = (mn + mx) * 0.5;
    let half_diagonal = 0.5 * (mx - mn).norm();
    let around = crate::hand::workspace::segment_distance(&centre, p, q) - half_diagonal;
    gap.norm().max(around)
}

/// Whether segment `p q` comes closer than `d` to the mesh: some triangle
/// at a distance below `d`. The answer of [`segment_mesh_closest`]'s
/// distance `< d`, found by a descent that skips every node farther than
/// `d` and stops at the first triangle within it, so a segment far from
/// the surface costs a few boxes and one near it a few triangles.
pub fn segment_mesh_within(mesh: &MeshQuery, p: &Vector3<f64>, q: &Vector3<f64>, d: f64) -> bool {
    if d.is_nan() || d <= 0.0 {
        return false;
    }
    let (lo, hi) = (p.inf(q), p.sup(q));
    let tm = mesh.trimesh();
    let mut found = false;
    tm.bvh().traverse(|node| {
        if node_bound(node, p, q, &lo, &hi) >= d {
            return TraversalAction::Prune;
        }
        if let Some(leaf) = node.leaf_data() {
            let t = tm.triangle(leaf);
            let (s, m) = segment_triangle_closest(p, q, &nv(t.a), &nv(t.b), &nv(t.c));
            if (s - m).norm_squared() < d * d {
                found = true;
                return TraversalAction::EarlyExit;
            }
        }
        TraversalAction::Continue
    });
    found
}

/// The closest points of segment `p q` and the mesh, `(on segment, on
/// mesh)`; `None` for a mesh with no triangles.
pub fn segment_mesh_closest(
    mesh: &MeshQuery,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let lo = p.inf(q);
    let hi = p.sup(q);
    let tm = mesh.trimesh();
    let found = tm.bvh().find_best(
        f64::MAX,
        |node, _| node_bound(node, p, q, &lo, &hi),
        |leaf, _| {
            let t = tm.triangle(leaf);
            let (s, m) = segment_triangle_closest(p, q, &nv(t.a), &nv(t.b), &nv(t.c));
            Some(Pair {
                distance: (s - m).norm(),
                on_segment: s,
                on_mesh: m,
            })
        },
    );
    found.map(|(_, pair)| (pair.on_segment, pair.on_mesh))
}
