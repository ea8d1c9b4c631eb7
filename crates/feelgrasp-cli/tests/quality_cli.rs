//! The `feelgrasp quality` command end to end: output, exit codes, errors.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn run(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_feelgrasp"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    if let Some(text) = stdin {
        // The command may refuse its input before reading it all.
        let _ = child.stdin.take().unwrap().write_all(text.as_bytes());
    } else {
        drop(child.stdin.take());
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).expect("stdout is JSON")
}

#[test]
fn the_readme_example_runs() {
    let o = run(&["quality", "--example", "sphere-120"], None);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("epsilon L1              0.2759"), "{text}");
    assert!(text.contains("force closure           yes"), "{text}");
}

#[test]
fn json_carries_every_field() {
    let o = run(&["quality", "--example", "sphere-120", "--json"], None);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    for key in [
        "rank",
        "reciprocal",
        "contrary_pairs",
        "mutually_contrary",
        "equilibrium",
        "reciprocal_twist_basis",
        "repelling_rays",
        "form_closure",
        "force_closure",
        "epsilon_l1",
        "epsilon_linf",
        "volume_l1",
        "sigma_min",
        "center",
        "torque_scale",
        "edges",
        "mu",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    assert_eq!(v["rank"], 6);
    assert_eq!(v["force_closure"], true);
    assert_eq!(v["form_closure"], false);
    assert!((v["epsilon_l1"].as_f64().unwrap() - 0.2759).abs() < 5e-5);
    assert!((v["epsilon_linf"].as_f64().unwrap() - 0.6708).abs() < 5e-5);
    assert!((v["volume_l1"].as_f64().unwrap() - 0.07888).abs() < 5e-6);
}

#[test]
fn defaults_fill_center_and_torque_scale() {
    let grasp =
        r#"{"contacts":[{"point":[2,0,0],"normal":[-1,0,0]},{"point":[0,0,0],"normal":[1,0,0]}]}"#;
    let o = run(&["quality", "-", "--json"], Some(grasp));
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["center"], serde_json::json!([1.0, 0.0, 0.0]));
    assert_eq!(v["torque_scale"], 1.0);
    assert_eq!(v["mu"], 0.5);
    assert_eq!(v["edges"], 8);
    assert_eq!(v["model"], "hard");
    assert_eq!(v["rank"], 5);
    assert_eq!(v["force_closure"], false);
}

#[test]
fn jsonl_answers_every_line_in_order() {
    let good = r#"{"contacts":[{"point":[1,0,0],"normal":[-1,0,0]},{"point":[-0.5,0.8660254037844386,0],"normal":[0.5,-0.8660254037844386,0]},{"point":[-0.5,-0.8660254037844386,0],"normal":[0.5,0.8660254037844386,0]}],"center":[0,0,0],"torque_scale":1}"#;
    let input = format!(
        "{good}\n{{\"contacts\":[]}}\nnot json\n{{\"contacts\":[{{\"point\":[0,0,0],\"normal\":[0,0,0]}}]}}\n{good}\n"
    );
    let o = run(
        &[
            "quality",
            "--jsonl",
            "-",
            "--metrics",
            "force_closure,epsilon_l1",
        ],
        Some(&input),
    );
    assert_eq!(o.status.code(), Some(2), "bad lines make the exit code 2");
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 5);
    assert_eq!(lines[0]["force_closure"], true);
    assert!(
        lines[0].get("volume_l1").is_none(),
        "only the chosen metrics"
    );
    assert_eq!(lines[1]["line"], 2);
    assert!(lines[1]["error"].as_str().unwrap().contains("contacts"));
    assert_eq!(lines[2]["line"], 3);
    assert_eq!(lines[3]["line"], 4);
    assert!(lines[3]["error"]
        .as_str()
        .unwrap()
        .contains("contacts[0].normal"));
    assert_eq!(lines[4]["force_closure"], true);
    assert!(stderr(&o).contains("line 2"), "{}", stderr(&o));
}

#[test]
fn bad_input_names_the_field_and_exits_2() {
    let cases = [
        (r#"{"contacts":[]}"#, "contacts"),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,0]}]}"#,
            "contacts[0].normal",
        ),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,1]}],"mu":-1}"#,
            "`mu`",
        ),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,1],"mu":-0.1}]}"#,
            "contacts[0].mu",
        ),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,1]}],"edges":2}"#,
            "edges",
        ),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,1]}],"edges":3.5}"#,
            "edges",
        ),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,1]}],"model":"sticky"}"#,
            "model",
        ),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,1]}],"torque_scale":0}"#,
            "torque_scale",
        ),
        (
            r#"{"contacts":[{"point":[0,0,0],"normal":[0,0,1]}],"colour":1}"#,
            "colour",
        ),
        (
            r#"{"contacts":[{"point":[0,0],"normal":[0,0,1]}]}"#,
            "line 1",
        ),
        (
            r#"{"contacts":[{"point":[1e999,0,0],"normal":[0,0,1]}]}"#,
            "line 1",
        ),
        ("{\"contacts\":[\n{\"point\":[0,0,0]}]}", "line 2"),
        ("", "line 1"),
    ];
    for (text, needle) in cases {
        let o = run(&["quality", "-"], Some(text));
        assert_eq!(o.status.code(), Some(2), "{text}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(needle), "{text}: message {e:?} lacks {needle:?}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let o = run(&["quality", "/no/such/grasp.json"], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/no/such/grasp.json"));
    let o = run(&["quality", "--example", "nonsense"], None);
    assert_eq!(o.status.code(), Some(2));
    let o = run(
        &["quality", "--example", "sphere-120", "--metrics", "speed"],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["quality", "--bogus-flag"], None);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn every_example_runs() {
    let o = run(&["quality", "--example", "list"], None);
    assert!(o.status.success());
    let names: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect();
    assert!(names.len() >= 9);
    for name in names {
        let o = run(&["quality", "--example", &name, "--json"], None);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(json(&o).get("errors").is_none(), "{name}");
    }
}

#[test]
fn a_given_twist_is_classified_per_contact() {
    // Translating along +x pushes into the contact at (1, 0, 0) (inward
    // normal -x: g = n . v = -1) and away from the other two (g = 1/2).
    let o = run(
        &[
            "quality",
            "--example",
            "sphere-120",
            "--twist",
            "0,0,0,1,0,0",
            "--json",
        ],
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        json(&o)["twist_relations"],
        serde_json::json!(["contrary", "repelling", "repelling"])
    );
    let o = run(
        &["quality", "--example", "sphere-120", "--twist", "1,2"],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--twist"));
}

#[test]
fn three_hard_fingers_get_the_contact_plane_explanation() {
    // The sphere's equator at 0/120/240 deg, contact 1's normal rising out
    // of the contact plane (z = 0) at atan(0.8), beyond the friction angle
    // atan(0.5): that cone misses the plane.
    let tilted = r#"{"contacts":[
        {"point":[1,0,0],"normal":[-1,0,0]},
        {"point":[-0.5,0.8660254037844386,0],"normal":[0.5,-0.8660254037844386,0.8]},
        {"point":[-0.5,-0.8660254037844386,0],"normal":[0.5,0.8660254037844386,0]}]}"#;
    let o = run(&["quality", "-", "--json"], Some(tilted));
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["contact_plane"]["verdict"], "plane_misses_cone");
    assert_eq!(v["contact_plane"]["contact"], 1);
    assert_eq!(v["force_closure"], false);
    assert_eq!(v["epsilon_l1"], 0.0);
    let table = run(&["quality", "-"], Some(tilted));
    assert!(
        String::from_utf8_lossy(&table.stdout).contains("misses the friction cone of contact 1")
    );
    // The reference 0/60/120 case: every cone meets the plane, no squeeze
    // fits all three.
    let o = run(&["quality", "--example", "sphere-0-60-120", "--json"], None);
    assert_eq!(json(&o)["contact_plane"]["verdict"], "no_internal_force");
    // Closed grasps carry the margin; other grasps have no such key.
    let o = run(&["quality", "--example", "sphere-120", "--json"], None);
    assert!(json(&o)["contact_plane"]["margin"].as_f64().unwrap() > 0.1);
    let o = run(&["quality", "--example", "cube-seven", "--json"], None);
    assert!(json(&o).get("contact_plane").is_none());
    // Only when asked for, in the throughput mode.
    let o = run(
        &["quality", "--jsonl", "-", "--metrics", "force_closure"],
        Some(&tilted.replace('\n', "")),
    );
    assert!(json(&o).get("contact_plane").is_none());
}

#[test]
fn json_echoes_the_grasp_with_defaults_filled_in() {
    let input = r#"{"contacts":[{"point":[1,0,0],"normal":[-3,0,0]},{"point":[-1,0,0],"normal":[1,0,0],"mu":0.2},{"point":[0,1,0],"normal":[0,-1,0]}]}"#;
    let o = run(&["quality", "-", "--json"], Some(input));
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let contacts = v["contacts"].as_array().expect("contacts is the list");
    assert_eq!(contacts.len(), 3);
    assert_eq!(contacts[0]["point"], serde_json::json!([1.0, 0.0, 0.0]));
    assert_eq!(contacts[0]["normal"], serde_json::json!([-1.0, 0.0, 0.0]));
    assert_eq!(contacts[0]["mu"], 0.5);
    assert_eq!(contacts[1]["mu"], 0.2);
    assert_eq!(v["mu"], 0.5);
    assert_eq!(v["edges"], 8);
    assert_eq!(v["model"], "hard");
    assert_eq!(v["torsion"], 0.0);
    // The echo, read back as the input, gives the same analysis.
    let mut echo = serde_json::Map::new();
    for key in [
        "contacts",
        "mu",
        "edges",
        "model",
        "torsion",
        "center",
        "torque_scale",
    ] {
        echo.insert(key.into(), v[key].clone());
    }
    let again = run(
        &["quality", "-", "--json"],
        Some(&serde_json::Value::from(echo).to_string()),
    );
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(json(&again), v);
}

#[test]
fn the_twist_value_reads_as_six_numbers() {
    let o = run(&["quality", "--help"], None);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("--twist <wx,wy,wz,vx,vy,vz>"), "{help}");
    assert!(!help.contains("W;V"), "{help}");
}

#[test]
fn example_list_json_is_json() {
    let o = run(&["quality", "--example", "list", "--json"], None);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let list = v.as_array().expect("a list");
    assert_eq!(list.len(), feelgrasp::examples::EXAMPLES.len());
    assert_eq!(list[0]["name"], "sphere-120");
    assert!(list[0]["description"].as_str().unwrap().contains("sphere"));
    // Without --json, still the table.
    let o = run(&["quality", "--example", "list"], None);
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("sphere-120 "));
}

#[test]
fn a_zero_time_limit_nulls_the_hull_figures_and_exits_0() {
    let o = run(
        &[
            "quality",
            "--example",
            "cube-twelve",
            "--json",
            "--time-limit",
            "0",
        ],
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    for name in ["epsilon_l1", "epsilon_linf", "volume_l1"] {
        assert!(v[name].is_null(), "{name}: {}", v[name]);
        let bounds = v[format!("{name}_bounds")].as_array().unwrap().clone();
        assert!(bounds[0].as_f64().unwrap() <= bounds[1].as_f64().unwrap());
        let errors = v["errors"].as_array().unwrap();
        assert!(
            errors.iter().any(|e| {
                let e = e.as_str().unwrap();
                e.starts_with(&format!("{name}: ")) && e.contains("time limit of 0 s")
            }),
            "{errors:?}"
        );
    }
    // The rest of the report is there.
    assert_eq!(v["form_closure"], true);
    assert!(v["sigma_min"].as_f64().is_some());
    // The cube's epsilon L1 is 1 / (2 sqrt 3) (docs/quality.md): bracketed.
    let eps = 1.0 / (2.0 * 3f64.sqrt());
    let b = &v["epsilon_l1_bounds"];
    assert!(b[0].as_f64().unwrap() <= eps + 1e-9 && eps <= b[1].as_f64().unwrap() + 1e-9);
    // The table says so too.
    let o = run(
        &["quality", "--example", "cube-twelve", "--time-limit", "0"],
        None,
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("epsilon L1              between"), "{text}");
    assert!(
        text.contains("note: volume_l1: stopped at the time limit of 0 s"),
        "{text}"
    );
}

#[test]
fn a_bad_time_limit_exits_2() {
    for bad in ["-1", "soon", "nan"] {
        let o = run(
            &["quality", "--example", "sphere-120", "--time-limit", bad],
            None,
        );
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--time-limit"), "{}", stderr(&o));
    }
}

/// A thousand contacts (issue: `volume_l1` ran past 60 s and 5 GB) come back
/// from the command line with every figure either exact or bounded and named
/// in `errors`, and exit code 0.
#[test]
fn a_thousand_contacts_return_bounded_figures() {
    // Contacts on the unit sphere along a Fibonacci spiral, pointing inward.
    let n = 1000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let contacts: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let t = golden * i as f64;
            let p = [r * t.cos(), r * t.sin(), z];
            serde_json::json!({"point": p, "normal": [-p[0], -p[1], -p[2]]})
        })
        .collect();
    let grasp = serde_json::json!({"contacts": contacts, "mu": 0.5}).to_string();
    let o = run(&["quality", "-", "--json"], Some(&grasp));
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    // Computed exactly; a ball of radius epsilon in the hull has its force
    // slice inside the primitive forces' ball, of radius sqrt(1 + mu^2).
    let eps = v["epsilon_l1"].as_f64().expect("epsilon L1 is exact");
    assert!(eps > 0.0 && eps < 1.25f64.sqrt(), "{eps}");
    // The whole hull of 8 000 wrenches is past its limits: null, with bounds
    // that bracket a positive volume and an error naming the figure.
    assert!(v["volume_l1"].is_null(), "{}", v["volume_l1"]);
    let bounds = v["volume_l1_bounds"].as_array().expect("bounds");
    let (lo, hi) = (bounds[0].as_f64().unwrap(), bounds[1].as_f64().unwrap());
    assert!(0.0 < lo && lo <= hi, "{lo} {hi}");
    let errors = v["errors"].as_array().expect("errors");
    assert!(
        errors
            .iter()
            .any(|e| e.as_str().is_some_and(|s| s.starts_with("volume_l1"))),
        "{errors:?}"
    );
}
