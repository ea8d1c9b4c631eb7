//! The dict of one grasp's analysis, built straight from the library's
//! `GraspAnalysis` (the hot path of `quality`: no JSON value in between).
//! Keys, presence and values are those of its serde form, which
//! `feelgrasp quality --json` prints (tests/test_quality.py compares the
//! two on every example), with the array rule of [`crate::convert`].

use feelgrasp::closure::{ThreeContact, TwistRelation, Verdict};
use feelgrasp::GraspAnalysis;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Floats as a numpy array (an empty list when there are none, as the
/// JSON rule has it).
fn floats<'py>(py: Python<'py>, x: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    if x.is_empty() {
        return Ok(PyList::empty(py).into_any());
    }
    Ok(PyArray1::from_slice(py, x).into_any())
}

/// A `(rows, width)` array of `flat` (row-major), made in one allocation.
fn matrix<'py>(py: Python<'py>, flat: &[f64], width: usize) -> PyResult<Bound<'py, PyAny>> {
    let rows = flat.len() / width;
    // SAFETY: the new array is filled at once, before Python can see it.
    let a = unsafe { PyArray2::<f64>::new(py, [rows, width], false) };
    unsafe { a.as_slice_mut()? }.copy_from_slice(flat);
    Ok(a.into_any())
}

/// Rows of six floats as a `(k, 6)` array (an empty list when none).
fn rows6<'py>(py: Python<'py>, rows: &[[f64; 6]]) -> PyResult<Bound<'py, PyAny>> {
    if rows.is_empty() {
        return Ok(PyList::empty(py).into_any());
    }
    matrix(py, rows.as_flattened(), 6)
}

/// A square matrix given as rows (`k >= 1` of them, `k` long each).
fn square<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    matrix(py, &flat, rows.len().max(1))
}

fn verdict(v: Verdict) -> Option<bool> {
    v.as_option()
}

fn plane<'py>(py: Python<'py>, t: ThreeContact) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match t {
        ThreeContact::Closed { margin } => {
            d.set_item(intern!(py, "verdict"), "closed")?;
            d.set_item(intern!(py, "margin"), margin)?;
        }
        ThreeContact::PlaneMissesCone { contact } => {
            d.set_item(intern!(py, "verdict"), "plane_misses_cone")?;
            d.set_item(intern!(py, "contact"), contact)?;
        }
        ThreeContact::NoInternalForce => d.set_item(intern!(py, "verdict"), "no_internal_force")?,
        ThreeContact::Undecided => d.set_item(intern!(py, "verdict"), "undecided")?,
    }
    Ok(d)
}

fn relation(r: TwistRelation) -> &'static str {
    match r {
        TwistRelation::Repelling => "repelling",
        TwistRelation::Reciprocal => "reciprocal",
        TwistRelation::Contrary => "contrary",
    }
}

/// The analysis as the dict `quality` returns.
pub fn analysis_to_py<'py>(py: Python<'py>, a: &GraspAnalysis) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    let contacts = PyList::empty(py);
    for c in &a.contacts {
        let k = PyDict::new(py);
        k.set_item(intern!(py, "point"), floats(py, &c.point)?)?;
        k.set_item(intern!(py, "normal"), floats(py, &c.normal)?)?;
        k.set_item(intern!(py, "mu"), c.mu)?;
        contacts.append(k)?;
    }
    d.set_item(intern!(py, "contacts"), contacts)?;
    d.set_item(intern!(py, "mu"), a.mu)?;
    d.set_item(intern!(py, "edges"), a.edges)?;
    d.set_item(intern!(py, "model"), a.model)?;
    d.set_item(intern!(py, "torsion"), a.torsion)?;
    d.set_item(intern!(py, "center"), floats(py, &a.center)?)?;
    d.set_item(intern!(py, "torque_scale"), a.torque_scale)?;
    if let Some(r) = a.rank {
        d.set_item(intern!(py, "rank"), r)?;
    }
    if let Some(r) = &a.reciprocal {
        let v = match r {
            Some(rows) if !rows.is_empty() && rows.iter().all(|r| r.len() == rows.len()) => {
                square(py, rows)?
            }
            Some(rows) => crate::convert::to_py(py, rows)?,
            None => py.None().into_bound(py),
        };
        d.set_item(intern!(py, "reciprocal"), v)?;
    }
    if let Some(p) = &a.contrary_pairs {
        let v = match p {
            Some(pairs) => PyList::new(py, pairs.iter().map(|p| p.to_vec()))?.into_any(),
            None => py.None().into_bound(py),
        };
        d.set_item(intern!(py, "contrary_pairs"), v)?;
    }
    if let Some(m) = a.mutually_contrary {
        d.set_item(intern!(py, "mutually_contrary"), m)?;
    }
    if let Some(v) = a.equilibrium {
        d.set_item(intern!(py, "equilibrium"), verdict(v))?;
    }
    if let Some(b) = &a.reciprocal_twist_basis {
        d.set_item(intern!(py, "reciprocal_twist_basis"), rows6(py, b)?)?;
    }
    if let Some(r) = &a.repelling_rays {
        let v = match r {
            Some(rays) => rows6(py, rays)?,
            None => py.None().into_bound(py),
        };
        d.set_item(intern!(py, "repelling_rays"), v)?;
    }
    if let Some(v) = a.form_closure {
        d.set_item(intern!(py, "form_closure"), verdict(v))?;
    }
    if let Some(v) = a.force_closure {
        d.set_item(intern!(py, "force_closure"), verdict(v))?;
    }
    if let Some(v) = a.force_closure_exact {
        d.set_item(intern!(py, "force_closure_exact"), verdict(v))?;
    }
    if let Some(t) = a.contact_plane {
        d.set_item(intern!(py, "contact_plane"), plane(py, t)?)?;
    }
    // The hull figures, each with its bounds when a limit stopped it.
    let bounds = |b: Option<[f64; 2]>| b.map(|b| floats(py, &b)).transpose();
    if let Some(v) = a.epsilon_l1 {
        d.set_item(intern!(py, "epsilon_l1"), v)?;
    }
    if let Some(b) = bounds(a.epsilon_l1_bounds)? {
        d.set_item(intern!(py, "epsilon_l1_bounds"), b)?;
    }
    if let Some(v) = a.epsilon_linf {
        d.set_item(intern!(py, "epsilon_linf"), v)?;
    }
    if let Some(b) = bounds(a.epsilon_linf_bounds)? {
        d.set_item(intern!(py, "epsilon_linf_bounds"), b)?;
    }
    if let Some(v) = a.volume_l1 {
        d.set_item(intern!(py, "volume_l1"), v)?;
    }
    if let Some(b) = bounds(a.volume_l1_bounds)? {
        d.set_item(intern!(py, "volume_l1_bounds"), b)?;
    }
    if let Some(s) = a.sigma_min {
        d.set_item(intern!(py, "sigma_min"), s)?;
    }
    if let Some(s) = &a.singular_values {
        d.set_item(intern!(py, "singular_values"), floats(py, s)?)?;
    }
    if let Some(t) = &a.twist_relations {
        let names: Vec<&str> = t.iter().map(|r| relation(*r)).collect();
        d.set_item(intern!(py, "twist_relations"), names)?;
    }
    if !a.errors.is_empty() {
        d.set_item(intern!(py, "errors"), a.errors.clone())?;
    }
    Ok(d.into_any())
}
