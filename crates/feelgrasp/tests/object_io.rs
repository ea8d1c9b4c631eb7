//! Loading OBJ, STL and PLY, and bad input: every malformed file is a clear
//! error naming the file and the problem, never a panic, hang or huge
//! allocation.

use feelgrasp::object::io::{self, Format};
use feelgrasp::object::{analyze, mass, AnalyzeOptions, LoadOptions, ObjectError};
use proptest::prelude::*;
use std::io::Write;

fn tmp(name: &str, bytes: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("feelgrasp-object-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::File::create(&p).unwrap().write_all(bytes).unwrap();
    p.to_string_lossy().into_owned()
}

fn load(path: &str) -> Result<feelgrasp::object::Mesh, ObjectError> {
    io::load(path, &LoadOptions::default())
}

const TET_OBJ: &str =
    "# tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

fn tet_binary_stl() -> Vec<u8> {
    let v = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut b = b"solid but really binary".to_vec();
    b.resize(80, b' ');
    b.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in faces {
        b.extend_from_slice(&[0u8; 12]);
        for i in f {
            for c in v[i] {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

/// The tetrahedron as binary STL with one corner moved to 1e30 m.
fn huge_stl() -> Vec<u8> {
    let mut b = tet_binary_stl();
    // Triangle 0's second corner (vertex 2 of the input), its x.
    b[84 + 12 + 12..84 + 12 + 16].copy_from_slice(&1e30f32.to_le_bytes());
    b
}

#[test]
fn the_three_formats_give_the_same_tetrahedron() {
    let obj = load(&tmp("tet.obj", TET_OBJ.as_bytes())).unwrap();
    let stl = load(&tmp("tet.stl", &tet_binary_stl())).unwrap();
    let ascii_stl = "solid t\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n  endloop\n endfacet\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 0 1\n  endloop\n endfacet\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0 1\n   vertex 0 1 0\n  endloop\n endfacet\n facet normal 0 0 0\n  outer loop\n   vertex 1 0 0\n   vertex 0 1 0\n   vertex 0 0 1\n  endloop\n endfacet\nendsolid t\n";
    let astl = load(&tmp("tet_ascii.stl", ascii_stl.as_bytes())).unwrap();
    let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    let aply = load(&tmp("tet.ply", ply.as_bytes())).unwrap();
    // Binary little-endian PLY with a quad split into a fan is covered by
    // the same code path; here the four triangles.
    let mut bply = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\nelement face 4\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
    for v in [
        [0.0f64, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ] {
        for c in v {
            bply.extend_from_slice(&c.to_le_bytes());
        }
    }
    for f in [[0u32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        bply.push(3);
        for i in f {
            bply.extend_from_slice(&i.to_le_bytes());
        }
    }
    let bply = load(&tmp("tet_bin.ply", &bply)).unwrap();
    for m in [obj, stl, astl, aply, bply] {
        let a = analyze(&m, &AnalyzeOptions::default()).unwrap();
        assert!(
            (a.volume - 1.0 / 6.0).abs() < 1e-7,
            "{}: {}",
            m.name,
            a.volume
        );
        assert_eq!(a.mesh_report.vertices, 4);
        assert_eq!(a.genus, Some(0));
    }
}

#[test]
fn obj_polygons_are_triangulated_and_units_apply() {
    let cube = "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\nv 0 10 10\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    let p = tmp("cube_mm.obj", cube.as_bytes());
    let m = io::load(
        &p,
        &LoadOptions {
            units: io::Units::Millimetres,
            scale: 1.0,
        },
    )
    .unwrap();
    assert_eq!(m.faces.len(), 12);
    assert!((mass::signed_volume(&m) - 1e-6).abs() < 1e-15);
    let m = io::load(
        &p,
        &LoadOptions {
            units: io::Units::Centimetres,
            scale: 0.5,
        },
    )
    .unwrap();
    assert!((mass::signed_volume(&m) - 1.25e-4).abs() < 1e-12);
}

fn err_text(path: &str) -> String {
    load(path).expect_err("should fail").to_string()
}

#[test]
fn bad_files_are_clear_errors() {
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty.stl", vec![], "too short"),
        ("empty.obj", vec![], "no triangles"),
        ("empty.ply", vec![], "malformed PLY file: the file is empty"),
        ("not_ply.ply", b"solid x\n".to_vec(), "does not begin with the line \"ply\""),
        ("no_end.ply", b"ply\nformat ascii 1.0\nelement vertex 3\n".to_vec(), "no \"end_header\" line"),
        ("bad_header.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty flaot x\nend_header\n".to_vec(), "header: Line 4"),
        ("bad_number.obj", b"v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n".to_vec(), "line 2: vertex coordinate \"x\" is not a number"),
        ("short_vertex.obj", b"v 0 0 0\n# c\nv 1 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "line 3: a vertex needs x y z"),
        ("overflow.obj", b"v 0 0 0\nv 1 0 1e999\nv 0 1 0\nf 1 2 3\n".to_vec(), "line 2: non-finite vertex coordinate \"1e999\""),
        ("zero_w.obj", b"v 0 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "line 1: the vertex weight w is 0"),
        ("two_corners.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n".to_vec(), "line 4: a face needs at least 3 corners, found 2"),
        ("huge.obj", b"v 0 0 0\nv 1e154 0 0\nv 0 1e154 0\nv 0 0 1e154\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n".to_vec(), "vertex 1 has a coordinate of 1e154 m"),
        ("huge_bin.stl", huge_stl(), "vertex 1 has a coordinate of 1.0000000150474662e30 m"),
        ("truncated.stl", tet_binary_stl()[..150].to_vec(), "truncated"),
        ("badindex.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".to_vec(), "face 0 refers to vertex 9, but there are only 3"),
        ("nan.obj", b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "non-finite"),
        ("inf.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n".to_vec(), "malformed PLY"),
        ("nan_bin.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".iter().copied().chain([0u8; 32]).chain(f32::NAN.to_le_bytes()).chain([3u8, 0,0,0,0, 1,0,0,0, 2,0,0,0]).collect(), "non-finite"),
        ("badindex.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n".to_vec(), "vertex 7"),
        ("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n".to_vec(), "zero area"),
        ("lie.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\x00\x00".to_vec(), "2000000000"),
        ("lie_ascii.ply", b"ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n".to_vec(), "2000000000"),
        ("noprops.ply", b"ply\nformat binary_little_endian 1.0\nelement junk 4000000000\nend_header\n".to_vec(), "no properties"),
        ("huge_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999/1/1\n".to_vec(), "bad face corner"),
        ("relative.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n".to_vec(), "refers to vertex 4"),
        ("huge_count.ply", b"ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nproperty float x\nend_header\n".to_vec(), "too large"),
        ("garbage.xyz", b"\x01\x02\x03hello".to_vec(), "unknown mesh format"),
    ];
    for (name, bytes, want) in cases {
        let p = tmp(name, &bytes);
        let e = load(&p).and_then(|m| analyze(&m, &AnalyzeOptions::default()).map(|_| m));
        let text = e.expect_err(name).to_string();
        assert!(text.contains(name), "{name}: {text}");
        assert!(text.contains(want), "{name}: {text}");
        // One line, and none of a parser's internal state.
        assert!(
            !text.contains('\n') && !text.contains("ParseError"),
            "{name}: {text}"
        );
    }
    // A binary STL header claiming 2^31 triangles (a 107 GB file) in 284 bytes.
    let mut lie = tet_binary_stl();
    lie[80..84].copy_from_slice(&(1u32 << 31).to_le_bytes());
    let t = err_text(&tmp("lie.stl", &lie));
    assert!(
        t.contains("2147483648 triangles") && t.contains("284 bytes"),
        "{t}"
    );
    let t = err_text("/nonexistent/dir/x.stl");
    assert!(
        t.contains("/nonexistent/dir/x.stl") && t.contains("cannot read"),
        "{t}"
    );
    let t = io::load("builtin:teapot", &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(t.contains("teapot") && t.contains("vase"), "{t}");
}

#[test]
fn stl_leniencies_padding_and_upper_case() {
    let mut padded = tet_binary_stl();
    padded.push(b'\n');
    let m = load(&tmp("padded.stl", &padded)).unwrap();
    assert_eq!(m.faces.len(), 4);
    let upper = "SOLID T\nFACET NORMAL 0 0 0\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\nVERTEX 0 1E0 0\nENDLOOP\nENDFACET\nENDSOLID T\n";
    let m = load(&tmp("upper.stl", upper.as_bytes())).unwrap();
    assert_eq!(m.faces.len(), 1);
    assert_eq!(m.vertices[2].y, 1.0);
}

#[test]
fn sniffing_without_extension() {
    assert_eq!(io::sniff(b"ply\nformat ascii 1.0\n"), Some(Format::Ply));
    assert_eq!(io::sniff(b"solid x\n"), Some(Format::Stl));
    assert_eq!(io::sniff(&tet_binary_stl()[5..]), None);
    assert_eq!(io::sniff(TET_OBJ.as_bytes()), Some(Format::Obj));
    let p = tmp("tet_no_ext", TET_OBJ.as_bytes());
    assert_eq!(load(&p).unwrap().faces.len(), 4);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Random bytes, and random corruptions of valid files, never panic.
    #[test]
    fn parsers_survive_garbage(bytes in proptest::collection::vec(any::<u8>(), 0..600), fmt in 0usize..3) {
        let f = [Format::Obj, Format::Stl, Format::Ply][fmt];
        let _ = io::parse("garbage", &bytes, f);
    }

    #[test]
    fn parsers_survive_corrupted_files(pos in 0usize..400, val in any::<u8>(), cut in 0usize..400, fmt in 0usize..3) {
        let good: Vec<u8> = match fmt {
            0 => TET_OBJ.as_bytes().to_vec(),
            1 => tet_binary_stl(),
            _ => b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".iter().copied().chain([0u8; 36]).chain([3u8, 0,0,0,0, 1,0,0,0, 2,0,0,0]).collect(),
        };
        let mut bad = good.clone();
        let n = bad.len();
        bad[pos % n] = val;
        bad.truncate(cut.max(1).min(n));
        let f = [Format::Obj, Format::Stl, Format::Ply][fmt];
        if let Ok(m) = io::parse("corrupt", &bad, f) {
            // Whatever parses is a valid mesh: indices in range, finite.
            prop_assert!(m.validate().is_ok());
            let _ = analyze(&m, &AnalyzeOptions::default());
        }
    }
}

/// The fuzz corpus (fuzz/corpus/) parses without panicking; the valid seeds
/// give the tetrahedron.
#[test]
fn fuzz_corpus_seeds() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/corpus");
    let mut n = 0;
    for (dir, fmt) in [
        ("parse_obj", Format::Obj),
        ("parse_stl", Format::Stl),
        ("parse_ply", Format::Ply),
    ] {
        for entry in std::fs::read_dir(format!("{root}/{dir}")).unwrap() {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            let name = path.to_string_lossy().into_owned();
            let r = io::parse(&name, &bytes, fmt);
            if name.contains("tet") {
                let m = r.unwrap();
                assert!((mass::signed_volume(&m) - 1.0 / 6.0).abs() < 1e-7, "{name}");
            } else if name.contains("seed-huge-coordinate") {
                // Parses, and the checks refuse it by its size.
                let e = feelgrasp::object::check::repair(&r.unwrap(), 1e-9).unwrap_err();
                assert!(e.to_string().contains("beyond the 1e9 m"), "{name}: {e}");
            } else if name.contains("/seed-") {
                // Each other seed is a file the loader must refuse.
                assert!(r.is_err(), "{name}");
            }
            n += 1;
        }
    }
    assert!(n >= 9);
}

/// OBJ texture coordinates, normals, polylines and points are not used, so
/// their numbers are not held against the file; positions still are.
#[test]
fn obj_ignores_unused_records() {
    let text = format!("{TET_OBJ}vt 0.5\nvn 0 0 x\nl 1 2 99\np 7\n");
    let m = load(&tmp("extras.obj", text.as_bytes())).unwrap();
    assert_eq!(m.faces.len(), 4);
    assert!((mass::signed_volume(&m) - 1.0 / 6.0).abs() < 1e-15);
}

fn box_scaled(s: f64) -> feelgrasp::object::Mesh {
    io::load(
        "builtin:box",
        &LoadOptions {
            units: io::Units::Metres,
            scale: s,
        },
    )
    .unwrap()
}

/// A mesh a thousand times too large (a millimetre file read as metres)
/// is analysed, with a warning that names `--units mm`; a graspable one has
/// none. The built-in box is 0.1 x 0.06 x 0.04 m (diagonal 0.123 m).
#[test]
fn a_mesh_too_large_to_grasp_is_warned_about() {
    use feelgrasp::object::check::{MeshWarning, GRASPABLE_DIAGONAL};
    let a = analyze(&box_scaled(1000.0), &AnalyzeOptions::default()).unwrap();
    assert_eq!(a.warnings.len(), 1);
    let MeshWarning::TooLargeToGrasp {
        diagonal, limit, ..
    } = &a.warnings[0]
    else {
        panic!("{:?}", a.warnings)
    };
    let exact = (0.1f64.powi(2) + 0.06f64.powi(2) + 0.04f64.powi(2)).sqrt() * 1000.0;
    assert!((diagonal - exact).abs() < 1e-9, "{diagonal}");
    assert_eq!(*limit, GRASPABLE_DIAGONAL);
    let text = a.warnings[0].to_string();
    assert!(
        text.contains("--units mm") && text.contains("builtin:box"),
        "{text}"
    );
    // Ten times the box (1.23 m across) is large but could be held.
    let a = analyze(&box_scaled(10.0), &AnalyzeOptions::default()).unwrap();
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
    // The box itself has none.
    let a = analyze(&box_scaled(1.0), &AnalyzeOptions::default()).unwrap();
    assert!(a.warnings.is_empty());
}

/// A figure that overflows (the mass of a 10 000 km box at 1e300 kg/m^3)
/// is an error naming it, not a null in the output.
#[test]
fn overflowing_figures_are_errors_naming_the_field() {
    let opts = AnalyzeOptions {
        density: 1e300,
        ..Default::default()
    };
    let e = analyze(&box_scaled(1e8), &opts).unwrap_err().to_string();
    assert!(
        e.contains("`mass` overflows") && e.contains("builtin:box"),
        "{e}"
    );
    // The same box at a real density is fine, with finite figures.
    let a = analyze(&box_scaled(1e8), &AnalyzeOptions::default()).unwrap();
    assert!((a.volume / (0.1 * 0.06 * 0.04 * 1e24) - 1.0).abs() < 1e-9);
    assert!(a.inertia.iter().flatten().all(|x| x.is_finite()));
}
