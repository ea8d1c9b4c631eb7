//! How library errors become Python exceptions: bad input is a
//! `ValueError` (a missing file a `FileNotFoundError`) carrying the
//! library's message; anything else a `RuntimeError`.

use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::PyErr;

/// A `ValueError` with this message.
pub fn bad(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A `RuntimeError` with this message (a failure that is not the input's).
pub fn failed(msg: impl Into<String>) -> PyErr {
    PyRuntimeError::new_err(msg.into())
}

/// A `FileNotFoundError` naming the argument and the file.
pub fn missing(arg: &str, path: &str) -> PyErr {
    PyFileNotFoundError::new_err(format!("{arg}: no such file: {path}"))
}

/// Rewrites the grasp fields the library names (`contacts[2].point`) as
/// the arguments of `quality` (`points[2]`; of grasp `g` of
/// `quality_many`, `points[g, 2]`), so that a message names what the
/// caller passed.
pub fn grasp_fields_as_arguments(msg: &str, grasp: Option<usize>) -> String {
    let prefix = grasp.map_or(String::new(), |g| format!("{g}, "));
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg;
    while let Some(at) = rest.find("contacts[") {
        out.push_str(&rest[..at]);
        let after = &rest[at + "contacts[".len()..];
        let digits = after.chars().take_while(char::is_ascii_digit).count();
        let tail = &after[digits..];
        let field = [".point", ".normal", ".mu"]
            .into_iter()
            .find(|f| tail.starts_with(&format!("]{f}")));
        match field {
            Some(f) if digits > 0 => {
                let arg = match f {
                    ".point" => "points",
                    ".normal" => "normals",
                    _ => "mu",
                };
                out.push_str(&format!("{arg}[{prefix}{}]", &after[..digits]));
                rest = &tail[1 + f.len()..];
            }
            _ => {
                out.push_str("contacts[");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out.replace("field `contacts`", "argument `points`")
}
