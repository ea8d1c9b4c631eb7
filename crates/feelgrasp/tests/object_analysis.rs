//! The whole analysis: shape classes, symmetry, built-ins, invariance, and a
//! real mesh from outside the project checked against an independent tool.

use feelgrasp::object::shape::{GrossShape, ShapeClass};
use feelgrasp::object::{analyze, builtins, io, primitives, AnalyzeOptions, LoadOptions};
use nalgebra::{Rotation3, Vector3};

fn opts() -> AnalyzeOptions {
    AnalyzeOptions {
        density: 1.0,
        ..Default::default()
    }
}

#[test]
fn zingg_classes_of_boxes() {
    for (size, class) in [
        ((3.0, 1.0, 1.0), ShapeClass::Elongated),
        ((3.0, 3.0, 1.0), ShapeClass::Flat),
        ((1.0, 1.0, 1.0), ShapeClass::Round),
        ((4.0, 2.0, 1.0), ShapeClass::Bladed),
    ] {
        let b = primitives::box_mesh(Vector3::new(size.0, size.1, size.2), 2).unwrap();
        let a = analyze(&b, &opts()).unwrap();
        assert_eq!(a.shape_class.class, class, "{size:?}");
        // Ratios of the equivalent ellipsoid equal the side ratios for a box.
        let s = [size.0, size.1, size.2];
        assert!((a.shape_class.p - s[1] / s[0]).abs() < 1e-9);
        assert!((a.shape_class.q - s[2] / s[1]).abs() < 1e-9);
    }
}

#[test]
fn the_papers_gross_categories_of_everyday_boxes() {
    // (size in mm, Zingg's class, the paper's category). A box's
    // equivalent-ellipsoid ratios are its side ratios: the domino has
    // p = 0.5, q = 0.29, the Jenga block p = 0.33, q = 0.6, both blades in
    // Zingg's terms and flat to a hand; a pencil-sized rod is elongated.
    for (size, class, category) in [
        ((48.0, 24.0, 7.0), ShapeClass::Bladed, GrossShape::Flat),
        ((75.0, 25.0, 15.0), ShapeClass::Bladed, GrossShape::Flat),
        (
            (7.0, 175.0, 7.0),
            ShapeClass::Elongated,
            GrossShape::Elongated,
        ),
        ((85.0, 54.0, 0.8), ShapeClass::Bladed, GrossShape::Flat),
        ((120.0, 120.0, 10.0), ShapeClass::Flat, GrossShape::Flat),
        ((40.0, 40.0, 40.0), ShapeClass::Round, GrossShape::Round),
        ((50.0, 40.0, 45.0), ShapeClass::Round, GrossShape::Round),
    ] {
        let s = Vector3::new(size.0, size.1, size.2) * 1e-3;
        let b = primitives::box_mesh(s, 1).unwrap();
        let a = analyze(&b, &opts()).unwrap();
        assert_eq!(a.shape_class.class, class, "{size:?}");
        assert_eq!(a.shape_class.category, category, "{size:?}");
    }
    // A fine sphere is round, a pencil-like cylinder elongated.
    let s = primitives::icosphere(0.03, 3).unwrap();
    assert_eq!(
        analyze(&s, &opts()).unwrap().shape_class.category,
        GrossShape::Round
    );
    let c = primitives::cylinder(0.004, 0.17, 24, 4).unwrap();
    assert_eq!(
        analyze(&c, &opts()).unwrap().shape_class.category,
        GrossShape::Elongated
    );
}

#[test]
fn symmetry_of_a_box_a_cylinder_and_a_cone() {
    let b = primitives::box_mesh(Vector3::new(3.0, 2.0, 1.0), 2).unwrap();
    let a = analyze(&b, &opts()).unwrap();
    for ax in &a.symmetry.axes {
        assert_eq!(ax.rotational_order, 2);
        assert!(ax.mirror_plane && !ax.revolution);
    }
    assert!(a.symmetry.central);
    let c = primitives::cylinder(0.2, 1.0, 64, 8).unwrap();
    let a = analyze(&c, &opts()).unwrap();
    let e1 = &a.symmetry.axes[0];
    assert!(e1.axis.z.abs() > 0.999);
    assert!(e1.revolution && e1.mirror_plane);
    let k = primitives::cone(0.2, 1.0, 64, 8).unwrap();
    let a = analyze(&k, &opts()).unwrap();
    let e1 = &a.symmetry.axes[0];
    assert!(e1.revolution && !e1.mirror_plane && !a.symmetry.central);
}

#[test]
fn builtins_analyse_cleanly() {
    for name in builtins::NAMES {
        let m = io::load(&format!("builtin:{name}"), &LoadOptions::default()).unwrap();
        let a = analyze(&m, &AnalyzeOptions::default()).unwrap();
        assert!(a.mesh_report.closed && !a.volume_is_estimate, "{name}");
        assert_eq!(a.components, 1, "{name}");
        let g = if name == "torus" || name == "mug" {
            1
        } else {
            0
        };
        assert_eq!(a.genus, Some(g), "{name}");
        assert_eq!(a.holes.len(), g as usize, "{name}");
        assert!(!a.contact_sites.is_empty(), "{name}");
        assert!(!a.resting_poses.is_empty(), "{name}");
        for s in &a.contact_sites {
            assert!((s.normal.norm() - 1.0).abs() < 1e-9);
        }
        match name {
            "vase" | "bottle" => assert_eq!(a.necks.len(), 1, "{name}: {:?}", a.necks),
            "box" | "sphere" | "torus" => assert!(a.necks.is_empty(), "{name}"),
            _ => {}
        }
    }
}

#[test]
fn torus_centre_of_gravity_is_in_its_hole() {
    let a = analyze(&builtins::builtin("torus").unwrap(), &opts()).unwrap();
    assert_eq!(a.shape_class.class, ShapeClass::Flat);
    let h = &a.holes[0];
    assert!((h.centre - a.center_of_mass).norm() < 0.002);
    // Free diameter 2(R - r) = 2(0.04 - 0.012) = 0.056 m.
    assert!(
        (h.free_diameter - 0.056).abs() < 0.004,
        "{}",
        h.free_diameter
    );
}

#[test]
fn analysis_is_invariant_under_rigid_motion_and_retriangulation() {
    let base = builtins::builtin("vase").unwrap();
    let a = analyze(&base, &opts()).unwrap();
    let r = *Rotation3::from_euler_angles(0.4, 1.0, -0.3).matrix();
    let t = Vector3::new(0.1, -0.2, 0.3);
    let b = analyze(&base.transformed(&r, &t), &opts()).unwrap();
    let c = analyze(&base.subdivided(), &opts()).unwrap();
    for other in [&b, &c] {
        assert!((a.volume - other.volume).abs() < 1e-12);
        assert_eq!(a.shape_class.class, other.shape_class.class);
        assert_eq!(a.genus, other.genus);
        assert_eq!(a.necks.len(), other.necks.len());
        assert!((a.necks[0].area - other.necks[0].area).abs() < 0.03 * a.necks[0].area);
        for k in 0..3 {
            assert!((a.principal_moments[k] - other.principal_moments[k]).abs() < 1e-12);
        }
        assert_eq!(
            a.symmetry.axes[0].revolution,
            other.symmetry.axes[0].revolution
        );
    }
    assert!((r * a.center_of_mass + t - b.center_of_mass).norm() < 1e-12);
    let na = r * a.necks[0].centre + t;
    assert!((na - b.necks[0].centre).norm() < 0.005);
}

#[test]
fn open_mesh_gets_hull_estimates_and_a_surface_analysis() {
    let mut b = primitives::box_mesh(Vector3::new(1.0, 1.0, 1.0), 2).unwrap();
    let n = b.faces.len();
    b.faces.truncate(n - 8); // remove one whole side
    let a = analyze(&b, &opts()).unwrap();
    assert!(a.volume_is_estimate);
    assert_eq!(a.boundary_loops, 1);
    assert!(
        (a.volume - 1.0).abs() < 1e-9,
        "hull of the open box is the cube"
    );
    assert!(a.holes.is_empty() && a.necks.is_empty());
    assert!(!a.patches.is_empty());
    // Sections and skeleton are empty, not missing (docs/cli.md).
    assert!(a.sections.is_empty());
    let v = serde_json::to_value(&a).unwrap();
    assert_eq!(
        v["skeleton"]["nodes"],
        serde_json::json!([]),
        "{}",
        v["skeleton"]
    );
    assert_eq!(v["skeleton"]["edges"], serde_json::json!([]));
    assert_eq!(v["skeleton"]["cycles"], 0);
}

/// `Moon.stl` and `Star.stl` ship in the numpy-stl 3.1.2 source
/// distribution (tests/stl_binary/, BSD-3-Clause, Rick van Hattem; the
/// licence is beside the files). Expected figures were computed with trimesh
/// 5.2.5 (`trimesh.load(f, force='mesh')`: `volume`, `area`, `center_mass`,
/// `moment_inertia` at density 1, `principal_inertia_components`,
/// `euler_number`, `convex_hull.volume`).
#[test]
fn real_meshes_match_trimesh() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/data/meshes/numpy-stl/");
    struct Want {
        file: &'static str,
        faces: usize,
        vertices: usize,
        volume: f64,
        area: f64,
        com: [f64; 3],
        inertia: [[f64; 3]; 3],
        principal: [f64; 3],
        hull_volume: f64,
    }
    let cases = [
        Want {
            file: "Moon.stl",
            faces: 116,
            vertices: 60,
            volume: 0.888722584992,
            area: 7.77263427697,
            com: [0.906912735392, 0.170731345735, 1.500000545129],
            inertia: [
                [
                    0.5620971475211128,
                    -0.00045695558623534997,
                    2.235394056411804e-07,
                ],
                [
                    -0.00045695558623534997,
                    0.656851691369911,
                    1.833381040862133e-08,
                ],
                [
                    2.235394056411804e-07,
                    1.833381040862133e-08,
                    0.11246476733793143,
                ],
            ],
            principal: [0.112464767338, 0.562094943895, 0.656853894996],
            hull_volume: 1.31818760733,
        },
        Want {
            file: "Star.stl",
            faces: 68,
            vertices: 36,
            volume: 1.41659933914,
            area: 11.2682054899,
            com: [1.299040201914, 0.17019659651, 1.499998801359],
            inertia: [
                [
                    0.5095491316240678,
                    4.248219763491436e-08,
                    7.402665543390487e-14,
                ],
                [
                    4.248219763491436e-08,
                    0.9912364497922411,
                    1.642255544457124e-08,
                ],
                [
                    7.402665543390487e-14,
                    1.642255544457124e-08,
                    0.5095500835122011,
                ],
            ],
            principal: [0.509549131624, 0.509550083512, 0.991236449792],
            hull_volume: 1.97873031267,
        },
    ];
    for w in cases {
        let m = io::load(&format!("{dir}{}", w.file), &LoadOptions::default()).unwrap();
        let a = analyze(&m, &opts()).unwrap();
        assert_eq!(a.mesh_report.faces, w.faces, "{}", w.file);
        assert_eq!(a.mesh_report.vertices, w.vertices, "{}", w.file);
        assert_eq!(
            (a.euler_characteristic, a.genus, a.components),
            (2, Some(0), 1)
        );
        assert!(a.mesh_report.closed);
        let rel = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs().max(1.0);
        assert!(rel(a.volume, w.volume), "{}: {}", w.file, a.volume);
        assert!(rel(a.surface_area, w.area), "{}", w.file);
        for i in 0..3 {
            assert!(rel(a.center_of_mass[i], w.com[i]), "{}", w.file);
            assert!(rel(a.principal_moments[i], w.principal[i]), "{}", w.file);
            for j in 0..3 {
                assert!(
                    (a.inertia[i][j] - w.inertia[i][j]).abs() < 1e-9,
                    "{}",
                    w.file
                );
            }
        }
        let hull = feelgrasp::object::resting::convex_hull(&m).unwrap();
        let hv = feelgrasp::object::mass::signed_volume(&hull);
        assert!(rel(hv, w.hull_volume), "{}: hull {hv}", w.file);
    }
    // The same moon as CRLF ASCII STL (numpy-stl tests/stl_tests/dos.stl);
    // trimesh: volume 0.888722627461 (read in double precision; the STL
    // reader here keeps single precision, as binary STL does).
    let m = io::load(
        &format!("{dir}Moon_ascii_crlf.stl"),
        &LoadOptions::default(),
    )
    .unwrap();
    let a = analyze(&m, &opts()).unwrap();
    assert!((a.volume - 0.888722627461).abs() < 1e-6);
    assert_eq!(a.mesh_report.vertices, 60);
}

/// `triamid.stl` (numpy-stl 3.1.2, tests/stl_tests/) has faces wound
/// inconsistently. trimesh 5.2.5 after `repair.fix_winding` and
/// `repair.fix_inversion`: volume 10.6666666667, centre of mass (1, 1, 1),
/// inertia [[12.8, 2.1333, 2.1333], [2.1333, 12.8, 2.1333], [2.1333, 2.1333, 12.8]]
/// (density 1).
#[test]
fn inconsistently_wound_real_mesh_is_repaired_like_trimesh() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/data/meshes/numpy-stl/");
    let m = io::load(&format!("{dir}triamid.stl"), &LoadOptions::default()).unwrap();
    let a = analyze(&m, &opts()).unwrap();
    assert!(a.mesh_report.faces_reoriented > 0);
    assert!(!a.volume_is_estimate);
    assert!((a.volume - 32.0 / 3.0).abs() < 1e-9, "{}", a.volume);
    assert!((a.center_of_mass - Vector3::new(1.0, 1.0, 1.0)).norm() < 1e-9);
    let want = [
        [12.8, 32.0 / 15.0, 32.0 / 15.0],
        [32.0 / 15.0, 12.8, 32.0 / 15.0],
        [32.0 / 15.0, 32.0 / 15.0, 12.8],
    ];
    for (row, want_row) in a.inertia.iter().zip(&want) {
        for (x, w) in row.iter().zip(want_row) {
            assert!((x - w).abs() < 1e-9, "{:?}", a.inertia);
        }
    }
}

#[test]
fn units_and_scale() {
    let mm = LoadOptions {
        units: io::Units::Millimetres,
        scale: 2.0,
    };
    let m = io::load("builtin:box", &mm).unwrap();
    let a = analyze(&m, &opts()).unwrap();
    let v = 0.10 * 0.06 * 0.04 * (0.002f64).powi(3);
    assert!((a.volume - v).abs() < 1e-9 * v);
}

mod properties {
    use super::*;
    use feelgrasp::object::queries::MeshQuery;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(8))]
        /// On any superquadric, every contact site lies on the surface and
        /// its normal points inward; volumes and classes survive a rigid motion.
        #[test]
        fn sites_lie_on_the_surface_and_push_inward(
            ax in 0.03..0.1f64, ay in 0.03..0.1f64, az in 0.03..0.1f64,
            e1 in 0.3..1.5f64, e2 in 0.3..1.5f64, rx in -3.0..3.0f64, rz in -3.0..3.0f64,
        ) {
            let m = primitives::superquadric(Vector3::new(ax, ay, az), e1, e2, 40, 20).unwrap();
            let a = analyze(&m, &AnalyzeOptions::default()).unwrap();
            let q = MeshQuery::new(&m).unwrap();
            prop_assert!(!a.contact_sites.is_empty());
            for s in &a.contact_sites {
                prop_assert!(q.distance(&s.point) < 1e-9);
                prop_assert!((s.normal.norm() - 1.0).abs() < 1e-9);
                let step = 1e-4 * a.max_radius;
                prop_assert!(q.signed_distance(&(s.point + s.normal * step)) < 0.0);
            }
            let r = *Rotation3::from_euler_angles(rx, 0.2, rz).matrix();
            let b = analyze(&m.transformed(&r, &Vector3::new(0.3, 0.1, -0.2)), &AnalyzeOptions::default()).unwrap();
            prop_assert!((a.volume - b.volume).abs() < 1e-12 * a.volume.max(1e-9) + 1e-15);
            prop_assert_eq!(a.shape_class.class, b.shape_class.class);
            prop_assert_eq!(a.genus, Some(0));
            prop_assert_eq!(a.resting_poses.len(), b.resting_poses.len());
        }
    }
}

#[test]
fn square_prism_axes_align_with_its_faces_whatever_the_mesh_frame() {
    // Two equal principal moments: the axes in that plane are arbitrary
    // until aligned with the mirror planes.
    let p = primitives::box_mesh(Vector3::new(1.0, 1.0, 3.0), 2).unwrap();
    let r = *Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5).matrix();
    let a = analyze(&p.transformed(&r, &Vector3::new(0.2, 0.0, 0.0)), &opts()).unwrap();
    let e1 = &a.symmetry.axes[0];
    assert!(e1.axis.z.abs() > 0.999);
    assert_eq!(e1.rotational_order, 4);
    assert!(
        a.symmetry.axes.iter().all(|s| s.mirror_plane),
        "{:?}",
        a.symmetry
    );
    // e2 lies along a face normal (or a diagonal mirror), at a multiple of 45°.
    let e2 = a.principal_axes[1];
    let ang = e2.y.atan2(e2.x) - 0.5;
    let k = (ang / std::f64::consts::FRAC_PI_4).round();
    assert!(
        (ang - k * std::f64::consts::FRAC_PI_4).abs() < 0.02,
        "{e2:?}"
    );
}
