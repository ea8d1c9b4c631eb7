//! Candidate contact sites: the input to the planner. Following the paper,
//! the preferred sites are on planar patches and on the patches of least
//! curvature, and larger patches carry more sites.
//!
//! Every usable patch is sampled over its area, not at its vertices: a
//! square lattice of step `spacing` is laid in the patch's plane (the plane
//! of its mean normal through its centre), turned to the patch's border (the
//! 4-fold mean direction of its border edges, so a rectangle's lattice runs
//! along its sides) and centred on the patch, and each lattice point that
//! falls on one of the patch's triangles (scanline rasterisation of the
//! triangles projected into the plane) becomes a site on that triangle. The
//! count therefore depends on the patch's area and shape, not on how many
//! triangles it has: a 150 mm face at 10 mm spacing carries 14 x 14 sites.
//!
//! Sites keep a finger pad's radius ([`SiteOptions::pad_radius`], 7.5 mm:
//! a 15 mm pad) from the patch's border, measured in the plane, so the whole
//! pad rests on the patch. A patch too narrow for the pad anywhere keeps
//! the sites farthest from its border (its middle row).
//!
//! Within a patch the sites are ordered by farthest-point selection from the
//! site nearest the patch's centre (the greedy permutation of Gonzalez,
//! "Clustering to minimize the maximum intercluster distance", 1985), so
//! any prefix is spread over the whole patch (the first 256; the rest
//! follow by their distance from those). Every site lies on a face of
//! the surface and carries the **inward** unit normal (the direction a
//! finger pushes).

use std::collections::{HashMap, HashSet};

use nalgebra::{Vector2, Vector3};
use serde::Serialize;

use super::patches::{Patch, PatchKind};
use super::Mesh;

/// How many sites, and how densely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteOptions {
    /// Step of the lattice: the least distance between two sites on one
    /// patch (m).
    pub spacing: f64,
    /// Most sites in all.
    pub max_sites: usize,
    /// Finger pad radius (m): used in the score, and the least distance
    /// from a site to its patch's border where the patch is wide enough.
    pub pad_radius: f64,
}

impl Default for SiteOptions {
    fn default() -> Self {
        SiteOptions {
            spacing: 0.02,
            max_sites: 200,
            pad_radius: 0.0075,
        }
    }
}

/// A candidate contact: a surface point with the **inward** normal.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ContactSite {
    /// The point, on the surface (m).
    pub point: Vector3<f64>,
    /// **Inward** unit normal (into the material): the direction of the
    /// finger's push. The opposite of the outward face normal that
    /// [`super::queries::SurfaceSample`] and [`super::queries::RayHit`]
    /// carry (their `inward_normal()` is this one).
    pub normal: Vector3<f64>,
    /// The patch it lies on.
    pub patch: usize,
    /// The face it lies on.
    pub face: usize,
    /// Score in (0, 1]: planar 1 or curved 0.6, times `1/(1 + κ r_pad)`,
    /// times `min(1, area / (4 pad area))`.
    pub score: f64,
}

/// Fewest lattice points a patch may always have; above this and above
/// `16 max_sites` the lattice step grows with the patch (the list keeps
/// `max_sites` at most, still at least `spacing` apart).
const MIN_LATTICE_BUDGET: usize = 10_000;

/// Sites on the usable patches, best first: by score, then by their place
/// in their patch's farthest-point order (so equally good patches share the
/// list), then by patch. At most `max_sites`.
pub fn contact_sites(mesh: &Mesh, patches: &[Patch], opts: &SiteOptions) -> Vec<ContactSite> {
    let pad_area = (2.0 * opts.pad_radius).powi(2);
    let mut ranked: Vec<(usize, ContactSite)> = Vec::new();
    for p in patches.iter().filter(|p| p.usable) {
        let kind = if p.kind == PatchKind::Planar {
            1.0
        } else {
            0.6
        };
        let score =
            kind / (1.0 + p.curvature * opts.pad_radius) * (p.area / (4.0 * pad_area)).min(1.0);
        for (rank, (point, face)) in patch_sites(mesh, p, opts).into_iter().enumerate() {
            ranked.push((
                rank,
                ContactSite {
                    point,
                    normal: -mesh.face_normal(face),
                    patch: p.id,
                    face,
                    score,
                },
            ));
        }
    }
    ranked.sort_by(|a, b| {
        b.1.score
            .total_cmp(&a.1.score)
            .then(a.0.cmp(&b.0))
            .then(a.1.patch.cmp(&b.1.patch))
    });
    ranked.truncate(opts.max_sites);
    ranked.into_iter().map(|(_, s)| s).collect()
}

/// A lattice point on the patch: where it lies, and how far it is (in the
/// plane, at most the pad radius) from the patch's border.
struct Candidate {
    ij: (i64, i64),
    point: Vector3<f64>,
    face: usize,
    clearance: f64,
}

/// The lattice in the plane of a patch: origin `centre`, axes `u`, `v`,
/// point `(i, j)` at `(x0 + i step, y0 + j step)`.
struct Lattice {
    centre: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    step: f64,
    x0: f64,
    y0: f64,
}

impl Lattice {
    fn project(&self, p: &Vector3<f64>) -> Vector2<f64> {
        let d = p - self.centre;
        Vector2::new(d.dot(&self.u), d.dot(&self.v))
    }

    fn point(&self, i: i64, j: i64) -> Vector2<f64> {
        Vector2::new(
            self.x0 + i as f64 * self.step,
            self.y0 + j as f64 * self.step,
        )
    }

    /// Lattice indices `k` with `lo <= x0 + k step <= hi` (slightly widened).
    fn range(&self, lo: f64, hi: f64, origin: f64) -> std::ops::RangeInclusive<i64> {
        let eps = 1e-9;
        let a = ((lo - origin) / self.step - eps).ceil();
        let b = ((hi - origin) / self.step + eps).floor();
        (a as i64)..=(b as i64)
    }
}

/// The sites of one patch, in farthest-point order, at most `max_sites`.
fn patch_sites(mesh: &Mesh, p: &Patch, opts: &SiteOptions) -> Vec<(Vector3<f64>, usize)> {
    let fallback = vec![(p.centre, p.centre_face)];
    let Some(lattice) = lattice_for(mesh, p, opts) else {
        return fallback;
    };
    let mut cands = rasterise(mesh, p, &lattice);
    if cands.is_empty() {
        return fallback;
    }
    measure_clearance(mesh, p, &lattice, &mut cands, opts.pad_radius);
    // Where the pad fits, only where it fits; else the middle of the patch.
    let best = cands.iter().map(|c| c.clearance).fold(0.0, f64::max);
    let need = if best >= opts.pad_radius * (1.0 - 1e-9) {
        opts.pad_radius * (1.0 - 1e-9)
    } else {
        best - lattice.step / 2.0
    };
    cands.retain(|c| c.clearance >= need);
    farthest_point_order(&cands, &p.centre, opts.max_sites.max(1))
        .into_iter()
        .map(|k| (cands[k].point, cands[k].face))
        .collect()
}

/// The lattice of a patch, or `None` when the patch has no plane.
fn lattice_for(mesh: &Mesh, p: &Patch, opts: &SiteOptions) -> Option<Lattice> {
    let n = p.normal;
    if n.norm().is_nan() || n.norm() <= 0.5 || p.area.is_nan() || p.area <= 0.0 {
        return None;
    }
    let (u0, v0) = super::sections::plane_basis(&n);
    // Mean direction of the border modulo 90° (a square lattice is unchanged
    // by a quarter turn): the argument of sum |e| exp(4 i phi), over 4.
    let (mut c4, mut s4, mut total) = (0.0, 0.0, 0.0);
    for [a, b] in &p.border {
        let d = mesh.vertices[*b as usize] - mesh.vertices[*a as usize];
        let (x, y) = (d.dot(&u0), d.dot(&v0));
        let len = x.hypot(y);
        if len > 0.0 {
            let phi = y.atan2(x);
            c4 += len * (4.0 * phi).cos();
            s4 += len * (4.0 * phi).sin();
            total += len;
        }
    }
    let theta = if c4.hypot(s4) > 1e-6 * total {
        s4.atan2(c4) / 4.0
    } else {
        0.0
    };
    let u = u0 * theta.cos() + v0 * theta.sin();
    let v = n.cross(&u);
    // The step: the spacing, or coarser when the patch would hold more
    // lattice points than the list could ever show.
    let budget = (16 * opts.max_sites).max(MIN_LATTICE_BUDGET) as f64;
    let step = opts.spacing.max((p.area / budget).sqrt());
    let mut lattice = Lattice {
        centre: p.centre,
        u,
        v,
        step,
        x0: 0.0,
        y0: 0.0,
    };
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for &f in &p.faces {
        for c in mesh.corners(f) {
            let q = lattice.project(&c);
            lo = lo.inf(&q);
            hi = hi.sup(&q);
        }
    }
    // Centre the rows and columns in the room the pad leaves; one row in
    // the middle where there is no such room.
    let centred = |lo: f64, hi: f64| -> f64 {
        let room = hi - lo - 2.0 * opts.pad_radius;
        let gaps = if room > 0.0 {
            (room / step).floor()
        } else {
            0.0
        };
        0.5 * (lo + hi) - 0.5 * gaps * step
    };
    lattice.x0 = centred(lo.x, hi.x);
    lattice.y0 = centred(lo.y, hi.y);
    Some(lattice)
}

/// Every lattice point on one of the patch's triangles (projected into the
/// plane), lifted back onto that triangle; a point on two triangles is kept
/// once, on the first.
fn rasterise(mesh: &Mesh, p: &Patch, lattice: &Lattice) -> Vec<Candidate> {
    let mut seen: HashSet<(i64, i64)> = HashSet::new();
    let mut out = Vec::new();
    for &f in &p.faces {
        let c3 = mesh.corners(f);
        let c2 = c3.map(|c| lattice.project(&c));
        let twice = (c2[1] - c2[0]).perp(&(c2[2] - c2[0]));
        if twice.abs() <= 1e-12 * lattice.step * lattice.step {
            continue; // edge-on in the plane
        }
        let ylo = c2.iter().map(|q| q.y).fold(f64::INFINITY, f64::min);
        let yhi = c2.iter().map(|q| q.y).fold(f64::NEG_INFINITY, f64::max);
        for j in lattice.range(ylo, yhi, lattice.y0) {
            let y = lattice.y0 + j as f64 * lattice.step;
            // The triangle's span along this row.
            let (mut xlo, mut xhi) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..3 {
                let (a, b) = (c2[k], c2[(k + 1) % 3]);
                let (ya, yb) = (a.y.min(b.y), a.y.max(b.y));
                if y < ya - 1e-12 * lattice.step || y > yb + 1e-12 * lattice.step {
                    continue;
                }
                let x = if yb - ya > 0.0 {
                    a.x + (b.x - a.x) * ((y - a.y) / (b.y - a.y)).clamp(0.0, 1.0)
                } else {
                    xlo = xlo.min(a.x.min(b.x));
                    a.x.max(b.x)
                };
                xlo = xlo.min(x);
                xhi = xhi.max(x);
            }
            if xlo > xhi {
                continue;
            }
            for i in lattice.range(xlo, xhi, lattice.x0) {
                if !seen.insert((i, j)) {
                    continue;
                }
                let q = lattice.point(i, j);
                // Barycentric coordinates in the projected triangle.
                let l1 = (q - c2[0]).perp(&(c2[2] - c2[0])) / twice;
                let l2 = (c2[1] - c2[0]).perp(&(q - c2[0])) / twice;
                let (l1, l2) = (l1.clamp(0.0, 1.0), l2.clamp(0.0, 1.0));
                let s = (l1 + l2).max(1.0);
                let (l1, l2) = (l1 / s, l2 / s);
                let point = c3[0] + (c3[1] - c3[0]) * l1 + (c3[2] - c3[0]) * l2;
                out.push(Candidate {
                    ij: (i, j),
                    point,
                    face: f,
                    clearance: f64::INFINITY,
                });
            }
        }
    }
    out
}

/// Sets each candidate's clearance: its distance in the plane to the
/// nearest border edge of the patch, at most `reach`. Each edge visits only
/// the lattice points within `reach` of it.
fn measure_clearance(
    mesh: &Mesh,
    p: &Patch,
    lattice: &Lattice,
    cands: &mut [Candidate],
    reach: f64,
) {
    let reach = reach.max(0.0);
    let index: HashMap<(i64, i64), usize> =
        cands.iter().enumerate().map(|(k, c)| (c.ij, k)).collect();
    for c in cands.iter_mut() {
        c.clearance = reach;
    }
    for [a, b] in &p.border {
        let a = lattice.project(&mesh.vertices[*a as usize]);
        let b = lattice.project(&mesh.vertices[*b as usize]);
        let (lo, hi) = (a.inf(&b), a.sup(&b));
        for j in lattice.range(lo.y - reach, hi.y + reach, lattice.y0) {
            for i in lattice.range(lo.x - reach, hi.x + reach, lattice.x0) {
                let Some(&k) = index.get(&(i, j)) else {
                    continue;
                };
                let d = segment_distance(&lattice.point(i, j), &a, &b);
                let c = &mut cands[k];
                c.clearance = c.clearance.min(d);
            }
        }
    }
}

/// Distance from `q` to the segment `ab`.
fn segment_distance(q: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((q - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q - (a + ab * t)).norm()
}

/// How many sites of a patch are put in farthest-point order; the rest
/// follow by their distance from those, farthest first (a full order would
/// cost the square of the lattice's size).
const FARTHEST_POINT_PREFIX: usize = 256;

/// Indices of `cands` in farthest-point order from the one nearest `start`
/// (the first [`FARTHEST_POINT_PREFIX`]; then the rest by their distance
/// from those), at most `limit`; ties go to the lower index.
fn farthest_point_order(cands: &[Candidate], start: &Vector3<f64>, limit: usize) -> Vec<usize> {
    let mut order = Vec::new();
    if cands.is_empty() {
        return order;
    }
    let limit = limit.min(cands.len());
    let mut dmin: Vec<f64> = cands.iter().map(|c| (c.point - start).norm()).collect();
    let mut next = argmin(&dmin);
    while order.len() < limit.min(FARTHEST_POINT_PREFIX) {
        order.push(next);
        let p = cands[next].point;
        for (d, c) in dmin.iter_mut().zip(cands) {
            *d = d.min((c.point - p).norm());
        }
        dmin[next] = f64::NEG_INFINITY;
        next = argmax(&dmin);
    }
    if order.len() < limit {
        let mut rest: Vec<usize> = (0..cands.len()).filter(|&k| dmin[k] >= 0.0).collect();
        rest.sort_by(|&a, &b| dmin[b].total_cmp(&dmin[a]).then(a.cmp(&b)));
        order.extend(rest.into_iter().take(limit - order.len()));
    }
    order
}

fn argmin(x: &[f64]) -> usize {
    let mut best = 0;
    for (k, v) in x.iter().enumerate() {
        if *v < x[best] {
            best = k;
        }
    }
    best
}

fn argmax(x: &[f64]) -> usize {
    let mut best = 0;
    for (k, v) in x.iter().enumerate() {
        if *v > x[best] {
            best = k;
        }
    }
    best
}
