//! The object: mesh loading and repair, primitives and built-in objects, mass
//! properties, resting poses, topology, volumetric shape (class, symmetry,
//! cross-sections, skeleton, necks, holes), surface curvature, patches and
//! candidate contact sites, and geometric queries.
//!
//! This is the paper's second constraint (Bajcsy, McCarthy and Trinkle 1984):
//! the representation of the object says where fingers may go. The entry
//! point is [`analyze`], which takes a [`Mesh`] (from [`load`], a primitive in
//! [`primitives`] or a [`builtins`] object) and returns an [`Analysis`].
//!
//! All lengths are metres, the object frame is the mesh's own frame, and a
//! contact site is a point on the surface with the **inward** unit normal.
//!
//! ```
//! use feelgrasp::object::{analyze, primitives, AnalyzeOptions};
//! let cube = primitives::box_mesh(nalgebra::Vector3::new(1.0, 1.0, 1.0), 4).unwrap();
//! let a = analyze(&cube, &AnalyzeOptions::default()).unwrap();
//! assert!((a.volume - 1.0).abs() < 1e-12);
//! assert_eq!(a.genus, Some(0));
//! // Sites lie on the surface and push inward.
//! let s = &a.contact_sites[0];
//! assert!((s.point.abs().max() - 0.5).abs() < 1e-12);
//! assert!(s.normal.dot(&s.point) < 0.0);
//! ```

#![allow(clippy::needless_range_loop)] // index loops read best in mesh code

pub mod analysis;
pub mod builtins;
pub mod check;
pub mod curvature;
mod error;
mod hash;
pub mod implicit;
pub mod inside_cache;
pub mod io;
pub mod mass;
mod mesh;
pub mod patches;
pub mod primitives;
pub mod queries;
pub mod resting;
pub mod sections;
pub mod shape;
pub mod sites;
pub mod size_check;
pub mod skeleton;
pub mod symmetry;
pub mod topology;

pub use analysis::{analyze, Analysis, AnalyzeOptions};
pub use error::ObjectError;
pub use io::{load, LoadOptions, Units};
pub use mesh::Mesh;
