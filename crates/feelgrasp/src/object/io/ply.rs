//! PLY, ASCII and binary (ply-rs-bw), with the header's element counts
//! checked against the rest of the file before the payload is read.

use std::io::{BufReader, Cursor};

use nalgebra::Vector3;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Encoding, Property, PropertyType, ScalarType};

use super::super::error::{ObjectError, Result};
use super::super::Mesh;
use super::{long_number, parse_error};

fn scalar_size(t: &ScalarType) -> u64 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

fn as_f64(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(x) => x as f64,
        Property::UChar(x) => x as f64,
        Property::Short(x) => x as f64,
        Property::UShort(x) => x as f64,
        Property::Int(x) => x as f64,
        Property::UInt(x) => x as f64,
        Property::Float(x) => x as f64,
        Property::Double(x) => x,
        _ => return None,
    })
}

fn as_index_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}

/// The first line of a ply-rs error: the line number and what was expected
/// (the rest is the parser's internal state, of no use to a reader).
fn first_line(e: &std::io::Error) -> String {
    let text = e.to_string();
    text.lines().next().unwrap_or("").trim().to_string()
}

/// Checks that the element counts of a PLY header fit in the `rest` of the
/// file after the header: in ASCII every entry takes a line of its own, in
/// binary at least the bytes of its scalars and list counts. The check is
/// against the whole remainder of the file (a lying header is refused
/// before the parser allocates for it).
fn check_ply_counts(name: &str, header: &ply_rs_bw::ply::Header, rest: &[u8]) -> Result<()> {
    let lines = rest
        .split(|&b| b == b'\n')
        .filter(|l| !l.trim_ascii().is_empty())
        .count() as u64;
    let (mut need_lines, mut need_bytes) = (0u64, 0u64);
    for (ename, e) in &header.elements {
        let count = e.count as u64;
        if e.properties.is_empty() {
            if count > 0 {
                return Err(parse_error(
                    name,
                    "PLY",
                    format!("element {ename:?} has {count} entries but no properties"),
                ));
            }
            continue;
        }
        let min: u64 = e
            .properties
            .values()
            .map(|p| match &p.data_type {
                PropertyType::Scalar(s) => scalar_size(s),
                PropertyType::List(i, _) => scalar_size(i),
            })
            .sum();
        need_lines = need_lines.saturating_add(count);
        need_bytes = need_bytes.saturating_add(count.saturating_mul(min));
        let fits = match header.encoding {
            Encoding::Ascii => need_lines <= lines,
            _ => need_bytes <= rest.len() as u64,
        };
        if !fits {
            let room = match header.encoding {
                Encoding::Ascii => format!("the {lines} lines"),
                _ => format!("the {} bytes", rest.len()),
            };
            return Err(parse_error(
                name,
                "PLY",
                format!(
                    "header declares {count} {ename:?} elements, more than {room} after the header can hold (truncated or corrupt)"
                ),
            ));
        }
    }
    Ok(())
}

/// Parses a PLY file (ASCII or binary): the `vertex` element's `x y z` and
/// the `face` element's `vertex_indices` (or `vertex_index`) lists,
/// fan-triangulated. Other properties (normals, colours, texture
/// coordinates) and other elements are read and ignored.
pub fn parse_ply(name: &str, bytes: &[u8]) -> Result<Mesh> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(parse_error(name, "PLY", "the file is empty"));
    }
    if !bytes.starts_with(b"ply") {
        return Err(parse_error(
            name,
            "PLY",
            "the file does not begin with the line \"ply\"",
        ));
    }
    let Some(header_end) = bytes.windows(10).position(|w| w == b"end_header") else {
        return Err(parse_error(
            name,
            "PLY",
            "header: no \"end_header\" line (the header is incomplete)",
        ));
    };
    // Header numbers beyond u64 make the header parser fail hard.
    if long_number(&bytes[..header_end], 18).is_some() {
        return Err(parse_error(name, "PLY", "header: a number is too large"));
    }
    let parser = Parser::<DefaultElement>::new();
    let mut reader = BufReader::new(Cursor::new(bytes));
    let header = parser
        .read_header(&mut reader)
        .map_err(|e| parse_error(name, "PLY", format!("header: {}", first_line(&e))))?;
    // Where the header ended: what the cursor has read, less what is still
    // buffered (the buffer holds only the next few KiB of the payload).
    let consumed = reader.get_ref().position() as usize - reader.buffer().len();
    check_ply_counts(name, &header, &bytes[consumed.min(bytes.len())..])?;
    let payload = parser
        .read_payload(&mut reader, &header)
        .map_err(|e| parse_error(name, "PLY", format!("payload: {}", first_line(&e))))?;
    let verts = payload
        .get("vertex")
        .ok_or_else(|| parse_error(name, "PLY", "no \"vertex\" element"))?;
    let mut vertices = Vec::with_capacity(verts.len());
    for (i, v) in verts.iter().enumerate() {
        let get = |k: &str| {
            v.get(k)
                .and_then(as_f64)
                .ok_or_else(|| parse_error(name, "PLY", format!("vertex {i} has no numeric {k:?}")))
        };
        vertices.push(Vector3::new(get("x")?, get("y")?, get("z")?));
    }
    let mut faces = Vec::new();
    if let Some(fs) = payload.get("face") {
        for (i, f) in fs.iter().enumerate() {
            let list = f
                .get("vertex_indices")
                .or_else(|| f.get("vertex_index"))
                .and_then(as_index_list)
                .ok_or_else(|| {
                    parse_error(name, "PLY", format!("face {i} has no vertex_indices list"))
                })?;
            if list.len() < 3 {
                return Err(parse_error(
                    name,
                    "PLY",
                    format!("face {i} has {} corners (at least 3 needed)", list.len()),
                ));
            }
            for &x in &list {
                if x < 0 || x as usize >= vertices.len() {
                    return Err(ObjectError::BadIndex {
                        file: name.to_string(),
                        face: i,
                        index: x as u64,
                        count: vertices.len(),
                    });
                }
            }
            for k in 1..list.len() - 1 {
                faces.push([list[0] as u32, list[k] as u32, list[k + 1] as u32]);
            }
        }
    }
    Mesh::new(name, vertices, faces)
}
