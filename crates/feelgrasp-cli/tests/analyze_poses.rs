//! `feelgrasp analyze`: merged resting poses, `--max-poses`, and the keys
//! of an open mesh.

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

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

fn probabilities(v: &serde_json::Value) -> Vec<f64> {
    v["resting_poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["probability"].as_f64().unwrap())
        .collect()
}

#[test]
fn a_sphere_rests_in_one_pose_standing_for_all_its_facets() {
    let v = json(&["builtin:sphere", "--json"]);
    let poses = v["resting_poses"].as_array().unwrap();
    assert_eq!(poses.len(), 1, "{poses:?}");
    // builtin:sphere is an icosphere of 5120 faces.
    assert_eq!(poses[0]["equivalent_facets"], 5120);
    assert!((poses[0]["probability"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(v["default_pose"], 0);
    assert_eq!(v["resting_poses_dropped"]["count"], 0);
}

#[test]
fn max_poses_keeps_the_most_likely_and_counts_the_rest() {
    let all = json(&["builtin:vase", "--json"]);
    let p_all = probabilities(&all);
    assert!(p_all.len() >= 2, "{p_all:?}");
    let dropped_all = all["resting_poses_dropped"]["probability"]
        .as_f64()
        .unwrap();
    assert!((p_all.iter().sum::<f64>() + dropped_all - 1.0).abs() < 1e-9);
    let one = json(&["builtin:vase", "--json", "--max-poses", "1"]);
    let p_one = probabilities(&one);
    assert_eq!(p_one, vec![p_all[0]]);
    let d = &one["resting_poses_dropped"];
    assert_eq!(
        d["count"].as_u64().unwrap() as usize,
        p_all.len() - 1 + all["resting_poses_dropped"]["count"].as_u64().unwrap() as usize
    );
    assert!((p_one[0] + d["probability"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    // The readable report says so too.
    let (code, out, _) = run(&["builtin:vase", "--max-poses", "1"]);
    assert_eq!(code, 0);
    assert!(out.contains("resting poses: 1 ("), "{out}");
}

#[test]
fn max_poses_must_be_at_least_one() {
    for bad in ["0", "many"] {
        let (code, _, err) = run(&["builtin:vase", "--max-poses", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("--max-poses"), "{err}");
    }
}

#[test]
fn an_open_mesh_has_an_empty_skeleton() {
    // A unit cube without its top: two triangles per side, five sides.
    let dir = std::env::temp_dir().join(format!("feelgrasp-cli-poses-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("open_box.obj");
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
               f 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n\
               f 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
    std::fs::write(&path, obj).unwrap();
    let v = json(&[path.to_str().unwrap(), "--json"]);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(v["boundary_loops"], 1);
    let s = &v["skeleton"];
    assert!(s.is_object(), "{s}");
    assert_eq!(s["nodes"], serde_json::json!([]));
    assert_eq!(s["edges"], serde_json::json!([]));
    assert_eq!(v["sections"], serde_json::json!([]));
}
