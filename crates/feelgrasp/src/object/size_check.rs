//! The size check before planning: a mesh whose bounding box is under
//! [`MIN_DIAGONAL`] or over [`MAX_DIAGONAL`] across is refused, since the
//! hand could never grasp it and its units are most likely wrong. The CLI
//! (`feelgrasp plan`, `feel`) and the Python package share it; each names
//! its own flags or keywords in the hints ([`SizeHints`]).
//!
//! ```
//! use feelgrasp::object::size_check::{check_size, SizeHints, SizeProblem};
//! use feelgrasp::object::Mesh;
//! use nalgebra::Vector3;
//! // A triangle 1 mm on a side: far too small to grasp.
//! let v = vec![Vector3::zeros(), Vector3::x() * 1e-3, Vector3::y() * 1e-3];
//! let mesh = Mesh::new("tiny", v, vec![[0, 1, 2]]).unwrap();
//! let problem = check_size(&mesh).unwrap_err();
//! assert!(matches!(problem, SizeProblem::TooSmall { .. }));
//! let hints = SizeHints {
//!     enlarge: "--scale S enlarges it",
//!     in_metres: "a file in metres needs --units m",
//!     shrink: "--scale S shrinks it",
//!     in_millimetres: "a file in millimetres needs --units mm",
//! };
//! assert!(problem.message("tiny", "m", &hints).starts_with("tiny: the mesh is only 1.414 mm"));
//! ```

use nalgebra::Vector3;

use super::Mesh;

/// Smallest bounding-box diagonal of a mesh accepted (m).
pub const MIN_DIAGONAL: f64 = 0.005;
/// Largest bounding-box diagonal accepted (m).
pub const MAX_DIAGONAL: f64 = 10.0;

/// Why a mesh's size is refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SizeProblem {
    /// The mesh has no faces, so no size.
    NoFaces,
    /// Under [`MIN_DIAGONAL`]: the bounding-box diagonal (m).
    TooSmall { diagonal: f64 },
    /// Over [`MAX_DIAGONAL`]: the bounding-box diagonal (m).
    TooLarge { diagonal: f64 },
}

/// The remedies a refusal suggests, in the words of the caller's flags or
/// keywords.
pub struct SizeHints<'a> {
    /// A small mesh read in metres: how to enlarge it.
    pub enlarge: &'a str,
    /// A small mesh read in mm or cm: how to read it in metres.
    pub in_metres: &'a str,
    /// A large mesh read in millimetres: how to shrink it.
    pub shrink: &'a str,
    /// A large mesh read in m or cm: how to read it in millimetres.
    pub in_millimetres: &'a str,
}

/// Checks the bounding-box diagonal of the mesh's faces (m).
pub fn check_size(mesh: &Mesh) -> Result<(), SizeProblem> {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for &v in mesh.faces.iter().flatten() {
        let p = mesh.vertices[v as usize];
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    let diagonal = (hi - lo).norm();
    if !diagonal.is_finite() {
        Err(SizeProblem::NoFaces)
    } else if diagonal < MIN_DIAGONAL {
        Err(SizeProblem::TooSmall { diagonal })
    } else if diagonal > MAX_DIAGONAL {
        Err(SizeProblem::TooLarge { diagonal })
    } else {
        Ok(())
    }
}

impl SizeProblem {
    /// The refusal, starting with `source` (the mesh's name), for a mesh
    /// whose numbers were read in `units` (`m`, `cm` or `mm`).
    pub fn message(&self, source: &str, units: &str, hints: &SizeHints) -> String {
        let read_as = match units {
            "mm" => "millimetres",
            "cm" => "centimetres",
            _ => "metres",
        };
        match *self {
            SizeProblem::NoFaces => format!("{source}: the mesh has no faces"),
            SizeProblem::TooSmall { diagonal } => {
                // Reading the numbers in a smaller unit only shrinks the object.
                let hint = match units {
                    "m" => hints.enlarge,
                    _ => hints.in_metres,
                };
                format!(
                    "{source}: the mesh is only {:.3} mm across (bounding-box diagonal), under {} mm: are the units right? its numbers are read as {read_as}; {hint}",
                    diagonal * 1e3,
                    MIN_DIAGONAL * 1e3
                )
            }
            SizeProblem::TooLarge { diagonal } => {
                let hint = match units {
                    "mm" => hints.shrink,
                    _ => hints.in_millimetres,
                };
                format!(
                    "{source}: the mesh is {diagonal:.1} m across (bounding-box diagonal), over {MAX_DIAGONAL} m: are the units right? its numbers are read as {read_as}; {hint}"
                )
            }
        }
    }
}
