//! A Gaussian-process implicit surface (Williams and Fitzgibbon, "Gaussian
//! process implicit surfaces", Gaussian Processes in Practice, 2007; Dragiev,
//! Toussaint and Gienger, "Gaussian process implicit surfaces for shape
//! estimation and grasping", ICRA 2011). A function `f` of space, negative
//! inside, is a Gaussian process with a prior mean `m` (here the fitted
//! superquadric's radial distance, so that the surface closes on it where
//! nothing was felt; a ring's distance when the ring fits better, see
//! [`super::ring`]) and a squared-exponential kernel
//! `k(x, y) = s^2 exp(-|x - y|^2 / (2 l^2))`. It is conditioned on three
//! observations per contact `p` with inward normal `n`: `f(p) = 0`,
//! `f(p + d n) = -d` (inside) and `f(p - d n) = d` (outside), each with a
//! noise of `sigma`. The posterior mean is meshed where it is zero by Naive
//! Surface Nets (the `fast-surface-nets` crate) on a regular grid; the
//! posterior standard deviation at the mesh's vertices is its uncertainty.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, Vector3};
use rayon::prelude::*;
use serde::Serialize;

use super::ring::Ring;
use super::superquadric::Superquadric;
use super::LearnError;
use crate::object::mass::signed_volume;
use crate::object::topology::topology;
use crate::object::Mesh;

/// Settings of the implicit surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImplicitOptions {
    /// Kernel length scale `l` (m).
    pub length_scale: f64,
    /// Kernel amplitude `s` (m): how far the surface may stray from the
    /// prior.
    pub amplitude: f64,
    /// Noise `sigma` of each observation (m).
    pub noise: f64,
    /// Offset `d` of the inside and outside observations (m).
    pub offset: f64,
    /// Grid cell edge (m); the grid is made coarser when it would exceed
    /// `max_cells` per side.
    pub cell: f64,
    /// Most grid cells per side.
    pub max_cells: usize,
    /// Most contacts conditioned on (every k-th beyond it): the solve is
    /// cubic in three times their number.
    pub max_contacts: usize,
}

impl Default for ImplicitOptions {
    fn default() -> Self {
        ImplicitOptions {
            length_scale: 0.01,
            amplitude: 0.005,
            noise: 0.001,
            offset: 0.003,
            cell: 0.0015,
            max_cells: 80,
            max_contacts: 400,
        }
    }
}

impl ImplicitOptions {
    fn check(&self) -> Result<(), LearnError> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if pos(self.length_scale)
            && pos(self.amplitude)
            && pos(self.noise)
            && pos(self.offset)
            && pos(self.cell)
            && (8..=400).contains(&self.max_cells)
            && (1..=2000).contains(&self.max_contacts)
        {
            Ok(())
        } else {
            Err(LearnError::BadInput(format!(
                "bad implicit options {self:?}"
            )))
        }
    }
}

/// The solid whose distance is the prior mean.
#[derive(Debug, Clone)]
pub enum Prior {
    /// A superquadric's radial distance.
    Superquadric(Superquadric),
    /// A ring's exact distance.
    Ring(Ring),
}

impl Prior {
    /// The prior mean at `x` (m, negative inside).
    pub fn distance(&self, x: &Vector3<f64>) -> f64 {
        match self {
            Prior::Superquadric(s) => s.radial_distance(x),
            Prior::Ring(r) => r.distance(x),
        }
    }
}

/// The posterior of the implicit function.
pub struct Gpis {
    inputs: Vec<Vector3<f64>>,
    alpha: DVector<f64>,
    chol: Cholesky<f64, Dyn>,
    prior: Prior,
    opts: ImplicitOptions,
}

/// The squared-exponential kernel.
fn se(a: &Vector3<f64>, b: &Vector3<f64>, o: &ImplicitOptions) -> f64 {
    let l = o.length_scale;
    o.amplitude.powi(2) * (-(a - b).norm_squared() / (2.0 * l * l)).exp()
}

impl Gpis {
    fn kernel(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        se(a, b, &self.opts)
    }

    /// The posterior mean at `x` (m, negative inside).
    pub fn mean(&self, x: &Vector3<f64>) -> f64 {
        let cut = (6.0 * self.opts.length_scale).powi(2);
        let mut f = self.prior.distance(x);
        for (i, p) in self.inputs.iter().enumerate() {
            if (x - p).norm_squared() < cut {
                f += self.alpha[i] * self.kernel(x, p);
            }
        }
        f
    }

    /// The posterior standard deviation at `x` (m).
    pub fn sd(&self, x: &Vector3<f64>) -> f64 {
        posterior_sd(&self.inputs, &self.chol, &self.opts, x)
    }
}

/// The posterior standard deviation alone: it depends on where the
/// process was observed, not on what it saw (nor on the prior's mean), so
/// it needs only the contacts' places (Rasmussen and Williams, Gaussian
/// Processes for Machine Learning, 2006, eq. 2.26). What the variance
/// strategy of [`fn@crate::feel::explore`] asks of the felt contacts.
pub struct Uncertainty {
    inputs: Vec<Vector3<f64>>,
    chol: Cholesky<f64, Dyn>,
    opts: ImplicitOptions,
}

impl Uncertainty {
    /// The posterior standard deviation at `x` (m), [`Gpis::sd`].
    pub fn sd(&self, x: &Vector3<f64>) -> f64 {
        posterior_sd(&self.inputs, &self.chol, &self.opts, x)
    }
}

fn posterior_sd(
    inputs: &[Vector3<f64>],
    chol: &Cholesky<f64, Dyn>,
    opts: &ImplicitOptions,
    x: &Vector3<f64>,
) -> f64 {
    let k = DVector::from_iterator(inputs.len(), inputs.iter().map(|p| se(x, p, opts)));
    let v = chol.l().solve_lower_triangular(&k).unwrap_or(k);
    (opts.amplitude.powi(2) - v.norm_squared()).max(0.0).sqrt()
}

/// The observation places of the contacts (each contact and a point
/// `offset` out and in along its normal) and their targets (0, -offset,
/// +offset), at most `max_contacts` contacts evenly taken.
fn observations(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    opts: &ImplicitOptions,
) -> (Vec<Vector3<f64>>, Vec<f64>) {
    let d = opts.offset;
    let mut inputs = Vec::with_capacity(3 * points.len());
    let mut targets = Vec::with_capacity(3 * points.len());
    let stride = points.len().div_ceil(opts.max_contacts).max(1);
    for (p, n) in points.iter().zip(normals).step_by(stride) {
        inputs.extend([*p, p + n * d, p - n * d]);
        targets.extend([0.0, -d, d]);
    }
    (inputs, targets)
}

/// The kernel matrix of the observations with the noise, factored.
fn factor(
    inputs: &[Vector3<f64>],
    opts: &ImplicitOptions,
) -> Result<Cholesky<f64, Dyn>, LearnError> {
    let m = inputs.len();
    let mut k = DMatrix::from_fn(m, m, |i, j| se(&inputs[i], &inputs[j], opts));
    for i in 0..m {
        k[(i, i)] += opts.noise.powi(2);
    }
    Cholesky::new(k).ok_or_else(|| {
        LearnError::Degenerate("the implicit surface's kernel matrix is singular".into())
    })
}

/// The posterior deviation of the process observed at the contacts
/// (inward normals), without a prior or a fit.
pub fn uncertainty(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    opts: &ImplicitOptions,
) -> Result<Uncertainty, LearnError> {
    opts.check()?;
    let (inputs, _) = observations(points, normals, opts);
    let chol = factor(&inputs, opts)?;
    Ok(Uncertainty {
        inputs,
        chol,
        opts: *opts,
    })
}

/// Conditions the process on the contacts (inward normals).
pub fn condition(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    prior: &Prior,
    opts: &ImplicitOptions,
) -> Result<Gpis, LearnError> {
    opts.check()?;
    let (inputs, targets) = observations(points, normals, opts);
    let m = inputs.len();
    let chol = factor(&inputs, opts)?;
    let resid = DVector::from_iterator(
        m,
        inputs
            .iter()
            .zip(&targets)
            .map(|(x, t)| t - prior.distance(x)),
    );
    if resid.iter().any(|r| !r.is_finite()) {
        return Err(LearnError::Degenerate(
            "the prior is not finite at a contact".into(),
        ));
    }
    Ok(Gpis {
        alpha: chol.solve(&resid),
        chol,
        inputs,
        prior: prior.clone(),
        opts: *opts,
    })
}

/// The meshed implicit surface.
#[derive(Debug, Clone, Serialize)]
pub struct ImplicitSurface {
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Its triangles.
    pub triangles: usize,
    /// Connected pieces.
    pub components: usize,
    /// Euler characteristic `V - E + F`.
    pub euler_characteristic: i64,
    /// Edges with more than two triangles: surface nets joins two sheets
    /// that pass through one cell at such an edge.
    pub non_manifold_edges: usize,
    /// Genus `(2c - V + E - F) / 2` for `c` pieces, when the surface has no
    /// boundary (`None` otherwise); with non-manifold edges it counts the
    /// complex as surface nets built it.
    pub genus: Option<i64>,
    /// The volume it encloses (m^3).
    pub volume: f64,
    /// The grid cell used (m).
    pub cell: f64,
    /// Mean posterior standard deviation over the vertices (m).
    pub mean_sd: f64,
    /// Largest (m).
    pub max_sd: f64,
    /// The mesh, object frame, outward wound. Not serialised.
    #[serde(skip)]
    pub mesh: Mesh,
}

/// Meshes the zero set of `gp`'s mean inside the box `lo..hi`.
pub fn mesh(gp: &Gpis, lo: Vector3<f64>, hi: Vector3<f64>) -> Result<ImplicitSurface, LearnError> {
    use fast_surface_nets::ndshape::{RuntimeShape, Shape};
    use fast_surface_nets::{surface_nets, SurfaceNetsBuffer};

    let span = hi - lo;
    let cell = gp.opts.cell.max(span.max() / gp.opts.max_cells as f64);
    // One padding cell on each side, outside (positive) by construction.
    let n: Vec<u32> = (0..3).map(|i| (span[i] / cell).ceil() as u32 + 3).collect();
    let shape = RuntimeShape::<u32, 3>::new([n[0], n[1], n[2]]);
    let origin = lo - Vector3::repeat(cell);
    let at = |i: u32| -> Vector3<f64> {
        let [x, y, z] = shape.delinearize(i);
        origin + Vector3::new(x as f64, y as f64, z as f64) * cell
    };
    let size = shape.size();
    let sdf: Vec<f32> = (0..size)
        .into_par_iter()
        .map(|i| {
            let [x, y, z] = shape.delinearize(i);
            let border =
                x == 0 || y == 0 || z == 0 || x + 1 == n[0] || y + 1 == n[1] || z + 1 == n[2];
            if border {
                cell as f32
            } else {
                gp.mean(&at(i)) as f32
            }
        })
        .collect();
    let mut buf = SurfaceNetsBuffer::default();
    surface_nets(
        &sdf,
        &shape,
        [0; 3],
        [n[0] - 1, n[1] - 1, n[2] - 1],
        &mut buf,
    );
    if buf.indices.is_empty() {
        return Err(LearnError::Degenerate(
            "the implicit surface encloses nothing".into(),
        ));
    }
    let vertices: Vec<Vector3<f64>> = buf
        .positions
        .iter()
        .map(|p| origin + Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) * cell)
        .collect();
    let faces: Vec<[u32; 3]> = buf
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let mut m = Mesh::new("implicit surface", vertices, faces)
        .map_err(|e| LearnError::Mesh(e.to_string()))?;
    if signed_volume(&m) < 0.0 {
        m.flip();
    }
    let top = topology(&m);
    let twice = 2 * top.components as i64 - top.euler_characteristic;
    let genus = top
        .genus
        .or_else(|| (top.boundary_edges == 0 && twice >= 0 && twice % 2 == 0).then_some(twice / 2));
    // The uncertainty on the surface, from at most 2000 of its vertices.
    let stride = (m.vertices.len() / 2000).max(1);
    let sds: Vec<f64> = m
        .vertices
        .par_iter()
        .step_by(stride)
        .map(|v| gp.sd(v))
        .collect();
    let mean_sd = sds.iter().sum::<f64>() / sds.len().max(1) as f64;
    let max_sd = sds.iter().cloned().fold(0.0, f64::max);
    Ok(ImplicitSurface {
        vertices: m.vertices.len(),
        triangles: m.faces.len(),
        components: top.components,
        euler_characteristic: top.euler_characteristic,
        non_manifold_edges: top.non_manifold_edges,
        genus,
        volume: signed_volume(&m),
        cell,
        mean_sd,
        max_sd,
        mesh: m,
    })
}
