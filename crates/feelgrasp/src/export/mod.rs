//! Exports of a plan for other tools: MuJoCo scenes of its grasps
//! ([`mjcf`]), built from the plan as written ([`plan_file`]), with the
//! object as convex pieces ([`decompose`]). docs/validation.md documents
//! the scenes and how `validate/` runs them.

pub mod decompose;
pub mod error;
pub mod gltf;
pub mod mjcf;
pub mod mjcf_hand;
pub mod plan_file;
mod xml;

pub use decompose::{convex_pieces, ConvexPiece, Decomposition, DecompositionOptions};
pub use error::ExportError;
pub use mjcf::{mjcf_scenes, SceneInfo, SceneOptions, SceneSet};
pub use plan_file::PlanFile;
