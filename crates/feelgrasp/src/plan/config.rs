//! The planner's settings: the goal and what it demands, the object's
//! limits from the paper's setting, the search's budgets and the ranking's
//! weights. Every default is documented in docs/planner.md.

use nalgebra::{Vector3, Vector6};
use serde::Serialize;

use super::error::{bad, Result};
use crate::goal::Goal;
use crate::restraint::contact::ContactModel;

/// The payload of the arm that carries the hand in the paper's setting:
/// 3 lb (0.45359237 kg per lb).
pub const ARM_PAYLOAD_KG: f64 = 3.0 * 0.453_592_37;

/// Standard gravity (m/s^2).
pub const GRAVITY: f64 = 9.806_65;

/// A region of the object to keep free of contacts (the `manipulate`
/// goal's handle, the part the other person takes).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum FreeRegion {
    /// The object's handle: the surface beyond the near edge of its first
    /// hole, seen from the centre of mass (see [`super::candidates`]).
    Handle,
    /// An axis-aligned box in the object frame (m).
    Box {
        /// Lower corner.
        min: Vector3<f64>,
        /// Upper corner.
        max: Vector3<f64>,
    },
    /// A surface patch of the object analysis, by index.
    Patch {
        /// Index into the analysis' patches.
        index: usize,
    },
}

/// A region already felt: a ball in the object frame. With
/// [`PlanConfig::felt`] the `feel` goal prefers contacts outside them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeltRegion {
    /// Centre (m, object frame).
    pub centre: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

/// Weights of the ranking's terms (each term lies in [0, 1]; the score is
/// the weighted mean). See [`super::ranking`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Weights {
    /// Epsilon L1 of the contacts (the worst-case disturbance resisted).
    pub epsilon: f64,
    /// The force stage's margin: how far the drives are from their limits.
    pub force_margin: f64,
    /// Closeness of the grasp centre to a neck, or else to the centre of mass.
    pub centre: f64,
    /// The contact sites' surface: planar and low-curvature patches first.
    pub surface: f64,
    /// Joints away from their limits.
    pub joints: f64,
    /// Contacts outside the regions already felt.
    pub novelty: f64,
}

impl Weights {
    /// The default weights of a goal (docs/planner.md).
    pub fn for_goal(goal: Goal) -> Weights {
        match goal {
            Goal::Feel => Weights {
                epsilon: 0.1,
                force_margin: 0.15,
                centre: 0.1,
                surface: 0.35,
                joints: 0.15,
                novelty: 0.15,
            },
            Goal::Hold => Weights {
                epsilon: 0.3,
                force_margin: 0.25,
                centre: 0.25,
                surface: 0.1,
                joints: 0.1,
                novelty: 0.0,
            },
            Goal::Manipulate => Weights {
                epsilon: 0.3,
                force_margin: 0.3,
                centre: 0.2,
                surface: 0.1,
                joints: 0.1,
                novelty: 0.0,
            },
        }
    }

    fn values(&self) -> [(&'static str, f64); 6] {
        [
            ("weights.epsilon", self.epsilon),
            ("weights.force_margin", self.force_margin),
            ("weights.centre", self.centre),
            ("weights.surface", self.surface),
            ("weights.joints", self.joints),
            ("weights.novelty", self.novelty),
        ]
    }
}

/// Everything the planner can be told.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanConfig {
    /// Feel, hold or manipulate.
    pub goal: Goal,
    /// Coulomb friction coefficient between the digits and the object.
    pub mu: f64,
    /// How a contact transmits force (hard fingers by default).
    pub model: ContactModel,
    /// Edges of the linearised friction cones of the quality figures.
    pub edges: usize,
    /// Index of the resting pose the object stands in (most likely first);
    /// `None`: the most likely.
    pub rest: Option<usize>,
    /// How many grasps to return.
    pub top: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// Heaviest object the arm can carry (kg); the paper's 3 lb.
    pub payload: f64,
    /// Widest part the hand may grasp (m); `None`: the hand's own span.
    pub max_width: Option<f64>,
    /// Smallest normal force of every contact (N): the squeeze of `feel`,
    /// the grip that keeps contact for `hold` and `manipulate`.
    pub min_normal_force: f64,
    /// Largest normal force (N).
    pub max_normal_force: f64,
    /// `manipulate`: the task wrenches `(force; moment about the centre of
    /// mass)` in the table frame (N, N m). Empty: gravity plus a cone of
    /// disturbances ([`PlanConfig::disturbance`]).
    pub task_wrenches: Vec<Vector6<f64>>,
    /// `manipulate` without task wrenches: the disturbance added to gravity
    /// along each of the six table directions, as a fraction of the weight.
    pub disturbance: f64,
    /// `manipulate`: a region of the object no contact may touch.
    pub keep_free: Option<FreeRegion>,
    /// `feel`: regions already felt, to be avoided.
    pub felt: Vec<FeltRegion>,
    /// Ranking weights; `None`: the goal's defaults.
    pub weights: Option<Weights>,
    /// Most candidate contacts kept after the candidate stage.
    pub max_candidates: usize,
    /// Most opposed pairs kept, best first.
    pub max_pairs: usize,
    /// Most third contacts tried with each pair.
    pub thirds_per_pair: usize,
    /// Most assignments given to the palm-pose optimiser of a hand other
    /// than the PAMH (each costs milliseconds), best first.
    pub max_fits: usize,
    /// Penetration accepted between a link and the object, the table or
    /// another link (m).
    pub penetration_tolerance: f64,
    /// Voxel size of the workspace stage (m).
    pub workspace_resolution: f64,
    /// The expensive stages (clearance, forces) run best first until this
    /// many times `top` grasps are found; 0 runs them on every candidate.
    pub oversample: usize,
    /// Least difference between two returned grasps: mean contact
    /// displacement (m) ...
    pub diversity_distance: f64,
    /// ... or palm rotation (rad).
    pub diversity_angle: f64,
    /// Record each stage's time in the report. Without timings the plan is
    /// the same, byte for byte, for the same inputs and seed on any machine
    /// and any number of threads.
    pub timings: bool,
}

impl PlanConfig {
    /// The defaults for `goal`.
    pub fn new(goal: Goal) -> PlanConfig {
        PlanConfig {
            goal,
            mu: 0.5,
            model: ContactModel::Hard,
            edges: 8,
            rest: None,
            top: 5,
            seed: 0,
            payload: ARM_PAYLOAD_KG,
            max_width: None,
            min_normal_force: 0.5,
            max_normal_force: 20.0,
            task_wrenches: Vec::new(),
            disturbance: 0.5,
            keep_free: None,
            felt: Vec::new(),
            weights: None,
            max_candidates: 160,
            max_pairs: 240,
            thirds_per_pair: 12,
            max_fits: 150,
            penetration_tolerance: crate::hand::clearance::PLANNER_TOLERANCE,
            workspace_resolution: 0.004,
            oversample: 8,
            diversity_distance: 0.01,
            diversity_angle: 0.5,
            timings: true,
        }
    }

    /// The weights in force.
    pub fn weights(&self) -> Weights {
        self.weights.unwrap_or_else(|| Weights::for_goal(self.goal))
    }

    /// Checks every setting; the error names it.
    pub fn validate(&self) -> Result<()> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("must be positive and finite, got {v}")))
            }
        };
        if !(self.mu.is_finite() && (0.0..=10.0).contains(&self.mu)) {
            return Err(bad("mu", format!("must lie in [0, 10], got {}", self.mu)));
        }
        if !(3..=64).contains(&self.edges) {
            return Err(bad(
                "edges",
                format!("must lie in 3..=64, got {}", self.edges),
            ));
        }
        if let ContactModel::Soft { torsion } = self.model {
            if !(torsion.is_finite() && torsion >= 0.0) {
                return Err(bad("torsion", format!("must be >= 0, got {torsion}")));
            }
        }
        if !(1..=1000).contains(&self.top) {
            return Err(bad(
                "top",
                format!("must lie in 1..=1000, got {}", self.top),
            ));
        }
        positive("payload", self.payload)?;
        if let Some(w) = self.max_width {
            positive("max_width", w)?;
        }
        if !(self.min_normal_force.is_finite() && self.min_normal_force >= 0.0) {
            return Err(bad(
                "min_normal_force",
                format!("must be >= 0, got {}", self.min_normal_force),
            ));
        }
        positive("max_normal_force", self.max_normal_force)?;
        if self.max_normal_force <= self.min_normal_force {
            return Err(bad(
                "max_normal_force",
                format!(
                    "must exceed min_normal_force ({} N), got {} N",
                    self.min_normal_force, self.max_normal_force
                ),
            ));
        }
        for (i, w) in self.task_wrenches.iter().enumerate() {
            if !w.iter().all(|v| v.is_finite()) {
                return Err(bad("task_wrenches", format!("wrench {i} is not finite")));
            }
        }
        if !(self.disturbance.is_finite() && (0.0..=100.0).contains(&self.disturbance)) {
            return Err(bad(
                "disturbance",
                format!("must lie in [0, 100], got {}", self.disturbance),
            ));
        }
        if let Some(FreeRegion::Box { min, max }) = &self.keep_free {
            if !(min.iter().chain(max.iter()).all(|v| v.is_finite())
                && (0..3).all(|k| min[k] < max[k]))
            {
                return Err(bad(
                    "keep_free",
                    "a box needs finite corners with min < max on every axis",
                ));
            }
        }
        for (i, f) in self.felt.iter().enumerate() {
            if !(f.centre.iter().all(|v| v.is_finite()) && f.radius.is_finite() && f.radius > 0.0) {
                return Err(bad(
                    "felt",
                    format!("region {i} needs a finite centre and a positive radius"),
                ));
            }
        }
        for (field, v) in self.weights().values() {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, format!("must be >= 0, got {v}")));
            }
        }
        if self.weights().values().iter().map(|v| v.1).sum::<f64>() <= 0.0 {
            return Err(bad("weights", "at least one weight must be positive"));
        }
        for (field, v) in [
            ("max_candidates", self.max_candidates),
            ("max_pairs", self.max_pairs),
            ("thirds_per_pair", self.thirds_per_pair),
            ("max_fits", self.max_fits),
        ] {
            if !(1..=100_000).contains(&v) {
                return Err(bad(field, format!("must lie in 1..=100000, got {v}")));
            }
        }
        if !(self.penetration_tolerance.is_finite() && self.penetration_tolerance >= 0.0) {
            return Err(bad("penetration_tolerance", "must be >= 0"));
        }
        if !(self.workspace_resolution.is_finite()
            && (0.001..=0.05).contains(&self.workspace_resolution))
        {
            return Err(bad(
                "workspace_resolution",
                format!(
                    "must lie in [0.001, 0.05] m, got {}",
                    self.workspace_resolution
                ),
            ));
        }
        positive("diversity_distance", self.diversity_distance + 1e-300)?;
        positive("diversity_angle", self.diversity_angle + 1e-300)?;
        Ok(())
    }
}
