//! The hand: the fourth constraint of the paper, "the model of the particular
//! gripper". A [`HandModel`] (kinematic tree, collision geometry, fingers,
//! taxels, drives) is what the planner sees; [`Pamh`] builds the paper's
//! Pennsylvania Articulated Mechanical Hand, and [`urdf_in`] loads any hand
//! from URDF ([`urdf_out`] writes one). [`Workspace`] holds the workspace and
//! collision space of eqs. (5)-(9); [`actuation`] the drives and force
//! feasibility; [`collision`] the interference checks; [`clearance`] the
//! posed hand against the object, the table and itself.
//!
//! ```
//! use feelgrasp::hand::Pamh;
//! let pamh = Pamh::builtin();
//! let q = vec![0.0; pamh.model.dof()];
//! // All joints zero: each fingertip stands at L1 + L2 + L3 = 0.110 m above the palm.
//! let tip = pamh.model.fingertip(&q, 1).unwrap();
//! assert!((tip.z - 0.110).abs() < 1e-12);
//! assert_eq!(pamh.model.taxels.len(), 63);
//! ```

// Index loops read as the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod actuation;
pub mod builtin;
pub mod clearance;
pub mod collision;
pub mod contact_point;
pub mod dh;
pub mod error;
pub mod fk;
pub mod force_feasibility;
pub mod ik_dls;
pub mod ik_pad;
pub mod ik_pamh;
pub mod ik_surface;
pub mod inertia;
pub mod jacobian;
pub mod link_object;
pub mod mesh;
pub mod model;
pub mod pamh;
pub mod segment_mesh;
pub mod side;
pub mod stl;
pub mod urdf_in;
pub mod urdf_out;
pub mod voxel;
pub mod workspace;

pub use actuation::{
    Actuator, DriveResponse, DriveState, FingerForce, ForceCheck, JointServo, ServoMode,
};
pub use clearance::{ClearanceReport, HandClearance, PairClass, Proximity, Scene};
pub use contact_point::{SurfacePoint, SurfaceSpot, TipCap};
pub use error::{HandError, Result};
pub use fk::TaxelPose;
pub use ik_dls::{DlsOptions, DlsSolution, PointTarget, IK_NORMAL_TOLERANCE, IK_TOLERANCE};
pub use ik_pamh::{DigitPoint, IkAnswer, IkBranch, IkRequest, IkSolution};
pub use ik_surface::{SurfaceAnswer, SurfaceRequest, SurfaceSolution};
pub use model::{Finger, HandModel, Joint, JointKind, Link, Mimic, Pad, Shape, Taxel};
pub use pamh::{Pamh, PamhParams};
pub use voxel::{Lattice, VoxelSet};
pub use workspace::Workspace;
