//! The glTF export read back by independent readers: trimesh loads the
//! `.gltf` and the `.glb` of each grasp of a plan of the vase, and the test
//! compares the object's vertices with the plan's mesh posed on its table,
//! every link's node with yourdfpy's forward kinematics of the hand's URDF
//! at the grasp's joint angles and palm pose, and the contacts with the
//! plan's points; all through glTF's `+y`-up turn of the table frame. The
//! JSON is also checked by hand: one scene per grasp, buffers that cover
//! their views, and the GLB header.

mod pytools;

use std::path::Path;

use feelgrasp::export::gltf::{gltf, GltfFormat};
use feelgrasp::hand::urdf_out::{link_meshes, write_urdf, UrdfOptions};
use feelgrasp::hand::Pamh;
use feelgrasp::object::{analyze, builtins, AnalyzeOptions};
use feelgrasp::plan::{plan, Gripper, Plan, PlanConfig};
use feelgrasp::view::build::{hand_view, scene};
use feelgrasp::view::{PlanInput, SceneInput, ViewOptions};
use feelgrasp::Goal;
use serde_json::{json, Value};

/// The checks of one exported file, in Python (trimesh, yourdfpy).
const CHECK: &str = r#"
import json, sys
import numpy as np, trimesh, yourdfpy
from trimesh.transformations import quaternion_matrix, rotation_matrix
path, urdf, expect = sys.argv[1:4]
e = json.load(open(expect))
def pose(p):
    m = quaternion_matrix(p["quaternion"])  # w, x, y, z
    m[:3, 3] = p["position"]
    return m
up = rotation_matrix(-np.pi / 2, [1, 0, 0])  # the table's +z to glTF's +y
table = up @ pose(e["pose_on_table"])
sc = trimesh.load(path, force="scene", process=False)
worst = 0.0
T, geom = sc.graph["object"]
g = sc.geometry[geom]
assert len(g.vertices) == len(e["object_vertices"]), (len(g.vertices), len(e["object_vertices"]))
assert len(g.faces) == e["object_faces"], (len(g.faces), e["object_faces"])
ours = trimesh.transform_points(np.asarray(g.vertices), T)
theirs = trimesh.transform_points(np.asarray(e["object_vertices"]), table)
worst = max(worst, float(np.abs(ours - theirs).max()))
robot = yourdfpy.URDF.load(urdf, load_meshes=False, load_collision_meshes=False, build_scene_graph=True)
robot.update_cfg(e["joint_angles"])
palm = table @ pose(e["palm_pose"])
top = "grasp_%d" % e["rank"]
links = 0
for link in e["links"]:
    T, _ = sc.graph[top + "/" + link]
    fk = palm @ robot.get_transform(frame_to=link, frame_from=robot.base_link)
    worst = max(worst, float(np.abs(T - fk).max()))
    links += 1
for i, p in enumerate(e["contacts"]):
    T, _ = sc.graph["%s/contact_%d" % (top, i + 1)]
    worst = max(worst, float(np.abs(T[:3, 3] - trimesh.transform_points([p], table)[0]).max()))
print(json.dumps({"worst": worst, "links": links, "bounds": sc.bounds.tolist()}))
"#;

fn vase_plan() -> (Plan, feelgrasp::object::Mesh, Pamh) {
    let mesh = builtins::builtin("vase").unwrap();
    let opts = AnalyzeOptions {
        density: builtins::density("vase").unwrap(),
        ..AnalyzeOptions::default()
    };
    let analysis = analyze(&mesh, &opts).unwrap();
    let pamh = Pamh::builtin();
    let mut cfg = PlanConfig::new(Goal::Feel);
    cfg.timings = false;
    cfg.top = 3;
    let p = plan(&analysis, Gripper::Pamh(&pamh), &cfg).unwrap();
    assert!(!p.grasps.is_empty());
    (p, analysis.mesh, pamh)
}

/// What the Python check expects of grasp `k`, straight from the plan.
fn expectation(plan: &Value, mesh: &feelgrasp::object::Mesh, links: &[String], k: usize) -> Value {
    let g = &plan["grasps"][k];
    let vertices: Vec<[f64; 3]> = mesh.vertices.iter().map(|v| [v.x, v.y, v.z]).collect();
    let contacts: Vec<Value> = g["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["point"].clone())
        .collect();
    json!({
        "pose_on_table": plan["object"]["pose_on_table"],
        "object_vertices": vertices,
        "object_faces": mesh.faces.len(),
        "rank": g["rank"],
        "palm_pose": g["palm_pose"],
        "joint_angles": g["joint_angles"],
        "links": links,
        "contacts": contacts,
    })
}

fn chunk_u32(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
}

#[test]
fn gltf_structure_one_scene_per_grasp_and_a_valid_glb() {
    let (p, mesh, pamh) = vase_plan();
    let input = PlanInput::parse(&serde_json::to_string(&p).unwrap()).unwrap();
    let opts = ViewOptions {
        workspace_resolution: None,
        ..ViewOptions::default()
    };
    let s = scene(
        &SceneInput {
            plan: &input,
            mesh: &mesh,
            feel: None,
            name: None,
        },
        &pamh.model,
        &opts,
    )
    .unwrap();
    let hv = hand_view(&pamh.model);
    let all: Vec<usize> = (0..s.grasps.len()).collect();
    let text = gltf(&s, &hv, &all, GltfFormat::Embedded).unwrap();
    let doc: Value = serde_json::from_slice(&text).unwrap();
    assert_eq!(doc["asset"]["version"], "2.0");
    let scenes = doc["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), p.grasps.len());
    for (k, sc) in scenes.iter().enumerate() {
        assert_eq!(sc["name"], format!("grasp_{}", k + 1));
        assert_eq!(sc["nodes"].as_array().unwrap().len(), 3);
    }
    // The buffer holds every view, and the data URI decodes to its length.
    let buffer = &doc["buffers"][0];
    let len = buffer["byteLength"].as_u64().unwrap();
    let uri = buffer["uri"].as_str().unwrap();
    let b64 = uri
        .strip_prefix("data:application/octet-stream;base64,")
        .unwrap();
    let pad = b64.chars().rev().take_while(|&c| c == '=').count() as u64;
    assert_eq!(b64.len() as u64 / 4 * 3 - pad, len);
    for v in doc["bufferViews"].as_array().unwrap() {
        let end = v["byteOffset"].as_u64().unwrap() + v["byteLength"].as_u64().unwrap();
        assert!(end <= len);
    }
    // The object's accessor: as many vertices as the mesh, and its bounds.
    let object_mesh = doc["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["name"] == "object")
        .unwrap()["mesh"]
        .as_u64()
        .unwrap() as usize;
    let acc = doc["meshes"][object_mesh]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize;
    assert_eq!(
        doc["accessors"][acc]["count"].as_u64().unwrap() as usize,
        mesh.vertices.len()
    );
    // The GLB: magic, version 2, total length, a JSON then a BIN chunk.
    let glb = gltf(&s, &hv, &all, GltfFormat::Binary).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(chunk_u32(&glb, 4), 2);
    assert_eq!(chunk_u32(&glb, 8) as usize, glb.len());
    let json_len = chunk_u32(&glb, 12) as usize;
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let bin_at = 20 + json_len;
    assert_eq!(&glb[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(chunk_u32(&glb, bin_at) as u64, len);
    // An index out of range is a typed error, not a panic.
    assert!(gltf(&s, &hv, &[99], GltfFormat::Binary).is_err());
}

#[test]
fn trimesh_and_yourdfpy_read_the_object_and_the_posed_hand_back() {
    if !pytools::have(&["numpy", "trimesh", "yourdfpy"]) {
        return;
    }
    let (p, mesh, pamh) = vase_plan();
    let text = serde_json::to_string(&p).unwrap();
    let plan_json: Value = serde_json::from_str(&text).unwrap();
    let input = PlanInput::parse(&text).unwrap();
    let opts = ViewOptions {
        workspace_resolution: None,
        ..ViewOptions::default()
    };
    let s = scene(
        &SceneInput {
            plan: &input,
            mesh: &mesh,
            feel: None,
            name: None,
        },
        &pamh.model,
        &opts,
    )
    .unwrap();
    let hv = hand_view(&pamh.model);
    let dir = std::env::temp_dir().join(format!("feelgrasp-gltf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    for (file, bytes) in link_meshes(&pamh.model) {
        std::fs::write(dir.join("meshes").join(file), bytes).unwrap();
    }
    let urdf = dir.join("pamh.urdf");
    let uo = UrdfOptions {
        mesh_prefix: Some("meshes/"),
        density: 2700.0,
    };
    std::fs::write(&urdf, write_urdf(&pamh.model, &uo).unwrap()).unwrap();
    let links: Vec<String> = hv
        .links
        .iter()
        .filter(|l| l.mesh.is_some())
        .map(|l| l.name.clone())
        .collect();
    assert!(links.len() >= 10, "{links:?}");
    for k in 0..s.grasps.len() {
        let expect = dir.join(format!("expect_{k}.json"));
        let e = expectation(&plan_json, &mesh, &links, k);
        std::fs::write(&expect, e.to_string()).unwrap();
        for (format, ext) in [(GltfFormat::Embedded, "gltf"), (GltfFormat::Binary, "glb")] {
            let file = dir.join(format!("grasp_{}.{ext}", k + 1));
            std::fs::write(&file, gltf(&s, &hv, &[k], format).unwrap()).unwrap();
            let out = pytools::run_code(CHECK, &[&file, &urdf, &expect]);
            eprintln!("{}: {}", file.display(), out.trim());
            let r: Value = serde_json::from_str(out.trim()).unwrap();
            let worst = r["worst"].as_f64().unwrap();
            // f32 coordinates of a scene some 0.3 m across.
            assert!(worst < 2e-6, "{}: worst {worst}", file.display());
            assert_eq!(r["links"].as_u64().unwrap() as usize, links.len());
        }
    }
    let _ = std::fs::remove_dir_all(Path::new(&dir));
}
