pub mod analyze;
pub mod batch;
pub mod export;
pub mod feel;
pub mod hand;
mod hand_forces;
mod hand_ik;
mod hand_input;
pub mod merge;
pub mod plan;
mod plan_config;
mod plan_print;
pub mod quality;
mod quality_table;
pub mod serve;
mod summary;
#[cfg(feature = "parquet")]
mod summary_parquet;
pub mod view;
