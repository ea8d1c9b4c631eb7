//! The full restraint analysis of one grasp, as one plain report: the
//! paper's frictionless screw analysis, form and force closure, and quality.

use nalgebra::{DMatrix, Vector3};
use serde::Serialize;

use crate::closure::{
    compatible_twists, contrary_pairs, force_closure_socp, form_closure, mutually_contrary,
    reciprocal_matrix, ClosureTest, ScrewScale, Verdict,
};
use crate::contact::ContactModel;
use crate::grasp::Grasp;
use crate::linalg::rank;
use crate::quality;
use crate::screw::Screw;

/// Which parts of the analysis to compute (all by default).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalysisOptions {
    /// A twist `(w; v)` about the object-frame origin to classify against
    /// every contact as repelling, reciprocal or contrary (paper eqs. 2-3).
    pub twist: Option<Screw>,
    /// Reciprocal products, contrary pairs, eq. (4), compatible twists.
    pub screw: bool,
    /// Rank of the wrench matrix the verdict uses.
    pub rank: bool,
    /// First-order form closure (LP).
    pub form_closure: bool,
    /// Force closure with the linearised cones (from epsilon L1).
    pub force_closure: bool,
    /// Force closure with the exact cones (SOCP).
    pub exact_cone: bool,
    /// The contact-plane test of three hard fingers: closed with a margin,
    /// or which contact's cone the plane misses, or no internal force.
    pub contact_plane: bool,
    /// Epsilon L1.
    pub epsilon_l1: bool,
    /// Epsilon Linf.
    pub epsilon_linf: bool,
    /// Volume of the L1 hull.
    pub volume_l1: bool,
    /// Grasp-matrix singular values.
    pub sigma: bool,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            twist: None,
            screw: true,
            rank: true,
            form_closure: true,
            force_closure: true,
            exact_cone: true,
            contact_plane: true,
            epsilon_l1: true,
            epsilon_linf: true,
            volume_l1: true,
            sigma: true,
        }
    }
}

impl AnalysisOptions {
    /// Nothing selected; switch on what you need.
    pub fn none() -> Self {
        AnalysisOptions {
            twist: None,
            screw: false,
            rank: false,
            form_closure: false,
            force_closure: false,
            exact_cone: false,
            contact_plane: false,
            epsilon_l1: false,
            epsilon_linf: false,
            volume_l1: false,
            sigma: false,
        }
    }
}

/// A twist or wrench as `[s; s0]`.
fn six(s: &Screw) -> [f64; 6] {
    let v = s.to_vector();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// The report of [`analyze`]; absent parts were not asked for. Screws are
/// `[s; s0]` about the object-frame origin; twists are `[w; v]`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct GraspAnalysis {
    /// Number of contacts.
    pub contacts: usize,
    /// Contact model name.
    pub model: &'static str,
    /// Friction coefficient of the grasp.
    pub mu: f64,
    /// Cone edges.
    pub edges: usize,
    /// Reference point of moments.
    pub center: [f64; 3],
    /// Torque scale `L`.
    pub torque_scale: f64,
    /// Rank of the wrench matrix the verdict used: the line screws when
    /// frictionless, the primitive wrenches otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rank: Option<usize>,
    /// Pairwise reciprocal products `g(N_i, N_j)` of the contact line screws.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reciprocal: Option<Vec<Vec<f64>>>,
    /// Pairs `[i, j]` with `g(N_i, N_j) < 0`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contrary_pairs: Option<Vec<[usize; 2]>>,
    /// Paper eq. (4): every pair contrary.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mutually_contrary: Option<bool>,
    /// A strictly positive equilibrium of the line screws exists (then only
    /// reciprocal twists are compatible).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equilibrium: Option<Verdict>,
    /// Orthonormal basis of the twists reciprocal to every contact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reciprocal_twist_basis: Option<Vec<[f64; 6]>>,
    /// Extreme rays of the compatible-twist cone beyond the reciprocal ones
    /// (`null` when too many contacts to enumerate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repelling_rays: Option<Option<Vec<[f64; 6]>>>,
    /// First-order form closure (frictionless).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub form_closure: Option<Verdict>,
    /// Force closure with the linearised cones (`form_closure` when frictionless).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_closure: Option<Verdict>,
    /// Force closure with the exact second-order cones.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_closure_exact: Option<Verdict>,
    /// Three hard fingers: what the plane of the contacts says
    /// (`closure::three_contact_closure`); absent for other grasps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_plane: Option<crate::closure::ThreeContact>,
    /// Ferrari–Canny epsilon, L1 (`null` if it could not be computed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_l1: Option<Option<f64>>,
    /// Ferrari–Canny epsilon, Linf.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_linf: Option<Option<f64>>,
    /// 6-volume of the L1 hull.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_l1: Option<Option<f64>>,
    /// Smallest singular value of the grasp matrix.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_min: Option<f64>,
    /// All six singular values, largest first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub singular_values: Option<Vec<f64>>,
    /// How the twist given in the options meets each contact (eqs. 2-3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub twist_relations: Option<Vec<crate::closure::TwistRelation>>,
    /// Why a figure is `null`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<String>,
}

/// Analyses `grasp`, computing the parts `options` selects.
pub fn analyze(grasp: &Grasp, options: &AnalysisOptions) -> GraspAnalysis {
    let c: Vector3<f64> = grasp.center;
    let mut out = GraspAnalysis {
        contacts: grasp.contacts.len(),
        model: grasp.model.name(),
        mu: grasp.mu,
        edges: grasp.edges,
        center: [c.x, c.y, c.z],
        torque_scale: grasp.torque_scale,
        ..GraspAnalysis::default()
    };
    let frictionless = grasp.model == ContactModel::Frictionless;
    let prepared = quality::GraspWrenches::new(grasp);
    let wrenches = prepared.points();
    if options.rank {
        let r = if frictionless {
            form_closure_rank(grasp)
        } else {
            rank(&DMatrix::from_fn(6, wrenches.len(), |r, k| wrenches[k][r]))
        };
        match r {
            Ok(r) => out.rank = Some(r),
            Err(e) => out.errors.push(format!("rank: {e}")),
        }
    }
    let scale = ScrewScale::of_grasp(grasp);
    if let Some(t) = &options.twist {
        out.twist_relations = Some(crate::closure::classify_twist(
            &grasp.line_screws(),
            t,
            &scale,
        ));
    }
    if options.screw {
        let screws = grasp.line_screws();
        let m = reciprocal_matrix(&screws);
        out.reciprocal = Some(m.row_iter().map(|r| r.iter().copied().collect()).collect());
        out.contrary_pairs = Some(
            contrary_pairs(&screws, &scale)
                .iter()
                .map(|&(i, j)| [i, j])
                .collect(),
        );
        out.mutually_contrary = Some(mutually_contrary(&screws, &scale));
        match compatible_twists(&screws, &scale) {
            Ok(cone) => {
                out.equilibrium = Some(cone.equilibrium);
                out.reciprocal_twist_basis = Some(cone.reciprocal_basis.iter().map(six).collect());
                out.repelling_rays = Some(Some(cone.repelling_rays.iter().map(six).collect()));
            }
            Err(e) => {
                out.equilibrium = Some(crate::closure::equilibrium(&screws, &scale));
                out.repelling_rays = Some(None);
                out.errors.push(format!("repelling_rays: {e}"));
            }
        }
    }
    let form: Option<ClosureTest> = (options.form_closure
        || (frictionless && options.force_closure))
        .then(|| form_closure(grasp));
    if options.form_closure {
        out.form_closure = form.map(|f| f.verdict);
    }
    let eps = (options.epsilon_l1 || options.force_closure).then(|| prepared.epsilon_l1());
    if options.epsilon_l1 {
        out.epsilon_l1 = Some(match &eps {
            Some(Ok(e)) => Some(*e),
            Some(Err(err)) => {
                out.errors.push(format!("epsilon_l1: {err}"));
                None
            }
            None => None,
        });
    }
    if options.force_closure {
        out.force_closure = Some(if frictionless {
            form.map_or(Verdict::Unknown, |f| f.verdict)
        } else {
            match &eps {
                Some(Ok(e)) => (*e > 0.0).into(),
                _ => Verdict::Unknown,
            }
        });
    }
    if options.exact_cone {
        out.force_closure_exact = Some(force_closure_socp(grasp).verdict);
    }
    if options.contact_plane && quality::three_hard_fingers(grasp) {
        out.contact_plane = Some(crate::closure::three_contact_closure(
            &grasp.contacts,
            grasp.edges,
            grasp.torque_scale,
        ));
    }
    if options.epsilon_linf {
        out.epsilon_linf = Some(
            quality::epsilon_linf(grasp)
                .map_err(|e| {
                    out.errors.push(format!("epsilon_linf: {e}"));
                })
                .ok(),
        );
    }
    if options.volume_l1 {
        out.volume_l1 = Some(
            prepared
                .volume_l1()
                .map_err(|e| {
                    out.errors.push(format!("volume_l1: {e}"));
                })
                .ok(),
        );
    }
    if options.sigma {
        match quality::grasp_singular_values(grasp) {
            Ok(s) => {
                out.sigma_min = s.last().copied();
                out.singular_values = Some(s);
            }
            Err(e) => out.errors.push(format!("singular_values: {e}")),
        }
    }
    out
}

fn form_closure_rank(grasp: &Grasp) -> Result<usize, crate::linalg::LinalgError> {
    let cols: Vec<_> = grasp
        .contacts
        .iter()
        .map(|c| grasp.wrench_of(&c.point, &c.normal))
        .collect();
    rank(&DMatrix::from_fn(6, cols.len(), |r, k| cols[k][r]))
}
