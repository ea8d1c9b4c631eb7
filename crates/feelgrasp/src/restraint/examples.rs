//! Built-in example grasps: the reference cases of the restraint engine, on
//! the unit sphere or the cube `[-1, 1]^3`, about the centre with `L = 1`.

use crate::restraint::grasp::{ContactSpec, GraspSpec};

/// Names and one-line descriptions of the built-in examples.
pub const EXAMPLES: &[(&str, &str)] = &[
    (
        "sphere-120",
        "unit sphere, 3 hard contacts at 0/120/240 deg on the equator, mu 0.5",
    ),
    (
        "sphere-120-frictionless",
        "the same contacts without friction",
    ),
    (
        "antipodal-hard",
        "unit sphere, 2 antipodal hard contacts, mu 0.5",
    ),
    ("antipodal-soft", "the same with soft fingers, torsion 0.1"),
    (
        "sphere-0-60-120",
        "unit sphere, 3 hard contacts at 0/60/120 deg, mu 0.5",
    ),
    (
        "sphere-0-90-180",
        "unit sphere, 3 hard contacts at 0/90/180 deg, mu 0.5",
    ),
    (
        "cube-faces",
        "cube, one frictionless contact at each face centre",
    ),
    (
        "cube-seven",
        "cube, seven form-closing frictionless contacts",
    ),
    (
        "cube-twelve",
        "cube, two frictionless contacts per face, offset 1/2",
    ),
];

fn sphere(angles_deg: &[f64], model: &str, torsion: Option<f64>) -> GraspSpec {
    let contacts = angles_deg
        .iter()
        .map(|a| {
            let (s, c) = a.to_radians().sin_cos();
            ContactSpec {
                point: [c, s, 0.0],
                normal: [-c, -s, 0.0],
                mu: None,
            }
        })
        .collect();
    GraspSpec {
        contacts,
        mu: Some(0.5),
        edges: Some(8.0),
        model: Some(model.to_string()),
        torsion,
        center: Some([0.0; 3]),
        torque_scale: Some(1.0),
    }
}

fn cube(list: &[([f64; 3], [f64; 3])]) -> GraspSpec {
    GraspSpec {
        contacts: list
            .iter()
            .map(|&(point, normal)| ContactSpec {
                point,
                normal,
                mu: None,
            })
            .collect(),
        mu: Some(0.0),
        edges: Some(8.0),
        model: Some("frictionless".to_string()),
        torsion: None,
        center: Some([0.0; 3]),
        torque_scale: Some(1.0),
    }
}

/// The seven form-closing contacts on the cube (point; inward normal).
pub const CUBE_SEVEN: [([f64; 3], [f64; 3]); 7] = [
    ([1.0, 0.5, -0.5], [-1.0, 0.0, 0.0]),
    ([-1.0, -0.5, -0.5], [1.0, 0.0, 0.0]),
    ([0.5, 1.0, -0.5], [0.0, -1.0, 0.0]),
    ([-0.5, -1.0, 0.0], [0.0, 1.0, 0.0]),
    ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
    ([-0.5, 0.0, -1.0], [0.0, 0.0, 1.0]),
    ([0.5, 0.5, -1.0], [0.0, 0.0, 1.0]),
];

/// The built-in example called `name`.
pub fn example(name: &str) -> Option<GraspSpec> {
    Some(match name {
        "sphere-120" => sphere(&[0.0, 120.0, 240.0], "hard", None),
        "sphere-120-frictionless" => sphere(&[0.0, 120.0, 240.0], "frictionless", None),
        "antipodal-hard" => sphere(&[0.0, 180.0], "hard", None),
        "antipodal-soft" => sphere(&[0.0, 180.0], "soft", Some(0.1)),
        "sphere-0-60-120" => sphere(&[0.0, 60.0, 120.0], "hard", None),
        "sphere-0-90-180" => sphere(&[0.0, 90.0, 180.0], "hard", None),
        "cube-faces" => {
            let mut list = Vec::new();
            for axis in 0..3 {
                for s in [1.0, -1.0] {
                    let mut p = [0.0; 3];
                    p[axis] = s;
                    let mut n = [0.0; 3];
                    n[axis] = -s;
                    list.push((p, n));
                }
            }
            cube(&list)
        }
        "cube-seven" => cube(&CUBE_SEVEN),
        "cube-twelve" => {
            let a = 0.5;
            let mut list = Vec::new();
            for s in [1.0, -1.0] {
                for t in [1.0, -1.0] {
                    list.push(([s, t * a, 0.0], [-s, 0.0, 0.0]));
                    list.push(([0.0, s, t * a], [0.0, -s, 0.0]));
                    list.push(([t * a, 0.0, s], [0.0, 0.0, -s]));
                }
            }
            cube(&list)
        }
        _ => return None,
    })
}
