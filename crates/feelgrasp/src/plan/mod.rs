//! The planner: the paper's process of elimination, end to end. Of the
//! countless ways to grasp an object it keeps those that pass the goal,
//! the object, the screw analysis and the hand, ranks the survivors and
//! returns a few, with a report of what every stage eliminated and why.
//!
//! The stages, in order ([`PlanReport::stages`]):
//!
//! 1. `object` — the seed's limits: the object's weight within the arm's
//!    payload (3 lb) and its least width within the hand's span;
//! 2. `candidates` — contact sites on patches, round necks, round the
//!    centre of gravity, on the inner faces of holes ([`candidates`]);
//! 3. `pairs` and `thirds` — the opposed pair, then the third contact
//!    ([`tuples`]);
//! 4. `restraint` — the goal's test in the object frame ([`restraint_stage`]);
//! 5. `assignment` — contacts to fingers;
//! 6. `palm pose` — solved for the PAMH ([`palm_pamh`]), by an optimiser
//!    from several starts for any other hand ([`palm_fit`]);
//! 7. `workspace` (eqs. 5-7, voxels) and `collision space` (eqs. 8-9);
//! 8. `inverse kinematics` — every digit's surface on its contact (for
//!    `feel`, where some taxel can feel it: [`felt`]);
//! 9. `clearance` — the posed hand against the object's mesh, the table
//!    and itself;
//! 10. `forces` — the grasp-force program through the cam and lead-screw
//!     drives for each of the goal's load cases;
//! 11. `ranking` — the score of [`ranking`], best first, diverse.
//!
//! Stages 6-10 are the expensive ones: they run on the assignments best
//! first (by the score known before them) until `oversample x top` grasps
//! have passed, and count the rest as not tried.
//!
//! ```
//! use feelgrasp::object::{analyze, builtins, AnalyzeOptions};
//! use feelgrasp::plan::{plan, Gripper, PlanConfig};
//! use feelgrasp::{hand::Pamh, Goal};
//! let object = analyze(&builtins::builtin("sphere").unwrap(), &AnalyzeOptions::default()).unwrap();
//! let pamh = Pamh::builtin();
//! let mut config = PlanConfig::new(Goal::Hold);
//! config.top = 1;
//! let p = plan(&object, Gripper::Pamh(&pamh), &config).unwrap();
//! assert_eq!(p.grasps.len(), 1);
//! assert!(p.grasps[0].verdict.margin > 0.0);
//! ```

pub mod approach;
mod build;
pub mod candidates;
pub mod closing;
pub mod config;
pub mod error;
pub mod felt;
mod fit_starts;
pub mod grasp_check;
pub mod palm_fit;
pub mod palm_pamh;
pub mod palm_thumb;
mod pipeline;
pub mod ranking;
pub mod report;
pub mod restraint_stage;
pub mod schema;
mod search;
pub mod self_collision;
pub mod span;
pub mod touch;
pub mod tuples;
pub mod workspace_cache;

pub use config::{FeltRegion, FreeRegion, PlanConfig, Weights};
pub use error::PlanError;
pub use pipeline::plan;
pub use report::{PlanReport, StageReport};
pub use schema::{Plan, PlannedContact, PlannedGrasp, Pose, PLAN_SCHEMA_VERSION};

use crate::hand::{HandModel, Pamh};

/// The hand to plan for: the PAMH (its palm pose is solved in closed
/// form) or any other hand model (an optimiser).
#[derive(Debug, Clone, Copy)]
pub enum Gripper<'a> {
    /// The paper's hand.
    Pamh(&'a Pamh),
    /// Any hand, e.g. from URDF.
    Model(&'a HandModel),
}

impl<'a> Gripper<'a> {
    /// The hand model.
    pub fn model(&self) -> &'a HandModel {
        match self {
            Gripper::Pamh(p) => &p.model,
            Gripper::Model(m) => m,
        }
    }
}
