//! Which way the normals point: ray hits and surface samples carry the
//! outward face normal, contact sites the inward one, and `inward_normal()`
//! turns the first into the second.

use feelgrasp::object::queries::{sample_surface, MeshQuery};
use feelgrasp::object::{analyze, primitives, AnalyzeOptions};
use nalgebra::Vector3;

#[test]
fn a_ray_hit_on_a_cube_face_has_the_outward_normal_and_its_inward_opposite() {
    // Unit cube centred on the origin; a ray along -x from x = 2 meets the
    // face x = 0.5, whose outward normal is +x.
    let cube = primitives::box_mesh(Vector3::new(1.0, 1.0, 1.0), 2).unwrap();
    let q = MeshQuery::new(&cube).unwrap();
    let origin = Vector3::new(2.0, 0.1, -0.2);
    let hit = q.ray_cast(&origin, &-Vector3::x(), 10.0).unwrap();
    assert!((hit.t - 1.5).abs() < 1e-12, "{}", hit.t);
    assert!(
        (hit.normal - Vector3::x()).norm() < 1e-12,
        "{:?}",
        hit.normal
    );
    assert!((hit.inward_normal() + Vector3::x()).norm() < 1e-12);
    // The inward normal points into the material: a step along it from
    // the hit is inside.
    assert!(q.signed_distance(&(hit.point + 0.01 * hit.inward_normal())) < 0.0);
    assert!(q.signed_distance(&(hit.point + 0.01 * hit.normal)) > 0.0);
}

#[test]
fn surface_samples_of_a_sphere_point_out_and_their_inward_normals_to_the_centre() {
    let s = primitives::icosphere(1.0, 3).unwrap();
    let samples = sample_surface(&s, 200, 7);
    assert_eq!(samples.len(), 200);
    for x in &samples {
        // On a sphere about the origin the outward normal is near the
        // radius direction: within a facet's angle (about 0.07 rad here).
        let radial = x.point.normalize();
        assert!(x.normal.dot(&radial) > 0.99, "{x:?}");
        assert!(x.inward_normal().dot(&radial) < -0.99);
        assert!((x.inward_normal().norm() - 1.0).abs() < 1e-12);
        assert_eq!(x.inward_normal(), -x.normal);
    }
}

#[test]
fn contact_sites_carry_the_inward_normal_a_ray_hit_there_gives() {
    let b = primitives::box_mesh(Vector3::new(0.1, 0.06, 0.04), 4).unwrap();
    let a = analyze(&b, &AnalyzeOptions::default()).unwrap();
    let q = MeshQuery::new(&a.mesh).unwrap();
    assert!(!a.contact_sites.is_empty());
    for s in &a.contact_sites {
        // From outside, along the push, the ray meets the site's face.
        let from = s.point - 0.5 * s.normal;
        let hit = q.ray_cast(&from, &s.normal, 1.0).unwrap();
        assert!((hit.point - s.point).norm() < 1e-9, "{s:?}");
        assert!((hit.inward_normal() - s.normal).norm() < 1e-9, "{s:?}");
        assert!(hit.normal.dot(&s.normal) < -0.999);
    }
}
