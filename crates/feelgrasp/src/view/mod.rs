//! The 3-D view of a plan (`feelgrasp view`, and `--html` on `plan`, `feel`
//! and `batch`): one self-contained HTML page with the object on its table,
//! the hand at each grasp (switchable), the contacts with their normals,
//! friction cones and forces, the taxels coloured by pressure when `feel`
//! read them, the workspace and collision space as point clouds that can be
//! switched on, and the elimination funnel as a chart. The same scene is
//! what [`crate::export::gltf`] writes for other viewers.
//!
//! - [`input`]: what a view reads (a plan, `feel.json`);
//! - [`scene`]: the view's data ([`Page`], [`Scene`], [`GraspView`], ...);
//! - [`build`]: the data from a plan, the object's mesh and the hand model;
//! - [`html`](mod@html): the page, with three.js embedded (docs/view.md).
//!
//! ```no_run
//! use feelgrasp::view::{build, html, PlanInput, SceneInput, ViewOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // The hand and the object the plan was made with (here the built-ins).
//! let hand = feelgrasp::hand::Pamh::builtin().model;
//! let mesh = feelgrasp::object::builtins::builtin("vase")?;
//! let plan = PlanInput::read("plan/".as_ref())?;
//! let input = SceneInput { plan: &plan, mesh: &mesh, feel: None, name: None };
//! let opts = ViewOptions::default();
//! let scene = build::scene(&input, &hand, &opts)?;
//! let page = build::page("my plan", &hand, vec![scene], &opts)?;
//! std::fs::write("plan.html", html(&page)?)?;
//! # Ok(()) }
//! ```

pub mod build;
pub mod html;
pub mod input;
pub mod scene;

pub use build::{SceneInput, ViewOptions};
pub use html::html;
pub use input::{FeelInput, PlanInput};
pub use scene::{
    ContactView, GraspKind, GraspView, HandView, LinkView, MeshData, Page, Scene, TaxelView,
};
