//! The whole description of an object, as the planner and `feelgrasp
//! analyze` use it: [`analyze`] runs the checks and every analysis of this
//! module and gathers the results in an [`Analysis`].

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::check::{self, MeshReport};
use super::curvature;
use super::error::{invalid, ObjectError, Result};
use super::mass::{self, MassProperties, DEFAULT_DENSITY};
use super::patches::{self, Patch, PatchOptions};
use super::queries::MeshQuery;
use super::resting::merge::{self as pose_merge, DroppedPoses, RestingOptions};
use super::resting::{self, RestingPose};
use super::shape::{self, ShapeDescription};
use super::sites::{self, ContactSite, SiteOptions};
use super::skeleton::{self, Hole, Neck, ProfilePoint, Skeleton};
use super::symmetry::{self, Symmetry};
use super::topology::{self, EdgeTable};
use super::Mesh;

/// Settings of [`analyze`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalyzeOptions {
    /// Uniform density (kg/m^3).
    pub density: f64,
    /// Welding distance as a fraction of the bounding-box diagonal.
    pub weld_relative: f64,
    /// Cross-section levels along each principal axis.
    pub section_levels: usize,
    /// Neck threshold: area at most this times the smaller neighbouring peak.
    pub neck_ratio: f64,
    /// Symmetry tolerance relative to L, on the 90th percentile of the
    /// moved samples' distances (raised to twice the facets' sagitta).
    pub symmetry_tolerance: f64,
    /// Surface samples used by the symmetry test.
    pub symmetry_samples: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// Patch growing.
    pub patches: PatchOptions,
    /// Contact sites.
    pub sites: SiteOptions,
    /// Merging and pruning of the resting poses.
    pub resting: RestingOptions,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            density: DEFAULT_DENSITY,
            weld_relative: 1e-9,
            section_levels: 64,
            neck_ratio: 0.6,
            symmetry_tolerance: 0.01,
            symmetry_samples: 256,
            seed: 0,
            patches: PatchOptions::default(),
            sites: SiteOptions::default(),
            resting: RestingOptions::default(),
        }
    }
}

/// Curvature summary.
#[derive(Debug, Clone, Serialize)]
pub struct CurvatureSummary {
    /// Sum of angle deficits over interior vertices (rad).
    pub total_angle_deficit: f64,
    /// `2πχ`, which the sum equals on a closed surface (discrete Gauss-Bonnet).
    pub two_pi_chi: f64,
    /// Area-weighted mean of the signed mean curvature (1/m).
    pub mean_curvature: f64,
    /// Largest `max(|κ1|, |κ2|)` at a vertex (1/m).
    pub max_abs_curvature: f64,
}

/// Cross-sections along one principal axis.
#[derive(Debug, Clone, Serialize)]
pub struct SectionProfile {
    /// The axis (unit), through the centre of mass.
    pub axis: Vector3<f64>,
    /// Spacing of the levels (m).
    pub spacing: f64,
    /// Independent cycles of the sampled Reeb graph along this axis.
    pub reeb_cycles: usize,
    /// One entry per level, from the lowest.
    pub levels: Vec<ProfilePoint>,
}

/// Everything known about the object, in SI units and the object frame.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// The mesh's name (path or built-in).
    pub name: String,
    /// Volume (m^3); from the convex hull when `volume_is_estimate`.
    pub volume: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Whether volume, mass, centre of mass and inertia are estimates from
    /// the convex hull (open or inside-out meshes).
    pub volume_is_estimate: bool,
    /// Centre of mass (m).
    pub center_of_mass: Vector3<f64>,
    /// Inertia tensor about the centre of mass, rows (kg m^2).
    pub inertia: [[f64; 3]; 3],
    /// Principal moments, ascending (kg m^2).
    pub principal_moments: [f64; 3],
    /// Principal axes `e1, e2, e3` (unit vectors, matching the moments).
    pub principal_axes: [Vector3<f64>; 3],
    /// Surface area (m^2).
    pub surface_area: f64,
    /// Largest distance from the centre of mass to the surface, L (m).
    pub max_radius: f64,
    /// Axis-aligned bounds `[min, max]` (m).
    pub bounding_box: [Vector3<f64>; 2],
    /// Gross volumetric class.
    pub shape_class: ShapeDescription,
    /// Connected components.
    pub components: usize,
    /// Boundary loops.
    pub boundary_loops: usize,
    /// Euler characteristic.
    pub euler_characteristic: i64,
    /// Genus, when defined.
    pub genus: Option<i64>,
    /// Symmetry about the principal axes.
    pub symmetry: Symmetry,
    /// Cross-section profiles along e1, e2 and e3.
    pub sections: Vec<SectionProfile>,
    /// Curve skeleton along e1; empty (no nodes, no edges) when the
    /// surface is open.
    pub skeleton: Skeleton,
    /// Necks along e1.
    pub necks: Vec<Neck>,
    /// Holes.
    pub holes: Vec<Hole>,
    /// Curvature summary.
    pub curvature: CurvatureSummary,
    /// Surface patches, best first.
    pub patches: Vec<Patch>,
    /// Candidate contact sites, best first.
    pub contact_sites: Vec<ContactSite>,
    /// Stable resting poses, merged up to symmetry and a small angle, most
    /// likely first.
    pub resting_poses: Vec<RestingPose>,
    /// The merged poses dropped below the probability floor or beyond
    /// `max_poses`.
    pub resting_poses_dropped: DroppedPoses,
    /// Index of the default resting pose (the most likely).
    pub default_pose: Option<usize>,
    /// What the checks found and repaired.
    pub mesh_report: MeshReport,
    /// Things to look at, e.g. a mesh too large to grasp ([`check::warnings`]).
    pub warnings: Vec<check::MeshWarning>,
    /// The checked and repaired mesh every figure above refers to: the
    /// face indices of [`ContactSite::face`] and of the patches are faces
    /// of this mesh (not of the input, which repair may have welded,
    /// re-wound or cleaned). Not serialised.
    #[serde(skip)]
    pub mesh: Mesh,
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

/// Checks, repairs and analyses `mesh`.
pub fn analyze(mesh: &Mesh, opts: &AnalyzeOptions) -> Result<Analysis> {
    if !(opts.density.is_finite() && opts.density > 0.0) {
        return Err(invalid(
            "density",
            format!("must be positive, got {}", opts.density),
        ));
    }
    if opts.section_levels < 3 || opts.section_levels > 4096 {
        return Err(invalid("section levels", "must be in 3..=4096"));
    }
    let (mesh, mut report) = check::repair(mesh, opts.weld_relative)?;
    let table = EdgeTable::new(&mesh);
    let top = topology::topology_with(&mesh, &table);
    // Volumetric figures: exact when closed, else from the convex hull.
    let exact = if report.volume_is_estimate {
        None
    } else {
        mass::mass_properties(&mesh, opts.density)
    };
    let mp: MassProperties = match exact {
        Some(m) => m,
        None => {
            report.volume_is_estimate = true;
            let hull = resting::convex_hull(&mesh)?;
            mass::mass_properties(&hull, opts.density).ok_or_else(|| ObjectError::Geometry {
                file: mesh.name.clone(),
                what: "mass properties",
                reason: "the convex hull has no volume (the mesh is flat)".into(),
            })?
        }
    };
    let com = mp.center_of_mass;
    let max_radius = mesh
        .faces
        .iter()
        .flatten()
        .map(|&v| (mesh.vertices[v as usize] - com).norm())
        .fold(0.0, f64::max);
    let query = MeshQuery::unsigned(&mesh)?;
    let sym_test = symmetry::SymmetryTest::new(
        &mesh,
        &table,
        &query,
        &com,
        opts.symmetry_tolerance,
        opts.symmetry_samples,
        opts.seed,
    );
    let principal = sym_test.align_axes(&mp.principal_axes, &mp.covariance_eigenvalues);
    let axes: [Vector3<f64>; 3] = [
        principal.column(0).into(),
        principal.column(1).into(),
        principal.column(2).into(),
    ];
    let sym = sym_test.symmetry(&principal);
    // Sections, skeleton, necks and holes need a closed surface.
    let mut skel = Skeleton::empty(axes[0]);
    let (mut profile, mut necks, mut holes) = (Vec::new(), Vec::new(), Vec::new());
    if top.closed {
        let mut candidates = Vec::new();
        for (k, axis) in axes.iter().enumerate() {
            let g = skeleton::reeb_graph(&mesh, &table, &com, axis, opts.section_levels);
            candidates.extend(g.holes());
            profile.push(SectionProfile {
                axis: *axis,
                spacing: g.spacing,
                reeb_cycles: g.cycles,
                levels: g.profile(),
            });
            if k == 0 {
                skel = g.skeleton();
                necks = g.necks(opts.neck_ratio);
            }
        }
        let limit = top.genus.map(|g| g.max(0) as usize);
        holes = skeleton::merge_holes(candidates, limit);
    } else {
        report
            .notes
            .push("sections, skeleton, necks and holes need a closed surface: skipped".into());
    }
    let curv = curvature::curvature(&mesh, &table);
    let area = mesh.area();
    let mean_h = (0..mesh.vertices.len())
        .map(|v| curv.mean[v] * curv.area[v])
        .sum::<f64>()
        / curv.area.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let max_k = (0..mesh.vertices.len())
        .map(|v| curv.max_abs(v))
        .fold(0.0, f64::max);
    let pts = patches::segment(&mesh, &table, &curv, max_radius, &opts.patches);
    let site_list = sites::contact_sites(&mesh, &pts, &opts.sites);
    let poses = pose_merge::resting_pose_classes(&mesh, &com, Some(&sym), &opts.resting)?;
    let (lo, hi) = mesh.bounds();
    let analysis = Analysis {
        name: mesh.name.clone(),
        volume: mp.volume,
        mass: mp.mass,
        density: mp.density,
        volume_is_estimate: report.volume_is_estimate,
        center_of_mass: com,
        inertia: rows(&mp.inertia),
        principal_moments: mp.principal_moments,
        principal_axes: axes,
        surface_area: area,
        max_radius,
        bounding_box: [lo, hi],
        shape_class: shape::classify(&mp),
        components: top.components,
        boundary_loops: top.boundary_loops,
        euler_characteristic: top.euler_characteristic,
        genus: top.genus,
        symmetry: sym,
        sections: profile,
        skeleton: skel,
        necks,
        holes,
        curvature: CurvatureSummary {
            total_angle_deficit: curv.total_deficit(),
            two_pi_chi: 2.0 * std::f64::consts::PI * top.euler_characteristic as f64,
            mean_curvature: mean_h,
            max_abs_curvature: max_k,
        },
        patches: pts,
        contact_sites: site_list,
        default_pose: (!poses.poses.is_empty()).then_some(0),
        resting_poses: poses.poses,
        resting_poses_dropped: poses.dropped,
        mesh_report: report,
        warnings: check::warnings(&mesh),
        mesh,
    };
    check::finite_figures(&analysis)?;
    Ok(analysis)
}
