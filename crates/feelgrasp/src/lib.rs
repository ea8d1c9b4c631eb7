//! feelgrasp: grasp analysis and planning for multi-fingered hands, after
//! Bajcsy, McCarthy and Trinkle, "Feeling by Grasping" (1984).
//!
//! The paper keeps, of the countless ways to grasp an object, those that pass
//! four kinds of constraint. Each has a module:
//!
//! 1. The goal of grasping — [`goal`]: feel, hold or manipulate, and what
//!    each demands of the contacts.
//! 2. The representation of the object — [`object`]: loads and repairs
//!    meshes and describes the object (mass, resting poses, class, topology,
//!    symmetry, necks, holes, patches, contact sites).
//! 3. The screw analysis of restraint — [`restraint`]: twists and wrenches
//!    ([`screw`]), contacts and friction ([`contact`], [`grasp`]), the
//!    paper's eqs. (1)-(4), form and force closure ([`closure`]), quality
//!    ([`quality`]) and the report of all of them for one grasp
//!    ([`analysis`]). Its modules are re-exported here, so
//!    `feelgrasp::closure` is `feelgrasp::restraint::closure`.
//! 4. The model of the gripper — [`hand`]: the hand model any hand fills,
//!    PAMH built in after the paper's eqs. (5)-(16), kinematics, the
//!    workspace and collision space, the drives, URDF in and out.
//!
//! ```
//! use feelgrasp::grasp::GraspSpec;
//! let spec: GraspSpec = serde_json::from_str(r#"{"contacts":[
//!   {"point":[1,0,0],"normal":[-1,0,0]},
//!   {"point":[-0.5,0.8660254037844386,0],"normal":[0.5,-0.8660254037844386,0]},
//!   {"point":[-0.5,-0.8660254037844386,0],"normal":[0.5,0.8660254037844386,0]}],
//!   "center":[0,0,0], "torque_scale":1}"#).unwrap();
//! let grasp = spec.build().unwrap();
//! let eps = feelgrasp::quality::epsilon_l1(&grasp).unwrap();
//! assert!((eps - 0.2759).abs() < 5e-5);
//! ```

pub mod batch;
pub mod export;
pub mod feel;
pub mod goal;
pub mod hand;
pub mod object;
pub mod plan;
pub mod restraint;
pub mod view;

pub use restraint::{analysis, closure, contact, error, examples, grasp, linalg, quality, screw};

pub use analysis::{analyze, AnalysisOptions, GraspAnalysis};
pub use contact::{Contact, ContactModel};
pub use error::{GraspError, QualityError};
pub use goal::{Goal, GoalError};
pub use grasp::{Grasp, GraspSpec};

/// The README's Rust example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
mod readme {}
