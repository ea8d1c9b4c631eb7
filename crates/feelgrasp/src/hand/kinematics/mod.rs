//! Kinematics of the hand: Paul's A matrices, forward kinematics, Jacobians,
//! points on a digit's surface, and inverse kinematics (PAMH's closed form,
//! eqs. 10-16, and damped least squares for any hand).

pub mod contact_point;
pub mod dh;
pub mod fk;
pub mod ik_dls;
pub mod ik_pad;
pub mod ik_pamh;
pub mod ik_surface;
pub mod jacobian;
