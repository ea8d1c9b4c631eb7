//! `feel_update`: taxel readings -> the contacts they imply, checked
//! against the skin model worked by hand on `hand fk`'s taxel frames (a
//! pressure `p` puts the surface `p / k` behind the taxel, the palm pose
//! carries it into the object frame), and against `feelgrasp feel`, whose
//! simulated readings, fed back, must imply the contacts it reported.

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::{json, Value};

const BIN: &str = env!("CARGO_BIN_EXE_feelgrasp");

fn cli_json(args: &[&str]) -> Value {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The answers of `feelgrasp serve` to these requests, in request order.
fn ask(requests: &[Value]) -> Vec<Value> {
    let mut child = Command::new(BIN)
        .arg("serve")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let text: String = requests
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let mut r = r.clone();
            r["id"] = json!(k);
            format!("{r}\n")
        })
        .collect();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let mut answers: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    answers.sort_by_key(|a| a["id"].as_u64());
    assert_eq!(answers.len(), requests.len());
    answers
}

fn v(value: &Value) -> [f64; 3] {
    let a = value
        .as_array()
        .unwrap_or_else(|| panic!("a vector, not {value}"));
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() <= tol)
}

/// A turn of 90 degrees about z: (x, y, z) -> (-y, x, z).
fn turn(p: [f64; 3]) -> [f64; 3] {
    [-p[1], p[0], p[2]]
}

#[test]
fn readings_imply_contacts_by_the_skin_model() {
    let joints = [0.1, 0.3, 0.2, 0.5, 0.4, 0.5, 0.4];
    let text = joints.map(|x| x.to_string()).join(",");
    let fk = cli_json(&["hand", "fk", "--joints", &text, "--json"]);
    let info = cli_json(&["hand", "info", "--json", "--resolution", "10mm"]);
    let taxel = |name: &str| -> ([f64; 3], [f64; 3], f64) {
        let posed = fk["taxels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["name"] == name)
            .unwrap();
        let own = info["taxels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["name"] == name)
            .unwrap();
        let area = own["size"][0].as_f64().unwrap() * own["size"][1].as_f64().unwrap();
        (v(&posed["position"]), v(&posed["normal"]), area)
    };
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let t = [0.01, 0.02, -0.1];
    let readings = [
        ("f1_d3_r2_c2", 31000.0),
        ("f1_d3_r2_c1", 9000.0),
        ("f0_d3_r2_c1", 1000.0),
        ("f2_d2_r0_c0", 0.0),
    ];
    let request = |extra: Value| {
        let mut r = json!({"op": "feel_update", "joints": joints,
            "palm_pose": {"position": t, "quaternion": [h, 0, 0, h]},
            "readings": readings.map(|(n, p)| json!({"name": n, "pressure": p}))});
        r.as_object_mut()
            .unwrap()
            .extend(extra.as_object().unwrap().clone());
        r
    };
    let answers = ask(&[
        request(json!({})),
        request(json!({"stiffness": 1e6, "threshold": 500})),
    ]);
    for (answer, k, threshold) in [
        (&answers[0], 1e6 / 0.002, 2000.0),
        (&answers[1], 1e6, 500.0),
    ] {
        assert_eq!(answer["ok"], true, "{answer}");
        let r = &answer["result"];
        let mut weighted = ([0.0; 3], [0.0; 3], 0.0);
        for (k_reading, (name, p)) in readings.iter().enumerate() {
            let got = &r["readings"][k_reading];
            assert_eq!(got["name"], *name);
            let (c, n, area) = taxel(name);
            assert!(
                close(v(&got["centre"]), c, 1e-12) && close(v(&got["normal"]), n, 1e-12),
                "{got}"
            );
            if *p < threshold || *p == 0.0 {
                assert_eq!(
                    (got["pressure"].as_f64(), &got["point"]),
                    (Some(0.0), &Value::Null),
                    "{got}"
                );
                continue;
            }
            let point = [0, 1, 2].map(|i| c[i] - n[i] * p / k);
            let turned = turn(point);
            let object = [0, 1, 2].map(|i| turned[i] + t[i]);
            assert!(close(v(&got["point"]), point, 1e-12), "{got}");
            assert!(close(v(&got["point_object"]), object, 1e-12), "{got}");
            assert!(close(v(&got["normal_object"]), turn(n), 1e-12), "{got}");
            let force = p * area;
            assert!((got["force"].as_f64().unwrap() - force).abs() < 1e-12);
            if name.starts_with("f1") {
                let turned_n = turn(n);
                for (i, x) in object.iter().enumerate() {
                    weighted.0[i] += force * x;
                    weighted.1[i] += force * turned_n[i];
                }
                weighted.2 += force;
            }
        }
        // Finger 1's contact: the force-weighted mean of its lit taxels'.
        let contact = r["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["finger"] == 1)
            .unwrap();
        let mean = weighted.0.map(|x| x / weighted.2);
        let norm = weighted.1.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(close(v(&contact["point_object"]), mean, 1e-12), "{contact}");
        assert!(
            close(
                v(&contact["normal_object"]),
                weighted.1.map(|x| x / norm),
                1e-12
            ),
            "{contact}"
        );
        let palm = [mean[1] - t[1], -(mean[0] - t[0]), mean[2] - t[2]]; // the turn undone
        assert!(close(v(&contact["point"]), palm, 1e-12), "{contact}");
    }
    // Under the default threshold, finger 0's reading lights nothing.
    assert_eq!(answers[0]["result"]["lit"], 2);
    assert_eq!(answers[1]["result"]["lit"], 3);
}

#[test]
fn the_readings_feel_simulates_imply_the_contacts_it_reported() {
    let dir = std::env::temp_dir().join(format!("serve-feel-{}", std::process::id()));
    let felt = cli_json(&[
        "feel",
        "builtin:sphere",
        "--grasps",
        "1",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let plan: Value =
        serde_json::from_slice(&std::fs::read(dir.join("plan.json")).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let run = &felt["grasps"][0]["execution"];
    let taxels = run["taxels"].as_array().unwrap();
    let request = json!({"op": "feel_update", "joints": run["joints"], "palm_pose": plan["grasps"][0]["palm_pose"],
        "readings": taxels.iter().map(|t| json!({"name": t["name"], "pressure": t["pressure"]})).collect::<Vec<_>>()});
    let answer = &ask(&[request])[0];
    assert_eq!(answer["ok"], true, "{answer}");
    let mine = answer["result"]["readings"].as_array().unwrap();
    let mut lit = 0;
    for (sim, got) in taxels.iter().zip(mine) {
        assert_eq!(sim["name"], got["name"]);
        assert!(
            close(v(&sim["centre"]), v(&got["centre"]), 1e-12),
            "{sim} {got}"
        );
        assert!(close(v(&sim["normal"]), v(&got["normal"]), 1e-12));
        assert_eq!(
            sim["point"].is_null(),
            got["point"].is_null(),
            "{sim} {got}"
        );
        if sim["point"].is_null() {
            continue;
        }
        lit += 1;
        assert!(
            close(v(&sim["normal_object"]), v(&got["normal_object"]), 1e-9),
            "{sim} {got}"
        );
        // feel takes the depth over the part of the taxel the object
        // reaches, the reading alone its mean over the whole taxel (plus
        // noise of 200 Pa): the two points are at most that depth apart.
        let depth = (0..3)
            .map(|i| (v(&sim["point"])[i] - v(&sim["centre"])[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            close(
                v(&sim["point_object"]),
                v(&got["point_object"]),
                depth + 1e-5
            ),
            "{sim} {got}"
        );
    }
    assert!(lit >= 2, "the grasp touched with at least two taxels");
}
