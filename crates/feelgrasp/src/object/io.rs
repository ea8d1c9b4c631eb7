//! Loading meshes from OBJ (tobj), STL ASCII and binary (stl_io) and PLY
//! ASCII and binary (ply-rs-bw), or from a `builtin:NAME`; units and scale.
//!
//! Every parser is guarded against lying headers before it runs: a binary
//! STL must be exactly `84 + 50 n` bytes for its `n` triangles, and a PLY
//! header's element counts must fit in the bytes (or lines) that follow, so
//! a 2 GB claim in a small file is an error, not an allocation.

use std::io::{BufReader, Cursor, Read};
use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::Vector3;

use super::builtins;
use super::error::{invalid, ObjectError, Result};
use super::Mesh;

mod ply;
pub use ply::parse_ply;

/// The largest file the loader reads (1 GiB).
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Length unit of the numbers in a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// Metres (the default).
    #[default]
    Metres,
    /// Centimetres.
    Centimetres,
    /// Millimetres.
    Millimetres,
}

impl Units {
    /// Metres per unit.
    pub fn factor(self) -> f64 {
        match self {
            Units::Metres => 1.0,
            Units::Centimetres => 0.01,
            Units::Millimetres => 0.001,
        }
    }
}

impl std::str::FromStr for Units {
    type Err = ObjectError;
    fn from_str(s: &str) -> Result<Units> {
        match s {
            "m" => Ok(Units::Metres),
            "cm" => Ok(Units::Centimetres),
            "mm" => Ok(Units::Millimetres),
            _ => Err(invalid("units", format!("{s:?} (expected m, cm or mm)"))),
        }
    }
}

/// How to read a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadOptions {
    /// Unit of the file's numbers.
    pub units: Units,
    /// Extra scale factor applied after the unit conversion.
    pub scale: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            units: Units::Metres,
            scale: 1.0,
        }
    }
}

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// STL, ASCII or binary.
    Stl,
    /// PLY, ASCII or binary.
    Ply,
}

/// Loads `spec`: a file path (format from the extension, else from the
/// contents) or `builtin:NAME`. Coordinates are converted to metres.
pub fn load(spec: &str, opts: &LoadOptions) -> Result<Mesh> {
    if !(opts.scale.is_finite() && opts.scale > 0.0) {
        return Err(invalid(
            "scale",
            format!("must be positive, got {}", opts.scale),
        ));
    }
    let factor = opts.units.factor() * opts.scale;
    if let Some(name) = spec.strip_prefix("builtin:") {
        let mesh = builtins::builtin(name)?;
        return Ok(if factor != 1.0 {
            mesh.scaled(factor)
        } else {
            mesh
        });
    }
    let path = std::path::Path::new(spec);
    let io_err = |source| ObjectError::Io {
        file: spec.to_string(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io_err)?.len();
    if size > MAX_FILE_BYTES {
        return Err(ObjectError::TooLarge {
            file: spec.to_string(),
            size,
            limit: MAX_FILE_BYTES,
        });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    std::fs::File::open(path)
        .map_err(io_err)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io_err)?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let format = match ext.as_deref() {
        Some("obj") => Format::Obj,
        Some("stl") => Format::Stl,
        Some("ply") => Format::Ply,
        _ => sniff(&bytes).ok_or_else(|| ObjectError::UnknownFormat {
            file: spec.to_string(),
        })?,
    };
    let mesh = parse(spec, &bytes, format)?;
    Ok(if factor != 1.0 {
        mesh.scaled(factor)
    } else {
        mesh
    })
}

/// Guesses the format from the first bytes.
pub fn sniff(bytes: &[u8]) -> Option<Format> {
    let head = &bytes[..bytes.len().min(512)];
    let text = String::from_utf8_lossy(head);
    let t = text.trim_start();
    if t.starts_with("ply") {
        Some(Format::Ply)
    } else if t.to_ascii_lowercase().starts_with("solid") || binary_stl_count(bytes).is_some() {
        Some(Format::Stl)
    } else if t
        .lines()
        .any(|l| l.starts_with("v ") || l.starts_with("f ") || l.starts_with('#'))
    {
        Some(Format::Obj)
    } else {
        None
    }
}

/// Parses `bytes` in `format`; `name` is used in messages. Never panics.
pub fn parse(name: &str, bytes: &[u8], format: Format) -> Result<Mesh> {
    let run = || match format {
        Format::Obj => parse_obj(name, bytes),
        Format::Stl => parse_stl(name, bytes),
        Format::Ply => parse_ply(name, bytes),
    };
    let fmt = match format {
        Format::Obj => "OBJ",
        Format::Stl => "STL",
        Format::Ply => "PLY",
    };
    catch_unwind(AssertUnwindSafe(run)).unwrap_or_else(|_| {
        Err(ObjectError::Parse {
            file: name.to_string(),
            format: fmt,
            problem: "the parser failed on this input".into(),
        })
    })
}

fn parse_error(name: &str, format: &'static str, problem: impl Into<String>) -> ObjectError {
    ObjectError::Parse {
        file: name.to_string(),
        format,
        problem: problem.into(),
    }
}

/// The first run of more than `max` decimal digits in `text`, if any: such
/// numbers overflow the parsers' integer types.
fn long_number(text: &[u8], max: usize) -> Option<usize> {
    let mut run = 0;
    for (i, b) in text.iter().enumerate() {
        if b.is_ascii_digit() {
            run += 1;
            if run > max {
                return Some(i + 1 - run);
            }
        } else {
            run = 0;
        }
    }
    None
}

/// Rewrites each face corner `v/vt/vn` of an OBJ file as the absolute
/// vertex index `v` (relative indices resolved), since only positions are
/// used; a corner that names no existing vertex is an error here rather
/// than an arithmetic overflow inside the parser. Vertex lines are checked
/// here too, so that a bad number is reported with its line.
fn clean_obj_faces(name: &str, bytes: &[u8]) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(bytes.len());
    let mut vertices: i64 = 0;
    let mut faces = 0usize;
    for (ln, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let t = line.trim_ascii_start();
        let keyword = t.split(|b| b.is_ascii_whitespace()).next().unwrap_or(b"");
        if keyword == b"v" {
            check_obj_vertex(name, ln + 1, &t[1..])?;
            vertices += 1;
        }
        if [&b"vt"[..], b"vn", b"l", b"p"].contains(&keyword) {
            // Texture coordinates, normals, polylines and points are not
            // used (faces keep only their vertex indices): not parsed.
            out.push(b'\n');
            continue;
        }
        if keyword != b"f" {
            out.extend_from_slice(line);
            out.push(b'\n');
            continue;
        }
        out.push(b'f');
        let mut corners = 0;
        for corner in t[1..]
            .split(|b| b.is_ascii_whitespace())
            .filter(|c| !c.is_empty())
        {
            let first = corner.split(|&b| b == b'/').next().unwrap_or(corner);
            let text = String::from_utf8_lossy(first);
            let Ok(i) = text.parse::<i64>() else {
                return Err(parse_error(
                    name,
                    "OBJ",
                    format!(
                        "line {}: bad face corner {:?}",
                        ln + 1,
                        String::from_utf8_lossy(corner)
                    ),
                ));
            };
            let abs = if i < 0 { vertices + 1 + i } else { i };
            if abs < 1 || abs > vertices {
                return Err(ObjectError::BadIndex {
                    file: name.to_string(),
                    face: faces,
                    index: i.unsigned_abs(),
                    count: vertices as usize,
                });
            }
            out.push(b' ');
            out.extend_from_slice(abs.to_string().as_bytes());
            corners += 1;
        }
        out.push(b'\n');
        if corners < 3 {
            return Err(parse_error(
                name,
                "OBJ",
                format!(
                    "line {}: a face needs at least 3 corners, found {corners}",
                    ln + 1
                ),
            ));
        }
        faces += 1;
    }
    Ok(out)
}

/// Checks the numbers of an OBJ vertex line (`x y z`, optionally a weight
/// `w` or a colour `r g b`), so that a bad number is reported with its line.
fn check_obj_vertex(name: &str, line: usize, rest: &[u8]) -> Result<()> {
    let words: Vec<&[u8]> = rest
        .split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
        .collect();
    let bad = |problem: String| parse_error(name, "OBJ", format!("line {line}: {problem}"));
    for w in &words {
        let text = String::from_utf8_lossy(w);
        match text.parse::<f64>() {
            Err(_) => return Err(bad(format!("vertex coordinate {text:?} is not a number"))),
            Ok(x) if !x.is_finite() => {
                return Err(bad(format!(
                "non-finite vertex coordinate {text:?} (NaN, infinite or beyond double precision)"
            )))
            }
            Ok(_) => {}
        }
    }
    match words.len() {
        3 | 6 => Ok(()),
        4 if String::from_utf8_lossy(words[3]).parse::<f64>() == Ok(0.0) => {
            Err(bad("the vertex weight w is 0".into()))
        }
        4 => Ok(()),
        n => Err(bad(format!(
            "a vertex needs x y z (then optionally w, or r g b): found {n} numbers"
        ))),
    }
}

/// Parses an OBJ file (polygons are fan-triangulated; all objects merged).
pub fn parse_obj(name: &str, bytes: &[u8]) -> Result<Mesh> {
    let cleaned = clean_obj_faces(name, bytes)?;
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = BufReader::new(Cursor::new(&cleaned));
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
            .map_err(|e| parse_error(name, "OBJ", e.to_string()))?;
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for m in models {
        let base = vertices.len();
        let pos = &m.mesh.positions;
        for p in pos.chunks_exact(3) {
            vertices.push(Vector3::new(p[0], p[1], p[2]));
        }
        let nv = pos.len() / 3;
        for (k, t) in m.mesh.indices.chunks_exact(3).enumerate() {
            if let Some(&bad) = t.iter().find(|&&i| i as usize >= nv) {
                return Err(ObjectError::BadIndex {
                    file: name.to_string(),
                    face: faces.len() + k,
                    index: bad as u64,
                    count: nv,
                });
            }
            let off = |i: u32| (i as usize + base) as u32;
            faces.push([off(t[0]), off(t[1]), off(t[2])]);
        }
    }
    Mesh::new(name, vertices, faces)
}

/// The triangle count of a well-formed binary STL, if `bytes` is one:
/// `84 + 50 n` bytes for its `n` triangles, allowing fewer than 50 bytes of
/// trailing padding (some exporters end with a newline).
fn binary_stl_count(bytes: &[u8]) -> Option<u64> {
    if bytes.len() < 84 {
        return None;
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    let need = 84 + 50 * n;
    let have = bytes.len() as u64;
    (have >= need && have - need < 50).then_some(n)
}

/// Parses an STL file, ASCII or binary. A binary file must be exactly
/// `84 + 50 n` bytes for the `n` triangles its header declares.
pub fn parse_stl(name: &str, bytes: &[u8]) -> Result<Mesh> {
    let mut data: std::borrow::Cow<[u8]> = std::borrow::Cow::Borrowed(bytes);
    let text_start = bytes.iter().position(|b| !b.is_ascii_whitespace());
    let head = bytes[..bytes.len().min(1024)].to_ascii_lowercase();
    let texty =
        !head.contains(&0) && (bytes.len() < 1024 || head.windows(5).any(|w| w == b"facet"));
    let starts_solid = text_start
        .is_some_and(|s| bytes.len() >= s + 5 && bytes[s..s + 5].eq_ignore_ascii_case(b"solid"));
    let looks_ascii = starts_solid && (texty || bytes.len() < 84);
    if binary_stl_count(bytes).is_some() {
        // Binary, even if the free header happens to begin with "solid".
        if bytes.starts_with(b"solid ") {
            let mut owned = bytes.to_vec();
            owned[..5].copy_from_slice(b"     ");
            data = std::borrow::Cow::Owned(owned);
        }
    } else if looks_ascii {
        // ASCII: stl_io wants "solid " at the very start and lower-case
        // keywords (files in upper case are common).
        let s = text_start.unwrap_or(0);
        let mut owned = bytes[s..].to_ascii_lowercase();
        if owned.len() == 5
            || owned
                .get(5)
                .is_some_and(|b| b.is_ascii_whitespace() && *b != b' ')
        {
            owned.insert(5, b' ');
        }
        data = std::borrow::Cow::Owned(owned);
    } else if bytes.len() < 84 {
        return Err(parse_error(
            name,
            "STL",
            format!(
                "only {} bytes: too short for a binary STL header (84 bytes) and not ASCII STL",
                bytes.len()
            ),
        ));
    } else {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        return Err(parse_error(
            name,
            "STL",
            format!(
                "binary header declares {n} triangles ({} bytes) but the file has {} bytes (truncated or corrupt)",
                84 + 50 * n,
                bytes.len()
            ),
        ));
    }
    let mut cursor = Cursor::new(data.as_ref());
    let reader = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| parse_error(name, "STL", e.to_string()))?;
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for (i, t) in reader.enumerate() {
        let t = t.map_err(|e| parse_error(name, "STL", format!("triangle {i}: {e}")))?;
        let base = vertices.len() as u32;
        for v in t.vertices {
            vertices.push(Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64));
        }
        faces.push([base, base + 1, base + 2]);
    }
    Mesh::new(name, vertices, faces)
}
