//! Rotational and reflective symmetry about the principal axes through the
//! centre of mass, tested by the distance between the surface and its
//! transformed copy: seeded surface samples are moved by the candidate
//! motion, and a **high quantile** (the 90th percentile, [`QUANTILE`]) of
//! their distances to the surface, relative to the object's size `L`, must
//! stay under a tolerance.
//!
//! The quantile, not the worst sample, so that a feature covering a few
//! per cent of the surface (a keyway, a set screw, an embossed mark) does
//! not hide the symmetry of the rest; a feature covering a tenth of the
//! surface or more does break it. The tolerance is the larger of a fixed
//! fraction of `L` and twice the **sagitta** of the mesh's facets
//! ([`faceting_sagitta`]): a sample on a facet lies within one sagitta of
//! the smooth surface the facets approximate, and so does the moved
//! sample's nearest facet, so a faceted copy of a symmetric smooth surface
//! whose triangles do not repeat with the symmetry still fits within two.
//!
//! Where two principal moments coincide, or one axis turns out at least
//! 3-fold (the other two moments are then equal in theory, if not in a
//! faceted mesh), the pair of axes is turned onto a mirror plane when there
//! is one, preferring the direction of highest rotational order. Where all
//! three coincide (a cube, a regular polyhedron, a sphere) the first axis
//! is chosen among the mesh's largest faces' normals and its farthest
//! vertices' directions as the one of highest rotational order, and the
//! other two are aligned about it.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use serde::Serialize;

use super::queries::{sample_surface, MeshQuery};
use super::topology::EdgeTable;
use super::Mesh;

/// Largest rotational order tested: a turn of `2π/n` for `n` in
/// `2..=MAX_ORDER`. A gear of up to 12 teeth shows its own count; an
/// object of higher order shows its largest divisor in range (or `revolution`).
pub const MAX_ORDER: u32 = 12;

/// The quantile of the moved samples' distances that is compared with the
/// tolerance.
pub const QUANTILE: f64 = 0.9;

/// Edges whose faces turn by at most this (rad, 25°) are taken as the
/// faceting of a smooth surface; sharper edges are features (a box's
/// edges). A regular prism of 15 sides or more is then a faceted cylinder,
/// one of 12 sides or fewer a prism.
pub const SMOOTH_EDGE_ANGLE: f64 = 25.0 * PI / 180.0;

/// Symmetry about one principal axis.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AxisSymmetry {
    /// The axis (unit), through the centre of mass.
    pub axis: Vector3<f64>,
    /// Largest `n` (2..=[`MAX_ORDER`]) with the object unchanged by a turn
    /// of `2π/n` about the axis; 1 when none.
    pub rotational_order: u32,
    /// Whether the object is unchanged by any turn (a solid of revolution).
    pub revolution: bool,
    /// Whether the plane through the centre of mass normal to the axis is a
    /// mirror plane.
    pub mirror_plane: bool,
}

/// Symmetry of the object.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Symmetry {
    /// One entry per principal axis `e1, e2, e3`.
    pub axes: Vec<AxisSymmetry>,
    /// Whether the centre of mass is a centre of inversion.
    pub central: bool,
    /// The tolerance used, relative to `L`: the larger of the requested
    /// one and `2 faceting`.
    pub tolerance: f64,
    /// The facets' sagitta relative to `L` ([`faceting_sagitta`]).
    pub faceting: f64,
}

/// The sagitta of the mesh's facets (m): how far a facet strays from the
/// smooth surface it approximates. Two faces of width `w` that turn by `θ`
/// across their shared edge approximate an arc of radius `w/θ`, and a chord
/// `w` of it stands `w θ / 8` off the arc. Each face takes the largest such
/// figure over its edges that turn by at most [`SMOOTH_EDGE_ANGLE`] (and by
/// more than nothing), `w` the mean height of the two faces over the edge,
/// or 0 (a plane face, or only feature edges); the result is the
/// area-weighted [`QUANTILE`] over the faces, the same quantile the
/// misfit is taken at, so faceting over a small part of the surface (or a
/// polyhedron's flat faces) leaves it at 0.
pub fn faceting_sagitta(mesh: &Mesh, table: &EdgeTable) -> f64 {
    let mut per_face = vec![0.0f64; mesh.faces.len()];
    for e in &table.edges {
        let (Some(f1), 2) = (e.f1, e.count) else {
            continue;
        };
        let (f, g) = (e.f0.0 as usize, f1.0 as usize);
        let turn = mesh
            .face_normal(f)
            .dot(&mesh.face_normal(g))
            .clamp(-1.0, 1.0)
            .acos();
        if !(turn > 1e-6 && turn <= SMOOTH_EDGE_ANGLE) {
            continue;
        }
        let len = (mesh.vertices[e.a as usize] - mesh.vertices[e.b as usize]).norm();
        if len <= 0.0 {
            continue;
        }
        let s = (mesh.face_area(f) + mesh.face_area(g)) / len * turn / 8.0;
        per_face[f] = per_face[f].max(s);
        per_face[g] = per_face[g].max(s);
    }
    let mut order: Vec<usize> = (0..mesh.faces.len()).collect();
    order.sort_by(|&a, &b| per_face[a].total_cmp(&per_face[b]));
    let total = mesh.area();
    let mut acc = 0.0;
    for f in order {
        acc += mesh.face_area(f);
        if acc >= QUANTILE * total {
            return per_face[f];
        }
    }
    0.0
}

/// The `q` quantile of `v` (nearest rank), 0 when empty.
fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

/// Seeded surface samples and the query that measures how far a moved
/// sample lies from the surface.
pub struct SymmetryTest<'a> {
    mesh: &'a Mesh,
    query: &'a MeshQuery,
    points: Vec<Vector3<f64>>,
    centre: Vector3<f64>,
    scale: f64,
    tolerance: f64,
    faceting: f64,
}

impl<'a> SymmetryTest<'a> {
    /// `samples` seeded samples of `mesh` (whose edges are `table`), about
    /// `centre`, with the tolerance `tolerance` relative to `L` (raised to
    /// twice the facets' sagitta when that is larger).
    pub fn new(
        mesh: &'a Mesh,
        table: &EdgeTable,
        query: &'a MeshQuery,
        centre: &Vector3<f64>,
        tolerance: f64,
        samples: usize,
        seed: u64,
    ) -> SymmetryTest<'a> {
        let points: Vec<Vector3<f64>> = sample_surface(mesh, samples, seed)
            .into_iter()
            .map(|s| s.point)
            .collect();
        let scale = mesh
            .faces
            .iter()
            .flatten()
            .map(|&v| (mesh.vertices[v as usize] - centre).norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let faceting = faceting_sagitta(mesh, table) / scale;
        SymmetryTest {
            mesh,
            query,
            points,
            centre: *centre,
            scale,
            tolerance: tolerance.max(2.0 * faceting),
            faceting,
        }
    }

    /// The tolerance in use, relative to `L`.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The [`QUANTILE`] of the moved samples' distances to the surface,
    /// relative to `L`, for the linear map `t` about the centre.
    pub fn misfit(&self, t: &Matrix3<f64>) -> f64 {
        let c = self.centre;
        let mut d: Vec<f64> = self
            .points
            .iter()
            .map(|p| self.query.distance(&(t * (p - c) + c)) / self.scale)
            .collect();
        quantile(&mut d, QUANTILE)
    }

    /// The misfit of `t` when it is within the tolerance, else `None`,
    /// found out as soon as more samples lie beyond the tolerance than the
    /// quantile allows.
    fn fit_within(&self, t: &Matrix3<f64>) -> Option<f64> {
        let n = self.points.len();
        if n == 0 {
            return None;
        }
        let rank = ((QUANTILE * n as f64).ceil() as usize).clamp(1, n);
        let allowed = n - rank;
        let c = self.centre;
        let mut d = Vec::with_capacity(n);
        let mut beyond = 0;
        for p in &self.points {
            let x = self.query.distance(&(t * (p - c) + c)) / self.scale;
            if x > self.tolerance {
                beyond += 1;
                if beyond > allowed {
                    return None;
                }
            }
            d.push(x);
        }
        Some(quantile(&mut d, QUANTILE))
    }

    /// Whether `t` maps the object onto itself.
    pub fn holds(&self, t: &Matrix3<f64>) -> bool {
        self.fit_within(t).is_some()
    }

    /// The largest `n <= MAX_ORDER` with a turn of `2π/n` about `axis` a
    /// symmetry, and its misfit; `(1, ∞)` when none.
    pub fn rotational_order(&self, axis: &Vector3<f64>) -> (u32, f64) {
        let u = Unit::new_normalize(*axis);
        for n in (2..=MAX_ORDER).rev() {
            let turn = Rotation3::from_axis_angle(&u, 2.0 * PI / n as f64);
            if let Some(m) = self.fit_within(turn.matrix()) {
                return (n, m);
            }
        }
        (1, f64::INFINITY)
    }

    /// The symmetries about the columns of `axes` (unit).
    pub fn symmetry(&self, axes: &Matrix3<f64>) -> Symmetry {
        let mut out = Vec::new();
        for k in 0..3 {
            let axis: Vector3<f64> = axes.column(k).into();
            let u = Unit::new_normalize(axis);
            let (order, _) = self.rotational_order(&axis);
            let revolution = order > 1
                && [0.37, 1.1, 2.3]
                    .iter()
                    .all(|&a| self.holds(Rotation3::from_axis_angle(&u, a).matrix()));
            out.push(AxisSymmetry {
                axis,
                rotational_order: order,
                revolution,
                mirror_plane: self.holds(&mirror(&axis)),
            });
        }
        Symmetry {
            axes: out,
            central: self.holds(&(-Matrix3::identity())),
            tolerance: self.tolerance,
            faceting: self.faceting,
        }
    }

    /// Within a repeated principal moment the principal axes are arbitrary;
    /// turns them onto the object's symmetry (see the module's
    /// documentation). `eigenvalues` are the covariance eigenvalues matching
    /// the columns of `axes`; the result stays right-handed.
    pub fn align_axes(&self, axes: &Matrix3<f64>, eigenvalues: &[f64; 3]) -> Matrix3<f64> {
        let scale_l = eigenvalues[0].abs().max(f64::MIN_POSITIVE);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * scale_l;
        let (c01, c12) = (
            close(eigenvalues[0], eigenvalues[1]),
            close(eigenvalues[1], eigenvalues[2]),
        );
        let col = |k: usize| -> Vector3<f64> { axes.column(k).into() };
        match (c01, c12) {
            (true, true) => self.align_triple(axes),
            (true, false) => self.align_pair(axes, 2),
            (false, true) => self.align_pair(axes, 0),
            (false, false) => {
                // An axis of order 3 or more makes the other two moments
                // equal, whatever the faceting makes of them.
                match (0..3).find(|&k| self.rotational_order(&col(k)).0 >= 3) {
                    Some(k) => self.align_pair(axes, k),
                    None => *axes,
                }
            }
        }
    }

    /// The mesh's width along `d` (unit): the spread of its vertices.
    fn width(&self, d: &Vector3<f64>) -> f64 {
        let (lo, hi) = self
            .mesh
            .vertices
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v.dot(d)), hi.max(v.dot(d)))
            });
        hi - lo
    }

    /// Keeps column `keep` and turns the other two about it onto the mirror
    /// plane (normal in the pair's plane) whose normal has the highest
    /// rotational order, among equal orders the one across which the object
    /// is narrowest (a square prism's axes run across its faces, not its
    /// corners); unchanged when there is no mirror.
    fn align_pair(&self, axes: &Matrix3<f64>, keep: usize) -> Matrix3<f64> {
        let (i, j) = ((keep + 1) % 3, (keep + 2) % 3);
        let (ei, ej): (Vector3<f64>, Vector3<f64>) = (axes.column(i).into(), axes.column(j).into());
        let turned = |t: f64| (ei * t.cos() + ej * t.sin(), -ei * t.sin() + ej * t.cos());
        let fit = |t: f64| self.misfit(&mirror(&turned(t).0));
        // Local minima of the misfit over half a turn (5° steps), refined
        // to 0.5° then 0.05°.
        let step = 5f64.to_radians();
        let grid: Vec<f64> = (0..36).map(|k| fit(k as f64 * step)).collect();
        if grid.iter().all(|&g| g <= self.tolerance) {
            // Every plane through the kept axis is a mirror (a solid of
            // revolution): any pair will do.
            return *axes;
        }
        let mut minima: Vec<(f64, f64)> = (0..36)
            .filter(|&k| grid[k] <= grid[(k + 35) % 36] && grid[k] <= grid[(k + 1) % 36])
            .map(|k| (grid[k], k as f64 * step))
            .collect();
        minima.sort_by(|a, b| a.0.total_cmp(&b.0));
        minima.truncate(4);
        let mut best: Option<(u32, f64, f64)> = None;
        let l = self.scale;
        for &(f0, t0) in &minima {
            let mut m = (f0, t0);
            // The grid point is within half a step of the minimum.
            for fine in [step / 10.0, step / 100.0] {
                let c = m.1;
                for k in -5..=5 {
                    let t = c + k as f64 * fine;
                    let f = fit(t);
                    if f < m.0 {
                        m = (f, t);
                    }
                }
            }
            if m.0 > self.tolerance {
                continue;
            }
            let a = turned(m.1).0;
            let (order, _) = self.rotational_order(&a);
            let w = self.width(&a);
            let better = match best {
                None => true,
                Some((o, bw, _)) => order > o || (order == o && w < bw - 1e-9 * l),
            };
            if better {
                best = Some((order, w, m.1));
            }
        }
        let Some((_, _, t)) = best else {
            return *axes;
        };
        let (a, b) = turned(t);
        let mut out = *axes;
        out.set_column(i, &a);
        out.set_column(j, &b);
        out
    }

    /// All three moments equal: the first axis is the candidate of highest
    /// rotational order among the normals of the largest faces and the
    /// directions of the farthest vertices, the other two aligned about it.
    fn align_triple(&self, axes: &Matrix3<f64>) -> Matrix3<f64> {
        let mesh = self.mesh;
        let mut by_area: Vec<usize> = (0..mesh.faces.len()).collect();
        by_area.sort_by(|&a, &b| mesh.face_area(b).total_cmp(&mesh.face_area(a)));
        let mut by_reach: Vec<usize> = (0..mesh.vertices.len()).collect();
        let reach = |v: usize| (mesh.vertices[v] - self.centre).norm();
        by_reach.sort_by(|&a, &b| reach(b).total_cmp(&reach(a)));
        let mut candidates: Vec<Vector3<f64>> = Vec::new();
        let directions = by_area.iter().take(24).map(|&f| mesh.face_normal(f)).chain(
            by_reach
                .iter()
                .take(24)
                .map(|&v| mesh.vertices[v] - self.centre),
        );
        for d in directions {
            let n = d.norm();
            if n <= 0.0 {
                continue;
            }
            let d = d / n;
            if candidates.len() < 8 && candidates.iter().all(|c| c.dot(&d).abs() < 0.9998) {
                candidates.push(d);
            }
        }
        let mut best: Option<(u32, f64, Vector3<f64>)> = None;
        for c in candidates {
            let (order, m) = self.rotational_order(&c);
            let better = match best {
                None => true,
                Some((o, f, _)) => order > o || (order == o && m < f),
            };
            if better {
                best = Some((order, m, c));
            }
        }
        let Some((order, _, a)) = best else {
            return *axes;
        };
        if order < 2 {
            return *axes;
        }
        // Any right-handed frame with `a` first, then align the pair.
        let helper = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let b = a.cross(&helper).normalize();
        let frame = Matrix3::from_columns(&[a, b, a.cross(&b)]);
        self.align_pair(&frame, 0)
    }
}

/// The reflection in the plane through the origin normal to `n` (unit).
fn mirror(n: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() - 2.0 * n * n.transpose()
}
