//! Rust values out as Python objects: a value is serialised as the CLI's
//! JSON would be (`serde_json::Value`), then built as Python objects with
//! one rule for arrays: a list of floats, or a list of equally long lists
//! of floats, becomes a `float64` numpy array; lists of whole numbers
//! (indices, pairs) and of anything else stay Python lists. The numbers
//! are the very `f64`s the CLI prints (it prints the shortest text that
//! reads back as the same `f64`).

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::Serialize;
use serde_json::Value;

use crate::errors::failed;

/// `value` serialised, then as Python objects (see the module docs).
pub fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value).map_err(|e| failed(format!("serialising: {e}")))?;
    value_to_py(py, &v)
}

/// A float if this JSON number came from an `f64`.
fn as_float(v: &Value) -> Option<f64> {
    match v {
        Value::Number(n) if n.is_f64() => n.as_f64(),
        _ => None,
    }
}

/// The floats of `list` when every element is a float.
fn floats(list: &[Value]) -> Option<Vec<f64>> {
    list.iter().map(as_float).collect()
}

/// A JSON value as Python objects.
pub fn value_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            _ if n.is_f64() => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (_, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(list) => list_to_py(py, list)?,
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, x) in map {
                d.set_item(k, value_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn list_to_py<'py>(py: Python<'py>, list: &[Value]) -> PyResult<Bound<'py, PyAny>> {
    if !list.is_empty() {
        if let Some(xs) = floats(list) {
            return Ok(PyArray1::from_slice(py, &xs).into_any());
        }
        if let Some(rows) = float_rows(list) {
            let rows: Vec<Vec<f64>> = rows;
            if let Ok(a) = PyArray2::from_vec2(py, &rows) {
                return Ok(a.into_any());
            }
        }
    }
    let items: PyResult<Vec<Bound<'py, PyAny>>> = list.iter().map(|x| value_to_py(py, x)).collect();
    Ok(PyList::new(py, items?)?.into_any())
}

/// The rows of `list` when it is a non-empty list of equally long,
/// non-empty lists of floats.
fn float_rows(list: &[Value]) -> Option<Vec<Vec<f64>>> {
    let mut width = None;
    list.iter()
        .map(|row| {
            let Value::Array(r) = row else { return None };
            if r.is_empty() || width.is_some_and(|w| w != r.len()) {
                return None;
            }
            width = Some(r.len());
            floats(r)
        })
        .collect()
}
