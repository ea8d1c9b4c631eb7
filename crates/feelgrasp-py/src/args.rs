//! Reading the arguments: numpy arrays (or anything numpy turns into an
//! array of numbers) of a given shape, checked for NaN and infinities.
//! Every error is a `ValueError` that names the argument, and the index of
//! a bad number (`points[1, 2] is NaN`).

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::bad;

/// A checked array of `f64`: its numbers (row-major) and its shape.
pub struct Floats {
    /// The numbers, in row-major order.
    pub data: Vec<f64>,
    /// The shape.
    pub shape: Vec<usize>,
}

/// `"(k, 3)"` from `[None, Some(3)]`, `"(n, k, 3)"` from `[None, None, Some(3)]`.
fn shape_text(want: &[Option<usize>]) -> String {
    let names = if want.len() == 3 {
        ["n", "k", "m"]
    } else {
        ["k", "m", "j"]
    };
    let dims: Vec<String> = want
        .iter()
        .zip(names)
        .map(|(d, name)| d.map_or(name.to_string(), |d| d.to_string()))
        .collect();
    if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    }
}

/// `arg` as a float array of shape `want` (`None`: any length). Accepts
/// float64 arrays as they are, other real or integer arrays and nested
/// lists converted to float64; refuses other dtypes, wrong shapes, NaN
/// and infinities.
pub fn floats(obj: &Bound<'_, PyAny>, arg: &str, want: &[Option<usize>]) -> PyResult<Floats> {
    let owned;
    let array = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a,
        Err(_) => {
            owned = as_float_array(obj, arg, want)?;
            owned.cast::<PyArrayDyn<f64>>().map_err(|_| {
                bad(format!(
                    "{arg}: expected an array of numbers of shape {}",
                    shape_text(want)
                ))
            })?
        }
    };
    let shape = array.shape().to_vec();
    let fits = shape.len() == want.len()
        && shape
            .iter()
            .zip(want)
            .all(|(s, w)| w.is_none_or(|w| w == *s));
    if !fits {
        return Err(bad(format!(
            "{arg}: expected shape {}, got {shape:?}",
            shape_text(want)
        )));
    }
    let data: Vec<f64> = if array.is_c_contiguous() {
        // SAFETY: the numbers are copied at once, holding the GIL; this
        // crate never borrows an argument mutably, so nothing writes them
        // meanwhile (the borrow tracking of `readonly` costs a few
        // microseconds a call, a good part of `quality`'s overhead).
        unsafe { array.as_slice() }
            .map_err(|e| bad(format!("{arg}: {e}")))?
            .to_vec()
    } else {
        array.readonly().as_array().iter().copied().collect()
    };
    if let Some(i) = data.iter().position(|x| !x.is_finite()) {
        return Err(bad(format!(
            "{arg}[{}] is {}: every number must be finite",
            index_text(i, &shape),
            data[i]
        )));
    }
    Ok(Floats { data, shape })
}

/// `numpy.asarray(obj)` as float64, refusing what is not real numbers.
fn as_float_array<'py>(
    obj: &Bound<'py, PyAny>,
    arg: &str,
    want: &[Option<usize>],
) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    let expected = || {
        format!(
            "{arg}: expected an array of numbers of shape {}",
            shape_text(want)
        )
    };
    let a = np
        .call_method1("asarray", (obj,))
        .map_err(|e| bad(format!("{}: {e}", expected())))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = a.getattr("dtype")?.str()?.to_string();
        return Err(bad(format!("{}, got dtype {dtype}", expected())));
    }
    a.call_method1("astype", ("float64",))
}

/// `1, 2` for flat index `i` of `shape`.
fn index_text(mut i: usize, shape: &[usize]) -> String {
    let mut idx = vec![0; shape.len()];
    for (k, &d) in shape.iter().enumerate().rev() {
        if d > 0 {
            idx[k] = i % d;
            i /= d;
        }
    }
    idx.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A 3-vector argument.
pub fn vec3(obj: &Bound<'_, PyAny>, arg: &str) -> PyResult<[f64; 3]> {
    let f = floats(obj, arg, &[Some(3)])?;
    Ok([f.data[0], f.data[1], f.data[2]])
}

/// A finite number argument.
pub fn finite(x: f64, arg: &str) -> PyResult<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(bad(format!("{arg} is {x}: must be a finite number")))
    }
}

/// Vertex-index triples `(m, 3)` of an integer array, each below `vertices`.
pub fn faces(obj: &Bound<'_, PyAny>, arg: &str, vertices: usize) -> PyResult<Vec<[u32; 3]>> {
    let np = obj.py().import("numpy")?;
    let a = np.call_method1("asarray", (obj,)).map_err(|e| {
        bad(format!(
            "{arg}: expected an integer array of shape (m, 3): {e}"
        ))
    })?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u") {
        let dtype = a.getattr("dtype")?.str()?.to_string();
        return Err(bad(format!(
            "{arg}: expected an integer array of shape (m, 3) (vertex indices), got dtype {dtype}"
        )));
    }
    let a = a.call_method1("astype", ("int64",))?;
    let a = a.cast::<PyArrayDyn<i64>>()?;
    let shape = a.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(bad(format!("{arg}: expected shape (m, 3), got {shape:?}")));
    }
    let data: Vec<i64> = a.readonly().as_array().iter().copied().collect();
    if let Some(i) = data
        .iter()
        .position(|&x| x < 0 || x as u64 >= vertices as u64)
    {
        return Err(bad(format!(
            "{arg}[{}] is {}: not a vertex index (there are {vertices} vertices)",
            index_text(i, &shape),
            data[i]
        )));
    }
    Ok(data
        .chunks_exact(3)
        .map(|c| [c[0] as u32, c[1] as u32, c[2] as u32])
        .collect())
}
