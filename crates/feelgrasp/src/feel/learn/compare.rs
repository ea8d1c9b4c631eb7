//! The estimate beside the truth computed from the object's mesh (used here
//! only, never by the estimate), for each of its surfaces (superquadric,
//! ring, implicit surface): the symmetric Chamfer distance between the
//! surfaces, the class and the hole by the object module's own analysis of
//! the true mesh, the volume error and the intersection over union of the
//! solids by voxel occupancy.
//!
//! - **Chamfer distance**: `n` points sampled uniformly by area on each
//!   surface, each one's distance to the other surface (not to its samples),
//!   the two means averaged, in mm.
//! - **IoU**: the centres of a `voxels`^3 grid over both solids' bounds,
//!   each inside a solid when its signed distance to the mesh is negative
//!   (pseudo-normals); `|A and B| / |A or B|`.

use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;

use super::{LearnError, ShapeEstimate};
use crate::object::queries::{sample_surface, MeshQuery};
use crate::object::shape::GrossShape;
use crate::object::{Analysis, Mesh};

/// How to compare.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CompareOptions {
    /// Samples per surface for the Chamfer distance.
    pub samples: usize,
    /// Voxels per side for the IoU.
    pub voxels: usize,
    /// Seed of the samples.
    pub seed: u64,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            samples: 4000,
            voxels: 48,
            seed: 0,
        }
    }
}

/// One reconstructed surface against the true one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfaceError {
    /// Symmetric Chamfer distance (mm).
    pub chamfer_mm: f64,
    /// Mean distance of the true surface to the estimate (mm): what was
    /// missed.
    pub truth_to_estimate_mm: f64,
    /// Mean distance of the estimate to the true surface (mm): what was
    /// made up.
    pub estimate_to_truth_mm: f64,
    /// `(V_est - V_true) / V_true`.
    pub volume_error: f64,
    /// Intersection over union of the solids.
    pub iou: f64,
}

/// The truth from the mesh and the errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The true class (the object module's analysis of the mesh).
    pub true_class: GrossShape,
    /// Whether the estimate's class is it.
    pub class_agrees: bool,
    /// Whether the true mesh has a hole (genus 1 or more).
    pub true_hole: bool,
    /// Whether the estimate says so too.
    pub hole_agrees: bool,
    /// The true centre of mass (m).
    pub true_centre: [f64; 3],
    /// Distance from the estimated centre (mm).
    pub centre_error_mm: f64,
    /// The true extents along the true principal axes, longest first (m).
    pub true_extents: [f64; 3],
    /// The true volume (m^3).
    pub true_volume: f64,
    /// The superquadric against the truth.
    pub superquadric: SurfaceError,
    /// The ring against the truth, when there is one.
    pub ring: Option<SurfaceError>,
    /// The implicit surface against the truth, when there is one.
    pub implicit: Option<SurfaceError>,
}

fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, LearnError>) -> Result<T, LearnError> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| {
        Err(LearnError::Mesh(format!(
            "{what}: the geometry query failed"
        )))
    })
}

fn mean_distance(from: &Mesh, to: &MeshQuery, n: usize, seed: u64) -> f64 {
    let s = sample_surface(from, n, seed);
    // Distances in parallel, summed in order: the same total on any
    // number of threads.
    let d: Vec<f64> = s.par_iter().map(|x| to.distance(&x.point)).collect();
    let total: f64 = d.iter().sum();
    total / s.len().max(1) as f64
}

/// One surface against the truth.
fn surface_error(
    est: &Mesh,
    truth: &Mesh,
    true_volume: f64,
    opts: &CompareOptions,
) -> Result<SurfaceError, LearnError> {
    guarded("comparing the surfaces", || {
        let mq = |m: &Mesh| MeshQuery::new(m).map_err(|e| LearnError::Mesh(e.to_string()));
        let (qe, qt) = (mq(est)?, mq(truth)?);
        let t2e = mean_distance(truth, &qe, opts.samples, opts.seed);
        let e2t = mean_distance(est, &qt, opts.samples, opts.seed.wrapping_add(1));
        let (lo_e, hi_e) = est.bounds();
        let (lo_t, hi_t) = truth.bounds();
        let (lo, hi) = (lo_e.inf(&lo_t), hi_e.sup(&hi_t));
        let n = opts.voxels.max(2);
        let step = (hi - lo) / n as f64;
        let (both, either) = (0..n * n * n)
            .into_par_iter()
            .map(|i| {
                let (a, b, c) = (i / (n * n), (i / n) % n, i % n);
                let p = lo
                    + step.component_mul(&Vector3::new(
                        a as f64 + 0.5,
                        b as f64 + 0.5,
                        c as f64 + 0.5,
                    ));
                let (ie, it) = (qe.signed_distance(&p) < 0.0, qt.signed_distance(&p) < 0.0);
                ((ie && it) as usize, (ie || it) as usize)
            })
            .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1));
        let volume = crate::object::mass::signed_volume(est);
        Ok(SurfaceError {
            chamfer_mm: 500.0 * (t2e + e2t),
            truth_to_estimate_mm: 1000.0 * t2e,
            estimate_to_truth_mm: 1000.0 * e2t,
            volume_error: (volume - true_volume) / true_volume,
            iou: if either > 0 {
                both as f64 / either as f64
            } else {
                0.0
            },
        })
    })
}

/// Compares `estimate` with the truth of `analysis` (the true object).
pub fn compare(
    estimate: &ShapeEstimate,
    analysis: &Analysis,
    opts: &CompareOptions,
) -> Result<Comparison, LearnError> {
    if opts.samples == 0 || !(2..=400).contains(&opts.voxels) {
        return Err(LearnError::BadInput(format!(
            "bad compare options {opts:?}"
        )));
    }
    let truth = &analysis.mesh;
    let com = analysis.center_of_mass;
    let true_extents = analysis.principal_axes.map(|axis| {
        let (lo, hi) =
            truth
                .vertices
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    let s = (v - com).dot(&axis);
                    (l.min(s), h.max(s))
                });
        hi - lo
    });
    let mut true_extents = true_extents;
    true_extents.sort_by(|a, b| b.total_cmp(a));
    let true_hole = analysis.genus.is_some_and(|g| g >= 1);
    let superquadric = surface_error(&estimate.superquadric_mesh, truth, analysis.volume, opts)?;
    let implicit = match &estimate.implicit {
        Some(i) => Some(surface_error(&i.mesh, truth, analysis.volume, opts)?),
        None => None,
    };
    let ring = match &estimate.ring_mesh {
        Some(m) => Some(surface_error(m, truth, analysis.volume, opts)?),
        None => None,
    };
    let true_class = analysis.shape_class.category;
    Ok(Comparison {
        true_class,
        class_agrees: estimate.class == true_class,
        true_hole,
        hole_agrees: estimate.hole.found == true_hole,
        true_centre: [com.x, com.y, com.z],
        centre_error_mm: 1000.0 * (Vector3::from(estimate.centre) - com).norm(),
        true_extents,
        true_volume: analysis.volume,
        superquadric,
        ring,
        implicit,
    })
}
