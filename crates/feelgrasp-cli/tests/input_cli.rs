//! What the commands make of their input files: a byte-order mark is
//! accepted in every JSON file, and numbers that would overflow are bad
//! input (exit 2) naming the field.

use std::path::PathBuf;
use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_feelgrasp"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("feelgrasp-cli-input-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, bytes: &[u8]) -> String {
    let p = dir().join(name);
    std::fs::write(&p, bytes).unwrap();
    p.to_string_lossy().into_owned()
}

const BOM: &[u8] = b"\xef\xbb\xbf";

fn with_bom(text: &[u8]) -> Vec<u8> {
    [BOM, text].concat()
}

const ANTIPODAL: &str =
    r#"{"contacts":[{"point":[1,0,0],"normal":[-1,0,0]},{"point":[-1,0,0],"normal":[1,0,0]}]}"#;

#[test]
fn grasp_files_with_a_byte_order_mark_are_read() {
    let plain = write("plain.json", ANTIPODAL.as_bytes());
    let bom = write("bom.json", &with_bom(ANTIPODAL.as_bytes()));
    let (c0, want, e0) = run(&["quality", &plain, "--json"]);
    assert_eq!(c0, 0, "{e0}");
    let (c1, got, e1) = run(&["quality", &bom, "--json"]);
    assert_eq!(c1, 0, "{e1}");
    assert_eq!(got, want);
    // JSONL: the mark sits before the first line only.
    let lines = format!("{ANTIPODAL}\n{ANTIPODAL}\n");
    let jl = write("bom.jsonl", &with_bom(lines.as_bytes()));
    let (c, out, e) = run(&["quality", "--jsonl", &jl]);
    assert_eq!(c, 0, "{e}");
    let out: Vec<&str> = out.lines().collect();
    assert_eq!(out.len(), 2);
    assert_eq!(out[0], out[1]);
}

#[test]
fn hand_side_and_parameter_files_with_a_byte_order_mark_are_read() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../feelgrasp/data/hands/");
    let params = std::fs::read(format!("{data}pamh.json")).unwrap();
    let p = write("pamh_bom.json", &with_bom(&params));
    let (c, want, e) = run(&["hand", "fk", "--json"]);
    assert_eq!(c, 0, "{e}");
    let (c, got, e) = run(&["hand", "fk", "--json", "--params", &p]);
    assert_eq!(c, 0, "{e}");
    assert_eq!(got, want);
    let urdf = std::fs::read(format!("{data}barrett_like.urdf")).unwrap();
    let side = std::fs::read(format!("{data}barrett_like.hand.json")).unwrap();
    let u = write("bl.urdf", &urdf);
    let s = write("bl_side_bom.json", &with_bom(&side));
    let (c, out, e) = run(&["hand", "fk", "--json", "--hand", &u, "--side", &s]);
    assert_eq!(c, 0, "{e}");
    assert!(out.contains("taxels"), "{out}");
}

#[test]
fn overflowing_grasps_exit_2_naming_the_field() {
    let g = write(
        "huge.json",
        br#"{"contacts":[{"point":[1e154,1e154,1e154],"normal":[-1,0,0]},{"point":[-1e154,0,0],"normal":[1,0,0]},{"point":[0,1e154,0],"normal":[0,-1,0]}]}"#,
    );
    let (c, out, e) = run(&["quality", &g, "--json"]);
    assert_eq!(c, 2, "{out}");
    assert!(e.contains("field `contacts[0].point`"), "{e}");
    assert!(out.is_empty(), "{out}");
    let g = write(
        "edges.json",
        br#"{"contacts":[{"point":[1,0,0],"normal":[-1,0,0]}],"edges":1000000000}"#,
    );
    let (c, _, e) = run(&["quality", &g]);
    assert_eq!(c, 2);
    assert!(e.contains("from 3 to 64"), "{e}");
}
