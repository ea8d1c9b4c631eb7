//! The full restraint analysis of one grasp, as one plain report: the
//! paper's frictionless screw analysis, form and force closure, and quality.

use nalgebra::{DMatrix, Vector3};
use serde::Serialize;

use crate::restraint::closure::{
    compatible_twists, contrary_pairs, force_closure_socp, form_closure, mutually_contrary,
    reciprocal_matrix, ClosureTest, ScrewScale, Verdict,
};
use crate::restraint::contact::ContactModel;
use crate::restraint::error::QualityError;
use crate::restraint::grasp::Grasp;
use crate::restraint::linalg::rank;
use crate::restraint::quality::{self, Budget, Limits};
use crate::restraint::screw::Screw;

/// Most contacts for which the pairwise figures (`reciprocal`, a `k x k`
/// matrix, and `contrary_pairs`, up to `k (k - 1) / 2` pairs) are listed:
/// a million products, about 20 MB of JSON.
pub const MAX_PAIRWISE_CONTACTS: usize = 1000;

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
    /// Facet, work and time limits of the hull figures (epsilon L1 and
    /// Linf, volume); the time limit holds for the whole analysis.
    pub limits: Limits,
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
            limits: Limits::default(),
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
            limits: Limits::default(),
        }
    }
}

/// A twist or wrench as `[s; s0]`.
fn six(s: &Screw) -> [f64; 6] {
    let v = s.to_vector();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// One contact as analysed: its unit inward normal and its own friction.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ContactReport {
    /// Contact point.
    pub point: [f64; 3],
    /// Inward unit normal (normalised).
    pub normal: [f64; 3],
    /// Friction coefficient of this contact.
    pub mu: f64,
}

/// The report of [`analyze`]; absent parts were not asked for. Screws are
/// `[s; s0]` about the object-frame origin; twists are `[w; v]`. Its first
/// keys echo the grasp with every default filled in, in the form of the
/// input (`GraspSpec`), so they can be read back as the same grasp.
#[derive(Clone, Debug, Default, Serialize)]
pub struct GraspAnalysis {
    /// The contacts.
    pub contacts: Vec<ContactReport>,
    /// Friction coefficient of the grasp.
    pub mu: f64,
    /// Cone edges.
    pub edges: usize,
    /// Contact model name.
    pub model: &'static str,
    /// Torsional friction of soft fingers (0 for the other models).
    pub torsion: f64,
    /// Reference point of moments.
    pub center: [f64; 3],
    /// Torque scale `L`.
    pub torque_scale: f64,
    /// Rank of the wrench matrix the verdict used: the line screws when
    /// frictionless, the primitive wrenches otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rank: Option<usize>,
    /// Pairwise reciprocal products `g(N_i, N_j)` of the contact line screws
    /// (`null` beyond [`MAX_PAIRWISE_CONTACTS`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reciprocal: Option<Option<Vec<Vec<f64>>>>,
    /// Pairs `[i, j]` with `g(N_i, N_j) < 0` (`null` beyond
    /// [`MAX_PAIRWISE_CONTACTS`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contrary_pairs: Option<Option<Vec<[usize; 2]>>>,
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
    pub contact_plane: Option<crate::restraint::closure::ThreeContact>,
    /// Ferrari–Canny epsilon, L1 (`null` if it could not be computed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_l1: Option<Option<f64>>,
    /// `[lower, upper]` of epsilon L1 when a limit stopped it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_l1_bounds: Option<[f64; 2]>,
    /// Ferrari–Canny epsilon, Linf.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_linf: Option<Option<f64>>,
    /// `[lower, upper]` of epsilon Linf when a limit stopped it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_linf_bounds: Option<[f64; 2]>,
    /// 6-volume of the L1 hull.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_l1: Option<Option<f64>>,
    /// `[lower, upper]` of the volume when a limit stopped it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_l1_bounds: Option<[f64; 2]>,
    /// Smallest singular value of the grasp matrix.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_min: Option<f64>,
    /// All six singular values, largest first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub singular_values: Option<Vec<f64>>,
    /// How the twist given in the options meets each contact (eqs. 2-3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub twist_relations: Option<Vec<crate::restraint::closure::TwistRelation>>,
    /// Why a figure is `null`, each entry `name: reason`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<String>,
}

/// Analyses `grasp`, computing the parts `options` selects.
pub fn analyze(grasp: &Grasp, options: &AnalysisOptions) -> GraspAnalysis {
    let budget = Budget::start(options.limits);
    let c: Vector3<f64> = grasp.center;
    let mut out = GraspAnalysis {
        contacts: grasp
            .contacts
            .iter()
            .map(|k| ContactReport {
                point: k.point.into(),
                normal: k.normal.into(),
                mu: k.mu,
            })
            .collect(),
        mu: grasp.mu,
        edges: grasp.edges,
        model: grasp.model.name(),
        torsion: match grasp.model {
            ContactModel::Soft { torsion } => torsion,
            _ => 0.0,
        },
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
        out.twist_relations = Some(crate::restraint::closure::classify_twist(
            &grasp.line_screws(),
            t,
            &scale,
        ));
    }
    if options.screw {
        let screws = grasp.line_screws();
        pairwise(&screws, &scale, &mut out);
        match compatible_twists(&screws, &scale) {
            Ok(cone) => {
                out.equilibrium = Some(cone.equilibrium);
                out.reciprocal_twist_basis = Some(cone.reciprocal_basis.iter().map(six).collect());
                out.repelling_rays = Some(Some(cone.repelling_rays.iter().map(six).collect()));
            }
            Err(e) => {
                out.equilibrium = Some(crate::restraint::closure::equilibrium(&screws, &scale));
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
    let eps =
        (options.epsilon_l1 || options.force_closure).then(|| prepared.epsilon_l1_within(&budget));
    if options.epsilon_l1 {
        if let Some(eps) = &eps {
            (out.epsilon_l1, out.epsilon_l1_bounds) = figure("epsilon_l1", eps, &mut out.errors);
        }
    }
    if options.force_closure {
        out.force_closure = Some(if frictionless {
            form.map_or(Verdict::Unknown, |f| f.verdict)
        } else {
            match &eps {
                Some(Ok(e)) => (*e > 0.0).into(),
                // Bounds decide when they keep away from zero.
                // A positive lower bound proves closure.
                Some(Err(QualityError::Stopped { lower, .. })) if *lower > 0.0 => Verdict::Yes,
                _ => Verdict::Unknown,
            }
        });
    }
    if options.exact_cone {
        out.force_closure_exact = Some(force_closure_socp(grasp).verdict);
    }
    if options.contact_plane && quality::three_hard_fingers(grasp) {
        out.contact_plane = Some(crate::restraint::closure::three_contact_closure(
            &grasp.contacts,
            grasp.edges,
            grasp.torque_scale,
        ));
    }
    if options.epsilon_linf {
        let eps = quality::epsilon_linf_within(grasp, &budget);
        (out.epsilon_linf, out.epsilon_linf_bounds) = figure("epsilon_linf", &eps, &mut out.errors);
    }
    if options.volume_l1 {
        let volume = prepared.volume_l1_within(&budget);
        (out.volume_l1, out.volume_l1_bounds) = figure("volume_l1", &volume, &mut out.errors);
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

/// A hull figure for the report: its value, or `null` with an entry in
/// `errors` naming it (and, when a limit stopped it, its bounds).
fn figure(
    name: &str,
    result: &Result<f64, QualityError>,
    errors: &mut Vec<String>,
) -> (Option<Option<f64>>, Option<[f64; 2]>) {
    match result {
        Ok(v) => (Some(Some(*v)), None),
        Err(e) => {
            errors.push(format!("{name}: {e}"));
            let bounds = match e {
                QualityError::Stopped { lower, upper, .. } => Some([*lower, *upper]),
                _ => None,
            };
            (Some(None), bounds)
        }
    }
}

/// The pairwise screw figures: the reciprocal products and contrary pairs
/// up to [`MAX_PAIRWISE_CONTACTS`] contacts (beyond, `null` with an entry in
/// `errors`), and eq. (4) for any number, without listing the pairs.
fn pairwise(screws: &[Screw], scale: &ScrewScale, out: &mut GraspAnalysis) {
    let k = screws.len();
    if k <= MAX_PAIRWISE_CONTACTS {
        let m = reciprocal_matrix(screws);
        out.reciprocal = Some(Some(
            m.row_iter().map(|r| r.iter().copied().collect()).collect(),
        ));
        let pairs: Vec<[usize; 2]> = contrary_pairs(screws, scale)
            .iter()
            .map(|&(i, j)| [i, j])
            .collect();
        out.mutually_contrary = Some(k >= 2 && pairs.len() == k * (k - 1) / 2);
        out.contrary_pairs = Some(Some(pairs));
    } else {
        let too_many = QualityError::TooLarge {
            what: "contacts for the pairwise products",
            count: k,
            limit: MAX_PAIRWISE_CONTACTS,
        };
        out.errors.push(format!("reciprocal: {too_many}"));
        out.errors.push(format!("contrary_pairs: {too_many}"));
        out.reciprocal = Some(None);
        out.contrary_pairs = Some(None);
        out.mutually_contrary = Some(mutually_contrary(screws, scale));
    }
}

fn form_closure_rank(grasp: &Grasp) -> Result<usize, crate::restraint::linalg::LinalgError> {
    let cols: Vec<_> = grasp
        .contacts
        .iter()
        .map(|c| grasp.wrench_of(&c.point, &c.normal))
        .collect();
    rank(&DMatrix::from_fn(6, cols.len(), |r, k| cols[k][r]))
}
