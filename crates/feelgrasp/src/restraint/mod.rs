//! Restraint: the paper's third constraint, "the screw analysis of restraint".
//! A contact without friction pushes along its normal line, the line screw
//! `N = F (n; p x n)` of eq. (1); a twist `T` of the object breaks the
//! contact if `g(N, T) > 0`, keeps it if `g(N, T) = 0` (eqs. 2-3), and the
//! contacts restrain the object when their screws are mutually contrary,
//! eq. (4). Beyond the paper's frictionless analysis come friction cones,
//! form and force closure, and the quality of a grasp.
//!
//! - [`screw`]: twists, wrenches, line screws and the reciprocal product;
//! - [`contact`]: contacts and contact models (frictionless, hard, soft);
//! - [`cone`]: friction cones, the tangent basis and the linearised edges;
//! - [`grasp`]: a grasp (contacts, friction cones, centre and torque scale)
//!   and its primitive wrenches;
//! - [`closure`]: contrary pairs, eq. (4), compatible twists, form closure,
//!   force closure (LP and SOCP), the forces that hold a load;
//! - [`quality`]: the Ferrari–Canny epsilon (L1 and Linf), the L1 hull
//!   volume and grasp-matrix singular values, by an exact 6-D method;
//! - [`analysis`]: all of the above for one grasp, as one report;
//! - [`metric_names`]: the names of its figures, as `--metrics` takes them;
//! - [`examples`]: the built-in reference grasps;
//! - [`linalg`]: numerical rank and subspace bases, with capped SVDs;
//! - [`error`]: why a grasp or a quality figure was refused.

pub mod analysis;
pub mod closure;
pub mod cone;
pub mod contact;
pub mod error;
pub mod examples;
pub mod grasp;
pub mod linalg;
pub mod metric_names;
pub mod quality;
pub mod screw;
