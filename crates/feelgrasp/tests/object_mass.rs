//! Mass properties, topology and repair against analytic answers.

use feelgrasp::object::{builtins, check, mass, primitives, topology, Mesh};
use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-300)
}

#[test]
fn unit_cube_volume_and_covariance() {
    let cube = primitives::box_mesh(Vector3::new(1.0, 1.0, 1.0), 3).unwrap();
    let m = mass::mass_properties(&cube, 1.0).unwrap();
    assert!((m.volume - 1.0).abs() < 1e-12);
    assert!(m.center_of_mass.norm() < 1e-12);
    assert!((m.covariance - Matrix3::identity() / 12.0).norm() < 1e-12);
    // J = ρ(tr C I - C) = I/6 for the unit cube.
    assert!((m.inertia - Matrix3::identity() / 6.0).norm() < 1e-12);
}

#[test]
fn box_covariance_is_v_over_12_diag() {
    let (a, b, c) = (3.0, 1.5, 0.5);
    let bx = primitives::box_mesh(Vector3::new(a, b, c), 2)
        .unwrap()
        .transformed(&Matrix3::identity(), &Vector3::new(1.0, -2.0, 0.5));
    let m = mass::mass_properties(&bx, 2.0).unwrap();
    let v = a * b * c;
    assert!(close(m.volume, v, 1e-12));
    assert!((m.center_of_mass - Vector3::new(1.0, -2.0, 0.5)).norm() < 1e-12);
    let want = Matrix3::from_diagonal(&Vector3::new(a * a, b * b, c * c)) * v / 12.0;
    assert!((m.covariance - want).norm() < 1e-12);
    assert!(close(m.mass, 2.0 * v, 1e-12));
    // Principal axes: e1 along x (largest spread).
    assert!(m.principal_axes.column(0).x.abs() > 1.0 - 1e-9);
}

#[test]
fn sphere_covariance_converges_to_vr2_over_5() {
    let r = 0.7;
    let s = primitives::icosphere(r, 5).unwrap();
    let m = mass::mass_properties(&s, 1.0).unwrap();
    let v = 4.0 / 3.0 * PI * r.powi(3);
    // An inscribed polyhedron: volume slightly low, within 0.1 % at 20480 faces.
    assert!(close(m.volume, v, 1e-3), "{}", m.volume);
    for i in 0..3 {
        assert!(close(m.covariance[(i, i)], v * r * r / 5.0, 2e-3));
    }
}

#[test]
fn cylinder_and_torus_volumes() {
    let c = primitives::cylinder(0.5, 2.0, 256, 4).unwrap();
    let want = PI * 0.25 * 2.0;
    let got = mass::signed_volume(&c);
    // Polygon area factor (n/2π) sin(2π/n).
    let n = 256.0;
    let poly = want * n / (2.0 * PI) * (2.0 * PI / n).sin();
    assert!(close(got, poly, 1e-9));
    let t = primitives::torus(2.0, 0.5, 128, 64).unwrap();
    assert!(close(
        mass::signed_volume(&t),
        2.0 * PI * PI * 2.0 * 0.25,
        4e-3
    ));
}

#[test]
fn topology_of_primitives() {
    for (mesh, chi, g) in [
        (primitives::icosphere(1.0, 2).unwrap(), 2, 0),
        (
            primitives::box_mesh(Vector3::new(1.0, 2.0, 3.0), 3).unwrap(),
            2,
            0,
        ),
        (primitives::cylinder(1.0, 1.0, 16, 3).unwrap(), 2, 0),
        (primitives::cone(1.0, 1.0, 16, 3).unwrap(), 2, 0),
        (primitives::capsule(1.0, 1.0, 16, 4).unwrap(), 2, 0),
        (primitives::torus(2.0, 0.5, 24, 12).unwrap(), 0, 1),
        (
            primitives::superquadric(Vector3::new(1.0, 2.0, 0.5), 0.5, 1.5, 24, 12).unwrap(),
            2,
            0,
        ),
    ] {
        let t = topology::topology(&mesh);
        assert!(t.closed, "{}", mesh.name);
        assert_eq!(t.components, 1, "{}", mesh.name);
        assert_eq!(t.euler_characteristic, chi, "{}", mesh.name);
        assert_eq!(t.genus, Some(g), "{}", mesh.name);
        assert!(mass::signed_volume(&mesh) > 0.0, "{}", mesh.name);
    }
}

#[test]
fn mug_has_genus_one() {
    let mug = builtins::builtin("mug").unwrap();
    let (mug, report) = check::repair(&mug, 1e-9).unwrap();
    assert!(report.closed);
    let t = topology::topology(&mug);
    assert_eq!(t.components, 1);
    assert_eq!(t.genus, Some(1));
    // Volume: cup (outer cylinder minus cavity) plus about half a torus tube.
    // Outer radius 0.035 m, height 0.09 m; cavity radius 0.03 m above a
    // 6 mm base.
    let cup = PI * 0.035f64.powi(2) * 0.09 - PI * 0.03f64.powi(2) * 0.084;
    let v = mass::signed_volume(&mug);
    assert!(v > cup * 0.9 && v < cup * 1.6, "{v} vs cup {cup}");
}

#[test]
fn open_mesh_topology_has_boundary_loops() {
    let mut cube = primitives::box_mesh(Vector3::new(1.0, 1.0, 1.0), 2).unwrap();
    // Remove the two triangles of one corner square: one hole.
    let n = cube.faces.len();
    cube.faces.truncate(n - 2);
    let t = topology::topology(&cube);
    assert!(!t.closed);
    assert_eq!(t.boundary_loops, 1);
    // Disc: χ = 1, genus 0.
    assert_eq!(t.euler_characteristic, 1);
    assert_eq!(t.genus, Some(0));
}

#[test]
fn repair_welds_flips_and_reports() {
    // Unwelded "STL soup" of an inside-out cube with one face wound the
    // other way and one duplicate.
    let cube = primitives::box_mesh(Vector3::new(1.0, 1.0, 1.0), 1).unwrap();
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for (i, f) in cube.faces.iter().enumerate() {
        let b = vertices.len() as u32;
        for &v in f {
            vertices.push(cube.vertices[v as usize] + Vector3::repeat(1e-12));
        }
        faces.push(if i == 3 {
            [b, b + 1, b + 2]
        } else {
            [b, b + 2, b + 1]
        });
    }
    faces.push(faces[0]);
    let soup = Mesh::new("soup", vertices, faces).unwrap();
    let (fixed, r) = check::repair(&soup, 1e-9).unwrap();
    assert_eq!(r.vertices, 8);
    assert_eq!(r.duplicate_faces_removed, 1);
    assert_eq!(r.faces_reoriented, 1);
    assert_eq!(r.inverted_components_flipped, 1);
    assert!(r.closed && !r.volume_is_estimate);
    assert!((mass::signed_volume(&fixed) - 1.0).abs() < 1e-9);
}

#[test]
fn non_manifold_edge_is_an_error_naming_faces() {
    let v = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::new(0.0, 0.0, 1.0),
    ];
    let m = Mesh::new("fan", v, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap();
    let err = check::repair(&m, 1e-9).unwrap_err().to_string();
    assert!(err.contains("fan") && err.contains("non-manifold"), "{err}");
    assert!(err.contains("[0, 1, 2]"), "{err}");
}

#[test]
fn zero_area_mesh_is_an_error() {
    let v = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(2.0, 0.0, 0.0),
    ];
    let m = Mesh::new("line", v, vec![[0, 1, 2]]).unwrap();
    let err = check::repair(&m, 1e-9).unwrap_err().to_string();
    assert!(err.contains("line") && err.contains("zero area"), "{err}");
}

fn rotation(ax: f64, ay: f64, az: f64) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(ax, ay, az).matrix()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn mass_properties_follow_rigid_motion(
        ax in -3.0..3.0f64, ay in -3.0..3.0f64, az in -3.0..3.0f64,
        tx in -5.0..5.0f64, ty in -5.0..5.0f64, tz in -5.0..5.0f64,
    ) {
        let mesh = primitives::superquadric(Vector3::new(1.0, 0.6, 0.3), 0.7, 1.2, 24, 12).unwrap();
        let r = rotation(ax, ay, az);
        let t = Vector3::new(tx, ty, tz);
        let a = mass::mass_properties(&mesh, 1.0).unwrap();
        let b = mass::mass_properties(&mesh.transformed(&r, &t), 1.0).unwrap();
        prop_assert!((a.volume - b.volume).abs() < 1e-9);
        prop_assert!((r * a.center_of_mass + t - b.center_of_mass).norm() < 1e-9);
        prop_assert!((r * a.inertia * r.transpose() - b.inertia).norm() < 1e-9);
        for i in 0..3 {
            prop_assert!((a.principal_moments[i] - b.principal_moments[i]).abs() < 1e-9);
        }
        let ta = topology::topology(&mesh);
        let tb = topology::topology(&mesh.transformed(&r, &t));
        prop_assert_eq!(ta, tb);
    }

    #[test]
    fn retriangulation_keeps_volume_and_topology(levels in 1usize..3) {
        let mut mesh = primitives::box_mesh(Vector3::new(2.0, 1.0, 0.5), 1).unwrap();
        for _ in 0..levels { mesh = mesh.subdivided(); }
        let m = mass::mass_properties(&mesh, 1.0).unwrap();
        prop_assert!((m.volume - 1.0).abs() < 1e-12);
        prop_assert!((m.covariance[(0, 0)] - 4.0 / 12.0).abs() < 1e-12);
        let t = topology::topology(&mesh);
        prop_assert_eq!((t.euler_characteristic, t.genus), (2, Some(0)));
    }
}

#[test]
fn hollow_sphere_keeps_its_cavity() {
    let outer = primitives::icosphere(1.0, 3).unwrap();
    let mut inner = primitives::icosphere(0.5, 3).unwrap();
    inner.flip(); // a cavity: normals point into the hole
    let n = outer.vertices.len() as u32;
    let mut v = outer.vertices.clone();
    v.extend(inner.vertices.iter().copied());
    let mut f = outer.faces.clone();
    f.extend(inner.faces.iter().map(|t| [t[0] + n, t[1] + n, t[2] + n]));
    let shell = Mesh::new("shell", v, f).unwrap();
    let (fixed, r) = check::repair(&shell, 1e-9).unwrap();
    assert_eq!(r.inverted_components_flipped, 0);
    assert_eq!(r.components, 2);
    let want = mass::signed_volume(&outer) + mass::signed_volume(&inner);
    assert!((mass::signed_volume(&fixed) - want).abs() < 1e-12);
    let t = topology::topology(&fixed);
    assert_eq!((t.euler_characteristic, t.genus), (4, Some(0)));
}

#[test]
fn moebius_band_is_refused_as_non_orientable() {
    let n = 24;
    let mut v = Vec::new();
    for i in 0..n {
        let a = 2.0 * PI * i as f64 / n as f64;
        for s in [-0.2, 0.2] {
            let (c, d) = ((a / 2.0).cos(), (a / 2.0).sin());
            v.push(Vector3::new(
                (1.0 + s * c) * a.cos(),
                (1.0 + s * c) * a.sin(),
                s * d,
            ));
        }
    }
    let mut f = Vec::new();
    for i in 0..n {
        let (a, b) = (2 * i as u32, 2 * i as u32 + 1);
        let (c, d) = if i + 1 < n {
            (2 * (i + 1) as u32, 2 * (i + 1) as u32 + 1)
        } else {
            (1, 0) // the half twist joins the ends crosswise
        };
        f.push([a, c, b]);
        f.push([b, c, d]);
    }
    let m = Mesh::new("band", v, f).unwrap();
    let e = check::repair(&m, 1e-9).unwrap_err().to_string();
    assert!(e.contains("band") && e.contains("not orientable"), "{e}");
}

#[test]
fn open_tube_has_two_boundary_loops_and_genus_zero() {
    let mut c = primitives::cylinder(0.5, 2.0, 32, 4).unwrap();
    let cap = |m: &Mesh, f: &[u32; 3]| {
        f.iter()
            .all(|&v| (m.vertices[v as usize].z.abs() - 1.0).abs() < 1e-12)
    };
    let keep: Vec<[u32; 3]> = c.faces.iter().copied().filter(|f| !cap(&c, f)).collect();
    c.faces = keep;
    let t = topology::topology(&c);
    assert_eq!(
        (t.boundary_loops, t.euler_characteristic, t.genus),
        (2, 0, Some(0))
    );
    let table = topology::EdgeTable::new(&c);
    let loops = topology::boundary_loops(&table);
    assert!(loops.iter().all(|l| l.len() == 32));
}

#[test]
fn bow_tie_vertex_is_split() {
    // Two tetrahedra touching at the origin only.
    let v = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(-1.0, 0.0, 0.0),
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
    ];
    let f = vec![
        [0, 2, 1],
        [0, 1, 3],
        [0, 3, 2],
        [1, 2, 3],
        [0, 4, 5],
        [0, 6, 4],
        [0, 5, 6],
        [4, 6, 5],
    ];
    let m = Mesh::new("bowtie", v, f).unwrap();
    let before = topology::topology(&m);
    assert_eq!(
        before.genus, None,
        "χ = 3 with two components is no surface"
    );
    let (fixed, r) = check::repair(&m, 1e-9).unwrap();
    assert_eq!(r.non_manifold_vertices_split, 1);
    let t = topology::topology(&fixed);
    assert_eq!(
        (t.components, t.euler_characteristic, t.genus),
        (2, 4, Some(0))
    );
    assert!((mass::signed_volume(&fixed) - 2.0 / 6.0).abs() < 1e-12);
}
