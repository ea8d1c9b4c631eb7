//! Section-based Reeb analysis: the Reeb graph of the height function along
//! an axis, sampled at levels (nodes: the section loops; junctions: the
//! connected pieces of surface between consecutive levels), which gives a
//! curve skeleton (loop centroids joined through the surface between them,
//! Biasotti et al., "Reeb graphs for shape analysis and applications",
//! Theor. Comput. Sci. 392, 2008), its loops (the Reeb graph of a closed
//! orientable surface of genus g has g independent cycles; Cole-McLaughlin
//! et al., "Loops in Reeb graphs of 2-manifolds", DCG 32(2), 2004), the
//! object's **holes** and its **necks** (local minima of the section area).

use nalgebra::Vector3;
use serde::Serialize;

use super::sections::{self, Section};
use super::topology::{EdgeTable, UnionFind};
use super::Mesh;

/// The sampled Reeb graph along one axis.
#[derive(Debug, Clone)]
pub struct ReebGraph {
    /// The axis (unit).
    pub axis: Vector3<f64>,
    /// The origin of heights.
    pub origin: Vector3<f64>,
    /// The sections, one per level.
    pub sections: Vec<Section>,
    /// Spacing of the levels (m).
    pub spacing: f64,
    /// `(level, loop index)` of each loop node.
    pub loop_nodes: Vec<(usize, usize)>,
    /// For each loop node, its junction below and above.
    pub junctions: Vec<[usize; 2]>,
    /// Number of junction nodes.
    pub junction_count: usize,
    /// Number of independent cycles (first Betti number).
    pub cycles: usize,
    /// Edges `(loop node, junction, side)` closing a cycle.
    pub cycle_edges: Vec<(usize, usize, usize)>,
}

/// Builds the sampled Reeb graph of a closed mesh along `axis` with `n` levels.
pub fn reeb_graph(
    mesh: &Mesh,
    table: &EdgeTable,
    origin: &Vector3<f64>,
    axis: &Vector3<f64>,
    n: usize,
) -> ReebGraph {
    let h = sections::heights(mesh, origin, axis);
    let lv = sections::levels(&h, n.max(2));
    let secs = sections::slice(mesh, table, origin, axis, &h, &lv);
    let t0 = lv[0];
    let dt = lv[1] - lv[0];
    let nl = lv.len() as i64;
    // Slab k holds heights in [t_k, t_{k+1}); -1 below t_0, nl-1 above the last.
    let slab = |x: f64| -> i64 {
        if dt <= 0.0 {
            return 0;
        }
        (((x - t0) / dt).floor() as i64).clamp(-1, nl - 1)
    };
    let nf = mesh.faces.len();
    let mut base = vec![0usize; nf + 1];
    let mut klo = vec![0i64; nf];
    for (f, face) in mesh.faces.iter().enumerate() {
        let hs = face.map(|i| h[i as usize]);
        let lo = slab(hs[0].min(hs[1]).min(hs[2]));
        let hi = slab(hs[0].max(hs[1]).max(hs[2]));
        klo[f] = lo;
        base[f + 1] = base[f] + (hi - lo + 1) as usize;
    }
    let id = |f: usize, k: i64| base[f] + (k - klo[f]) as usize;
    let mut uf = UnionFind::new(base[nf]);
    for e in &table.edges {
        let Some(f1) = e.f1 else { continue };
        let (f, g) = (e.f0.0 as usize, f1.0 as usize);
        let (ha, hb) = (h[e.a as usize], h[e.b as usize]);
        for k in slab(ha.min(hb))..=slab(ha.max(hb)) {
            uf.union(id(f, k), id(g, k));
        }
    }
    let mut loop_nodes = Vec::new();
    let mut raw = Vec::new();
    for (i, s) in secs.iter().enumerate() {
        for (j, l) in s.loops.iter().enumerate() {
            if l.face == u32::MAX {
                continue;
            }
            let f = l.face as usize;
            loop_nodes.push((i, j));
            raw.push([uf.find(id(f, i as i64 - 1)), uf.find(id(f, i as i64))]);
        }
    }
    // Number the junctions that touch loops.
    let mut map: super::hash::FastMap<usize, usize> = Default::default();
    let junctions: Vec<[usize; 2]> = raw
        .iter()
        .map(|r| {
            r.map(|x| {
                let n = map.len();
                *map.entry(x).or_insert(n)
            })
        })
        .collect();
    let nj = map.len();
    let nlp = loop_nodes.len();
    let mut g = UnionFind::new(nlp + nj);
    let mut cycle_edges = Vec::new();
    for (l, j) in junctions.iter().enumerate() {
        for side in 0..2 {
            if !g.union(l, nlp + j[side]) {
                cycle_edges.push((l, j[side], side));
            }
        }
    }
    ReebGraph {
        axis: *axis,
        origin: *origin,
        sections: secs,
        spacing: dt,
        loop_nodes,
        junctions,
        junction_count: nj,
        cycles: cycle_edges.len(),
        cycle_edges,
    }
}

/// A node of the curve skeleton.
#[derive(Debug, Clone, Serialize)]
pub struct SkeletonNode {
    /// Position (m): a loop's centroid, or a junction's mean.
    pub position: Vector3<f64>,
    /// Radius of the equal-area disc (m); 0 for junctions.
    pub radius: f64,
}

/// A curve skeleton: nodes joined by edges.
#[derive(Debug, Clone, Serialize)]
pub struct Skeleton {
    /// The axis the sections were taken along.
    pub axis: Vector3<f64>,
    /// Nodes.
    pub nodes: Vec<SkeletonNode>,
    /// Edges as node index pairs.
    pub edges: Vec<[usize; 2]>,
    /// Independent cycles (holes seen along this axis).
    pub cycles: usize,
}

impl Skeleton {
    /// The skeleton with no nodes and no edges along `axis`: what an open
    /// surface, which has no sections, gets.
    pub fn empty(axis: Vector3<f64>) -> Skeleton {
        Skeleton {
            axis,
            nodes: Vec::new(),
            edges: Vec::new(),
            cycles: 0,
        }
    }
}

impl ReebGraph {
    fn lp(&self, node: usize) -> &sections::SectionLoop {
        let (i, j) = self.loop_nodes[node];
        &self.sections[i].loops[j]
    }

    /// The curve skeleton: outer-loop centroids (with the radius of the
    /// equal-area disc) joined through junctions. Junctions touching two
    /// loops become plain edges; others become branch nodes.
    pub fn skeleton(&self) -> Skeleton {
        let mut nodes: Vec<SkeletonNode> = (0..self.loop_nodes.len())
            .map(|l| {
                let lp = self.lp(l);
                SkeletonNode {
                    position: lp.centroid,
                    radius: (lp.area.abs() / std::f64::consts::PI).sqrt(),
                }
            })
            .collect();
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); self.junction_count];
        for (l, j) in self.junctions.iter().enumerate() {
            members[j[0]].push(l);
            if j[1] != j[0] {
                members[j[1]].push(l);
            }
        }
        let mut edges = Vec::new();
        for m in &members {
            match m.len() {
                0 | 1 => {}
                2 => edges.push([m[0], m[1]]),
                _ => {
                    let c = m.iter().map(|&l| self.lp(l).centroid).sum::<Vector3<f64>>()
                        / m.len() as f64;
                    nodes.push(SkeletonNode {
                        position: c,
                        radius: 0.0,
                    });
                    let k = nodes.len() - 1;
                    edges.extend(m.iter().map(|&l| [l, k]));
                }
            }
        }
        Skeleton {
            axis: self.axis,
            nodes,
            edges,
            cycles: self.cycles,
        }
    }

    /// Hole candidates seen along this axis.
    pub fn holes(&self) -> Vec<Hole> {
        let mut out = Vec::new();
        let nlp = self.loop_nodes.len();
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); self.junction_count];
        for (l, j) in self.junctions.iter().enumerate() {
            members[j[0]].push(l);
            members[j[1]].push(l);
        }
        // (a) Tracks of inner loops that merge into other surface at both ends.
        let mut in_track = vec![false; nlp];
        for start in 0..nlp {
            if in_track[start] || self.lp(start).area >= 0.0 {
                continue;
            }
            let mut track = vec![start];
            in_track[start] = true;
            let mut ends = [usize::MAX; 2];
            for side in 0..2 {
                let mut cur = start;
                loop {
                    let j = self.junctions[cur][side];
                    let others: Vec<usize> =
                        members[j].iter().copied().filter(|&o| o != cur).collect();
                    let next = (others.len() == 1
                        && self.lp(others[0]).area < 0.0
                        && self.junctions[others[0]][1 - side] == j
                        && !in_track[others[0]])
                        .then(|| others[0]);
                    match next {
                        Some(n) => {
                            in_track[n] = true;
                            track.push(n);
                            cur = n;
                        }
                        None => {
                            ends[side] = j;
                            break;
                        }
                    }
                }
            }
            let merges = |j: usize| members[j].len() >= 2;
            if !(merges(ends[0]) && merges(ends[1])) {
                continue;
            }
            let total: f64 = track.iter().map(|&l| self.lp(l).area).sum();
            let centre = track
                .iter()
                .map(|&l| self.lp(l).centroid * self.lp(l).area)
                .sum::<Vector3<f64>>()
                / total;
            // The narrowest passage is where the hole's section is smallest:
            // measure the largest disc in the three smallest inner loops.
            let (u, v) = sections::plane_basis(&self.axis);
            let mut by_area = track.clone();
            by_area.sort_by(|&a, &b| self.lp(b).area.total_cmp(&self.lp(a).area));
            let free = by_area
                .iter()
                .take(3)
                .map(|&l| {
                    let poly: Vec<[f64; 2]> = self
                        .lp(l)
                        .points
                        .iter()
                        .map(|p| [p.dot(&u), p.dot(&v)])
                        .collect();
                    2.0 * inscribed_radius(&poly)
                })
                .fold(f64::INFINITY, f64::min);
            out.push(Hole {
                centre,
                axis: self.axis,
                free_diameter: free,
                kind: HoleKind::InnerLoop,
            });
        }
        // (b) Cycles through separate loops (a split and a merge).
        let adj = self.tree_adjacency();
        for &(l, j, _) in &self.cycle_edges {
            let Some(path) = tree_path(&adj, l, nlp + j) else {
                continue;
            };
            let loops: Vec<usize> = path.iter().copied().filter(|&x| x < nlp).collect();
            if loops.iter().any(|&x| self.lp(x).area < 0.0) {
                continue;
            }
            let mut by_level: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
            for &x in &loops {
                by_level.entry(self.loop_nodes[x].0).or_default().push(x);
            }
            let pairs: Vec<(usize, usize, usize)> = by_level
                .iter()
                .filter(|(_, v)| v.len() >= 2)
                .map(|(&lvl, v)| (lvl, v[0], v[1]))
                .collect();
            if pairs.is_empty() {
                continue;
            }
            let (_, a, b) = pairs[pairs.len() / 2];
            let (pa, pb) = closest_pair(&self.lp(a).points, &self.lp(b).points);
            let gap = (pb - pa).norm();
            let span = pairs.len() as f64 * self.spacing;
            let dir = self.axis.cross(&(pb - pa));
            if dir.norm() <= 0.0 {
                continue;
            }
            out.push(Hole {
                centre: (pa + pb) / 2.0,
                axis: dir.normalize(),
                free_diameter: gap.min(span),
                kind: HoleKind::SplitMerge,
            });
        }
        out
    }

    fn tree_adjacency(&self) -> Vec<Vec<usize>> {
        let nlp = self.loop_nodes.len();
        let mut adj = vec![Vec::new(); nlp + self.junction_count];
        let closing: std::collections::HashSet<(usize, usize)> =
            self.cycle_edges.iter().map(|&(l, _, s)| (l, s)).collect();
        for (l, j) in self.junctions.iter().enumerate() {
            for side in 0..2 {
                if !closing.contains(&(l, side)) {
                    adj[l].push(nlp + j[side]);
                    adj[nlp + j[side]].push(l);
                }
            }
        }
        adj
    }

    /// The section-area profile `A(t)` and loop counts, as used for necks.
    pub fn profile(&self) -> Vec<ProfilePoint> {
        self.sections
            .iter()
            .map(|s| ProfilePoint {
                t: s.t,
                area: s.area(),
                outer_loops: s.outer_loops(),
                inner_loops: s.inner_loops(),
                centroid: s.centroid(),
            })
            .collect()
    }

    /// Necks: local minima of the (3-point smoothed) section area along the
    /// axis, with one outer loop, no larger than `ratio` (0.6) times the
    /// smaller of the largest sections on either side. A plateau of equal
    /// minima (within 2 %) counts once, at its middle.
    pub fn necks(&self, ratio: f64) -> Vec<Neck> {
        let p = self.profile();
        let n = p.len();
        if n < 3 {
            return Vec::new();
        }
        let a: Vec<f64> = (0..n)
            .map(|i| {
                let lo = i.saturating_sub(1);
                let hi = (i + 1).min(n - 1);
                (p[lo].area + p[i].area + p[hi].area) / 3.0
            })
            .collect();
        let mut out = Vec::new();
        let mut i = 1;
        while i + 1 < n {
            // Extend a plateau [i, j] of values within 2 % of a[i].
            let mut j = i;
            while j + 1 < n && (a[j + 1] - a[i]).abs() <= 0.02 * a[i].abs() {
                j += 1;
            }
            let m = a[i..=j].iter().copied().fold(f64::INFINITY, f64::min);
            let left_higher = a[i - 1] > m * 1.02;
            let right_higher = j + 1 < n && a[j + 1] > m * 1.02;
            if left_higher && right_higher && m > 0.0 {
                let lp = a[..i].iter().copied().fold(0.0, f64::max);
                let rp = a[j + 1..].iter().copied().fold(0.0, f64::max);
                let mid = (i + j) / 2;
                if m <= ratio * lp.min(rp) && p[mid].outer_loops == 1 && p[mid].inner_loops == 0 {
                    let area = p[mid].area;
                    out.push(Neck {
                        centre: p[mid]
                            .centroid
                            .unwrap_or(self.origin + self.axis * p[mid].t),
                        axis: self.axis,
                        t: p[mid].t,
                        area,
                        aperture: (4.0 * area / std::f64::consts::PI).sqrt(),
                        ratio: m / lp.min(rp),
                    });
                }
            }
            i = j + 1;
        }
        out
    }
}

/// Radius of the largest disc inside a simple polygon (its pole of
/// inaccessibility), by a coarse-to-fine grid search: the free size of a
/// hole seen as an inner section loop.
pub fn inscribed_radius(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return 0.0;
    }
    let inside = |x: f64, y: f64| {
        let mut c = false;
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
                c = !c;
            }
        }
        c
    };
    let clearance = |x: f64, y: f64| {
        let mut d = f64::INFINITY;
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let l2 = ex * ex + ey * ey;
            let t = if l2 > 0.0 {
                (((x - a[0]) * ex + (y - a[1]) * ey) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (px, py) = (a[0] + t * ex - x, a[1] + t * ey - y);
            d = d.min((px * px + py * py).sqrt());
        }
        d
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in poly {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let mut best = (0.0, (lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0);
    let mut half = [(hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0];
    let mut centre = [best.1, best.2];
    const G: usize = 12;
    for _ in 0..7 {
        for i in 0..=G {
            for j in 0..=G {
                let x = centre[0] - half[0] + 2.0 * half[0] * i as f64 / G as f64;
                let y = centre[1] - half[1] + 2.0 * half[1] * j as f64 / G as f64;
                if inside(x, y) {
                    let d = clearance(x, y);
                    if d > best.0 {
                        best = (d, x, y);
                    }
                }
            }
        }
        centre = [best.1, best.2];
        half = [half[0] / 4.0, half[1] / 4.0];
    }
    best.0
}

fn tree_path(adj: &[Vec<usize>], from: usize, to: usize) -> Option<Vec<usize>> {
    let mut prev = vec![usize::MAX; adj.len()];
    let mut queue = std::collections::VecDeque::from([from]);
    prev[from] = from;
    while let Some(x) = queue.pop_front() {
        if x == to {
            let mut path = vec![to];
            let mut c = to;
            while c != from {
                c = prev[c];
                path.push(c);
            }
            return Some(path);
        }
        for &y in &adj[x] {
            if prev[y] == usize::MAX {
                prev[y] = x;
                queue.push_back(y);
            }
        }
    }
    None
}

fn closest_pair(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let mut best = (f64::INFINITY, Vector3::zeros(), Vector3::zeros());
    for p in a {
        for q in b {
            let d = (p - q).norm_squared();
            if d < best.0 {
                best = (d, *p, *q);
            }
        }
    }
    (best.1, best.2)
}

/// One point of a section-area profile.
#[derive(Debug, Clone, Serialize)]
pub struct ProfilePoint {
    /// Level (m).
    pub t: f64,
    /// Material area (m^2).
    pub area: f64,
    /// Outer loops.
    pub outer_loops: usize,
    /// Inner loops.
    pub inner_loops: usize,
    /// Centroid of the material.
    pub centroid: Option<Vector3<f64>>,
}

/// How a hole was seen.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum HoleKind {
    /// As an inner loop persisting across sections along the hole's axis.
    InnerLoop,
    /// As a section splitting into two loops that merge again.
    SplitMerge,
}

/// A hole through the object.
#[derive(Debug, Clone, Serialize)]
pub struct Hole {
    /// A point in the hole (m).
    pub centre: Vector3<f64>,
    /// Direction through the hole (unit).
    pub axis: Vector3<f64>,
    /// Diameter of the largest disc that passes (m, estimate).
    pub free_diameter: f64,
    /// How it was found.
    pub kind: HoleKind,
}

/// A neck: a narrow section between larger ones, a natural grasp site.
#[derive(Debug, Clone, Serialize)]
pub struct Neck {
    /// Centroid of the narrowest section (m).
    pub centre: Vector3<f64>,
    /// The axis the sections were taken along; approach perpendicular to it.
    pub axis: Vector3<f64>,
    /// Level along the axis from the centre of mass (m).
    pub t: f64,
    /// Section area (m^2).
    pub area: f64,
    /// Diameter of the equal-area disc `sqrt(4A/π)` (m).
    pub aperture: f64,
    /// Area relative to the smaller neighbouring peak.
    pub ratio: f64,
}

/// Merges hole candidates from several axes: inner-loop sightings first,
/// then wider ones; a candidate within half a free diameter of one kept is
/// the same hole. At most `limit` are kept.
pub fn merge_holes(mut c: Vec<Hole>, limit: Option<usize>) -> Vec<Hole> {
    c.sort_by(|a, b| {
        (a.kind != HoleKind::InnerLoop)
            .cmp(&(b.kind != HoleKind::InnerLoop))
            .then(b.free_diameter.total_cmp(&a.free_diameter))
    });
    let mut kept: Vec<Hole> = Vec::new();
    for h in c {
        if !(h.free_diameter.is_finite() && h.free_diameter > 0.0) {
            continue;
        }
        let dup = kept
            .iter()
            .any(|k| (k.centre - h.centre).norm() < 0.5 * k.free_diameter.max(h.free_diameter));
        if !dup {
            kept.push(h);
        }
    }
    if let Some(l) = limit {
        kept.truncate(l);
    }
    kept
}
