//! Small scenes shared by the posed-clearance tests: one-link hands, a
//! capsule along x, a translated pose, a scene and a 100 mm cube.
#![allow(dead_code)]

use feelgrasp::hand::clearance::Scene;
use feelgrasp::hand::{HandModel, Link, Shape};
use feelgrasp::object::primitives::box_mesh;
use feelgrasp::object::queries::MeshQuery;
use nalgebra::{Isometry3, Vector3};

/// A hand of one rigid link (its root) with the given shapes.
pub fn one_link(shapes: Vec<Shape>) -> HandModel {
    let links = vec![Link {
        name: "palm".into(),
        shapes,
    }];
    HandModel::new("one", links, vec![], vec![], vec![]).unwrap()
}

/// A capsule of core half-length `half` along x, radius `r`.
pub fn capsule_x(half: f64, r: f64) -> Shape {
    Shape::Capsule {
        a: Vector3::new(-half, 0.0, 0.0),
        b: Vector3::new(half, 0.0, 0.0),
        radius: r,
    }
}

/// A pure translation.
pub fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

/// The palm at `palm` in the object frame, with an optional object and table.
pub fn scene(
    palm: Isometry3<f64>,
    object: Option<&MeshQuery>,
    rest: Option<Isometry3<f64>>,
) -> Scene<'_> {
    Scene {
        palm_pose: palm,
        object,
        resting_pose: rest,
    }
}

/// A 100 mm cube centred at the origin.
pub fn cube() -> MeshQuery {
    MeshQuery::new(&box_mesh(Vector3::new(0.1, 0.1, 0.1), 3).unwrap()).unwrap()
}
