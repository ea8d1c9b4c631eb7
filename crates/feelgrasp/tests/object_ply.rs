//! PLY files of several megabytes, binary and ASCII, with and without
//! normals and colours, read whole: the header's element counts are checked
//! against the real size of the file. The files are made here by a writer
//! that follows the PLY specification (Turk 1994, as published with the
//! Stanford 3D scanning repository), independent of the parser, and one
//! small file written by trimesh ships in `data/meshes/trimesh/`.

use std::f64::consts::PI;
use std::io::Write;

use feelgrasp::object::io::{self, Format};
use feelgrasp::object::{check, mass, LoadOptions};

fn tmp(name: &str, bytes: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("feelgrasp-object-ply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::File::create(&p).unwrap().write_all(bytes).unwrap();
    p.to_string_lossy().into_owned()
}

/// A closed prism over a regular `sides`-gon of circumradius `r`, height `h`,
/// cut into `rings - 1` bands (which do not change its volume), with a centre
/// vertex on each cap. Faces wind counter-clockwise seen from outside.
struct Prism {
    vertices: Vec<[f64; 3]>,
    faces: Vec<Vec<u32>>,
}

fn prism(sides: usize, rings: usize, r: f64, h: f64, quads: bool) -> Prism {
    let mut vertices = Vec::with_capacity(sides * rings + 2);
    for k in 0..rings {
        let z = h * k as f64 / (rings - 1) as f64;
        for i in 0..sides {
            let a = 2.0 * PI * i as f64 / sides as f64;
            vertices.push([r * a.cos(), r * a.sin(), z]);
        }
    }
    let bottom = vertices.len() as u32;
    vertices.push([0.0, 0.0, 0.0]);
    let top = vertices.len() as u32;
    vertices.push([0.0, 0.0, h]);
    let at = |k: usize, i: usize| (k * sides + i % sides) as u32;
    let mut faces = Vec::new();
    for k in 0..rings - 1 {
        for i in 0..sides {
            let (a, b, c, d) = (at(k, i), at(k, i + 1), at(k + 1, i + 1), at(k + 1, i));
            if quads {
                faces.push(vec![a, b, c, d]);
            } else {
                faces.push(vec![a, b, c]);
                faces.push(vec![a, c, d]);
            }
        }
    }
    for i in 0..sides {
        faces.push(vec![bottom, at(0, i + 1), at(0, i)]);
        faces.push(vec![top, at(rings - 1, i), at(rings - 1, i + 1)]);
    }
    Prism { vertices, faces }
}

/// The exact volume of [`prism`]: `sides` triangles of area
/// `r^2 sin(2 pi / sides) / 2` times the height.
fn prism_volume(sides: usize, r: f64, h: f64) -> f64 {
    sides as f64 * 0.5 * r * r * (2.0 * PI / sides as f64).sin() * h
}

/// How to write the file.
#[derive(Clone, Copy)]
struct Layout {
    /// `ascii`, `binary_little_endian` or `binary_big_endian`.
    format: &'static str,
    /// Coordinates as `double` (else `float`).
    double: bool,
    /// Per-vertex `nx ny nz` after `x y z`.
    normals: bool,
    /// Per-vertex `red green blue alpha` (uchar).
    colours: bool,
    /// A per-face `uchar flags` after the index list.
    face_extra: bool,
}

fn put_f(out: &mut Vec<u8>, layout: Layout, x: f64, double: bool) {
    let big = layout.format == "binary_big_endian";
    match (double, big) {
        (true, false) => out.extend_from_slice(&x.to_le_bytes()),
        (true, true) => out.extend_from_slice(&x.to_be_bytes()),
        (false, false) => out.extend_from_slice(&(x as f32).to_le_bytes()),
        (false, true) => out.extend_from_slice(&(x as f32).to_be_bytes()),
    }
}

fn put_i(out: &mut Vec<u8>, layout: Layout, i: u32) {
    if layout.format == "binary_big_endian" {
        out.extend_from_slice(&(i as i32).to_be_bytes());
    } else {
        out.extend_from_slice(&(i as i32).to_le_bytes());
    }
}

/// Writes `m` as PLY: header lines, then one vertex record and one face
/// record per entry, in header order (PLY 1.0).
fn write_ply(m: &Prism, layout: Layout) -> Vec<u8> {
    let ty = if layout.double { "double" } else { "float" };
    let mut h = format!(
        "ply\nformat {} 1.0\ncomment written by feelgrasp's tests\nelement vertex {}\n",
        layout.format,
        m.vertices.len()
    );
    for c in ["x", "y", "z"] {
        h += &format!("property {ty} {c}\n");
    }
    if layout.normals {
        for c in ["nx", "ny", "nz"] {
            h += &format!("property float {c}\n");
        }
    }
    if layout.colours {
        for c in ["red", "green", "blue", "alpha"] {
            h += &format!("property uchar {c}\n");
        }
    }
    h += &format!(
        "element face {}\nproperty list uchar int vertex_indices\n",
        m.faces.len()
    );
    if layout.face_extra {
        h += "property uchar flags\n";
    }
    h += "end_header\n";
    let mut out = h.into_bytes();
    let normal = |v: &[f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1]).sqrt().max(1e-12);
        [v[0] / l, v[1] / l, 0.0]
    };
    let colour = |k: usize| [(k % 256) as u8, (k * 7 % 256) as u8, 200u8, 255u8];
    if layout.format == "ascii" {
        for (k, v) in m.vertices.iter().enumerate() {
            let mut line = if layout.double {
                format!("{} {} {}", v[0], v[1], v[2])
            } else {
                format!("{} {} {}", v[0] as f32, v[1] as f32, v[2] as f32)
            };
            if layout.normals {
                let n = normal(v);
                line += &format!(" {} {} {}", n[0] as f32, n[1] as f32, n[2] as f32);
            }
            if layout.colours {
                let c = colour(k);
                line += &format!(" {} {} {} {}", c[0], c[1], c[2], c[3]);
            }
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
        for f in &m.faces {
            let mut line = f.len().to_string();
            for i in f {
                line += &format!(" {i}");
            }
            if layout.face_extra {
                line += " 3";
            }
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
    } else {
        for (k, v) in m.vertices.iter().enumerate() {
            for &c in v {
                put_f(&mut out, layout, c, layout.double);
            }
            if layout.normals {
                for c in normal(v) {
                    put_f(&mut out, layout, c, false);
                }
            }
            if layout.colours {
                out.extend_from_slice(&colour(k));
            }
        }
        for f in &m.faces {
            out.push(f.len() as u8);
            for &i in f {
                put_i(&mut out, layout, i);
            }
            if layout.face_extra {
                out.push(3);
            }
        }
    }
    out
}

/// Each layout of a prism of 2 562 x 40 vertices: all several megabytes.
#[test]
fn multi_megabyte_ply_files_load_whole() {
    let (sides, rings, r, h) = (2562, 40, 0.04, 0.12);
    let tri = prism(sides, rings, r, h, false);
    let quad = prism(sides, rings, r, h, true);
    let exact = prism_volume(sides, r, h);
    let layouts = [
        (
            "bin_plain",
            "binary_little_endian",
            false,
            false,
            false,
            false,
        ),
        (
            "bin_normals_colours",
            "binary_little_endian",
            false,
            true,
            true,
            true,
        ),
        (
            "bin_be_double",
            "binary_big_endian",
            true,
            true,
            false,
            false,
        ),
        ("ascii_plain", "ascii", false, false, false, false),
        ("ascii_normals_colours", "ascii", false, true, true, true),
        ("ascii_double_quads", "ascii", true, false, true, false),
    ];
    for (name, format, double, normals, colours, face_extra) in layouts {
        let layout = Layout {
            format,
            double,
            normals,
            colours,
            face_extra,
        };
        let quads = name.contains("quads");
        let m = if quads { &quad } else { &tri };
        let bytes = write_ply(m, layout);
        assert!(bytes.len() > 2_000_000, "{name}: {} bytes", bytes.len());
        let path = tmp(&format!("{name}.ply"), &bytes);
        let mesh = io::load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        // Several megabytes each: not left behind.
        std::fs::remove_file(&path).unwrap();
        assert_eq!(mesh.vertices.len(), m.vertices.len(), "{name}");
        // Quads are fanned into two triangles each.
        assert_eq!(
            mesh.faces.len(),
            2 * (rings - 1) * sides + 2 * sides,
            "{name}"
        );
        // The last vertex written is the top centre, exactly (0, 0, h) as
        // stored (h rounded to float when the file holds floats).
        let top = mesh.vertices[mesh.vertices.len() - 1];
        let h_stored = if double { h } else { h as f32 as f64 };
        assert_eq!([top.x, top.y, top.z], [0.0, 0.0, h_stored], "{name}");
        // Volume against the exact prism; floats round coordinates to 6e-8
        // relative, which bounds the volume's error by about 2e-7.
        let v = mass::signed_volume(&mesh);
        let tol = if double { 1e-12 } else { 1e-6 };
        assert!(((v - exact) / exact).abs() < tol, "{name}: {v} vs {exact}");
        let (_, report) = check::repair(&mesh, 1e-9).unwrap();
        assert!(report.closed, "{name}");
        assert_eq!(report.components, 1, "{name}");
    }
}

/// The same file cut short anywhere in its payload is refused by the count
/// check with a message giving the real room left, and a header that claims
/// one element more than the file holds is refused too.
#[test]
fn truncated_large_ply_is_refused_with_the_real_size() {
    let m = prism(2562, 10, 0.04, 0.12, false);
    let layout = Layout {
        format: "binary_little_endian",
        double: false,
        normals: true,
        colours: true,
        face_extra: false,
    };
    let bytes = write_ply(&m, layout);
    let header = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let cut = header + 12 * 28; // only 12 of the 25 622 vertex records
    let e = io::parse("cut.ply", &bytes[..cut], Format::Ply)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("25622 \"vertex\" elements") && e.contains(&format!("{} bytes", cut - header)),
        "{e}"
    );
    // All vertices, faces cut: the faces' minimum (1 + 12 bytes each) does
    // not fit in what is left.
    let cut = header + 25622 * 28 + 100 * 13;
    let e = io::parse("cut.ply", &bytes[..cut], Format::Ply)
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"face\" elements"), "{e}");
    // ASCII: one line per element; a lie by one line is caught.
    let ascii = write_ply(
        &m,
        Layout {
            format: "ascii",
            ..layout
        },
    );
    let text = String::from_utf8(ascii).unwrap();
    let lied = text.replacen(
        &format!("element face {}", m.faces.len()),
        &format!("element face {}", m.faces.len() + 1),
        1,
    );
    let e = io::parse("lie.ply", lied.as_bytes(), Format::Ply)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&format!("{} \"face\" elements", m.faces.len() + 1)),
        "{e}"
    );
    assert!(io::parse("ok.ply", text.as_bytes(), Format::Ply).is_ok());
}

/// trimesh 5.2.5 wrote this icosphere with normals and colours
/// (data/meshes/trimesh/README.md); its volume and area as trimesh reads
/// the file.
#[test]
fn trimesh_ply_with_normals_and_colours() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/meshes/trimesh/icosphere_normals_colours.ply"
    );
    let mesh = io::load(path, &LoadOptions::default()).unwrap();
    assert_eq!(mesh.vertices.len(), 2562);
    assert_eq!(mesh.faces.len(), 5120);
    let v = mass::signed_volume(&mesh);
    assert!((v - 0.0005224673718122067).abs() < 1e-15, "{v}");
    assert!((mesh.area() - 0.03137838483314358).abs() < 1e-13);
    let (_, report) = check::repair(&mesh, 1e-9).unwrap();
    assert!(report.closed && report.components == 1);
}
