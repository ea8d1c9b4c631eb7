//! Resting poses that a user would call the same, merged: a finely
//! tessellated sphere has one stable facet per triangle, a cylinder one per
//! side facet, a cube six that its symmetry makes alike. Stable facets are
//! joined (their probabilities summed) when
//!
//! - their outward normals are within a small angle of each other
//!   ([`RestingOptions::merge_angle`], 10°), by single linkage, so that the
//!   facets of a rolling surface (a sphere, a cylinder's side) chain into
//!   one pose; or
//! - a symmetry of the object ([`Symmetry`]: its turns, mirror planes and
//!   centre of inversion, and for an axis of revolution any turn about it)
//!   maps one onto the other, normals within the same angle and centre of
//!   mass heights within the symmetry's tolerance.
//!
//! The merged pose is shown by its most likely facet and reports how many
//! facets it stands for. Merged poses below a probability floor
//! ([`RestingOptions::probability_floor`], 1 %) are dropped, then all but
//! the `max_poses` most likely; the most likely pose is always kept, and
//! what was dropped is counted. Normals are bucketed on a grid, so the work
//! grows with the number of facets, not its square.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use serde::Serialize;

use super::super::error::{invalid, Result};
use super::super::hash::FastMap;
use super::super::symmetry::Symmetry;
use super::super::topology::UnionFind;
use super::super::Mesh;
use super::{stable_facets, RestingPose, StableFacet};

/// Settings of [`resting_pose_classes`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestingOptions {
    /// Facets whose normals are within this angle (rad) are the same pose.
    pub merge_angle: f64,
    /// Merged poses less likely than this are dropped (the most likely is
    /// always kept).
    pub probability_floor: f64,
    /// At most this many poses are kept (at least 1); `None`: no limit.
    pub max_poses: Option<usize>,
}

impl Default for RestingOptions {
    fn default() -> Self {
        RestingOptions {
            merge_angle: 10f64.to_radians(),
            probability_floor: 0.01,
            max_poses: None,
        }
    }
}

/// What [`resting_pose_classes`] left out.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Default)]
pub struct DroppedPoses {
    /// Merged poses dropped (below the floor or beyond `max_poses`).
    pub count: usize,
    /// Their total probability: the kept poses sum to 1 minus this.
    pub probability: f64,
}

/// Merged resting poses, most likely first, and what was dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct RestingPoses {
    /// The kept poses.
    pub poses: Vec<RestingPose>,
    /// The dropped ones.
    pub dropped: DroppedPoses,
    /// Stable facets of the hull before merging.
    pub stable_facets: usize,
}

/// Cell offsets up to two cells away along each axis (5^3).
const OFFSETS: [[i64; 3]; 125] = {
    let mut out = [[0i64; 3]; 125];
    let mut c = 0;
    while c < 125 {
        out[c] = [
            (c / 25) as i64 - 2,
            ((c / 5) % 5) as i64 - 2,
            (c % 5) as i64 - 2,
        ];
        c += 1;
    }
    out
};

/// Unit normals bucketed on a cubic grid of side `cell`.
struct NormalGrid {
    cell: f64,
    buckets: FastMap<[i64; 3], Vec<usize>>,
}

impl NormalGrid {
    fn key(&self, n: &Vector3<f64>) -> [i64; 3] {
        [n.x, n.y, n.z].map(|c| (c / self.cell).floor() as i64)
    }

    fn new(normals: &[Vector3<f64>], cell: f64) -> NormalGrid {
        let mut g = NormalGrid {
            cell,
            buckets: FastMap::default(),
        };
        for (i, n) in normals.iter().enumerate() {
            let k = g.key(n);
            g.buckets.entry(k).or_default().push(i);
        }
        g
    }

    /// The buckets that can hold a normal within `√3 cell` of `n`: its
    /// own and those up to two cells away along each axis.
    fn around(&self, n: &Vector3<f64>) -> impl Iterator<Item = &Vec<usize>> {
        let k = self.key(n);
        OFFSETS
            .iter()
            .filter_map(move |d| self.buckets.get(&[k[0] + d[0], k[1] + d[1], k[2] + d[2]]))
    }
}

/// The finite part of the symmetry group: products of the turns about axes
/// that are not of revolution, the mirror planes and the inversion, up to
/// 200 elements (identity excluded).
fn symmetry_group(sym: &Symmetry) -> Vec<Matrix3<f64>> {
    let mut gens: Vec<Matrix3<f64>> = Vec::new();
    for ax in &sym.axes {
        let u = Unit::new_normalize(ax.axis);
        if ax.rotational_order > 1 && !ax.revolution {
            let a = 2.0 * std::f64::consts::PI / ax.rotational_order as f64;
            gens.push(*Rotation3::from_axis_angle(&u, a).matrix());
        }
        if ax.mirror_plane {
            gens.push(Matrix3::identity() - 2.0 * ax.axis * ax.axis.transpose());
        }
    }
    if sym.central {
        gens.push(-Matrix3::identity());
    }
    let mut group = vec![Matrix3::identity()];
    let mut k = 0;
    while k < group.len() && group.len() < 200 {
        for g in &gens {
            let p = g * group[k];
            if group.iter().all(|q| (q - p).norm() > 0.05) {
                group.push(p);
            }
        }
        k += 1;
    }
    group.remove(0);
    group
}

/// Merged resting poses of a solid with centre of mass `com` (see the
/// module's documentation); `symmetry`, when given, about `com`.
///
/// ```
/// use feelgrasp::object::resting::merge::{resting_pose_classes, RestingOptions};
/// use feelgrasp::object::primitives;
/// // A fine sphere rests on any of its 20 480 facets: one pose.
/// let s = primitives::icosphere(0.05, 5).unwrap();
/// let p = resting_pose_classes(&s, &nalgebra::Vector3::zeros(), None, &RestingOptions::default()).unwrap();
/// assert_eq!(p.poses.len(), 1);
/// assert_eq!(p.poses[0].equivalent_facets, 20_480);
/// assert!((p.poses[0].probability - 1.0).abs() < 1e-9);
/// ```
pub fn resting_pose_classes(
    mesh: &Mesh,
    com: &Vector3<f64>,
    symmetry: Option<&Symmetry>,
    opts: &RestingOptions,
) -> Result<RestingPoses> {
    if !(opts.merge_angle.is_finite() && (0.0..=std::f64::consts::PI).contains(&opts.merge_angle)) {
        return Err(invalid("merge angle", "must be in 0..=pi radians"));
    }
    if !(opts.probability_floor.is_finite() && (0.0..1.0).contains(&opts.probability_floor)) {
        return Err(invalid("probability floor", "must be in [0, 1)"));
    }
    if opts.max_poses == Some(0) {
        return Err(invalid("max poses", "must be at least 1"));
    }
    let facets = stable_facets(mesh, com)?;
    let classes = merge(&facets, com, mesh, symmetry, opts.merge_angle);
    let mut poses: Vec<RestingPose> = classes
        .iter()
        .map(|members| {
            let best = members
                .iter()
                .copied()
                .max_by(|&a, &b| facets[a].probability.total_cmp(&facets[b].probability))
                .unwrap_or(members[0]);
            let p: f64 = members.iter().map(|&i| facets[i].probability).sum();
            let omega: f64 = members.iter().map(|&i| facets[i].solid_angle).sum();
            facets[best].pose(com, p, omega, members.len())
        })
        .collect();
    poses.sort_by(|a, b| b.probability.total_cmp(&a.probability));
    let mut keep = poses
        .iter()
        .take_while(|p| p.probability >= opts.probability_floor)
        .count()
        .max(1);
    if let Some(m) = opts.max_poses {
        keep = keep.min(m);
    }
    let rest = poses.split_off(keep.min(poses.len()));
    Ok(RestingPoses {
        poses,
        dropped: DroppedPoses {
            count: rest.len(),
            probability: rest.iter().fold(0.0, |s, p| s + p.probability),
        },
        stable_facets: facets.len(),
    })
}

/// The classes of `facets` (index lists), by angle and by symmetry.
fn merge(
    facets: &[StableFacet],
    com: &Vector3<f64>,
    mesh: &Mesh,
    symmetry: Option<&Symmetry>,
    angle: f64,
) -> Vec<Vec<usize>> {
    let n = facets.len();
    let normals: Vec<Vector3<f64>> = facets.iter().map(|f| f.normal).collect();
    // Normals within `angle` are within the chord `eps` on the unit sphere;
    // a grid cell of side eps/√3 has a diagonal of eps, so its members are
    // all within `angle` of one another.
    let eps = 2.0 * (angle / 2.0).sin();
    let cell = (eps / 3f64.sqrt()).max(1e-9);
    let grid = NormalGrid::new(&normals, cell);
    let mut uf = UnionFind::new(n);
    let near = |a: usize, b: usize| (normals[a] - normals[b]).norm() <= eps;
    for members in grid.buckets.values() {
        for w in members.windows(2) {
            uf.union(w[0], w[1]);
        }
    }
    // Cells up to two apart (pairs within `eps` can be): join when some
    // pair is near enough (the first such pair ends the search).
    let mut keys: Vec<[i64; 3]> = grid.buckets.keys().copied().collect();
    keys.sort_unstable();
    for k in &keys {
        let a = &grid.buckets[k];
        for d in OFFSETS {
            if d <= [0, 0, 0] {
                continue; // each pair of cells once, and not the cell itself
            }
            let Some(b) = grid.buckets.get(&[k[0] + d[0], k[1] + d[1], k[2] + d[2]]) else {
                continue;
            };
            if uf.find(a[0]) == uf.find(b[0]) {
                continue;
            }
            if let Some((i, j)) = a
                .iter()
                .find_map(|&i| b.iter().find(|&&j| near(i, j)).map(|&j| (i, j)))
            {
                uf.union(i, j);
            }
        }
    }
    if let Some(sym) = symmetry {
        let scale = mesh
            .vertices
            .iter()
            .map(|v| (v - com).norm())
            .fold(0.0, f64::max);
        let dh = sym.tolerance * scale;
        let height: Vec<f64> = facets.iter().map(|f| f.com_height(com)).collect();
        let alike = |i: usize, j: usize| (height[i] - height[j]).abs() <= dh;
        // One representative per class so far: the symmetry maps whole
        // classes onto classes.
        let mut reps: Vec<usize> = Vec::new();
        let mut seen = FastMap::default();
        for i in 0..n {
            let r = uf.find(i);
            if seen.insert(r, ()).is_none() {
                reps.push(i);
            }
        }
        for t in symmetry_group(sym) {
            for &i in &reps {
                let image = t * normals[i];
                let hit = grid
                    .around(&image)
                    .flatten()
                    .copied()
                    .find(|&j| (normals[j] - image).norm() <= eps && alike(i, j));
                if let Some(j) = hit {
                    uf.union(i, j);
                }
            }
        }
        // Any turn about an axis of revolution: the same angle to the axis.
        for ax in sym.axes.iter().filter(|a| a.revolution) {
            let along: Vec<f64> = normals.iter().map(|m| m.dot(&ax.axis)).collect();
            let mut by: Vec<usize> = reps.clone();
            by.sort_by(|&a, &b| along[a].total_cmp(&along[b]));
            for w in by.windows(2) {
                let (i, j) = (w[0], w[1]);
                let apart =
                    (along[i].clamp(-1.0, 1.0).acos() - along[j].clamp(-1.0, 1.0).acos()).abs();
                if apart <= angle && alike(i, j) {
                    uf.union(i, j);
                }
            }
        }
    }
    let mut classes: FastMap<usize, Vec<usize>> = FastMap::default();
    for i in 0..n {
        classes.entry(uf.find(i)).or_default().push(i);
    }
    let mut out: Vec<Vec<usize>> = classes.into_values().collect();
    out.sort_by_key(|c| c[0]);
    out
}
