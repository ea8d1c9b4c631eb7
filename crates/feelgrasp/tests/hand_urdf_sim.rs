//! The exported URDF in two simulators (PyBullet and MuJoCo, Python; see
//! `tests/pytools`): both load it with its meshes and read the masses,
//! centres of mass and inertia tensors written; MuJoCo's own formulas for
//! the same shapes (capsules, boxes, cylinders, balls, meshes) and trimesh's
//! for the hull meshes recompute them independently.

mod pytools;

use std::path::Path;

use feelgrasp::hand::inertia::{hand_inertials, ALUMINIUM_DENSITY, VIRTUAL_MASS};
use feelgrasp::hand::mesh::link_mesh;
use feelgrasp::hand::urdf_in::from_urdf;
use feelgrasp::hand::urdf_out::{hull_file_name, link_meshes, write_urdf, UrdfOptions};
use feelgrasp::hand::{builtin, HandModel, Pamh, Shape};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde_json::{json, Value};

fn v3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn pose_json(p: &Isometry3<f64>) -> (Value, Value) {
    let q = p.rotation.into_inner();
    (v3(&p.translation.vector), json!([q.w, q.i, q.j, q.k]))
}

/// A shape as the checking script describes it to MuJoCo.
fn shape_json(link: &str, k: usize, s: &Shape, meshes: &Path) -> Option<Value> {
    Some(match s {
        Shape::Capsule { a, b, radius } => {
            json!({"type": "capsule", "a": v3(a), "b": v3(b), "radius": radius})
        }
        Shape::Sphere { center, radius } => {
            json!({"type": "sphere", "center": v3(center), "radius": radius})
        }
        Shape::Cuboid { pose, half_extents } => {
            let (pos, quat) = pose_json(pose);
            json!({"type": "box", "pos": pos, "quat": quat, "half": v3(half_extents)})
        }
        Shape::Cylinder {
            pose,
            half_length,
            radius,
        } => {
            let (pos, quat) = pose_json(pose);
            json!({"type": "cylinder", "pos": pos, "quat": quat, "radius": radius, "half_length": half_length})
        }
        Shape::Hull { .. } => {
            let file = meshes.join(hull_file_name(link, k));
            json!({"type": "mesh", "file": file.display().to_string()})
        }
        Shape::Mesh { .. } => return None,
    })
}

/// Exports `hand` into a fresh folder, runs the script, and returns its
/// report with the masses written.
fn simulate(tag: &str, hand: &HandModel, density: f64) -> (Value, Vec<f64>) {
    let dir = std::env::temp_dir().join(format!("feelgrasp-sim-{tag}-{}", std::process::id()));
    let meshes = dir.join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    let files = link_meshes(hand);
    for (file, bytes) in &files {
        std::fs::write(meshes.join(file), bytes).unwrap();
    }
    let opts = UrdfOptions {
        mesh_prefix: Some("meshes/"),
        density,
    };
    let urdf = dir.join(format!("{tag}.urdf"));
    std::fs::write(&urdf, write_urdf(hand, &opts).unwrap()).unwrap();
    let inertials = hand_inertials(hand, density);
    let links: serde_json::Map<String, Value> = hand
        .links
        .iter()
        .zip(&inertials)
        .map(|(l, i)| {
            let m = i.inertia;
            let rows: Vec<f64> = (0..3)
                .flat_map(|r| (0..3).map(move |c| m[(r, c)]))
                .collect();
            let shapes: Vec<Value> = l
                .shapes
                .iter()
                .enumerate()
                .filter_map(|(k, s)| shape_json(&l.name, k, s, &meshes))
                .collect();
            let entry = json!({"mass": i.mass, "com": v3(&i.center_of_mass), "inertia": rows, "shapes": shapes});
            (l.name.clone(), entry)
        })
        .collect();
    let expect = dir.join(format!("{tag}.json"));
    let body = json!({"density": density, "links": links});
    std::fs::write(&expect, body.to_string()).unwrap();
    let out = pytools::run("urdf_sim_check.py", &[&urdf, &expect]);
    let report: Value = serde_json::from_str(out.trim().lines().last().unwrap_or(""))
        .unwrap_or_else(|e| panic!("{tag}: report {out:?}: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
    (report, inertials.iter().map(|i| i.mass).collect())
}

fn num(r: &Value, key: &str) -> f64 {
    r[key].as_f64().unwrap_or_else(|| panic!("no {key} in {r}"))
}

/// The checks every exported hand passes.
fn check(tag: &str, hand: &HandModel, density: f64) -> (Value, Vec<f64>) {
    let (r, masses) = simulate(tag, hand, density);
    eprintln!("{tag}: {r}");
    let total: f64 = masses.iter().sum();
    let visuals = hand.links.iter().filter(|l| link_mesh(l).is_some()).count();
    let files = link_meshes(hand).len();
    let n = hand.links.len() as f64;
    let eq = |key: &str, want: f64| assert_eq!(num(&r, key), want, "{tag}: {key} in {r}");
    let small = |key: &str, tol: f64| assert!(num(&r, key) <= tol, "{tag}: {key} in {r}");
    // PyBullet: every mesh read, every link, the masses as written.
    eq("pybullet_mesh_failures", 0.0);
    eq("pybullet_visual_shapes", visuals as f64);
    eq("pybullet_links", n);
    small("pybullet_mass_error", 1e-12);
    small("pybullet_com_error", 1e-12);
    small("pybullet_inertia_error", 1e-6);
    assert!((num(&r, "pybullet_total_mass") - total).abs() <= 1e-12 * total);
    // MuJoCo: every mesh file, a body per link, the same masses.
    eq("mujoco_meshes", files as f64);
    eq("mujoco_bodies", n);
    small("mujoco_mass_error", 1e-12);
    small("mujoco_com_error", 1e-12);
    small("mujoco_inertia_error", 1e-6);
    assert!((num(&r, "mujoco_total_mass") - total).abs() <= 1e-12 * total);
    // Independent: MuJoCo's formulas and trimesh's integrals of the same
    // solids (meshes as f32 STL: about 1e-7 relative).
    let solid = hand.links.iter().filter(|l| !l.shapes.is_empty()).count();
    eq("recomputed_links", solid as f64);
    small("recomputed_mass_error", 1e-6);
    small("recomputed_com_error", 1e-8);
    small("recomputed_inertia_error", 1e-6);
    (r, masses)
}

#[test]
fn exported_pamh_loads_in_pybullet_and_mujoco_with_its_masses() {
    if !pytools::have(&["pybullet", "mujoco", "trimesh", "numpy"]) {
        return;
    }
    let pamh = Pamh::builtin();
    let (r, masses) = check("pamh", &pamh.model, ALUMINIUM_DENSITY);
    assert_eq!(num(&r, "recomputed_meshes"), 1.0, "the palm: {r}");
    // The palm: the half-disc plate of radius R = 50 mm and thickness
    // 10 mm, rho pi R^2 t / 2 less the polygon's shortfall
    // (sin(pi/64) / (pi/64) = 0.99960).
    let (rad, t) = (0.05, 0.01);
    let n = feelgrasp::hand::mesh::HALF_DISC_SEGMENTS as f64;
    let th = std::f64::consts::PI / n;
    let polygon = 0.5 * n * rad * rad * th.sin();
    let palm = ALUMINIUM_DENSITY * polygon * t;
    assert!(
        (masses[0] - palm).abs() < 1e-12 * palm,
        "{} vs {palm}",
        masses[0]
    );
    let disc = ALUMINIUM_DENSITY * std::f64::consts::PI * rad * rad / 2.0 * t;
    assert!((masses[0] / disc - 1.0).abs() < 5e-4);
    // The digits: aluminium capsules of radius 7 mm and length L_j.
    let capsule = |l: f64| {
        let r: f64 = 0.007;
        ALUMINIUM_DENSITY * std::f64::consts::PI * r * r * (l + 4.0 * r / 3.0)
    };
    for (name, l) in [("f1_d1", 0.030), ("f1_d2", 0.045), ("f1_d3", 0.035)] {
        let k = pamh.model.link_index(name).unwrap();
        assert!((masses[k] - capsule(l)).abs() < 1e-12, "{name}");
    }
}

#[test]
fn exported_barrett_like_hand_loads_in_pybullet_and_mujoco() {
    if !pytools::have(&["pybullet", "mujoco", "trimesh", "numpy"]) {
        return;
    }
    let hand = builtin::barrett_like();
    let (_, masses) = check("barrett", &hand, 1200.0);
    // The palm cylinder, radius 45 mm and length 84 mm, of 1200 kg/m^3.
    let palm = 1200.0 * std::f64::consts::PI * 0.045f64.powi(2) * 0.084;
    assert!((masses[0] - palm).abs() < 1e-12 * palm);
}

/// Every kind of shape on one link, a hull off the origin, and a moving
/// link without geometry between two joints (MuJoCo rejects zero mass
/// there).
#[test]
fn every_shape_kind_and_a_virtual_moving_link_load_in_both() {
    if !pytools::have(&["pybullet", "mujoco", "trimesh", "numpy"]) {
        return;
    }
    let urdf = r#"<robot name="kinds">
  <link name="palm"><collision><origin xyz="0.01 -0.02 -0.01" rpy="0.3 0.2 0.1"/><geometry><box size="0.06 0.04 0.02"/></geometry></collision></link>
  <link name="spacer"/>
  <link name="finger">
    <collision><origin xyz="0 0 0.02" rpy="0.1 -0.4 0.2"/><geometry><cylinder radius="0.008" length="0.03"/></geometry></collision>
    <collision><origin xyz="0.03 0.01 0.05"/><geometry><sphere radius="0.006"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="palm"/><child link="spacer"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="spacer"/><child link="finger"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let mut hand = from_urdf(urdf, None).unwrap();
    let finger = hand.link_index("finger").unwrap();
    hand.links[finger].shapes.push(Shape::Capsule {
        a: Vector3::new(-0.01, 0.0, 0.06),
        b: Vector3::new(0.01, 0.02, 0.08),
        radius: 0.005,
    });
    // A hull: a box 20 x 10 x 6 mm turned and moved, as a closed mesh.
    let pose = Isometry3::from_parts(
        Vector3::new(0.02, 0.03, 0.04).into(),
        UnitQuaternion::from_euler_angles(0.5, -0.3, 0.9),
    );
    let cube = feelgrasp::hand::mesh::shape_mesh(&Shape::Cuboid {
        pose,
        half_extents: Vector3::new(0.01, 0.005, 0.003),
    })
    .unwrap();
    hand.links[finger].shapes.push(Shape::Hull {
        vertices: cube.vertices,
        triangles: cube
            .triangles
            .iter()
            .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
            .collect(),
    });
    let (r, masses) = check("kinds", &hand, ALUMINIUM_DENSITY);
    assert_eq!(num(&r, "recomputed_meshes"), 1.0, "the hull: {r}");
    let spacer = hand.link_index("spacer").unwrap();
    assert_eq!(masses[spacer], VIRTUAL_MASS);
}
