//! `feelgrasp hand` with bad input: exit code 2 and a message that names
//! the flag, the file and the field.

use std::process::Command;

use serde_json::Value;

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

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("feelgrasp-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn bad(args: &[&str]) -> String {
    let (code, _, err) = run(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    err
}

#[test]
fn loading_errors_name_the_file_and_the_field() {
    let dir = temp_dir("load-errors");
    let d = dir.to_str().unwrap();
    // A directory where a hand file is expected.
    let err = bad(&["hand", "info", "--hand", d]);
    assert!(
        err.contains("is a directory") && err.contains("URDF file"),
        "{err}"
    );
    let err = bad(&["hand", "info", "--params", d]);
    assert!(err.contains("is a directory"), "{err}");

    // Parameter files: the file and the field.
    let builtin: Value =
        serde_json::from_str(include_str!("../../feelgrasp/data/hands/pamh.json")).unwrap();
    let write = |name: &str, v: &Value| {
        let p = dir.join(name);
        std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
        p.to_str().unwrap().to_string()
    };
    let mut p = builtin.clone();
    p["actuator"]["ratio"] = Value::from("fast");
    let f = write("params_type.json", &p);
    let err = bad(&["hand", "info", "--params", &f]);
    assert!(err.contains(&f) && err.contains("actuator.ratio"), "{err}");
    let mut p = builtin.clone();
    p["palm_radius"] = Value::from(-0.05);
    let f = write("params_value.json", &p);
    let err = bad(&["hand", "info", "--params", &f]);
    assert!(err.contains(&f) && err.contains("palm_radius"), "{err}");
    let mut p = builtin.clone();
    p.as_object_mut().unwrap().remove("digit_lengths");
    let f = write("params_missing.json", &p);
    let err = bad(&["hand", "info", "--params", &f]);
    assert!(err.contains(&f) && err.contains("digit_lengths"), "{err}");
    let f = dir.join("absent.json");
    let err = bad(&["hand", "info", "--params", f.to_str().unwrap()]);
    assert!(err.contains(f.to_str().unwrap()), "{err}");

    // Side files: parse and validation errors name the side file.
    let urdf = dir.join("hand.urdf");
    std::fs::write(
        &urdf,
        include_str!("../../feelgrasp/data/hands/barrett_like.urdf"),
    )
    .unwrap();
    let urdf = urdf.to_str().unwrap();
    let side: Value = serde_json::from_str(include_str!(
        "../../feelgrasp/data/hands/barrett_like.hand.json"
    ))
    .unwrap();
    let mut s = side.clone();
    s["fingers"][1]["tip_point"][2] = Value::from("x");
    let f = write("side_type.json", &s);
    let err = bad(&["hand", "info", "--hand", urdf, "--side", &f]);
    assert!(
        err.contains(&f) && err.contains("fingers[1].tip_point[2]"),
        "{err}"
    );
    let mut s = side.clone();
    s["fingers"][1]["tip_link"] = Value::from("no_such_link");
    let f = write("side_link.json", &s);
    let err = bad(&["hand", "info", "--hand", urdf, "--side", &f]);
    assert!(err.contains(&f) && err.contains("no_such_link"), "{err}");
    let mut s = side.clone();
    s["taxels"][0]["finger"] = Value::from(7);
    let f = write("side_finger.json", &s);
    let err = bad(&["hand", "info", "--hand", urdf, "--side", &f]);
    assert!(err.contains(&f) && err.contains("finger 7"), "{err}");
    let mut s = side.clone();
    s["unknown_key"] = Value::from(1);
    let f = write("side_unknown.json", &s);
    let err = bad(&["hand", "info", "--hand", urdf, "--side", &f]);
    assert!(err.contains(&f) && err.contains("unknown_key"), "{err}");
    // The side file found beside the URDF is named too.
    let beside = dir.join("hand.hand.json");
    std::fs::write(&beside, "{\"fingers\": 3}").unwrap();
    let err = bad(&["hand", "info", "--hand", urdf]);
    assert!(
        err.contains(beside.to_str().unwrap()) && err.contains("fingers"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn side_applies_to_urdf_hands_only() {
    for hand in ["pamh", "barrett_like"] {
        let err = bad(&["hand", "info", "--hand", hand, "--side", "x.hand.json"]);
        assert!(err.contains("--side applies to a URDF hand"), "{err}");
    }
}

#[test]
fn ik_tolerances_are_checked() {
    for args in [
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--target",
            "0,0.035,0.1",
            "--tolerance",
            "-1",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--target",
            "0,0.035,0.1",
            "--tolerance",
            "x",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--target",
            "0,0.035,0.1",
            "--normal",
            "0,0,1",
            "--normal-tolerance",
            "-0.1",
        ],
    ] {
        let err = bad(&args);
        assert!(err.contains("tolerance"), "{err}");
    }
}
