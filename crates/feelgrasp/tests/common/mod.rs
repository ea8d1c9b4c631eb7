//! Grasps shared by the integration tests.
#![allow(dead_code)]

use feelgrasp::{Contact, ContactModel, Grasp};
use nalgebra::Vector3;

/// Contacts on the unit sphere's equator at the given angles (degrees),
/// inward normals, about the centre with L = 1.
pub fn sphere(angles_deg: &[f64], model: ContactModel, mu: f64, edges: usize) -> Grasp {
    let contacts = angles_deg
        .iter()
        .map(|a| {
            let t = a.to_radians();
            let p = Vector3::new(t.cos(), t.sin(), 0.0);
            Contact::new(p, -p, mu).expect("a point on the unit sphere")
        })
        .collect();
    Grasp::new(contacts, model, edges, Vector3::zeros(), 1.0)
}

/// Frictionless contacts (point; inward normal) on a body about the origin, L = 1.
pub fn frictionless(list: &[([f64; 3], [f64; 3])]) -> Grasp {
    let contacts = list
        .iter()
        .map(|(p, n)| {
            Contact::new(Vector3::from(*p), Vector3::from(*n), 0.0).expect("a valid contact")
        })
        .collect();
    Grasp::new(
        contacts,
        ContactModel::Frictionless,
        8,
        Vector3::zeros(),
        1.0,
    )
}

/// The seven form-closing contacts on the cube [-1, 1]^3 (theory notes, T7).
pub fn cube_seven() -> Vec<([f64; 3], [f64; 3])> {
    feelgrasp::examples::CUBE_SEVEN.to_vec()
}
