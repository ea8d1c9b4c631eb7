//! The one error type of the hand module.

use thiserror::Error;

/// What can go wrong when building, loading or querying a hand.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum HandError {
    /// A joint vector of the wrong length.
    #[error("joint vector has {input} values, the hand has {required} joints")]
    SizeMismatch {
        /// Values given.
        input: usize,
        /// Values the model needs.
        required: usize,
    },
    /// A joint value that is NaN or infinite.
    #[error("joint {joint} has a non-finite value {value}")]
    NonFinite {
        /// Joint name.
        joint: String,
        /// The value given.
        value: f64,
    },
    /// A joint value outside its limits.
    #[error("joint {joint} = {value} rad is outside its limits [{lower}, {upper}]")]
    OutOfLimits {
        /// Joint name.
        joint: String,
        /// The value given.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A malformed hand description (URDF, side file, parameter file).
    #[error("invalid hand description: {0}")]
    Invalid(String),
    /// A URDF feature this crate does not model.
    #[error("unsupported in a hand description: {0}")]
    Unsupported(String),
    /// A reference to a finger, link, joint or taxel that does not exist.
    #[error("no {kind} named or numbered {name}")]
    NotFound {
        /// "finger", "link", "joint", ...
        kind: &'static str,
        /// What was asked for.
        name: String,
    },
    /// An error in what a side file says (as opposed to the URDF it goes with).
    #[error("side file: {0}")]
    Side(Box<HandError>),
    /// An error in a named file: the file and what is wrong in it.
    #[error("{path}: {error}")]
    InFile {
        /// The file as given.
        path: String,
        /// What is wrong.
        error: Box<HandError>,
    },
    /// An index (of a finger, digit, link, ...) outside the valid range.
    #[error("{kind} index {index} is out of range: valid {kind} indices are {start}..{end}")]
    IndexOutOfRange {
        /// "finger", "digit", "link", ...
        kind: &'static str,
        /// The index given.
        index: usize,
        /// First valid index.
        start: usize,
        /// One past the last valid index.
        end: usize,
    },
    /// A bad argument (resolution, tolerance, target) other than the above.
    #[error("bad argument: {0}")]
    BadArgument(String),
    /// A failure of the geometry library on degenerate input.
    #[error("geometry query failed: {0}")]
    Geometry(String),
}

/// Results of the hand module.
pub type Result<T> = std::result::Result<T, HandError>;

/// `Ok(())` when `index` lies in `range`, else [`HandError::IndexOutOfRange`].
pub(crate) fn check_index(
    kind: &'static str,
    index: usize,
    range: std::ops::Range<usize>,
) -> Result<()> {
    if range.contains(&index) {
        Ok(())
    } else {
        Err(HandError::IndexOutOfRange {
            kind,
            index,
            start: range.start,
            end: range.end,
        })
    }
}

impl HandError {
    /// This error, as one found in the file `path`. A side-file error keeps
    /// only its inner message: the path says which file.
    pub fn in_file(self, path: &std::path::Path) -> HandError {
        let error = match self {
            HandError::Side(inner) => inner,
            other => Box::new(other),
        };
        HandError::InFile {
            path: path.display().to_string(),
            error,
        }
    }
}

/// A JSON parse error of `what` as an [`HandError::Invalid`] that names the
/// field: serde names a missing or unknown field itself, and for any other
/// error the path of the value at the error's line and column is added
/// (`fingers[1].tip_point[2]`).
pub(crate) fn json_error(what: &str, text: &str, e: &serde_json::Error) -> HandError {
    let path = json_path_at(text, e.line(), e.column());
    let said = e.to_string();
    if path.is_empty() || e.is_eof() {
        HandError::Invalid(format!("{what}: {said}"))
    } else {
        HandError::Invalid(format!("{what}: {said} (in {path})"))
    }
}

/// One level of nesting while scanning JSON text.
enum Level {
    /// In an object, after this key (if one was read).
    Object(Option<String>),
    /// In an array, at this element.
    Array(usize),
}

/// The path (`a.b[2].c`) of the value being read at a 1-based line and
/// column of JSON text, from the keys, brackets and commas before it.
fn json_path_at(text: &str, line: usize, column: usize) -> String {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    let end = text.len().min(start + column);
    let head = text.get(..end).unwrap_or(text);
    let mut levels: Vec<Level> = Vec::new();
    let mut chars = head.chars().peekable();
    let mut last_string: Option<String> = None;
    while let Some(c) = chars.next() {
        match c {
            '"' => {
                let mut s = String::new();
                while let Some(c) = chars.next() {
                    match c {
                        '\\' => {
                            chars.next();
                        }
                        '"' => break,
                        c => s.push(c),
                    }
                }
                last_string = Some(s);
                continue;
            }
            ':' => {
                if let Some(Level::Object(key)) = levels.last_mut() {
                    *key = last_string.take();
                }
            }
            ',' => match levels.last_mut() {
                Some(Level::Array(i)) => *i += 1,
                Some(Level::Object(key)) => *key = None,
                None => {}
            },
            '{' => levels.push(Level::Object(None)),
            '[' => levels.push(Level::Array(0)),
            '}' | ']' => {
                levels.pop();
            }
            _ => {}
        }
        if !c.is_whitespace() {
            last_string = None;
        }
    }
    let mut path = String::new();
    for level in &levels {
        match level {
            Level::Object(Some(key)) => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(key);
            }
            Level::Object(None) => {}
            Level::Array(i) => path.push_str(&format!("[{i}]")),
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::json_path_at;

    #[test]
    fn the_path_of_a_value_in_json_text() {
        let text = "{\"a\": 1,\n \"b\": [{\"c\": [0, 1, \"x\"]}],\n \"d\": {\"e\": 2}}";
        // Line 2, at the "x": the third element of b[0].c.
        let col = text.lines().nth(1).unwrap().find("\"x").unwrap() + 1;
        assert_eq!(json_path_at(text, 2, col), "b[0].c[2]");
        let col = text.lines().nth(2).unwrap().find('2').unwrap() + 1;
        assert_eq!(json_path_at(text, 3, col), "d.e");
        assert_eq!(json_path_at(text, 1, 7), "a");
        assert_eq!(json_path_at(text, 1, 1), "");
    }
}
