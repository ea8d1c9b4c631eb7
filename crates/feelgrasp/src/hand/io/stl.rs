//! Reading STL files (binary or ASCII) for the collision meshes of URDF
//! hands: only the vertices are kept, and their convex hull is used.

use nalgebra::Vector3;

use crate::hand::error::{HandError, Result};

/// Largest number of triangles read from one file.
pub const MAX_TRIANGLES: usize = 5_000_000;

/// The vertices of an STL file (three per triangle, duplicates kept).
pub fn read_stl(bytes: &[u8]) -> Result<Vec<Vector3<f64>>> {
    let bad = |m: &str| HandError::Invalid(format!("STL: {m}"));
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n <= MAX_TRIANGLES && bytes.len() == 84 + 50 * n {
            let mut out = Vec::with_capacity(3 * n);
            for t in 0..n {
                let base = 84 + 50 * t + 12;
                for v in 0..3 {
                    let mut c = [0.0f64; 3];
                    for (k, ck) in c.iter_mut().enumerate() {
                        let o = base + 12 * v + 4 * k;
                        *ck = f32::from_le_bytes([
                            bytes[o],
                            bytes[o + 1],
                            bytes[o + 2],
                            bytes[o + 3],
                        ]) as f64;
                    }
                    if !c.iter().all(|x| x.is_finite()) {
                        return Err(bad("non-finite vertex"));
                    }
                    out.push(Vector3::from(c));
                }
            }
            return Ok(out);
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| bad("neither binary nor ASCII"))?;
    if !text.trim_start().starts_with("solid") {
        return Err(bad("neither binary nor ASCII"));
    }
    let mut out = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        if it.next() != Some("vertex") {
            continue;
        }
        let c: Vec<f64> = it
            .map(|x| x.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad("bad vertex"))?;
        if c.len() != 3 || !c.iter().all(|x| x.is_finite()) {
            return Err(bad("bad vertex"));
        }
        out.push(Vector3::new(c[0], c[1], c[2]));
        if out.len() > 3 * MAX_TRIANGLES {
            return Err(bad("too many triangles"));
        }
    }
    if out.is_empty() {
        return Err(bad("no vertices"));
    }
    Ok(out)
}
