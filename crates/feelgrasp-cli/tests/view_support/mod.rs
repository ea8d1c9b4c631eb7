//! Helpers of the `feelgrasp view` tests: the page's embedded data, poses
//! from plan files, the object's OBJ, and close comparisons of JSON.

#![allow(dead_code)]

use std::path::Path;

use nalgebra::{Isometry3, Matrix4, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;

/// The JSON a page embeds (`<script id="feelgrasp-data">`).
pub fn page_data(html: &str) -> Value {
    let key = "id=\"feelgrasp-data\">";
    let start = html.find(key).expect("no data in the page") + key.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

/// The page's data read from a file.
pub fn page_file(path: &Path) -> Value {
    page_data(&std::fs::read_to_string(path).unwrap())
}

/// A pose `{"position", "quaternion": [w, x, y, z]}` of a plan file.
pub fn pose(v: &Value) -> Isometry3<f64> {
    let p: Vec<f64> = serde_json::from_value(v["position"].clone()).unwrap();
    let q: Vec<f64> = serde_json::from_value(v["quaternion"].clone()).unwrap();
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}

/// A 4x4 column-major matrix of the page.
pub fn matrix(v: &Value) -> Matrix4<f64> {
    let m: Vec<f64> = serde_json::from_value(v.clone()).unwrap();
    Matrix4::from_column_slice(&m)
}

/// `[x, y, z]` as a vector.
pub fn v3(v: &Value) -> Vector3<f64> {
    let a: Vec<f64> = serde_json::from_value(v.clone()).unwrap();
    Vector3::new(a[0], a[1], a[2])
}

/// A point moved by a 4x4 matrix.
pub fn apply(m: &Matrix4<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    let h = m * p.push(1.0);
    Vector3::new(h.x, h.y, h.z)
}

/// A point moved by a pose.
pub fn moved(iso: &Isometry3<f64>, p: &Vector3<f64>) -> Vector3<f64> {
    (iso * Point3::from(*p)).coords
}

/// The vertices of an OBJ file's `v` lines.
pub fn obj_vertices(path: &Path) -> Vec<Vector3<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            Vector3::new(v[0], v[1], v[2])
        })
        .collect()
}

/// Smallest and largest coordinates of flat `x, y, z` numbers.
pub fn bounds_flat(v: &Value) -> ([f64; 3], [f64; 3]) {
    let a: Vec<f64> = serde_json::from_value(v.clone()).unwrap();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in a.chunks_exact(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Smallest and largest coordinates of points.
pub fn bounds(points: &[Vector3<f64>]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Whether two JSON values agree, numbers within `tol`; the first
/// difference's path otherwise.
pub fn close(a: &Value, b: &Value, tol: f64, path: &str) -> Result<(), String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= tol {
                Ok(())
            } else {
                Err(format!("{path}: {x} vs {y}"))
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                return Err(format!("{path}: {} vs {} items", x.len(), y.len()));
            }
            for (k, (u, v)) in x.iter().zip(y).enumerate() {
                close(u, v, tol, &format!("{path}[{k}]"))?;
            }
            Ok(())
        }
        (Value::Object(x), Value::Object(y)) => {
            for (k, u) in x {
                let v = y.get(k).ok_or_else(|| format!("{path}.{k}: missing"))?;
                close(u, v, tol, &format!("{path}.{k}"))?;
            }
            if y.len() != x.len() {
                return Err(format!("{path}: other keys"));
            }
            Ok(())
        }
        _ if a == b => Ok(()),
        _ => Err(format!("{path}: {a} vs {b}")),
    }
}
