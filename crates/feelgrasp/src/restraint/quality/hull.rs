//! An incremental convex hull in `R^6` that grows only where asked.
//!
//! The hull is a simplicial polytope `P` (facets of six vertices, each with
//! its six neighbours) whose vertices are points of the wrench set `W`, so
//! `P ⊂ hull(W)`. `Hull::expand` adds a point beyond some facet by the
//! beneath-beyond step: delete the facets that see it, join the horizon
//! ridges to it. Facet planes are oriented away from an interior point of
//! the first simplex, which stays interior to every later `P`.
//!
//! Two strategies use it:
//! - **nearest facet first** (`epa::distance_to_boundary`, the expanding
//!   polytope of GJK/EPA): repeatedly take the facet whose plane is nearest
//!   the origin and ask the support map for a point beyond it; when there is
//!   none, that plane supports `W`, and its distance is the distance from the
//!   origin to the boundary of `hull(W)` (exact up to the tolerance);
//! - **every facet** (`epa::full_hull`): refine until no facet has a point
//!   beyond it, for the volume.

use super::simplex::{hyperplane_through, Simplex};
use super::support::V6;
use crate::restraint::error::QualityError;

/// Relative tolerance (times the set's radius) for "beyond a facet".
pub(crate) const BEYOND_TOL: f64 = 1e-11;
/// Most points the hull will hold (below 2^16: ridge keys pack four
/// vertex indices into 64 bits).
pub(crate) const MAX_VERTICES: usize = 20_000;

#[derive(Clone, Debug)]
pub(crate) struct Facet {
    pub v: [u32; 6],
    pub normal: V6,
    pub offset: f64,
    nb: [u32; 6],
    pub alive: bool,
}

/// A simplicial polytope in `R^6`.
pub(crate) struct Hull {
    pub verts: Vec<V6>,
    pub facets: Vec<Facet>,
    interior: V6,
    pub(crate) tol: f64,
    stamp: u32,
    pub(crate) work: Workspace,
}

/// Scratch buffers of a hull. Small hulls are built by the million, so the
/// buffers are kept per thread and reused instead of allocated each time.
#[derive(Default)]
pub(crate) struct Workspace {
    verts: Vec<V6>,
    facets: Vec<Facet>,
    mark: Vec<u32>,
    heights: Vec<f64>,
    visible: Vec<usize>,
    links: Vec<(u64, u32, u8)>,
    table: Vec<(u64, u32, u8)>,
    pub(crate) live: Vec<u32>,
}

thread_local! {
    static WORKSPACE: std::cell::Cell<Option<Workspace>> = const { std::cell::Cell::new(None) };
}

/// Buffers longer than this are freed, not kept for the next hull.
const KEEP_FACETS: usize = 1 << 16;

impl Drop for Hull {
    fn drop(&mut self) {
        if self.facets.capacity() > KEEP_FACETS {
            return;
        }
        let mut work = std::mem::take(&mut self.work);
        work.verts = std::mem::take(&mut self.verts);
        work.facets = std::mem::take(&mut self.facets);
        WORKSPACE.with(|w| w.set(Some(work)));
    }
}

/// The hyperplane `n . x = d` (unit `n`) through six points, oriented so that
/// `interior` lies on its negative side; `None` if they are (nearly) affinely
/// dependent.
fn plane(p: [&V6; 6], interior: &V6, scale: f64) -> Option<(V6, f64)> {
    let (mut n, mut d) = hyperplane_through(p, scale)?;
    let eps = 1e-13 * scale;
    let side = n.dot(interior) - d;
    if side.is_nan() || side.abs() <= eps {
        return None;
    }
    if side > 0.0 {
        n = -n;
        d = -d;
    }
    Some((n, d))
}

impl Hull {
    /// The polytope of one simplex.
    pub fn simplex(simplex: &Simplex, radius: f64) -> Hull {
        let points = &simplex.points;
        let interior = points.iter().sum::<V6>() / 7.0;
        let tol = BEYOND_TOL * radius.max(1e-300);
        let mut work = WORKSPACE.with(|w| w.take()).unwrap_or_default();
        let mut verts = std::mem::take(&mut work.verts);
        let mut facets = std::mem::take(&mut work.facets);
        verts.clear();
        facets.clear();
        work.mark.clear();
        verts.extend_from_slice(points);
        let mut hull = Hull {
            verts,
            facets,
            interior,
            tol,
            stamp: 0,
            work,
        };
        for (k, &(normal, offset)) in simplex.planes.iter().enumerate() {
            let mut vs = [0u32; 6];
            let mut n = 0;
            for i in 0..7u32 {
                if i as usize != k {
                    vs[n] = i;
                    n += 1;
                }
            }
            // Across the ridge without vertex j lies the facet without j.
            hull.facets.push(Facet {
                v: vs,
                normal,
                offset,
                nb: vs,
                alive: true,
            });
        }
        hull
    }

    fn plane_of(&self, v: &[u32; 6]) -> Result<(V6, f64), QualityError> {
        let p = v.map(|i| &self.verts[i as usize]);
        plane(p, &self.interior, self.tol / BEYOND_TOL).ok_or(QualityError::Degenerate {
            what: "a hull facet through affinely dependent wrenches",
        })
    }

    /// How far `p` lies beyond facet `f` (positive: beyond).
    fn height(&self, f: usize, p: &V6) -> f64 {
        self.facets[f].normal.dot(p) - self.facets[f].offset
    }

    /// The plane through ridge `r` of facet `f` (seen from `p`) and `p`,
    /// rotated about the ridge from the hidden neighbour `g`'s plane: the
    /// ridge's 4-flat is orthogonal to both normals, so the new normal is
    /// `h_f n_g - h_g n_f` with `h` the heights of `p` over each plane. Falls
    /// back to the six vertices when that is ill-conditioned.
    ///
    /// With `h_f > 0 >= h_g` the interior point stays on the inner side of
    /// the new plane by construction; only for `h_g > 0` (a point within the
    /// tolerance of `g`'s plane) is that checked.
    fn rotated_plane(
        &self,
        (f, hf): (usize, f64),
        (g, hg): (usize, f64),
        v: &[u32; 6],
    ) -> Result<(V6, f64), QualityError> {
        let (ff, gg) = (&self.facets[f], &self.facets[g]);
        let mut n = gg.normal * hf - ff.normal * hg;
        let mut d = gg.offset * hf - ff.offset * hg;
        let len = n.norm();
        if len > 1e-3 * hf.abs().max(hg.abs()) && len.is_finite() {
            n /= len;
            d /= len;
            if hg <= 0.0 || n.dot(&self.interior) < d - self.tol {
                return Ok((n, d));
            }
        }
        self.plane_of(v)
    }

    /// Adds `p`, which lies beyond facet `seed`; returns the new facets.
    pub fn expand(&mut self, seed: usize, p: V6) -> Result<std::ops::Range<usize>, QualityError> {
        if self.verts.len() >= MAX_VERTICES {
            return Err(QualityError::TooLarge {
                what: "hull vertices",
                count: self.verts.len(),
                limit: MAX_VERTICES,
            });
        }
        let pi = self.verts.len() as u32;
        self.verts.push(p);
        // Facets that see p: a connected set, found by search from the seed.
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.work.mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 1;
        }
        self.work.mark.resize(self.facets.len(), 0);
        let stamp = self.stamp;
        let mut visible = std::mem::take(&mut self.work.visible);
        let mut links = std::mem::take(&mut self.work.links);
        visible.clear();
        links.clear();
        // Heights of p over every facet the search looks at: all visible
        // facets and all their hidden neighbours.
        self.work.heights.resize(self.facets.len(), 0.0);
        visible.push(seed);
        self.work.mark[seed] = stamp;
        self.work.heights[seed] = self.height(seed, &p);
        let mut i = 0;
        while i < visible.len() {
            let f = visible[i];
            i += 1;
            for k in 0..6 {
                let g = self.facets[f].nb[k] as usize;
                if self.work.mark[g] != stamp {
                    let h = self.height(g, &p);
                    self.work.heights[g] = h;
                    if h > self.tol {
                        self.work.mark[g] = stamp;
                        visible.push(g);
                    }
                }
            }
        }
        // Horizon ridges: a visible facet's side whose neighbour is hidden.
        // Vertex lists stay sorted: the ridge keeps its order and p, the
        // newest vertex, goes last, so the neighbour across the ridge (the
        // hidden facet) sits in slot 5.
        let first = self.facets.len();
        for &f in &visible {
            for k in 0..6 {
                let g = self.facets[f].nb[k] as usize;
                if self.work.mark.get(g) == Some(&stamp) {
                    continue;
                }
                let old = self.facets[f].v;
                let mut v = [0u32; 6];
                let mut n = 0;
                for (t, &x) in old.iter().enumerate() {
                    if t != k {
                        v[n] = x;
                        n += 1;
                    }
                }
                v[5] = pi;
                let heights = (self.work.heights[f], self.work.heights[g]);
                let (normal, offset) = self.rotated_plane((f, heights.0), (g, heights.1), &v)?;
                let id = self.facets.len();
                let mut nb = [u32::MAX; 6];
                nb[5] = g as u32;
                // The hidden neighbour now borders the new facet.
                let slot = self.facets[g]
                    .nb
                    .iter()
                    .position(|&x| x as usize == f)
                    .ok_or(QualityError::Degenerate {
                        what: "inconsistent hull adjacency",
                    })?;
                self.facets[g].nb[slot] = id as u32;
                self.facets.push(Facet {
                    v,
                    normal,
                    offset,
                    nb,
                    alive: true,
                });
                // Ridges through p: the ridge minus one vertex s, plus p,
                // keyed by the other four ridge vertices in order, 16 bits
                // each (vertex indices stay below MAX_VERTICES).
                let w = v.map(u64::from);
                let keys = [
                    w[1] << 48 | w[2] << 32 | w[3] << 16 | w[4],
                    w[0] << 48 | w[2] << 32 | w[3] << 16 | w[4],
                    w[0] << 48 | w[1] << 32 | w[3] << 16 | w[4],
                    w[0] << 48 | w[1] << 32 | w[2] << 16 | w[4],
                    w[0] << 48 | w[1] << 32 | w[2] << 16 | w[3],
                ];
                for (s, key) in keys.into_iter().enumerate() {
                    links.push((key, id as u32, s as u8));
                }
            }
        }
        // New facets meet each other across ridges through p: pair them up
        // through a small open-addressing table keyed by the shared vertices.
        let size = links.len().next_power_of_two().max(16);
        let mut table = std::mem::take(&mut self.work.table);
        table.clear();
        table.resize(size, (u64::MAX, 0, 0));
        let shift = 64 - size.trailing_zeros();
        let mut open = 0usize;
        for &(key, id, slot) in &links {
            let mut h = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> shift) as usize;
            loop {
                let entry = table[h];
                if entry.0 == u64::MAX {
                    table[h] = (key, id, slot);
                    open += 1;
                    break;
                }
                if entry.0 == key {
                    self.facets[id as usize].nb[slot as usize] = entry.1;
                    self.facets[entry.1 as usize].nb[entry.2 as usize] = id;
                    table[h].0 = u64::MAX - 1; // paired: a tombstone
                    open -= 1;
                    break;
                }
                h = (h + 1) & (size - 1);
            }
        }
        self.work.table = table;
        if open != 0 {
            return Err(QualityError::Degenerate {
                what: "an open horizon",
            });
        }
        for &f in &visible {
            self.facets[f].alive = false;
        }
        self.work.visible = visible;
        self.work.links = links;
        Ok(first..self.facets.len())
    }

    /// Recomputes facet `f`'s plane from its six vertices.
    pub fn refresh_plane(&mut self, f: usize) -> Result<(), QualityError> {
        let (n, d) = self.plane_of(&self.facets[f].v)?;
        self.facets[f].normal = n;
        self.facets[f].offset = d;
        Ok(())
    }

    /// An interior point of every polytope this hull has been.
    pub fn interior(&self) -> &V6 {
        &self.interior
    }
}
