//! The drives of the hand: each joint's actuator and torque limit, and
//! whether the hand can exert the contact forces a grasp needs.

pub mod actuation;
pub mod actuator;
pub mod force_feasibility;
