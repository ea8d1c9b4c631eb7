//! The hand: the fourth constraint of the paper, "the model of the particular
//! gripper". A [`HandModel`] (kinematic tree, collision geometry, fingers,
//! taxels, drives) is what the planner sees; [`Pamh`] builds the paper's
//! Pennsylvania Articulated Mechanical Hand, and [`builtin`] holds the
//! built-in hands. The rest is split by role:
//!
//! - [`kinematics`]: A matrices, forward kinematics, Jacobians, surface
//!   points and inverse kinematics;
//! - [`spaces`]: the workspace and collision space of eqs. (5)-(9)
//!   ([`Workspace`]), the interference checks ([`collision`]) and the posed
//!   hand against the object, the table and itself ([`clearance`]);
//! - [`drive`]: the drives and force feasibility;
//! - [`io`]: URDF in ([`urdf_in`]) and out ([`urdf_out`]), the side file,
//!   STL and shape meshes, the links' inertia.
//!
//! Every module is also re-exported here: `hand::ik_pamh` is
//! `hand::kinematics::ik_pamh`.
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

pub mod builtin;
pub mod drive;
pub mod error;
mod finger_joints;
pub mod ik_report;
pub mod io;
pub mod kinematics;
pub mod model;
pub mod pamh;
pub mod report;
pub mod spaces;

pub use drive::{actuation, force_feasibility};
pub use io::{inertia, mesh, side, stl, urdf_in, urdf_out};
pub use kinematics::{contact_point, dh, fk, ik_dls, ik_pad, ik_pamh, ik_surface, jacobian};
pub use spaces::{
    clearance, collision, link_object, penetration, segment_mesh, skin, voxel, workspace,
};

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
