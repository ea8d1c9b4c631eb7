//! Workspace and collision space, eqs. (5)-(9), as voxel sets:
//! `WP_{i,j}` (what digit `j` of finger `i` can touch, eq. (5)),
//! `WD_i = U_j WP_{i,j}` (eq. (6)), `W = U_i WD_i` (eq. (7)) and
//! `CS = U_{i<j} (WD_i n WD_j)` (eqs. (8)-(9)).
//!
//! `WP_{i,j}` is the set of points within a digit's radius of the core
//! segments it sweeps. It is computed by sampling the joints of the digit's
//! chain finely enough that the core moves at most one voxel between
//! neighbouring samples, marking the voxels the core passes, and keeping
//! the voxels whose centre lies within the radius of a marked voxel centre
//! (an exact Euclidean distance transform). The error is of the order of
//! the resolution and vanishes as it refines.

use nalgebra::{Isometry3, Point3, Vector3};
use rayon::prelude::*;

use crate::hand::error::{HandError, Result};
use crate::hand::fk::joint_motion;
use crate::hand::model::{HandModel, Source};
use crate::hand::voxel::{squared_edt, Lattice, VoxelSet};

/// The workspace of a hand at one resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct Workspace {
    /// The common lattice.
    pub lattice: Lattice,
    /// `WP_{i,j}` for every finger `i` and digit `j` (index `j - 1`).
    pub digits: Vec<Vec<VoxelSet>>,
    /// `WD_i` (digits only).
    pub fingers: Vec<VoxelSet>,
    /// The palm's own volume (the paper's `j = 0`), shared by every finger.
    pub palm: VoxelSet,
    /// `W`: the palm and every `WD_i`.
    pub whole: VoxelSet,
    /// `WD_i n WD_j` for every pair `i < j`.
    pub pairs: Vec<((usize, usize), VoxelSet)>,
    /// `CS`: the union of the pairs.
    pub collision: VoxelSet,
}

/// Largest number of voxels of a lattice (bounds memory: 2^28 bits = 32 MiB).
pub const MAX_VOXELS: usize = 1 << 28;

impl Workspace {
    /// Computes every set of eqs. (5)-(9) at resolution `res` (m).
    pub fn compute(hand: &HandModel, res: f64) -> Result<Workspace> {
        let lattice = hand_lattice(hand, res)?;
        // Every digit on its own thread; the largest sweeps first.
        let tasks: Vec<(usize, usize)> = hand
            .fingers
            .iter()
            .enumerate()
            .flat_map(|(i, f)| (0..f.digits.len()).map(move |j| (i, j)))
            .collect();
        let sets: Vec<Result<VoxelSet>> = tasks
            .par_iter()
            .map(|&(i, j)| digit_workspace(hand, hand.fingers[i].digits[j], &lattice))
            .collect();
        let mut digits: Vec<Vec<VoxelSet>> = hand.fingers.iter().map(|_| Vec::new()).collect();
        for (&(i, _), s) in tasks.iter().zip(sets) {
            digits[i].push(s?);
        }
        let mut fingers = Vec::new();
        for sets in &digits {
            let mut wd = VoxelSet::empty(lattice);
            for s in sets {
                wd.union_with(s);
            }
            fingers.push(wd);
        }
        let palm = link_volume(hand, 0, &lattice);
        let mut whole = palm.clone();
        for wd in &fingers {
            whole.union_with(wd);
        }
        let mut pairs = Vec::new();
        let mut collision = VoxelSet::empty(lattice);
        for i in 0..fingers.len() {
            for j in i + 1..fingers.len() {
                let s = fingers[i].intersection(&fingers[j]);
                collision.union_with(&s);
                pairs.push(((i, j), s));
            }
        }
        Ok(Workspace {
            lattice,
            digits,
            fingers,
            palm,
            whole,
            pairs,
            collision,
        })
    }

    /// Whether finger `i` can touch `p` (`p` in `WD_i`).
    pub fn finger_reaches(&self, i: usize, p: &Vector3<f64>) -> bool {
        self.fingers.get(i).is_some_and(|s| s.contains(p))
    }

    /// Whether `p` lies in `WD_i n WD_j`.
    pub fn in_pair(&self, i: usize, j: usize, p: &Vector3<f64>) -> bool {
        self.finger_reaches(i, p) && self.finger_reaches(j, p)
    }

    /// PLY points of `W`, labelled with bit `i` for `WD_i` and bit 7 for the palm.
    pub fn labelled_points(&self) -> Vec<(Vector3<f64>, u8)> {
        let l = self.lattice;
        let mut out = Vec::new();
        for k in 0..l.dims[2] {
            for j in 0..l.dims[1] {
                for i in 0..l.dims[0] {
                    let idx = l.index(i, j, k);
                    if !self.whole.get(idx) {
                        continue;
                    }
                    let mut label = 0u8;
                    for (f, s) in self.fingers.iter().enumerate().take(7) {
                        if s.get(idx) {
                            label |= 1 << f;
                        }
                    }
                    if self.palm.get(idx) {
                        label |= 1 << 7;
                    }
                    out.push((l.center(i, j, k), label));
                }
            }
        }
        out
    }
}

/// A cube lattice centred on the palm origin that holds every reachable point.
pub fn hand_lattice(hand: &HandModel, res: f64) -> Result<Lattice> {
    if !(res.is_finite() && res > 0.0) {
        return Err(HandError::BadArgument(format!(
            "resolution must be positive, got {res}"
        )));
    }
    let mut reach: f64 = 0.0;
    for l in 0..hand.links.len() {
        let r = path_length(hand, l) + link_extent(hand, l);
        reach = reach.max(r);
    }
    let cells = (reach / res).ceil();
    if !(cells.is_finite() && cells < 1e6) {
        return Err(HandError::BadArgument(format!(
            "resolution {res} m is too fine for a hand of reach {reach:.3e} m"
        )));
    }
    let half = cells as usize + 1;
    let n = 2 * half + 1;
    if n.checked_pow(3).is_none_or(|v| v > MAX_VOXELS) {
        return Err(HandError::BadArgument(format!(
            "resolution {res} m is too fine for a hand of reach {reach:.3} m"
        )));
    }
    let o = -(half as f64) * res;
    Ok(Lattice {
        origin: Vector3::new(o, o, o),
        res,
        dims: [n, n, n],
    })
}

/// Sum of the joint origin offsets from the root to a link (prismatic
/// joints add their largest travel).
fn path_length(hand: &HandModel, link: usize) -> f64 {
    let mut s = 0.0;
    let mut cur = link;
    while let Some(k) = hand.parent_joint[cur] {
        let j = &hand.joints[k];
        s += j.origin.translation.vector.norm();
        if j.kind == crate::hand::model::JointKind::Prismatic {
            s += j.lower.abs().max(j.upper.abs());
        }
        cur = j.parent;
    }
    s
}

/// Largest distance from a link's origin to its geometry.
fn link_extent(hand: &HandModel, link: usize) -> f64 {
    hand.links[link]
        .shapes
        .iter()
        .filter_map(|s| s.core())
        .map(|(a, b, r)| a.norm().max(b.norm()) + r)
        .fold(0.0, f64::max)
}

/// Voxels whose centre lies in a link's shapes at the zero pose (used for
/// the fixed palm).
fn link_volume(hand: &HandModel, link: usize, lattice: &Lattice) -> VoxelSet {
    let mut set = VoxelSet::empty(*lattice);
    for shape in &hand.links[link].shapes {
        match shape {
            crate::hand::model::Shape::Cuboid { pose, half_extents } => {
                mark_box(&mut set, pose, half_extents, lattice);
                continue;
            }
            crate::hand::model::Shape::Cylinder {
                pose,
                half_length,
                radius,
            } => {
                let h = Vector3::new(*radius, *radius, *half_length);
                mark_solid(&mut set, pose, &h, lattice, |p| p.x.hypot(p.y) <= *radius);
                continue;
            }
            crate::hand::model::Shape::Hull {
                vertices,
                triangles,
            } => {
                mark_hull(&mut set, vertices, triangles, lattice);
                continue;
            }
            _ => {}
        }
        let Some((a, b, r)) = shape.core() else {
            continue;
        };
        mark_offset(&mut set, &[(a, b)], r, lattice);
    }
    set
}

/// Marks the voxels whose centre lies in a convex hull: behind the plane of
/// every (outward) triangle, within 1e-12 m.
fn mark_hull(set: &mut VoxelSet, vertices: &[Vector3<f64>], triangles: &[[u32; 3]], l: &Lattice) {
    let Some(first) = vertices.first() else {
        return;
    };
    let (lo, hi) = vertices
        .iter()
        .fold((*first, *first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    let c = (lo + hi) * 0.5;
    let planes: Vec<(Vector3<f64>, f64)> = triangles
        .iter()
        .filter_map(|t| {
            let [a, b, d] = t.map(|i| vertices[i as usize]);
            let n = (b - a).cross(&(d - a));
            (n.norm() > 0.0).then(|| {
                let n = n.normalize();
                (n, n.dot(&(a - c)))
            })
        })
        .collect();
    let pose = Isometry3::translation(c.x, c.y, c.z);
    mark_solid(set, &pose, &((hi - lo) * 0.5), l, |p| {
        planes.iter().all(|(n, d)| n.dot(&p.coords) <= d + 1e-12)
    });
}

/// Marks the voxels whose centre lies within `r` of segments.
fn mark_offset(set: &mut VoxelSet, segs: &[(Vector3<f64>, Vector3<f64>)], r: f64, l: &Lattice) {
    for (a, b) in segs {
        let lo = a.inf(b) - Vector3::repeat(r);
        let hi = a.sup(b) + Vector3::repeat(r);
        let (Some(c0), Some(c1)) = (
            l.cell(&lo.sup(&l.origin)),
            l.cell(&hi.inf(&l.center(l.dims[0] - 1, l.dims[1] - 1, l.dims[2] - 1))),
        ) else {
            continue;
        };
        for k in c0[2]..=c1[2] {
            for j in c0[1]..=c1[1] {
                for i in c0[0]..=c1[0] {
                    let p = l.center(i, j, k);
                    if segment_distance(&p, a, b) <= r {
                        set.insert(l.index(i, j, k));
                    }
                }
            }
        }
    }
}

/// Marks the voxels whose centre lies in a box.
fn mark_box(set: &mut VoxelSet, pose: &Isometry3<f64>, h: &Vector3<f64>, l: &Lattice) {
    mark_solid(set, pose, h, l, |_| true)
}

/// Marks the voxels whose centre, in the pose's frame, lies in the box of
/// half extents `h` and passes `inside`.
fn mark_solid(
    set: &mut VoxelSet,
    pose: &Isometry3<f64>,
    h: &Vector3<f64>,
    l: &Lattice,
    inside: impl Fn(&Point3<f64>) -> bool,
) {
    let reach = h.norm();
    let c = pose.translation.vector;
    let lo = (c - Vector3::repeat(reach)).sup(&l.origin);
    let top = l.center(l.dims[0] - 1, l.dims[1] - 1, l.dims[2] - 1);
    let hi = (c + Vector3::repeat(reach)).inf(&top);
    let (Some(c0), Some(c1)) = (l.cell(&lo), l.cell(&hi)) else {
        return;
    };
    for k in c0[2]..=c1[2] {
        for j in c0[1]..=c1[1] {
            for i in c0[0]..=c1[0] {
                let p = pose.inverse_transform_point(&Point3::from(l.center(i, j, k)));
                if (0..3).all(|a| p[a].abs() <= h[a]) && inside(&p) {
                    set.insert(l.index(i, j, k));
                }
            }
        }
    }
}

/// Distance from a point to a segment.
pub fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// `WP` of one digit (link): eq. (5) for every point of its geometry.
pub fn digit_workspace(hand: &HandModel, link: usize, lattice: &Lattice) -> Result<VoxelSet> {
    if link >= hand.links.len() {
        return Err(HandError::NotFound {
            kind: "link",
            name: link.to_string(),
        });
    }
    if lattice.is_empty()
        || lattice.len() > MAX_VOXELS
        || !(lattice.res.is_finite() && lattice.res > 0.0)
    {
        return Err(HandError::BadArgument("bad lattice".into()));
    }
    let mut result = VoxelSet::empty(*lattice);
    let cores: Vec<(Vector3<f64>, Vector3<f64>, f64)> = hand.links[link]
        .shapes
        .iter()
        .filter_map(|s| s.core())
        .collect();
    if cores.is_empty() {
        return Ok(result);
    }
    // Path joints, root to link.
    let mut path = Vec::new();
    let mut cur = link;
    while let Some(k) = hand.parent_joint[cur] {
        path.push(k);
        cur = hand.joints[k].parent;
    }
    path.reverse();
    let dofs = hand.chain_dofs(link);
    let level_of = |d: usize| dofs.iter().position(|&x| x == d);
    let src_level: Vec<Option<usize>> = path
        .iter()
        .map(|&k| match hand.sources[k] {
            Source::Fixed => None,
            Source::Free(i) | Source::Mimic { index: i, .. } => level_of(i),
        })
        .collect();
    let nl = dofs.len();
    // start[L]: first path joint whose source level is >= L.
    let mut start = vec![path.len(); nl + 1];
    for l in (0..nl).rev() {
        start[l] = start[l + 1];
        for (p, s) in src_level.iter().enumerate() {
            if s.is_some_and(|s| s >= l) {
                start[l] = start[l].min(p);
                break;
            }
        }
    }
    let core_len = cores
        .iter()
        .map(|(a, b, _)| (b - a).norm())
        .fold(0.0, f64::max);
    let ext = link_extent(hand, link);
    // Lever arm of each level: offsets of the later joints plus the link's extent.
    let mut values = Vec::with_capacity(nl);
    let res = lattice.res;
    let mut total = 1usize;
    for &d in dofs.iter() {
        let pj = path
            .iter()
            .position(|&k| {
                matches!(hand.sources[k], Source::Free(i) | Source::Mimic { index: i, .. } if i == d)
            })
            .unwrap_or(0);
        let mut lever = ext;
        for &k in &path[pj + 1..] {
            lever += hand.joints[k].origin.translation.vector.norm();
        }
        let j = &hand.joints[hand.free[d]];
        // Mimic joints turn faster by their multiplier.
        let mult = path
            .iter()
            .filter_map(|&k| match hand.sources[k] {
                Source::Mimic {
                    index, multiplier, ..
                } if index == d => Some(multiplier.abs()),
                Source::Free(i) if i == d => Some(1.0),
                _ => None,
            })
            .fold(0.0, f64::max);
        let speed = match j.kind {
            crate::hand::model::JointKind::Prismatic => 1.0,
            _ => lever.max(res) * mult.max(1e-12),
        };
        let range = j.upper - j.lower;
        let step = 2.0 * res / (nl as f64 * speed);
        let steps = (range / step).ceil();
        if !(steps.is_finite() && steps < 1e8) {
            return Err(HandError::BadArgument(format!(
                "cannot sample joint {} at resolution {res} m",
                j.name
            )));
        }
        let n = (steps as usize).max(1) + 1;
        total = total.saturating_mul(n);
        values.push(
            (0..n)
                .map(|s| j.lower + range * s as f64 / (n - 1) as f64)
                .collect::<Vec<f64>>(),
        );
    }
    if total > 50_000_000 {
        return Err(HandError::BadArgument(format!(
            "resolution {res} m needs {total} samples for link {}: too fine",
            hand.links[link].name
        )));
    }
    let steps = (core_len / res).ceil();
    let npts = if steps.is_finite() && steps < 1e7 {
        steps as usize
    } else {
        usize::MAX / 2
    }
    .max(1)
        + 1;
    // Bound the work (about 10 ns a point): never a hang on a huge hand.
    let work = total.saturating_mul(npts).saturating_mul(cores.len());
    if work > 1_500_000_000 {
        return Err(HandError::BadArgument(format!(
            "resolution {res} m needs {work} sweep points for link {}: too fine",
            hand.links[link].name
        )));
    }
    // Mark the voxels the cores pass, per radius.
    let mut radii: Vec<f64> = cores.iter().map(|c| c.2).collect();
    radii.sort_by(f64::total_cmp);
    radii.dedup();
    for &r in &radii {
        let segs: Vec<(Vector3<f64>, Vector3<f64>)> = cores
            .iter()
            .filter(|c| c.2 == r)
            .map(|c| (c.0, c.1))
            .collect();
        let mut marked = vec![0u64; lattice.len().div_ceil(64)];
        let mut bbox = ([usize::MAX; 3], [0usize; 3]);
        let mut q = vec![0.0; hand.dof()];
        let mut frames = vec![Isometry3::identity(); path.len() + 1];
        let mut ctx = Sweep {
            hand,
            path: &path,
            start: &start,
            values: &values,
            dofs: &dofs,
            segs: &segs,
            npts,
            lattice,
            marked: &mut marked,
            bbox: &mut bbox,
        };
        ctx.recurse(0, &mut q, &mut frames);
        if bbox.0[0] == usize::MAX {
            continue;
        }
        dilate_into(&mut result, &marked, bbox, r, lattice);
    }
    Ok(result)
}

struct Sweep<'a> {
    hand: &'a HandModel,
    path: &'a [usize],
    start: &'a [usize],
    values: &'a [Vec<f64>],
    dofs: &'a [usize],
    segs: &'a [(Vector3<f64>, Vector3<f64>)],
    npts: usize,
    lattice: &'a Lattice,
    marked: &'a mut [u64],
    bbox: &'a mut ([usize; 3], [usize; 3]),
}

impl Sweep<'_> {
    /// frames[p] is the pose of path joint p's parent link; frames[path.len()] the link.
    fn advance(&self, from: usize, to: usize, q: &[f64], frames: &mut [Isometry3<f64>]) {
        for p in from..to {
            let k = self.path[p];
            let j = &self.hand.joints[k];
            let v = self.hand.joint_value(k, q);
            frames[p + 1] = frames[p] * j.origin * joint_motion(j.kind, &j.axis, v);
        }
    }

    fn recurse(&mut self, level: usize, q: &mut [f64], frames: &mut [Isometry3<f64>]) {
        if level == 0 {
            self.advance(0, self.start[0], q, frames);
        }
        if level == self.dofs.len() {
            self.mark(&frames[self.path.len()]);
            return;
        }
        let d = self.dofs[level];
        for vi in 0..self.values[level].len() {
            q[d] = self.values[level][vi];
            self.advance(self.start[level], self.start[level + 1], q, frames);
            self.recurse(level + 1, q, frames);
        }
    }

    fn mark(&mut self, pose: &Isometry3<f64>) {
        let l = self.lattice;
        let inv = 1.0 / l.res;
        let (nx, ny, nz) = (l.dims[0] as i64, l.dims[1] as i64, l.dims[2] as i64);
        for (a, b) in self.segs {
            let pa = (pose * Point3::from(*a)).coords;
            let pb = (pose * Point3::from(*b)).coords;
            for end in [&pa, &pb] {
                if let Some(c) = l.cell(end) {
                    for k in 0..3 {
                        self.bbox.0[k] = self.bbox.0[k].min(c[k]);
                        self.bbox.1[k] = self.bbox.1[k].max(c[k]);
                    }
                }
            }
            // Grid coordinates (in voxels, +0.5 so that floor gives the cell).
            let ga = (pa - l.origin) * inv + Vector3::repeat(0.5);
            let gb = (pb - l.origin) * inv + Vector3::repeat(0.5);
            let step = if self.npts > 1 {
                (gb - ga) / (self.npts - 1) as f64
            } else {
                Vector3::zeros()
            };
            let mut g = ga;
            for _ in 0..self.npts {
                let (x, y, z) = (g.x.floor() as i64, g.y.floor() as i64, g.z.floor() as i64);
                if x >= 0 && y >= 0 && z >= 0 && x < nx && y < ny && z < nz {
                    let idx = ((z * ny + y) * nx + x) as usize;
                    self.marked[idx / 64] |= 1 << (idx % 64);
                }
                g += step;
            }
        }
    }
}

fn bit(words: &[u64], idx: usize) -> bool {
    words[idx / 64] >> (idx % 64) & 1 == 1
}

/// Adds the voxels within `r` of a marked voxel centre, by an exact EDT
/// over the marked box grown by `r`.
fn dilate_into(
    out: &mut VoxelSet,
    marked: &[u64],
    bbox: ([usize; 3], [usize; 3]),
    r: f64,
    l: &Lattice,
) {
    let m = (r / l.res).ceil() as usize + 1;
    let lo: [usize; 3] = std::array::from_fn(|a| bbox.0[a].saturating_sub(m));
    let hi: [usize; 3] = std::array::from_fn(|a| (bbox.1[a] + m).min(l.dims[a] - 1));
    let dims: [usize; 3] = std::array::from_fn(|a| hi[a] - lo[a] + 1);
    let mut sub = vec![false; dims[0] * dims[1] * dims[2]];
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                sub[(k * dims[1] + j) * dims[0] + i] =
                    bit(marked, l.index(lo[0] + i, lo[1] + j, lo[2] + k));
            }
        }
    }
    let d2 = squared_edt(&sub, dims);
    let lim = (r / l.res).powi(2) + 1e-9;
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                if d2[(k * dims[1] + j) * dims[0] + i] <= lim {
                    out.insert(l.index(lo[0] + i, lo[1] + j, lo[2] + k));
                }
            }
        }
    }
}
