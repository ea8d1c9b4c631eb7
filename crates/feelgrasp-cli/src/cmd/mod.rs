pub mod analyze;
pub mod hand;
mod hand_forces;
mod hand_ik;
mod hand_input;
pub mod quality;
mod quality_table;
