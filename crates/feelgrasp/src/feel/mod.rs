//! Feeling: what the hand's tactile sensors say when it touches an object,
//! and what that says about the object (the paper's eqs. 14-16: "reducing
//! the tactile sensor data from the various fingers to spatial information
//! in a common reference frame").
//!
//! - [`taxels`]: each taxel's pressure from the object pressed into the
//!   skin over it (a linear elastic skin, noise and a threshold), and the
//!   contact point and normal it implies in the palm and object frames.

//! - [`mod@execute`]: a planned grasp carried out against the object's mesh:
//!   guarded closing from the preshape, then the force servo on the taxels;
//! - [`mod@equilibrium`]: whether the contacts a grasp made leave the object
//!   where it rests (the `feel` goal's test on them);
//! - [`mod@explore`]: repeated grasps, each next one where nothing was felt yet;
//! - [`executed`]: the executed grasps in the plan's schema, for the
//!   validation's MuJoCo check;
//! - [`learn`]: what the contacts say about the object (centre, axes,
//!   extents, class, hole, a surface), and how that compares with the truth;
//! - [`report`]: what `feelgrasp feel` and the Python package report of an
//!   exploration (the learnt object next to the truth).

pub mod equilibrium;
pub mod execute;
pub mod executed;
pub mod explore;
pub mod learn;
pub mod report;
pub mod taxels;

pub use equilibrium::{equilibrium, Equilibrium};
pub use execute::{execute, ExecuteOptions, Execution, FingerOutcome, FingerRun};
pub use executed::{executed_plan, ExecutedError, ExecutedGrasp, ExecutedPlan};
pub use explore::{explore, ExploreOptions, ExploreStep, PlannedStart, Strategy};
pub use taxels::{
    finger_force_and_clearance, read_finger_taxels, read_taxels, SkinModel, TaxelReading,
};
