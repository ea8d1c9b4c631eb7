//! Keyword arguments read one by one by name, so that functions with many
//! settings (`plan`, `feel`) can refuse an unknown keyword with its name.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::bad;

/// The keyword arguments of a call to `function`, taken as they are read.
pub struct Kwargs<'py> {
    py: Python<'py>,
    function: &'static str,
    dict: Option<Bound<'py, PyDict>>,
}

impl<'py> Kwargs<'py> {
    /// The keywords of a call to `function` (a copy: the caller's dict is
    /// left alone).
    pub fn new(
        py: Python<'py>,
        function: &'static str,
        dict: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Self> {
        Ok(Kwargs {
            py,
            function,
            dict: dict.map(|d| d.copy()).transpose()?,
        })
    }

    /// The interpreter.
    pub fn py(&self) -> Python<'py> {
        self.py
    }

    /// Keyword `name` as a str, left in place (`None` when absent).
    pub fn peek_str(&self, name: &str) -> PyResult<Option<String>> {
        let Some(d) = &self.dict else { return Ok(None) };
        match d.get_item(name)? {
            Some(v) if !v.is_none() => Ok(Some(v.str()?.to_string())),
            _ => Ok(None),
        }
    }

    /// Takes keyword `name` (`None` when absent or given as `None`).
    pub fn take_any(&mut self, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(d) = &self.dict else { return Ok(None) };
        let v = d.get_item(name)?;
        if v.is_some() {
            d.del_item(name)?;
        }
        Ok(v.filter(|v| !v.is_none()))
    }

    /// Takes keyword `name` as a `T`; a value of another type is a
    /// `ValueError` naming it.
    pub fn take<T: for<'a> FromPyObject<'a, 'py>>(
        &mut self,
        name: &str,
        what: &str,
    ) -> PyResult<Option<T>> {
        match self.take_any(name)? {
            None => Ok(None),
            Some(v) => v.extract::<T>().map(Some).map_err(|_| {
                let got = v
                    .get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default();
                bad(format!("{name}: expected {what}, got {got} {}", short(&v)))
            }),
        }
    }

    /// Fails with a `TypeError` naming the first keyword not taken.
    pub fn finish(self) -> PyResult<()> {
        if let Some(d) = self.dict {
            if let Some((k, _)) = d.iter().next() {
                return Err(PyTypeError::new_err(format!(
                    "{}() got an unexpected keyword argument {}",
                    self.function,
                    k.repr()?
                )));
            }
        }
        Ok(())
    }
}

/// The first characters of `repr(v)`.
fn short(v: &Bound<'_, PyAny>) -> String {
    let r = v.repr().map(|r| r.to_string()).unwrap_or_default();
    if r.chars().count() > 40 {
        format!("{}...", r.chars().take(40).collect::<String>())
    } else {
        r
    }
}
