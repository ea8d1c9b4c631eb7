//! The two quick queries under the planner's clearance verdict, against
//! brute force: whether a segment comes within a distance of a mesh
//! (`segment_mesh_within`, a pruned descent of the mesh's tree) against
//! the smallest segment-triangle distance over every triangle, and the
//! inside test with its grid of cached verdicts (`MeshQuery::contains`)
//! against parry's pseudo-normal test on the same mesh, on a sphere, the
//! mug (with its handle) and a torus (whose hole is outside).

use feelgrasp::hand::segment_mesh::{segment_mesh_within, segment_triangle_closest};
use feelgrasp::object::queries::MeshQuery;
use feelgrasp::object::{builtins, primitives, Mesh};
use nalgebra::Vector3;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::PointQuery;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn meshes() -> Vec<Mesh> {
    vec![
        primitives::icosphere(0.04, 3).unwrap(),
        builtins::builtin("mug").unwrap(),
        primitives::torus(0.04, 0.012, 32, 16).unwrap(),
    ]
}

/// A random point in the mesh's bounding box grown by `grow` on each side.
fn around(mesh: &Mesh, grow: f64, rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let lo = mesh
        .vertices
        .iter()
        .fold(Vector3::repeat(f64::MAX), |a, v| a.inf(v));
    let hi = mesh
        .vertices
        .iter()
        .fold(Vector3::repeat(f64::MIN), |a, v| a.sup(v));
    Vector3::from_fn(|k, _| rng.gen_range(lo[k] - grow..hi[k] + grow))
}

fn brute_distance(mesh: &Mesh, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    mesh.faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| mesh.vertices[i as usize]);
            let (s, t) = segment_triangle_closest(p, q, &a, &b, &c);
            (s - t).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_segment_is_within_a_distance_exactly_when_some_triangle_is() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut near, mut far) = (0, 0);
    for mesh in meshes() {
        let query = MeshQuery::new(&mesh).unwrap();
        for _ in 0..150 {
            let p = around(&mesh, 0.03, &mut rng);
            let dir = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            let q = p + dir * rng.gen_range(0.0..0.04);
            let truth = brute_distance(&mesh, &p, &q);
            // Thresholds on both sides of the true distance, and far off.
            for d in [
                truth * 0.5,
                truth * 0.999,
                truth * 1.001,
                truth + 0.01,
                0.002,
            ] {
                if (d - truth).abs() < 1e-12 {
                    continue;
                }
                let within = segment_mesh_within(&query, &p, &q, d);
                assert_eq!(within, truth < d, "distance {truth}, threshold {d}");
                if within {
                    near += 1;
                } else {
                    far += 1;
                }
            }
        }
    }
    assert!(near > 100 && far > 100, "near {near} far {far}");
    // No distance is below zero or NaN.
    let query = MeshQuery::new(&meshes()[0]).unwrap();
    let p = Vector3::new(0.1, 0.0, 0.0);
    assert!(!segment_mesh_within(&query, &p, &p, 0.0));
    assert!(!segment_mesh_within(&query, &p, &p, f64::NAN));
}

#[test]
fn the_cached_inside_test_agrees_with_the_exact_one_in_any_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for mesh in meshes() {
        let exact = MeshQuery::new(&mesh).unwrap();
        let points: Vec<Vector3<f64>> = (0..4000).map(|_| around(&mesh, 0.01, &mut rng)).collect();
        let truth: Vec<bool> = points
            .iter()
            .map(|p| {
                exact
                    .trimesh()
                    .contains_local_point(PVec::new(p.x, p.y, p.z))
            })
            .collect();
        // The pseudo-normal test is the signed distance's sign.
        for (p, t) in points.iter().zip(&truth) {
            assert_eq!(exact.signed_distance(p) < 0.0, *t, "sign at {p:?}");
        }
        let inside = truth.iter().filter(|&&t| t).count();
        assert!(inside > 200 && inside < 3800, "{inside} of 4000 inside");
        // Forwards, then backwards on a fresh cache: the same answers.
        let cached = MeshQuery::new(&mesh).unwrap();
        for (p, t) in points.iter().zip(&truth) {
            assert_eq!(cached.contains(p), *t, "at {p:?}");
        }
        let fresh = MeshQuery::new(&mesh).unwrap();
        for (p, t) in points.iter().zip(&truth).rev() {
            assert_eq!(fresh.contains(p), *t, "at {p:?}");
        }
        // Asked again, the filled cache still agrees.
        for (p, t) in points.iter().zip(&truth) {
            assert_eq!(cached.contains(p), *t, "again at {p:?}");
        }
    }
}
