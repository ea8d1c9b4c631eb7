//! `analyze`: the object's description (`feelgrasp analyze --json`), and
//! the mesh argument every object function takes: a path or
//! `builtin:NAME`, a vertex array with a face array, or anything with
//! `vertices` and `faces` (a trimesh mesh).

use std::path::Path;

use feelgrasp::object::{self, Analysis, AnalyzeOptions, LoadOptions, Mesh, ObjectError, Units};
use nalgebra::Vector3;
use pyo3::prelude::*;

use crate::args::{faces as face_array, finite, floats};
use crate::convert::to_py;
use crate::errors::{bad, missing};

/// A mesh argument, read: the mesh in metres and the spec its default
/// density comes from (`builtin:NAME` has its own).
pub struct MeshArg {
    pub mesh: Mesh,
    pub spec: String,
}

/// The library's object errors: a file that is not there is a
/// `FileNotFoundError`, the rest `ValueError`s with the library's message.
pub fn object_error(arg: &str, e: ObjectError) -> PyErr {
    match &e {
        ObjectError::Io { file, source } if source.kind() == std::io::ErrorKind::NotFound => {
            missing(arg, file)
        }
        _ => bad(format!("{arg}: {e}")),
    }
}

/// Reads the mesh argument (`mesh`, and `faces` with a vertex array) in
/// `units` times `scale`.
pub fn mesh_arg(
    mesh: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    units: &str,
    scale: f64,
) -> PyResult<MeshArg> {
    let units: Units = units.parse().map_err(|e| object_error("units", e))?;
    let scale = finite(scale, "scale")?;
    if scale <= 0.0 {
        return Err(bad(format!("scale is {scale}: must be positive")));
    }
    let load = LoadOptions { units, scale };
    let text = if mesh.hasattr("__fspath__")? {
        Some(mesh.call_method0("__fspath__")?.extract::<String>()?)
    } else {
        mesh.extract::<String>().ok()
    };
    if let Some(spec) = text {
        if faces.is_some() {
            return Err(bad(
                "faces: only with a vertex array, not with a file or builtin",
            ));
        }
        if !spec.starts_with("builtin:") && !Path::new(&spec).exists() {
            return Err(missing("mesh", &spec));
        }
        if Path::new(&spec).is_dir() {
            return Err(bad(format!("mesh: {spec} is a directory, not a mesh file")));
        }
        let m = object::load(&spec, &load).map_err(|e| object_error("mesh", e))?;
        return Ok(MeshArg { mesh: m, spec });
    }
    let (vertices, faces, name) = match faces {
        Some(f) => (mesh.clone(), f.clone(), "arrays"),
        None if mesh.hasattr("vertices")? && mesh.hasattr("faces")? => {
            (mesh.getattr("vertices")?, mesh.getattr("faces")?, "trimesh")
        }
        None => {
            return Err(bad(
                "mesh: expected a path, builtin:NAME, a trimesh mesh, or vertices (n, 3) with faces (m, 3)",
            ))
        }
    };
    let v = floats(&vertices, "vertices", &[None, Some(3)])?;
    let f = face_array(&faces, "faces", v.shape[0])?;
    if f.is_empty() {
        return Err(bad("faces: the mesh has no triangles"));
    }
    let points = v
        .data
        .chunks_exact(3)
        .map(|c| Vector3::new(c[0], c[1], c[2]))
        .collect();
    let m = Mesh::new(name, points, f).map_err(|e| object_error("mesh", e))?;
    let factor = units.factor() * scale;
    let m = if factor != 1.0 { m.scaled(factor) } else { m };
    Ok(MeshArg {
        mesh: m,
        spec: name.to_string(),
    })
}

/// Issues the analysis' warnings as Python `UserWarning`s (the CLI prints
/// them on standard error).
pub fn warn(py: Python<'_>, a: &Analysis) -> PyResult<()> {
    for w in &a.warnings {
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        let text = std::ffi::CString::new(format!("feelgrasp: {w}")).unwrap_or_default();
        PyErr::warn(py, &category, &text, 1)?;
    }
    Ok(())
}

/// The object's description: the dict `feelgrasp analyze --json` prints.
#[pyfunction]
#[pyo3(signature = (mesh, faces=None, *, units="m", scale=1.0, density=None,
                    site_spacing=0.02, max_sites=200, max_poses=None, seed=0))]
#[allow(clippy::too_many_arguments)]
pub fn analyze<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    faces: Option<&Bound<'py, PyAny>>,
    units: &str,
    scale: f64,
    density: Option<f64>,
    site_spacing: f64,
    max_sites: usize,
    max_poses: Option<usize>,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    if !(site_spacing.is_finite() && site_spacing > 0.0) {
        return Err(bad(format!(
            "site_spacing is {site_spacing}: must be a positive number of metres"
        )));
    }
    if max_poses == Some(0) {
        return Err(bad("max_poses: must be at least 1"));
    }
    let m = mesh_arg(mesh, faces, units, scale)?;
    let density = match density {
        Some(d) => finite(d, "density")?,
        None => object::builtins::default_density(&m.spec).map_err(|e| object_error("mesh", e))?,
    };
    let mut opts = AnalyzeOptions {
        density,
        seed,
        ..Default::default()
    };
    opts.sites.spacing = site_spacing;
    opts.sites.max_sites = max_sites;
    opts.resting.max_poses = max_poses;
    let analysis = py
        .detach(|| object::analyze(&m.mesh, &opts))
        .map_err(|e| object_error("mesh", e))?;
    warn(py, &analysis)?;
    to_py(py, &analysis)
}
