//! `feelgrasp plan` end to end: the plan's schema and funnel, its quality
//! figures against `feelgrasp quality`, the output folder against
//! `feelgrasp analyze` and (with Python) yourdfpy's kinematics, determinism,
//! empty plans, bad input, the free handle and a second hand.

#[path = "../../feelgrasp/tests/pytools/mod.rs"]
mod pytools;

mod plan_support;

use plan_support::{
    json, on_triangle, run, run_env, same, scratch, sphere_hold, stage_names, write_cube,
};
use serde_json::Value;

#[test]
fn sphere_hold_plan_has_the_schema_and_grasps() {
    let p = sphere_hold();
    assert_eq!(p["schema"], "feelgrasp-plan");
    assert_eq!(p["version"], 1);
    assert_eq!(p["goal"], "hold");
    assert_eq!(p["object"]["source"], "builtin:sphere");
    let grasps = p["grasps"].as_array().unwrap();
    assert!(!grasps.is_empty());
    assert!(grasps.len() <= 5, "--top defaults to 5");
    for (i, g) in grasps.iter().enumerate() {
        assert_eq!(g["rank"], i + 1);
        assert_eq!(g["contacts"].as_array().unwrap().len(), 3);
        assert!(g["verdict"]["margin"].as_f64().unwrap() > 0.0);
        // Every contact on the sphere of radius 0.035 about the origin.
        for c in g["contacts"].as_array().unwrap() {
            let r: f64 = (0..3)
                .map(|k| c["point"][k].as_f64().unwrap().powi(2))
                .sum::<f64>()
                .sqrt();
            assert!((r - 0.035).abs() < 1e-3, "contact at radius {r}");
        }
    }
    assert!(p.get("report").unwrap().get("empty_because").is_none());
    // The funnel: no stage gains items.
    for s in p["report"]["stages"].as_array().unwrap() {
        assert!(
            s["input"].as_u64().unwrap() >= s["output"].as_u64().unwrap(),
            "stage {}: {} in, {} out",
            s["name"],
            s["input"],
            s["output"]
        );
    }
}

#[test]
fn every_grasp_quality_equals_feelgrasp_quality_of_its_input() {
    let p = sphere_hold();
    let dir = scratch("quality");
    for g in p["grasps"].as_array().unwrap() {
        let file = dir.join(format!("grasp{}.json", g["rank"]));
        std::fs::write(&file, serde_json::to_string(&g["quality_input"]).unwrap()).unwrap();
        let q = json(&["quality", file.to_str().unwrap(), "--json"]);
        same(&q, &g["quality"], "quality").unwrap();
    }
}

#[test]
fn out_folder_holds_the_plan_the_mesh_and_the_hand() {
    let dir = scratch("out");
    let out = dir.join("plan");
    let o = out.to_str().unwrap();
    let args = [
        "plan",
        "builtin:sphere",
        "--goal",
        "hold",
        "--no-timings",
        "--json",
    ];
    let (code, stdout, err) = run(&[&args[..], &["--out", o]].concat());
    assert_eq!(code, 0, "{err}");
    let plan_text = std::fs::read_to_string(out.join("plan.json")).unwrap();
    assert_eq!(plan_text, stdout, "plan.json is what --json prints");
    let p: Value = serde_json::from_str(&plan_text).unwrap();
    assert_eq!(p["object"]["mesh_file"], "object.obj");
    let urdf_name = p["hand"]["urdf_file"].as_str().unwrap().to_string();
    // The same plan as without --out, but for the two file names.
    let mut plain = json(&args);
    assert!(plain["object"]["mesh_file"].is_null() && plain["hand"]["urdf_file"].is_null());
    plain["object"]["mesh_file"] = "object.obj".into();
    plain["hand"]["urdf_file"] = urdf_name.clone().into();
    assert_eq!(p, plain);

    // object.obj: the analysed mesh, as `feelgrasp analyze` counts it.
    let a = json(&["analyze", "builtin:sphere", "--json"]);
    let obj = std::fs::read_to_string(out.join("object.obj")).unwrap();
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[usize; 3]> = Vec::new();
    for line in obj.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first() {
            Some(&"v") => vertices.push([0, 1, 2].map(|k| w[k + 1].parse().unwrap())),
            Some(&"f") => faces.push([0, 1, 2].map(|k| w[k + 1].parse().unwrap())),
            _ => {}
        }
    }
    assert_eq!(
        vertices.len() as u64,
        a["mesh_report"]["vertices"].as_u64().unwrap()
    );
    assert_eq!(
        faces.len() as u64,
        a["mesh_report"]["faces"].as_u64().unwrap()
    );
    assert!(faces
        .iter()
        .flatten()
        .all(|&i| (1..=vertices.len()).contains(&i)));
    // Each contact lies on the face of object.obj the plan names.
    for g in p["grasps"].as_array().unwrap() {
        for c in g["contacts"].as_array().unwrap() {
            let f = faces[c["face"].as_u64().unwrap() as usize];
            let t = f.map(|i| vertices[i - 1]);
            let pt = [0, 1, 2].map(|k| c["point"][k].as_f64().unwrap());
            assert!(
                on_triangle(pt, t),
                "contact {pt:?} is not on face {}",
                c["face"]
            );
        }
    }

    // The hand as `feelgrasp hand export-urdf` writes it.
    let exported = dir.join("export");
    json(&["hand", "export-urdf", exported.to_str().unwrap(), "--json"]);
    let urdf = std::fs::read_to_string(out.join(&urdf_name)).unwrap();
    assert_eq!(
        urdf,
        std::fs::read_to_string(exported.join(&urdf_name)).unwrap()
    );
    let meshes: Vec<&str> = urdf
        .split("filename=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    assert!(!meshes.is_empty());
    for m in &meshes {
        let mine = std::fs::read(out.join(m)).unwrap();
        assert_eq!(mine, std::fs::read(exported.join(m)).unwrap(), "{m}");
    }
    // No temporary file left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "{name}");
    }

    // yourdfpy's forward kinematics puts each contact's link point on it.
    if !pytools::have(&["yourdfpy", "numpy"]) {
        return;
    }
    let code = r#"
import json, sys
import numpy as np, yourdfpy
urdf, plan = sys.argv[1], json.load(open(sys.argv[2]))
robot = yourdfpy.URDF.load(urdf, load_meshes=False, load_collision_meshes=False, build_scene_graph=True)
worst, n = 0.0, 0
for g in plan["grasps"]:
    robot.update_cfg(g["joint_angles"])
    w, x, y, z = g["palm_pose"]["quaternion"]
    R = np.array([[1 - 2*(y*y + z*z), 2*(x*y - w*z), 2*(x*z + w*y)],
                  [2*(x*y + w*z), 1 - 2*(x*x + z*z), 2*(y*z - w*x)],
                  [2*(x*z - w*y), 2*(y*z + w*x), 1 - 2*(x*x + y*y)]])
    t = np.array(g["palm_pose"]["position"])
    for c in g["contacts"]:
        T = robot.get_transform(frame_to=c["link"], frame_from=plan["hand"]["root_link"])
        q = T[:3, :3] @ np.array(c["link_point"]) + T[:3, 3]
        worst = max(worst, float(np.linalg.norm(R @ q + t - np.array(c["point"]))))
        n += 1
print(n, worst)
"#;
    let urdf_path = out.join(&urdf_name);
    let plan_path = out.join("plan.json");
    let answer = pytools::run_code(code, &[&urdf_path, &plan_path]);
    let mut words = answer.split_whitespace();
    let n: usize = words.next().unwrap().parse().unwrap();
    let worst: f64 = words.next().unwrap().parse().unwrap();
    assert_eq!(n, 3 * p["grasps"].as_array().unwrap().len());
    assert!(
        worst < 1e-3,
        "a touching point is {worst} m from its contact"
    );
}

#[test]
fn same_seed_without_timings_gives_the_same_bytes() {
    for extra in [&[][..], &["--json"][..]] {
        let args = [
            &["plan", "builtin:sphere", "--seed", "3", "--no-timings"][..],
            extra,
        ]
        .concat();
        let (c1, a, e1) = run(&args);
        let (c2, b, e2) = run_env(&args, &[("RAYON_NUM_THREADS", "1")]);
        assert_eq!((c1, c2), (0, 0), "{e1} {e2}");
        assert_eq!(a, b, "{args:?}");
        // No time in the JSON, none in the summary's funnel or total.
        assert!(
            !a.contains("\"seconds\"") && !a.contains("planned in"),
            "{a}"
        );
    }
}

#[test]
fn an_ungraspable_object_gets_an_empty_plan_that_says_why() {
    let dir = scratch("empty");
    let cube = dir.join("cube30.obj");
    write_cube(&cube, 0.3);
    let c = cube.to_str().unwrap();
    let p = json(&["plan", c, "--json"]);
    assert!(p["grasps"].as_array().unwrap().is_empty());
    let why = p["report"]["empty_because"].as_str().unwrap();
    assert!(why.contains("`object`"), "{why}");
    let (code, text, err) = run(&["plan", c]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("no grasp: stage `object`"), "{text}");

    // Heavier than the arm's payload (3 lb).
    let p = json(&["plan", "builtin:sphere", "--mass", "5", "--json"]);
    assert!((p["object"]["mass"].as_f64().unwrap() - 5.0).abs() < 1e-9);
    assert!(p["grasps"].as_array().unwrap().is_empty());
    let why = p["report"]["empty_because"].as_str().unwrap();
    assert!(why.contains("`object`") && why.contains("payload"), "{why}");
}

#[test]
fn mass_sets_the_object_mass() {
    let p = json(&[
        "plan",
        "builtin:sphere",
        "--mass",
        "0.5",
        "--max-width",
        "0.01",
        "--json",
    ]);
    assert!((p["object"]["mass"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    let (code, _, err) = run(&["plan", "builtin:sphere", "--mass", "1", "--density", "900"]);
    assert_eq!(code, 2);
    assert!(err.contains("--mass") && err.contains("--density"), "{err}");
}

#[test]
fn flags_reach_the_planner_settings() {
    let dir = scratch("flags");
    let task = dir.join("task.json");
    std::fs::write(&task, "[[0, 0, 3, 0, 0, 0.01], [1, 0, 0, 0, 0, 0]]").unwrap();
    let felt = dir.join("felt.json");
    std::fs::write(&felt, r#"[{"centre": [0, 0, 0.01], "radius": 0.02}]"#).unwrap();
    // --max-width 0.01 ends the plan at the object stage: fast.
    let p = json(&[
        "plan",
        "builtin:sphere",
        "--goal",
        "manipulate",
        "--mu",
        "0.4",
        "--model",
        "soft",
        "--torsion",
        "0.002",
        "--rest",
        "0",
        "--top",
        "3",
        "--seed",
        "7",
        "--payload",
        "2",
        "--max-width",
        "0.01",
        "--min-force",
        "1",
        "--max-force",
        "9",
        "--keep-free",
        "box:0,0,0,0.01,0.02,0.03",
        "--task",
        task.to_str().unwrap(),
        "--felt",
        felt.to_str().unwrap(),
        "--weights",
        "novelty=0.7,epsilon=0.5",
        "--exhaustive",
        "--no-timings",
        "--json",
    ]);
    let s = &p["settings"];
    assert_eq!(s["goal"], "manipulate");
    assert_eq!(s["mu"], 0.4);
    assert_eq!(s["model"]["soft"]["torsion"], 0.002);
    assert_eq!(
        (s["rest"].clone(), s["top"].clone(), s["seed"].clone()),
        (0.into(), 3.into(), 7.into())
    );
    assert_eq!(s["payload"], 2.0);
    assert_eq!(s["max_width"], 0.01);
    assert_eq!(
        (s["min_normal_force"].clone(), s["max_normal_force"].clone()),
        (1.0.into(), 9.0.into())
    );
    assert_eq!(s["keep_free"]["kind"], "box");
    assert_eq!(s["keep_free"]["max"], serde_json::json!([0.01, 0.02, 0.03]));
    assert_eq!(
        s["task_wrenches"],
        serde_json::json!([
            [0.0, 0.0, 3.0, 0.0, 0.0, 0.01],
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ])
    );
    assert_eq!(s["felt"][0]["radius"], 0.02);
    assert_eq!(s["oversample"], 0);
    assert_eq!(s["timings"], false);
    // The named weights changed; the others are manipulate's defaults
    // (docs/planner.md): force_margin 0.3, centre 0.2, surface 0.1, joints 0.1.
    let w = &s["weights"];
    assert_eq!(
        (w["novelty"].clone(), w["epsilon"].clone()),
        (0.7.into(), 0.5.into())
    );
    assert_eq!(w["force_margin"], 0.3);
    assert_eq!(w["centre"], 0.2);
    assert_eq!(w["surface"], 0.1);
    assert_eq!(w["joints"], 0.1);
    let why = p["report"]["empty_because"].as_str().unwrap();
    assert!(why.contains("`object`"), "{why}");
}

#[test]
fn bad_input_exits_2_naming_the_flag_or_file() {
    let dir = scratch("bad");
    let regular = dir.join("regular");
    std::fs::write(&regular, "not a folder").unwrap();
    let under = regular.join("plan");
    let tiny = dir.join("tiny.obj");
    write_cube(&tiny, 0.001);
    let task = dir.join("task.json");
    std::fs::write(&task, "[[1, 2, 3]]").unwrap();
    let felt = dir.join("felt.json");
    std::fs::write(&felt, r#"[{"centre": [0, 0, 0], "radius": -1}]"#).unwrap();
    let felt_text = dir.join("felt_text.json");
    std::fs::write(&felt_text, "centre 0 0 0").unwrap();
    let broken = dir.join("broken.urdf");
    std::fs::write(&broken, "<robot name=\"r\"><link name=").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--goal", "fly"], "--goal"),
        (vec!["--seed", "abc"], "--seed"),
        (vec!["--rest", "99"], "--rest"),
        (vec!["--hand", "missing.urdf"], "missing.urdf"),
        (vec!["--out", under.to_str().unwrap()], "--out"),
        (vec!["--mu", "-1"], "--mu"),
        (vec!["--keep-free", "handle"], "--keep-free"),
        (vec!["--keep-free", "ring"], "--keep-free"),
        (vec!["--keep-free", "patch:100000"], "--keep-free"),
        (vec!["--weights", "grip=1"], "--weights"),
        (vec!["--model", "soft"], "--torsion"),
        (vec!["--min-force", "5", "--max-force", "1"], "--max-force"),
        (
            vec!["--goal", "manipulate", "--task", task.to_str().unwrap()],
            "task.json",
        ),
        (vec!["--top", "0"], "--top"),
        (vec!["--disturbance", "0.3"], "--disturbance"),
        (vec!["--torsion", "0.01"], "--torsion"),
        (vec!["--felt", felt.to_str().unwrap()], "--felt"),
        (
            vec!["--felt", felt_text.to_str().unwrap()],
            "felt_text.json",
        ),
        (vec!["--hand", broken.to_str().unwrap()], "broken.urdf"),
        (vec!["--mass", "-2"], "--mass"),
        (vec!["--weights", "epsilon=-1"], "--weights"),
    ];
    for (extra, needle) in cases {
        let args = [&["plan", "builtin:sphere"][..], &extra[..]].concat();
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.is_empty(), "{args:?}: {out}");
    }
    assert!(!under.exists());
    // A new --out folder is not left behind by a plan refused later.
    let fresh = dir.join("fresh");
    let (code, _, err) = run(&[
        "plan",
        "builtin:sphere",
        "--rest",
        "99",
        "--out",
        fresh.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(!fresh.exists());
    let (code, _, err) = run(&["plan", "builtin:sphere", "--out", regular.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--out") && err.contains("not a folder"),
        "{err}"
    );
    // A mesh 1 mm across: the units are wrong.
    let t = tiny.to_str().unwrap();
    let (code, _, err) = run(&["plan", t]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("tiny.obj") && err.contains("are the units right"),
        "{err}"
    );
    // A 70 mm cube written in millimetres but read as metres: too large,
    // and --units mm is the cure.
    let big = dir.join("cube70mm.obj");
    write_cube(&big, 70.0);
    let b = big.to_str().unwrap();
    let (code, _, err) = run(&["plan", b]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("cube70mm.obj") && err.contains("10 m") && err.contains("--units mm"),
        "{err}"
    );
    let (code, _, err) = run(&["plan", b, "--units", "mm", "--max-width", "0.01"]);
    assert_eq!(code, 0, "{err}");
    // The tiny cube read in millimetres is smaller still: still refused.
    let (code, _, err) = run(&["plan", t, "--units", "mm"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--units m"), "{err}");
    let (code, _, err) = run(&["plan", dir.join("none.obj").to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("none.obj"), "{err}");
}

#[test]
fn the_mug_handed_over_keeps_its_handle_free() {
    let p = json(&[
        "plan",
        "builtin:mug",
        "--goal",
        "manipulate",
        "--keep-free",
        "handle",
        "--top",
        "10",
        "--json",
    ]);
    let grasps = p["grasps"].as_array().unwrap();
    assert!(
        !grasps.is_empty(),
        "no grasp: {}",
        p["report"]["empty_because"]
    );
    // The cup's outer radius is 0.035 m; the handle lies beyond, on +x
    // (crates/feelgrasp/src/object/builtins.rs).
    for g in grasps {
        for c in g["contacts"].as_array().unwrap() {
            let x = c["point"][0].as_f64().unwrap();
            assert!(
                x <= 0.035 + 5e-4,
                "grasp {} touches the handle side at x = {x}",
                g["rank"]
            );
        }
    }
    // The region did eliminate candidates on the handle.
    let cands = &p["report"]["stages"][1];
    assert_eq!(cands["name"], "candidates");
    let kept_free = cands["reasons"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["reason"] == "in the region to keep free")
        .map(|r| r["count"].as_u64().unwrap());
    assert!(kept_free.unwrap_or(0) > 0, "{cands}");
}

#[test]
fn the_barrett_like_hand_runs_through_the_same_stages() {
    // A low friction coefficient keeps the pairs few, so the optimiser's
    // palm poses stay quick.
    let args = [
        "plan",
        "builtin:sphere",
        "--mu",
        "0.05",
        "--json",
        "--no-timings",
    ];
    let b = json(&[&args[..], &["--hand", "barrett_like"]].concat());
    let p = json(&args);
    assert_eq!(b["hand"]["name"], "barrett_like");
    assert_eq!(stage_names(&b), stage_names(&p));
    assert_eq!(stage_names(&b)[0], "object");
}
