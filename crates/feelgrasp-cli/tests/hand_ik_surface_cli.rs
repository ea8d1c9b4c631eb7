//! `feelgrasp hand ik --contact`: the finger's surface touches the contact.
//! Checked against `hand fk` of the answer's joints: the fingertip cap's
//! core end stands a radius (7 mm) outside the contact along the normal, a
//! pad point lies on the contact.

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

fn json(args: &[&str]) -> Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|k| a[k].as_f64().unwrap())
}

fn vec3_2(v: &Value) -> [f64; 2] {
    let a = v.as_array().unwrap();
    [0, 1].map(|k| a[k].as_f64().unwrap())
}

fn csv(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.12}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Positions of finger 1's digit-3 and fingertip frames at joints `q`.
fn digit3(q: &str) -> ([f64; 3], [f64; 3]) {
    let v = json(&["hand", "fk", "--joints", q, "--json"]);
    let find = |name: &str| {
        vec3(
            &v["links"]
                .as_array()
                .unwrap()
                .iter()
                .find(|l| l["name"] == name)
                .unwrap()["position"],
        )
    };
    (find("f1_d3"), find("f1_tip"))
}

fn joints_of(sol: &Value) -> String {
    let q: Vec<f64> = sol["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    csv(&q)
}

#[test]
fn contact_with_the_fingertip_cap_and_a_pad() {
    let r = 0.007;
    let (d3, tip) = digit3("0,0,0,0.3,0.6,0,0");
    // Digit 3's axis and its ventral normal (finger 1 flexes in the plane x = 0).
    let x: Vec<f64> = (0..3).map(|k| (tip[k] - d3[k]) / 0.035).collect();
    let y = [0.0, -x[2], x[1]];
    // The cap touches along the digit's axis.
    let c: Vec<f64> = (0..3).map(|k| tip[k] + r * x[k]).collect();
    let v = json(&[
        "hand",
        "ik",
        "--finger",
        "1",
        "--contact",
        &csv(&c),
        "--normal",
        &csv(&x),
        "--json",
    ]);
    assert_eq!(v["reached"], Value::Bool(true), "{v}");
    assert_eq!(v["point"], "tip");
    let sols = v["solutions"].as_array().unwrap();
    assert!(sols.iter().any(|s| {
        let q = s["joints"].as_array().unwrap();
        (q[3].as_f64().unwrap() - 0.3).abs() < 1e-6 && (q[4].as_f64().unwrap() - 0.6).abs() < 1e-6
    }));
    for s in sols {
        let (_, t) = digit3(&joints_of(s));
        for k in 0..3 {
            assert!((t[k] - (c[k] - r * x[k])).abs() < 2e-6, "core end {t:?}");
        }
        assert_eq!(s["surface_point"]["link"], "f1_d3");
    }
    // The old request puts the core end itself on the point.
    let old = json(&[
        "hand",
        "ik",
        "--finger",
        "1",
        "--target",
        &csv(&c),
        "--json",
    ]);
    if old["reached"] == Value::Bool(true) {
        let (_, t) = digit3(&joints_of(&old["solutions"][0]));
        assert!((0..3).all(|k| (t[k] - c[k]).abs() < 2e-6));
    }
    // Pad point (1, 0) of f1_d3_pad: the distal end of the pad, on the
    // ventral line of the capsule, r off the fingertip frame along y.
    let p: Vec<f64> = (0..3).map(|k| tip[k] + r * y[k]).collect();
    let v = json(&[
        "hand",
        "ik",
        "--finger",
        "1",
        "--contact",
        &csv(&p),
        "--normal",
        &csv(&y),
        "--pad",
        "1,0",
        "--json",
    ]);
    assert_eq!(v["reached"], Value::Bool(true), "{v}");
    assert_eq!(v["point"], "f1_d3_pad");
    for s in v["solutions"].as_array().unwrap() {
        let (_, t) = digit3(&joints_of(s));
        for k in 0..3 {
            assert!(
                (t[k] + r * y[k] - p[k]).abs() < 2e-6,
                "pad point off the contact"
            );
        }
    }
    // Anywhere on the face: the same contact is found at (1, 0).
    let v = json(&[
        "hand",
        "ik",
        "--finger",
        "1",
        "--contact",
        &csv(&p),
        "--normal",
        &csv(&y),
        "--pad",
        "any",
        "--json",
    ]);
    assert_eq!(v["reached"], Value::Bool(true), "{v}");
    assert!(v["solutions"].as_array().unwrap().iter().any(|s| {
        let uv = vec3_2(&s["uv"]);
        (uv[0] - 1.0).abs() < 1e-6 && uv[1].abs() < 1e-6
    }));
    // Human-readable output names the touching point.
    let (code, out, _) = run(&[
        "hand",
        "ik",
        "--finger",
        "1",
        "--contact",
        &csv(&c),
        "--normal",
        &csv(&x),
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("touching point f1_d3"), "{out}");
}

#[test]
fn bad_contact_requests_exit_2() {
    for args in [
        vec!["hand", "ik", "--finger", "1", "--contact", "0,0,0.1"],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--contact",
            "0,0,0.1",
            "--normal",
            "0,0,0",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--contact",
            "0,0",
            "--normal",
            "0,0,1",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--contact",
            "0,0,0.1",
            "--normal",
            "0,0,1",
            "--pad",
            "1.5,0",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--contact",
            "0,0,0.1",
            "--normal",
            "0,0,1",
            "--pad",
            "0,0",
            "--pad-name",
            "nope",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--contact",
            "0,0,0.1",
            "--normal",
            "0,0,1",
            "--pad",
            "0,0",
            "--pad-name",
            "f2_d3_pad",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--contact",
            "0,0,0.1",
            "--normal",
            "0,0,1",
            "--target",
            "0,0,0.1",
        ],
        vec![
            "hand", "ik", "--finger", "1", "--pad", "0,0", "--target", "0,0,0.1",
        ],
        vec!["hand", "ik", "--finger", "1"],
        vec![
            "hand",
            "ik",
            "--finger",
            "7",
            "--contact",
            "0,0,0.1",
            "--normal",
            "0,0,1",
        ],
        vec![
            "hand",
            "ik",
            "--finger",
            "1",
            "--contact",
            "0,0,0.1",
            "--normal",
            "0,0,1",
            "--pad",
            "nope",
        ],
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
