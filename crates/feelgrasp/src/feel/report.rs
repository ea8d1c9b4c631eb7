//! What an exploration by touch found, as `feelgrasp feel --json` prints
//! it, `feel.json` holds and the Python package's `feel` returns: the
//! grasps carried out (from [`feel::explore`](fn@crate::feel::explore)), what
//! their contacts say about the object ([`feel::learn`](crate::feel::learn))
//! and that estimate against the truth from the mesh.

use serde::Serialize;

use crate::feel::learn::{
    compare, learn, CompareOptions, Comparison, LearnError, LearnOptions, ShapeEstimate,
    SupportPlane,
};
use crate::feel::{ExploreOptions, ExploreStep};
use crate::object::Analysis;
use crate::plan::PlanConfig;

/// The report of an exploration.
#[derive(Serialize)]
pub struct FeelReport {
    /// The object, as it was named.
    pub object: String,
    pub options: ExploreOptions,
    pub grasps: Vec<ExploreStep>,
    /// What the contacts say about the object.
    pub estimate: Option<ShapeEstimate>,
    /// Why there is no estimate.
    pub estimate_error: Option<String>,
    /// The estimate against the truth from the mesh.
    pub truth: Option<Comparison>,
}

/// The table the object rests on: the plane of the resting pose the
/// planner used (`cfg.rest`, else the analysis's default), if any.
pub fn support_plane(analysis: &Analysis, cfg: &PlanConfig) -> Option<SupportPlane> {
    let pose = cfg.rest.or(analysis.default_pose);
    pose.and_then(|i| analysis.resting_poses.get(i))
        .map(SupportPlane::from_pose)
}

impl FeelReport {
    /// Learns from the contacts of `grasps` (seeded with `cfg.seed`) and
    /// compares the estimate with the mesh. An estimate that cannot be
    /// learnt is the report's `estimate_error`; a failed comparison is the
    /// error.
    pub fn learn(
        object: String,
        options: ExploreOptions,
        grasps: Vec<ExploreStep>,
        analysis: &Analysis,
        cfg: &PlanConfig,
    ) -> Result<FeelReport, LearnError> {
        let contacts: Vec<([f64; 3], [f64; 3])> = grasps
            .iter()
            .flat_map(|g| g.contacts.iter().copied())
            .collect();
        let support = support_plane(analysis, cfg);
        let learn_opts = LearnOptions {
            seed: cfg.seed,
            ..LearnOptions::default()
        };
        let (estimate, estimate_error) = match learn(&contacts, support.as_ref(), &learn_opts) {
            Ok(e) => (Some(e), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let truth = match &estimate {
            Some(e) => {
                let o = CompareOptions {
                    seed: cfg.seed,
                    ..CompareOptions::default()
                };
                Some(compare(e, analysis, &o)?)
            }
            None => None,
        };
        Ok(FeelReport {
            object,
            options,
            grasps,
            estimate,
            estimate_error,
            truth,
        })
    }
}
