//! The one error type of the object module.

/// What went wrong while loading, checking or analysing a mesh. Each variant
/// names the mesh (its file path or built-in name) and the problem.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ObjectError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than the loader accepts.
    #[error("{file}: the file is {size} bytes, more than the limit of {limit} bytes")]
    TooLarge {
        /// The file.
        file: String,
        /// Its size in bytes.
        size: u64,
        /// The limit in bytes.
        limit: u64,
    },
    /// The format could not be told from the name or the contents.
    #[error("{file}: unknown mesh format (expected .obj, .stl or .ply)")]
    UnknownFormat {
        /// The file.
        file: String,
    },
    /// The parser rejected the file.
    #[error("{file}: malformed {format} file: {problem}")]
    Parse {
        /// The file.
        file: String,
        /// `OBJ`, `STL` or `PLY`.
        format: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The mesh has no triangles.
    #[error("{file}: the mesh has no triangles")]
    Empty {
        /// The mesh.
        file: String,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{file}: vertex {vertex} has a non-finite coordinate ({value})")]
    NonFinite {
        /// The mesh.
        file: String,
        /// The vertex index.
        vertex: usize,
        /// The offending value, as text.
        value: String,
    },
    /// A vertex coordinate too large for the analysis.
    #[error("{file}: vertex {vertex} has a coordinate of {value:e} m, beyond the {limit:e} m the analysis accepts (volumes and inertia take up to the fifth power of lengths and would overflow); are the units right (--units, --scale)?")]
    OutOfRange {
        /// The mesh.
        file: String,
        /// The vertex index.
        vertex: usize,
        /// The coordinate (m).
        value: f64,
        /// The limit (m).
        limit: f64,
    },
    /// A figure of the analysis overflowed double precision.
    #[error("{file}: `{field}` overflows double precision: the mesh (check --units and --scale) or the density is too large")]
    Overflow {
        /// The mesh.
        file: String,
        /// The figure, as named in the analysis.
        field: &'static str,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{file}: face {face} refers to vertex {index}, but there are only {count} vertices")]
    BadIndex {
        /// The mesh.
        file: String,
        /// The face index.
        face: usize,
        /// The bad vertex index.
        index: u64,
        /// The number of vertices.
        count: usize,
    },
    /// Every face has zero area.
    #[error("{file}: all {faces} faces have zero area; there is no surface to analyse")]
    ZeroArea {
        /// The mesh.
        file: String,
        /// The number of faces.
        faces: usize,
    },
    /// Some edges are shared by more than two faces.
    #[error("{file}: {count} non-manifold edges (shared by more than two faces), e.g. edge {edge:?} shared by faces {faces:?}; the surface cannot be oriented or measured")]
    NonManifold {
        /// The mesh.
        file: String,
        /// How many such edges.
        count: usize,
        /// One such edge (vertex indices after welding).
        edge: [u32; 2],
        /// The faces (input indices) that share it.
        faces: Vec<usize>,
    },
    /// A component cannot be given a consistent winding (a Moebius-like band).
    #[error("{file}: the surface is not orientable: faces {faces:?} cannot be wound consistently with their neighbours")]
    NonOrientable {
        /// The mesh.
        file: String,
        /// Faces (input indices) where the contradiction was found.
        faces: Vec<usize>,
    },
    /// An unknown `builtin:` name.
    #[error("unknown built-in object {name:?}; known: {known}")]
    UnknownBuiltin {
        /// The name asked for.
        name: String,
        /// The known names, comma separated.
        known: String,
    },
    /// A parameter is out of its range.
    #[error("invalid {name}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A geometric computation failed on degenerate input.
    #[error("{file}: {what} failed: {reason}")]
    Geometry {
        /// The mesh.
        file: String,
        /// The computation.
        what: &'static str,
        /// Why.
        reason: String,
    },
}

/// Shorthand for results of this module.
pub type Result<T> = std::result::Result<T, ObjectError>;

pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> ObjectError {
    ObjectError::InvalidParameter {
        name,
        reason: reason.into(),
    }
}
