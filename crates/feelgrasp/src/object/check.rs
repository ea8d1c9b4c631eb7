//! Checks and safe repairs of an input mesh: vertex welding, degenerate and
//! duplicate faces, non-manifold edges, consistent winding, inverted
//! orientation and components. What can be fixed safely is fixed and
//! reported in a [`MeshReport`]; what cannot is an [`ObjectError`] naming
//! the faces.

use std::collections::VecDeque;

use super::hash::{FastMap, FastSet};

use nalgebra::Vector3;
use serde::Serialize;

use super::error::{ObjectError, Result};
use super::mass;
use super::topology::{self, EdgeTable};
use super::Mesh;

/// The largest coordinate (m) the analysis accepts: a million kilometres,
/// beyond any object in any unit mistake (a metre-sized object in
/// nanometres), and small enough that the fifth powers of lengths in the
/// inertia (and the cubes in the volume) stay far inside double precision.
pub const MAX_COORDINATE: f64 = 1e9;

/// The bounding-box diagonal (m) beyond which a mesh cannot be an object to
/// grasp. The PAMH's fingers reach about 0.11 m from a palm of radius
/// 0.05 m, so its widest grasp spans about 0.3 m, and the seed's payload
/// limit of 3 pounds (1.36 kg) is a water-dense cube 0.11 m on a side; 2 m
/// leaves room for long light objects and is still ten times the hand, while
/// a millimetre file of anything over 2 mm read as metres exceeds it.
pub const GRASPABLE_DIAGONAL: f64 = 2.0;

/// Something about a mesh that is not an error but should be looked at.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum MeshWarning {
    /// The mesh is larger than anything a hand can grasp: most likely a file
    /// in millimetres (or centimetres) read as metres.
    TooLargeToGrasp {
        /// Bounding-box diagonal (m).
        diagonal: f64,
        /// [`GRASPABLE_DIAGONAL`] (m).
        limit: f64,
        /// The warning in words.
        message: String,
    },
}

impl std::fmt::Display for MeshWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshWarning::TooLargeToGrasp { message, .. } => f.write_str(message),
        }
    }
}

/// The warnings about `mesh` (in metres): today, a mesh too large to grasp.
pub fn warnings(mesh: &Mesh) -> Vec<MeshWarning> {
    let diagonal = mesh.diagonal();
    let mut out = Vec::new();
    if diagonal > GRASPABLE_DIAGONAL {
        out.push(MeshWarning::TooLargeToGrasp {
            diagonal,
            limit: GRASPABLE_DIAGONAL,
            message: format!(
                "{}: the mesh is {diagonal:.4} m across (bounding-box diagonal), more than the {GRASPABLE_DIAGONAL} m of any object a hand can grasp; if the file is in millimetres, read it with --units mm (or --units cm for centimetres)",
                mesh.name
            ),
        });
    }
    out
}

/// Refuses a coordinate beyond [`MAX_COORDINATE`], naming the vertex.
fn check_coordinates(mesh: &Mesh) -> Result<()> {
    for (i, v) in mesh.vertices.iter().enumerate() {
        if let Some(&x) = v.iter().find(|x| x.abs() > MAX_COORDINATE) {
            return Err(ObjectError::OutOfRange {
                file: mesh.name.clone(),
                vertex: i,
                value: x,
                limit: MAX_COORDINATE,
            });
        }
    }
    Ok(())
}

/// Refuses an analysis whose volumetric figures overflowed (a huge density
/// or mesh), naming the first such figure.
pub fn finite_figures(a: &super::Analysis) -> Result<()> {
    let figures: [(&'static str, bool); 8] = [
        ("volume", a.volume.is_finite()),
        ("mass", a.mass.is_finite()),
        (
            "center_of_mass",
            a.center_of_mass.iter().all(|x| x.is_finite()),
        ),
        ("inertia", a.inertia.iter().flatten().all(|x| x.is_finite())),
        (
            "principal_moments",
            a.principal_moments.iter().all(|x| x.is_finite()),
        ),
        ("surface_area", a.surface_area.is_finite()),
        ("max_radius", a.max_radius.is_finite()),
        (
            "bounding_box",
            a.bounding_box.iter().flatten().all(|x| x.is_finite()),
        ),
    ];
    match figures.iter().find(|(_, ok)| !ok) {
        Some((field, _)) => Err(ObjectError::Overflow {
            file: a.name.clone(),
            field,
        }),
        None => Ok(()),
    }
}

/// What the checks found and what was repaired.
#[derive(Debug, Clone, Serialize, PartialEq, Default)]
pub struct MeshReport {
    /// Vertices in the input.
    pub input_vertices: usize,
    /// Faces in the input.
    pub input_faces: usize,
    /// Vertices after welding (only those used by faces).
    pub vertices: usize,
    /// Faces after repair.
    pub faces: usize,
    /// Welding distance used (m).
    pub weld_tolerance: f64,
    /// Vertices merged into another within the welding distance.
    pub welded_vertices: usize,
    /// Faces dropped because two of their corners were the same vertex.
    pub degenerate_faces_removed: usize,
    /// Faces of zero area with three distinct corners, kept (removing them
    /// could open the surface) and given no weight.
    pub zero_area_faces: usize,
    /// Faces dropped as repeats of another face.
    pub duplicate_faces_removed: usize,
    /// Vertices where separate fans of faces met at a single point (a
    /// "bow tie"), each split into one vertex per fan.
    pub non_manifold_vertices_split: usize,
    /// Faces flipped to agree with their neighbours' winding.
    pub faces_reoriented: usize,
    /// Closed components whose winding was inside-out (negative volume) and
    /// were flipped.
    pub inverted_components_flipped: usize,
    /// Connected components.
    pub components: usize,
    /// Boundary loops (holes in the surface).
    pub boundary_loops: usize,
    /// Whether the repaired surface is closed (every edge has two faces).
    pub closed: bool,
    /// Whether volumetric figures are exact (closed) or estimates from the
    /// convex hull (open).
    pub volume_is_estimate: bool,
    /// Human-readable notes, one per repair or warning.
    pub notes: Vec<String>,
}

/// Welds vertices closer than `tol` (grid hashing with 27-cell look-up) and
/// drops unused ones. Returns the new mesh and the number merged.
pub fn weld(mesh: &Mesh, tol: f64) -> (Mesh, usize) {
    let n = mesh.vertices.len();
    let mut used = vec![false; n];
    for f in &mesh.faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    let cell = if tol > 0.0 { tol } else { f64::MIN_POSITIVE };
    let key = |p: &Vector3<f64>| -> [i64; 3] {
        [
            (p.x / cell).floor() as i64,
            (p.y / cell).floor() as i64,
            (p.z / cell).floor() as i64,
        ]
    };
    let mut grid: FastMap<[i64; 3], Vec<u32>> = FastMap::default();
    grid.reserve(n);
    let mut remap = vec![u32::MAX; n];
    let mut out: Vec<Vector3<f64>> = Vec::with_capacity(n);
    let mut merged = 0;
    for i in 0..n {
        if !used[i] {
            continue;
        }
        let p = mesh.vertices[i];
        let k = key(&p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[
                        k[0].saturating_add(dx),
                        k[1].saturating_add(dy),
                        k[2].saturating_add(dz),
                    ]) {
                        for &j in list {
                            if (out[j as usize] - p).norm() <= tol {
                                found = Some(j);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        match found {
            Some(j) => {
                remap[i] = j;
                merged += 1;
            }
            None => {
                let j = out.len() as u32;
                out.push(p);
                grid.entry(k).or_default().push(j);
                remap[i] = j;
            }
        }
    }
    let faces = mesh
        .faces
        .iter()
        .map(|f| {
            [
                remap[f[0] as usize],
                remap[f[1] as usize],
                remap[f[2] as usize],
            ]
        })
        .collect();
    (
        Mesh {
            vertices: out,
            faces,
            name: mesh.name.clone(),
        },
        merged,
    )
}

/// Splits every vertex whose faces form more than one fan (faces joined
/// around the vertex through shared edges) into one vertex per fan, so the
/// surface is a manifold there too. Returns how many vertices were split.
pub fn split_bow_ties(mesh: &mut Mesh) -> usize {
    let nv = mesh.vertices.len();
    let mut start = vec![0usize; nv + 1];
    for f in &mesh.faces {
        for &v in f {
            start[v as usize + 1] += 1;
        }
    }
    for i in 0..nv {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut incident = vec![0u32; start[nv]];
    for (fi, f) in mesh.faces.iter().enumerate() {
        for &v in f {
            incident[fill[v as usize]] = fi as u32;
            fill[v as usize] += 1;
        }
    }
    let mut split = 0;
    // Small reused buffers: a vertex has only a handful of faces.
    let mut by_w: Vec<(u32, usize)> = Vec::new();
    let mut root_vertex: Vec<(usize, u32)> = Vec::new();
    for v in 0..nv {
        let fans = &incident[start[v]..start[v + 1]];
        if fans.len() < 2 {
            continue;
        }
        // Join faces around v that share an edge (v, w).
        let mut uf = super::topology::UnionFind::new(fans.len());
        by_w.clear();
        for (i, &f) in fans.iter().enumerate() {
            for &w in &mesh.faces[f as usize] {
                if w as usize == v {
                    continue;
                }
                match by_w.iter().find(|(x, _)| *x == w) {
                    Some(&(_, j)) => {
                        uf.union(i, j);
                    }
                    None => by_w.push((w, i)),
                }
            }
        }
        let first = uf.find(0);
        if (1..fans.len()).all(|i| uf.find(i) == first) {
            continue;
        }
        root_vertex.clear();
        root_vertex.push((first, v as u32));
        let mut extra = false;
        for (i, &f) in fans.iter().enumerate() {
            let r = uf.find(i);
            let nvid = match root_vertex.iter().find(|(x, _)| *x == r) {
                Some(&(_, id)) => id,
                None => {
                    mesh.vertices.push(mesh.vertices[v]);
                    extra = true;
                    let id = (mesh.vertices.len() - 1) as u32;
                    root_vertex.push((r, id));
                    id
                }
            };
            if nvid != v as u32 {
                for c in mesh.faces[f as usize].iter_mut() {
                    if *c as usize == v {
                        *c = nvid;
                    }
                }
            }
        }
        if extra {
            split += 1;
        }
    }
    split
}

/// Checks and repairs `mesh`. `weld_relative` is the welding distance as a
/// fraction of the bounding-box diagonal (1e-9 is a good default for
/// exported meshes whose shared corners are bit-identical or nearly so).
pub fn repair(mesh: &Mesh, weld_relative: f64) -> Result<(Mesh, MeshReport)> {
    mesh.validate()?;
    check_coordinates(mesh)?;
    let mut report = MeshReport {
        input_vertices: mesh.vertices.len(),
        input_faces: mesh.faces.len(),
        ..Default::default()
    };
    let diag = mesh.diagonal();
    let tol = weld_relative.max(0.0) * diag;
    report.weld_tolerance = tol;
    let (welded, merged) = weld(mesh, tol);
    report.welded_vertices = merged;
    if merged > 0 {
        report.notes.push(format!(
            "welded {merged} vertices lying within {tol:.3e} m of another"
        ));
    }
    // Degenerate and duplicate faces; keep the input index of each kept face.
    let mut faces = Vec::with_capacity(welded.faces.len());
    let mut origin = Vec::with_capacity(welded.faces.len());
    let mut seen: FastSet<[u32; 3]> = FastSet::default();
    seen.reserve(welded.faces.len());
    let area_eps = (diag * 1e-12).powi(2);
    for (fi, f) in welded.faces.iter().enumerate() {
        if f[0] == f[1] || f[1] == f[2] || f[2] == f[0] {
            report.degenerate_faces_removed += 1;
            continue;
        }
        let mut key = *f;
        key.sort_unstable();
        if !seen.insert(key) {
            report.duplicate_faces_removed += 1;
            continue;
        }
        faces.push(*f);
        origin.push(fi);
    }
    let mut out = Mesh {
        vertices: welded.vertices,
        faces,
        name: mesh.name.clone(),
    };
    if report.degenerate_faces_removed > 0 {
        report.notes.push(format!(
            "removed {} faces with a repeated corner",
            report.degenerate_faces_removed
        ));
    }
    if report.duplicate_faces_removed > 0 {
        report.notes.push(format!(
            "removed {} duplicate faces",
            report.duplicate_faces_removed
        ));
    }
    if out.faces.is_empty() {
        return Err(ObjectError::ZeroArea {
            file: mesh.name.clone(),
            faces: mesh.faces.len(),
        });
    }
    report.zero_area_faces = (0..out.faces.len())
        .filter(|&f| out.face_cross(f).norm_squared() <= area_eps)
        .count();
    if report.zero_area_faces == out.faces.len() {
        return Err(ObjectError::ZeroArea {
            file: mesh.name.clone(),
            faces: mesh.faces.len(),
        });
    }
    if report.zero_area_faces > 0 {
        report.notes.push(format!(
            "{} faces have zero area (kept, given no weight)",
            report.zero_area_faces
        ));
    }
    let table = EdgeTable::new(&out);
    let nm: Vec<_> = table.non_manifold_edges().collect();
    if let Some(e) = nm.first() {
        let fs: Vec<usize> = out
            .faces
            .iter()
            .enumerate()
            .filter(|(_, f)| f.contains(&e.a) && f.contains(&e.b))
            .map(|(i, _)| origin[i])
            .collect();
        return Err(ObjectError::NonManifold {
            file: mesh.name.clone(),
            count: nm.len(),
            edge: [e.a, e.b],
            faces: fs,
        });
    }
    report.non_manifold_vertices_split = split_bow_ties(&mut out);
    if report.non_manifold_vertices_split > 0 {
        report.notes.push(format!(
            "split {} vertices where separate fans of faces touched at a point",
            report.non_manifold_vertices_split
        ));
    }
    let table = EdgeTable::new(&out);
    // Consistent winding by breadth-first search over each component.
    let nf = out.faces.len();
    let mut flip = vec![false; nf];
    let mut visited = vec![false; nf];
    let mut comp = vec![0u32; nf];
    let mut ncomp = 0u32;
    for start in 0..nf {
        if visited[start] {
            continue;
        }
        visited[start] = true;
        comp[start] = ncomp;
        let mut queue = VecDeque::from([start]);
        while let Some(f) = queue.pop_front() {
            for k in 0..3 {
                let e = &table.edges[table.face_edges[f][k] as usize];
                let Some(f1) = e.f1 else { continue };
                let (me, other) = if e.f0.0 as usize == f {
                    (e.f0, f1)
                } else {
                    (f1, e.f0)
                };
                let g = other.0 as usize;
                // Consistent neighbours traverse the shared edge in opposite
                // directions (after the flips already decided).
                let my_dir = me.1 ^ flip[f];
                let want_flip = (other.1 == me.1) ^ flip[f];
                if !visited[g] {
                    visited[g] = true;
                    comp[g] = ncomp;
                    flip[g] = want_flip;
                    queue.push_back(g);
                } else if (other.1 ^ flip[g]) == my_dir {
                    return Err(ObjectError::NonOrientable {
                        file: mesh.name.clone(),
                        faces: vec![origin[f], origin[g]],
                    });
                }
            }
        }
        ncomp += 1;
    }
    // Flip the minority within each component, so the input's own winding wins.
    let mut votes = vec![(0usize, 0usize); ncomp as usize];
    for f in 0..nf {
        let v = &mut votes[comp[f] as usize];
        if flip[f] {
            v.1 += 1
        } else {
            v.0 += 1
        }
    }
    for f in 0..nf {
        let (keep, flipped) = votes[comp[f] as usize];
        let invert = flipped > keep;
        if flip[f] != invert {
            out.faces[f].swap(1, 2);
            report.faces_reoriented += 1;
        }
    }
    if report.faces_reoriented > 0 {
        report.notes.push(format!(
            "flipped {} faces to agree with their neighbours' winding",
            report.faces_reoriented
        ));
    }
    // Inside-out closed components.
    let table = EdgeTable::new(&out);
    let (labels, nc) = topology::face_components(&out, &table);
    let mut closed_comp = vec![true; nc];
    for e in table.boundary_edges() {
        closed_comp[labels[e.f0.0 as usize] as usize] = false;
    }
    let mut vol = vec![0.0; nc];
    for f in 0..nf {
        let [a, b, c] = out.corners(f);
        vol[labels[f] as usize] += a.dot(&b.cross(&c));
    }
    // A closed component inside another with opposite winding is a cavity;
    // only flip a component when the whole solid's volume would grow.
    let total: f64 = vol.iter().sum();
    for c in 0..nc {
        if closed_comp[c] && vol[c] < 0.0 && (total < 0.0 || nc == 1) {
            for f in 0..nf {
                if labels[f] as usize == c {
                    out.faces[f].swap(1, 2);
                }
            }
            report.inverted_components_flipped += 1;
        }
    }
    if report.inverted_components_flipped > 0 {
        report.notes.push(format!(
            "{} closed components were inside-out (negative volume) and were flipped",
            report.inverted_components_flipped
        ));
    }
    let top = topology::topology(&out);
    report.components = top.components;
    report.boundary_loops = top.boundary_loops;
    report.closed = top.closed;
    report.volume_is_estimate = !top.closed || mass::signed_volume(&out) <= 0.0;
    report.vertices = top.vertices;
    report.faces = out.faces.len();
    if top.components > 1 {
        report.notes.push(format!(
            "the mesh has {} separate components",
            top.components
        ));
    }
    if !top.closed {
        report.notes.push(format!(
            "the surface is open ({} boundary loops): volume, mass and inertia are estimates from the convex hull",
            top.boundary_loops
        ));
    }
    Ok((out, report))
}
