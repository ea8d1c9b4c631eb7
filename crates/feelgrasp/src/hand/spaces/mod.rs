//! The spaces of the hand: the workspace and collision space of eqs. (5)-(9)
//! as voxel sets, the interference checks between fingers, and the clearance
//! of the posed hand against the object mesh, the table and itself.

pub mod clearance;
pub mod collision;
pub mod link_object;
pub mod penetration;
pub mod segment_mesh;
pub mod skin;
pub mod voxel;
pub mod workspace;
