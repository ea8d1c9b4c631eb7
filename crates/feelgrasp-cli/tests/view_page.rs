//! `feelgrasp view` and `--html` without a browser: the page is
//! self-contained (three.js embedded, nothing fetched); its data agree with
//! the plan's files (the object on its table, each contact's `link_point`
//! carried by its link's posed frame onto the contact, the funnel), with
//! `hand workspace`'s voxel count, with `feel.json`'s readings and the palm
//! pose they imply, and with the page of the same plan made by `--html`;
//! `batch --html` shows every object; bad input exits 2 naming it.

mod plan_support;
mod view_support;

use std::path::{Path, PathBuf};

use plan_support::{run, scratch};
use serde_json::Value;
use view_support::{
    apply, bounds, bounds_flat, close, matrix, moved, obj_vertices, page_file, pose, v3,
};

/// `plan builtin:vase --out DIR/plan --html DIR/plan.html`.
fn vase(name: &str) -> PathBuf {
    let dir = scratch(name);
    let (code, _, err) = run(&[
        "plan",
        "builtin:vase",
        "--top",
        "3",
        "--no-timings",
        "--out",
        dir.join("plan").to_str().unwrap(),
        "--html",
        dir.join("plan.html").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    dir
}

fn view(plan: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "view",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_page_embeds_three_js_and_loads_nothing_from_the_network() {
    let dir = vase("offline");
    let html = std::fs::read_to_string(dir.join("plan.html")).unwrap();
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../feelgrasp/assets/three");
    for file in ["three.module.min.js", "OrbitControls.js"] {
        let text = std::fs::read_to_string(assets.join(file)).unwrap();
        assert!(html.contains(&text), "{file} is not embedded as it is");
    }
    // No script, stylesheet, image or module from anywhere else.
    for bad in [
        "src=\"http",
        "src='http",
        "href=\"http",
        "href='http",
        "from 'http",
        "from \"http",
        "import('http",
        "import(\"http",
        "url(http",
        "<link",
        "<img",
        "<iframe",
    ] {
        assert!(!html.contains(bad), "the page holds {bad:?}");
    }
    let mut rest = html.as_str();
    let mut tags = 0;
    while let Some(at) = rest.find("<script") {
        let tag = &rest[at..at + rest[at..].find('>').unwrap()];
        assert!(!tag.contains(" src"), "{tag}");
        tags += 1;
        rest = &rest[at + tag.len()..];
    }
    assert!(tags >= 6, "{tags} script tags");
}

#[test]
fn the_scene_puts_object_hand_and_contacts_where_the_plan_says() {
    let dir = vase("plan");
    let plan = read_json(&dir.join("plan/plan.json"));
    let data = page_file(&dir.join("plan.html"));
    let scene = &data["scenes"][0];
    let on_table = pose(&plan["object"]["pose_on_table"]);
    // The object: plan's mesh on its table, resting on z = 0.
    let verts = obj_vertices(&dir.join("plan/object.obj"));
    let posed: Vec<_> = verts.iter().map(|v| moved(&on_table, v)).collect();
    let (lo, hi) = bounds(&posed);
    let (dlo, dhi) = bounds_flat(&scene["object"]["positions"]);
    for k in 0..3 {
        assert!((lo[k] - dlo[k]).abs() < 1e-6 && (hi[k] - dhi[k]).abs() < 1e-6);
    }
    assert!(
        dlo[2].abs() < 1e-5,
        "the object floats: lowest z {}",
        dlo[2]
    );
    assert_eq!(
        scene["object"]["positions"].as_array().unwrap().len(),
        3 * verts.len()
    );
    assert_eq!(scene["mu"], plan["object"]["mu"]);
    // Each grasp: the contact's link frame carries its link_point onto it.
    let links: Vec<&str> = data["hand"]["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    let grasps = plan["grasps"].as_array().unwrap();
    assert_eq!(scene["grasps"].as_array().unwrap().len(), grasps.len());
    for (g, shown) in grasps.iter().zip(scene["grasps"].as_array().unwrap()) {
        assert_eq!(shown["number"], g["rank"]);
        assert_eq!(shown["kind"], "planned");
        let palm = on_table.to_homogeneous() * pose(&g["palm_pose"]).to_homogeneous();
        assert!((matrix(&shown["palm"]) - palm).abs().max() < 1e-12);
        assert!((matrix(&shown["links"][0]) - palm).abs().max() < 1e-12);
        for (c, sc) in g["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .zip(shown["contacts"].as_array().unwrap())
        {
            let point = moved(&on_table, &v3(&c["point"]));
            assert!((v3(&sc["point"]) - point).norm() < 1e-12);
            let k = links.iter().position(|l| *l == c["link"]).unwrap();
            let on_link = apply(&matrix(&shown["links"][k]), &v3(&c["link_point"]));
            assert!(
                (on_link - point).norm() < 1e-6,
                "grasp {}: {} is {} m off its contact",
                g["rank"],
                c["link"],
                (on_link - point).norm()
            );
            let force = on_table.rotation * v3(&c["force"]);
            assert!((v3(&sc["force"]) - force).norm() < 1e-12);
            assert_eq!(sc["spot"], c["spot"]);
        }
        let taxels = shown["taxels"].as_array().unwrap();
        assert_eq!(taxels.len(), 63);
        assert!(taxels.iter().all(|t| t["pressure"].is_null()));
    }
    // The funnel is the report's.
    let stages = plan["report"]["stages"].as_array().unwrap();
    let funnel = scene["funnel"].as_array().unwrap();
    assert_eq!(funnel.len(), stages.len());
    for (s, f) in stages.iter().zip(funnel) {
        for key in ["name", "unit", "input", "output", "not_tried"] {
            assert_eq!(s[key], f[key], "{key}");
        }
    }
}

#[test]
fn plan_html_and_view_of_the_folder_show_the_same_scene() {
    let dir = vase("same");
    let (code, out, err) = view(&dir.join("plan"), &dir.join("view.html"), &[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 object(s), 3 grasp(s)"), "{out}");
    let a = page_file(&dir.join("plan.html"));
    let b = page_file(&dir.join("view.html"));
    let (sa, sb) = (&a["scenes"][0], &b["scenes"][0]);
    for key in ["grasps", "funnel", "table", "mu", "goal", "name", "size"] {
        close(&sa[key], &sb[key], 1e-9, key).unwrap();
    }
    close(&a["clouds"], &b["clouds"], 0.0, "clouds").unwrap();
    // The same object and links, read back from object.obj and the URDF
    // (their vertices come back in another order).
    let same_bounds = |x: &Value, y: &Value| {
        let (l1, h1) = bounds_flat(x);
        let (l2, h2) = bounds_flat(y);
        (0..3).all(|k| (l1[k] - l2[k]).abs() < 1e-6 && (h1[k] - h2[k]).abs() < 1e-6)
    };
    assert!(same_bounds(
        &sa["object"]["positions"],
        &sb["object"]["positions"]
    ));
    for (la, lb) in a["hand"]["links"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["hand"]["links"].as_array().unwrap())
    {
        assert_eq!(la["name"], lb["name"]);
        if !la["mesh"].is_null() {
            assert!(
                same_bounds(&la["mesh"]["positions"], &lb["mesh"]["positions"]),
                "{}",
                la["name"]
            );
        }
    }
}

#[test]
fn the_clouds_hold_the_voxels_hand_workspace_counts() {
    let dir = vase("clouds");
    let data = page_file(&dir.join("plan.html"));
    let (code, out, err) = run(&["hand", "workspace", "--resolution", "4mm", "--json"]);
    assert_eq!(code, 0, "{err}");
    let ws: Value = serde_json::from_str(&out).unwrap();
    let clouds = &data["clouds"];
    assert_eq!(clouds["resolution"], 0.004);
    let res3 = 0.004f64.powi(3);
    let counts = clouds["counts"].as_array().unwrap();
    let whole = counts[0].as_f64().unwrap() * res3;
    let collision = counts[1].as_f64().unwrap() * res3;
    assert!((whole - ws["whole_volume"].as_f64().unwrap()).abs() < 1e-12);
    assert!((collision - ws["collision_space_volume"].as_f64().unwrap()).abs() < 1e-12);
    assert_eq!(
        clouds["workspace"].as_array().unwrap().len(),
        3 * counts[0].as_u64().unwrap() as usize
    );
    // --workspace none leaves them out.
    let (code, _, err) = view(
        &dir.join("plan"),
        &dir.join("none.html"),
        &["--workspace", "none"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(page_file(&dir.join("none.html"))["clouds"].is_null());
}

#[test]
fn feel_output_colours_the_taxels_by_what_they_read() {
    let dir = scratch("feel");
    let felt = dir.join("felt");
    let (code, _, err) = run(&[
        "feel",
        "builtin:sphere",
        "--grasps",
        "2",
        "--no-timings",
        "--out",
        felt.to_str().unwrap(),
        "--html",
        dir.join("feel.html").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = view(&felt, &dir.join("view.html"), &[]);
    assert_eq!(code, 0, "{err}");
    let report = read_json(&felt.join("feel.json"));
    let plan = read_json(&felt.join("plan.json"));
    let on_table = pose(&plan["object"]["pose_on_table"]);
    let a = page_file(&dir.join("feel.html"));
    let b = page_file(&dir.join("view.html"));
    close(
        &a["scenes"][0]["grasps"],
        &b["scenes"][0]["grasps"],
        1e-9,
        "grasps",
    )
    .unwrap();
    let scene = &b["scenes"][0];
    let felt_grasps: Vec<&Value> = scene["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|g| g["kind"] == "felt")
        .collect();
    let steps: Vec<&Value> = report["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| !s["execution"].is_null())
        .collect();
    assert_eq!(felt_grasps.len(), steps.len());
    assert!(!steps.is_empty());
    assert_eq!(
        scene["grasps"][scene["default_grasp"].as_u64().unwrap() as usize]["kind"],
        "felt"
    );
    for (g, s) in felt_grasps.iter().zip(&steps) {
        assert_eq!(g["number"], s["step"]);
        let palm = matrix(&g["palm"]);
        let readings = s["execution"]["taxels"].as_array().unwrap();
        let shown = g["taxels"].as_array().unwrap();
        assert_eq!(shown.len(), readings.len());
        let mut lit = 0;
        for r in readings {
            let t = shown.iter().find(|t| t["name"] == r["name"]).unwrap();
            assert_eq!(t["pressure"], r["pressure"]);
            // feel's own taxel centre (palm frame), carried by the palm.
            let c = apply(&palm, &v3(&r["centre"]));
            assert!((c - v3(&t["position"])).norm() < 1e-9);
            if !r["point"].is_null() {
                lit += 1;
                let p = apply(&palm, &v3(&r["point"]));
                let q = moved(&on_table, &v3(&r["point_object"]));
                assert!((p - q).norm() < 1e-9, "{}", (p - q).norm());
            }
        }
        assert_eq!(g["contacts"].as_array().unwrap().len(), lit);
    }
}

#[test]
fn batch_html_shows_every_planned_object() {
    let dir = scratch("batch");
    let manifest = dir.join("objects.txt");
    std::fs::write(&manifest, "builtin:sphere\nbuiltin:box\n").unwrap();
    let out = dir.join("batch");
    let (code, _, err) = run(&[
        "batch",
        manifest.to_str().unwrap(),
        "--top",
        "2",
        "--jobs",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--html",
        dir.join("batch.html").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let a = page_file(&dir.join("batch.html"));
    let names: Vec<&str> = a["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    let mut ids: Vec<String> = std::fs::read_dir(out.join("objects"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    ids.sort();
    assert_eq!(names, ids);
    assert_eq!(names.len(), 2);
    let (code, _, err) = view(&out, &dir.join("view.html"), &[]);
    assert_eq!(code, 0, "{err}");
    close(
        &a["scenes"],
        &page_file(&dir.join("view.html"))["scenes"],
        0.0,
        "",
    )
    .unwrap();
}

#[test]
fn bad_input_exits_2_naming_it_and_writes_nothing() {
    let dir = vase("bad");
    let plan = dir.join("plan");
    let out = dir.join("bad.html");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["view".into(), dir.join("missing").display().to_string()],
            "no such file",
        ),
        (
            vec![
                "view".into(),
                plan.display().to_string(),
                "--out".into(),
                dir.display().to_string(),
            ],
            "is a folder",
        ),
        (
            vec![
                "view".into(),
                plan.display().to_string(),
                "--out".into(),
                dir.join("no/such/dir/x.html").display().to_string(),
            ],
            "does not exist",
        ),
        (
            vec![
                "view".into(),
                plan.display().to_string(),
                "--out".into(),
                out.display().to_string(),
                "--workspace".into(),
                "0.1mm".into(),
            ],
            "--workspace",
        ),
        (
            vec![
                "view".into(),
                plan.display().to_string(),
                "--out".into(),
                out.display().to_string(),
                "--grasps".into(),
                "0".into(),
            ],
            "--grasps",
        ),
        (
            vec![
                "view".into(),
                plan.display().to_string(),
                "--out".into(),
                out.display().to_string(),
                "--feel".into(),
                dir.join("nope.json").display().to_string(),
            ],
            "--feel",
        ),
        (
            vec![
                "export".into(),
                "gltf".into(),
                plan.display().to_string(),
                "--out".into(),
                dir.join("x.obj").display().to_string(),
            ],
            ".gltf or .glb",
        ),
        (
            vec![
                "export".into(),
                "gltf".into(),
                plan.display().to_string(),
                "--out".into(),
                dir.join("x.gltf").display().to_string(),
                "--grasp".into(),
                "9".into(),
            ],
            "--grasp",
        ),
        (
            vec![
                "plan".into(),
                "builtin:sphere".into(),
                "--html".into(),
                dir.join("no/x.html").display().to_string(),
            ],
            "--html",
        ),
        (
            vec![
                "feel".into(),
                "builtin:sphere".into(),
                "--html".into(),
                dir.display().to_string(),
            ],
            "--html",
        ),
    ];
    for (args, needle) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(!out.exists() && !dir.join("x.gltf").exists());
    // A plan of another version, and a malformed feel.json, name the field.
    let text = std::fs::read_to_string(plan.join("plan.json")).unwrap();
    let other = dir.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(
        other.join("plan.json"),
        text.replace("\"version\": 1", "\"version\": 99"),
    )
    .unwrap();
    let (code, _, err) = view(&other, &out, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("version"), "{err}");
    std::fs::write(dir.join("feel.json"), "{\"grasps\": 3}").unwrap();
    let (code, _, err) = view(
        &plan,
        &out,
        &["--feel", dir.join("feel.json").to_str().unwrap()],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("feel.json"), "{err}");
    assert!(!out.exists());
}

/// The JSON chunk of a GLB file.
fn glb_json(bytes: &[u8]) -> Value {
    assert_eq!(&bytes[0..4], b"glTF");
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(&bytes[16..20], b"JSON");
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

#[test]
fn export_gltf_writes_a_scene_per_grasp_of_the_plan_folder() {
    let dir = vase("gltf");
    let plan = dir.join("plan");
    let grasps = read_json(&plan.join("plan.json"))["grasps"]
        .as_array()
        .unwrap()
        .len();
    let file = dir.join("vase.glb");
    let (code, out, err) = run(&[
        "export",
        "gltf",
        plan.to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains(&format!("{grasps} grasp(s)")), "{out}");
    let doc = glb_json(&std::fs::read(&file).unwrap());
    let names: Vec<&str> = doc["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    let expected: Vec<String> = (1..=grasps).map(|k| format!("grasp_{k}")).collect();
    assert_eq!(names, expected);
    // --grasp 2 as .gltf: that grasp alone, the same nodes as in the page.
    let file = dir.join("two.gltf");
    let (code, _, err) = run(&[
        "export",
        "gltf",
        plan.to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
        "--grasp",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    let doc = read_json(&file);
    assert_eq!(doc["scenes"].as_array().unwrap().len(), 1);
    assert_eq!(doc["scenes"][0]["name"], "grasp_2");
    let page = page_file(&dir.join("plan.html"));
    let shown = &page["scenes"][0]["grasps"][1];
    let nodes = doc["nodes"].as_array().unwrap();
    let contacts = nodes
        .iter()
        .filter(|n| n["name"].as_str().unwrap().starts_with("grasp_2/contact_"))
        .count();
    assert_eq!(contacts, shown["contacts"].as_array().unwrap().len());
    for (k, l) in page["hand"]["links"].as_array().unwrap().iter().enumerate() {
        if l["mesh"].is_null() {
            continue;
        }
        let name = format!("grasp_2/{}", l["name"].as_str().unwrap());
        let node = nodes.iter().find(|n| n["name"] == name.as_str()).unwrap();
        close(&node["matrix"], &shown["links"][k], 1e-6, &name).unwrap();
    }
}
