//! Python bindings of feelgrasp (`import feelgrasp`), built with maturin:
//! the restraint analysis (`quality`), the object description
//! (`object`), the hand (`hand`), and the planner and the feeling
//! (`plan`). Numbers come in as numpy arrays and go out as the CLI's
//! JSON would, lists of floats as numpy arrays (`convert`); bad input is
//! a `ValueError` naming the argument (`args`, `errors`).
//!
//! The functions that take meshes are wrapped in Python
//! (`python/feelgrasp/__init__.py`), which also accepts trimesh meshes.

mod args;
mod columns;
mod convert;
mod errors;
mod hand;
mod hand_ik;
mod kwargs;
mod object;
mod plan;
mod plan_config;
mod quality;
mod report;

use pyo3::prelude::*;

/// The native part of the `feelgrasp` package; use `feelgrasp` itself.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(quality::quality, m)?)?;
    m.add_function(wrap_pyfunction!(quality::quality_many, m)?)?;
    m.add_function(wrap_pyfunction!(object::analyze, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan::feel, m)?)?;
    m.add_class::<hand::Hand>()?;
    m.add_function(wrap_pyfunction!(quality::_rust_quality_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(quality::_rust_quality_many_seconds, m)?)?;
    Ok(())
}
