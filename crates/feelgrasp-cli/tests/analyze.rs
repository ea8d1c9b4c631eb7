//! `feelgrasp analyze` end to end: the report, the JSON keys, exit codes.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_feelgrasp"))
        .arg("analyze")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn json_has_the_documented_keys() {
    let (code, out, err) = run(&["builtin:torus", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "volume",
        "mass",
        "density",
        "center_of_mass",
        "inertia",
        "principal_moments",
        "principal_axes",
        "shape_class",
        "components",
        "boundary_loops",
        "euler_characteristic",
        "genus",
        "symmetry",
        "necks",
        "holes",
        "patches",
        "contact_sites",
        "resting_poses",
        "mesh_report",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["genus"], 1);
    assert_eq!(v["holes"].as_array().unwrap().len(), 1);
    assert_eq!(v["inertia"].as_array().unwrap().len(), 3);
    assert_eq!(v["shape_class"]["class"], "flat");
    let site = &v["contact_sites"][0];
    assert_eq!(site["normal"].as_array().unwrap().len(), 3);
}

#[test]
fn readable_report_and_units() {
    let (code, out, _) = run(&["builtin:vase"]);
    assert_eq!(code, 0);
    assert!(out.contains("neck at"), "{out}");
    assert!(out.contains("genus 0"));
    let (code, out, _) = run(&["builtin:box", "--units", "mm", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let vol = v["volume"].as_f64().unwrap();
    assert!((vol - 0.1 * 0.06 * 0.04 * 1e-9).abs() < 1e-18);
}

#[test]
fn bad_input_exits_2_with_the_file_named() {
    let dir = std::env::temp_dir().join(format!("feelgrasp-cli-analyze-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let empty = dir.join("empty.stl");
    std::fs::write(&empty, b"").unwrap();
    let (code, _, err) = run(&[empty.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("empty.stl"), "{err}");
    let (code, _, err) = run(&["builtin:nothing"]);
    assert_eq!(code, 2);
    assert!(err.contains("nothing"));
    let (code, _, _) = run(&["builtin:box", "--units", "inch"]);
    assert_eq!(code, 2);
    let (code, _, _) = run(&["builtin:box", "--scale", "-1"]);
    assert_eq!(code, 2);
}

#[test]
fn output_file_is_written_whole() {
    let dir =
        std::env::temp_dir().join(format!("feelgrasp-cli-analyze-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("a.json");
    let (code, _, err) = run(&["builtin:sphere", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["shape_class"]["class"], "round");
}

fn tmp(name: &str, bytes: &[u8]) -> String {
    let dir =
        std::env::temp_dir().join(format!("feelgrasp-cli-analyze-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn bad_numbers_exit_2_with_line_or_vertex() {
    // Coordinates whose squares overflow.
    let huge = tmp(
        "huge.obj",
        b"v 0 0 0\nv 1e154 0 0\nv 0 1e154 0\nv 0 0 1e154\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    );
    let (code, out, err) = run(&[&huge, "--json"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(
        err.contains("huge.obj") && err.contains("vertex 1 has a coordinate of 1e154 m"),
        "{err}"
    );
    let bad = tmp("bad.obj", b"v 0 0 0\nv 1 0 0,5\nv 0 1 0\nf 1 2 3\n");
    let (code, _, err) = run(&[&bad]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.obj") && err.contains("line 2"), "{err}");
    let empty = tmp("empty.ply", b"");
    let (code, _, err) = run(&[&empty]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        format!("feelgrasp: {empty}: malformed PLY file: the file is empty")
    );
}

#[test]
fn a_mesh_too_large_to_grasp_warns_on_stderr_and_in_json() {
    let (code, out, err) = run(&["builtin:box", "--scale", "1000", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning") && err.contains("--units mm"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["warnings"][0]["kind"], "too_large_to_grasp");
    assert!(v["warnings"][0]["diagonal"].as_f64().unwrap() > 100.0);
    let (code, out, err) = run(&["builtin:box", "--json"]);
    assert_eq!(code, 0);
    assert!(err.is_empty(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["warnings"].as_array().unwrap().len(), 0);
}

#[test]
fn a_builtin_is_analysed_at_its_own_density_unless_one_is_given() {
    // The vase's effective density is a 3 mm stoneware wall (2300 kg/m^3)
    // over its outer surface, spread over the volume it encloses.
    let (code, out, err) = run(&["builtin:vase", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (vol, area) = (
        v["volume"].as_f64().unwrap(),
        v["surface_area"].as_f64().unwrap(),
    );
    let rho = v["density"].as_f64().unwrap();
    assert!(
        (rho - 2300.0 * 0.003 * area / vol).abs() < 0.02 * rho,
        "{rho}"
    );
    assert!((v["mass"].as_f64().unwrap() - rho * vol).abs() < 1e-12);
    assert!(v["mass"].as_f64().unwrap() < 1.36 / 2.0);
    let (code, out, _) = run(&["builtin:vase", "--json", "--density", "1000"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["density"].as_f64().unwrap(), 1000.0);
    // A stoneware mug; other built-ins and files at water density.
    let (_, out, _) = run(&["builtin:mug", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["density"].as_f64().unwrap(), 2300.0);
    let (_, out, _) = run(&["builtin:torus", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["density"].as_f64().unwrap(), 1000.0);
}
