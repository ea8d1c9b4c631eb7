//! Cross-sections, the Reeb graph, holes and necks against known shapes.

use feelgrasp::object::topology::EdgeTable;
use feelgrasp::object::{builtins, check, mass, primitives, skeleton, Mesh};
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::PI;

/// Spheres of radius 1 at z = ±2 joined by a cylinder of radius 0.3.
fn dumbbell(segments: usize) -> Mesh {
    let zj = 2.0 - (1.0f64 - 0.09).sqrt(); // where the cylinder meets a sphere
    let mut p = vec![[0.0, -3.0]];
    let n = 40;
    let a_end = (0.3f64).asin(); // polar angle (from the far pole) at the joint
    for i in 1..=n {
        let phi = (PI - a_end) * i as f64 / n as f64; // angle from south pole
        p.push([phi.sin(), -2.0 - phi.cos()]);
    }
    for i in 1..20 {
        p.push([0.3, -zj + 2.0 * zj * i as f64 / 20.0]);
    }
    for i in (0..n).rev() {
        let phi = (PI - a_end) * i as f64 / n as f64;
        p.push([phi.sin(), 2.0 + phi.cos()]);
    }
    p.last_mut().unwrap()[0] = 0.0;
    primitives::revolution(&p, segments).unwrap()
}

fn graph(mesh: &Mesh, axis: Vector3<f64>, n: usize) -> skeleton::ReebGraph {
    let table = EdgeTable::new(mesh);
    let c = mass::mass_properties(mesh, 1.0).unwrap().center_of_mass;
    skeleton::reeb_graph(mesh, &table, &c, &axis, n)
}

#[test]
fn dumbbell_has_one_neck_of_area_009_pi_at_z0() {
    let m = dumbbell(96);
    let g = graph(&m, Vector3::z(), 64);
    assert_eq!(g.cycles, 0);
    let necks = g.necks(0.6);
    assert_eq!(necks.len(), 1, "{necks:?}");
    let n = &necks[0];
    // Polygon of 96 sides: area factor (96/2π) sin(2π/96) = 0.99929.
    assert!((n.area - 0.09 * PI).abs() < 0.01 * 0.09 * PI, "{}", n.area);
    assert!(n.centre.norm() < 0.1, "{:?}", n.centre);
    assert!((n.aperture - 0.6).abs() < 0.01);
    assert!(g.holes().is_empty());
}

#[test]
fn torus_sliced_along_x_goes_1_2_1_and_along_axis_has_inner_loop() {
    let t = primitives::torus(2.0, 0.5, 96, 32).unwrap();
    let gx = graph(&t, Vector3::x(), 64);
    let counts: Vec<usize> = gx.sections.iter().map(|s| s.loops.len()).collect();
    assert_eq!(counts[0], 1);
    assert_eq!(counts[32], 2);
    assert_eq!(counts[63], 1);
    assert_eq!(gx.cycles, 1);
    let gz = graph(&t, Vector3::z(), 64);
    assert!(gz
        .sections
        .iter()
        .all(|s| s.inner_loops() == 1 && s.outer_loops() == 1));
    assert_eq!(gz.cycles, 1);
    let mut cand = gx.holes();
    cand.extend(gz.holes());
    let holes = skeleton::merge_holes(cand, Some(1));
    assert_eq!(holes.len(), 1);
    let h = &holes[0];
    // The torus's centre of gravity lies in its hole.
    assert!(h.centre.norm() < 0.05, "{:?}", h.centre);
    assert!(h.axis.z.abs() > 0.99, "{:?}", h.axis);
    assert!((h.free_diameter - 3.0).abs() < 0.1, "{}", h.free_diameter);
}

#[test]
fn torus_hole_follows_rigid_motion() {
    let r = *Rotation3::from_euler_angles(0.3, -0.7, 1.1).matrix();
    let tr = Vector3::new(0.5, -1.0, 2.0);
    let t = primitives::torus(2.0, 0.5, 96, 32)
        .unwrap()
        .transformed(&r, &tr);
    let props = mass::mass_properties(&t, 1.0).unwrap();
    let mut cand = Vec::new();
    for k in 0..3 {
        let axis: Vector3<f64> = props.principal_axes.column(k).into();
        cand.extend(graph(&t, axis, 64).holes());
    }
    let holes = skeleton::merge_holes(cand, Some(1));
    assert_eq!(holes.len(), 1);
    assert!((holes[0].centre - tr).norm() < 0.05);
    assert!(holes[0].axis.dot(&(r * Vector3::z())).abs() > 0.99);
}

#[test]
fn mug_handle_hole_is_found_and_cavity_is_not_a_hole() {
    let (mug, _) = check::repair(&builtins::builtin("mug").unwrap(), 1e-9).unwrap();
    let mut cand = Vec::new();
    let mut cycles = Vec::new();
    for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
        let g = graph(&mug, axis, 64);
        cycles.push(g.cycles);
        cand.extend(g.holes());
    }
    assert!(cycles.iter().all(|&c| c <= 1), "{cycles:?}");
    assert!(cycles.contains(&1));
    let holes = skeleton::merge_holes(cand, Some(1));
    assert_eq!(holes.len(), 1, "{holes:?}");
    let h = &holes[0];
    // The cup's outer radius is 0.035 m, its height 0.09 m; the handle is a
    // half torus of radius Rh = 0.025 m and tube rh = 0.006 m centred on
    // the wall at half height. The hole runs from the wall (x = 0.035) to
    // the handle's inner side (x = 0.035 + Rh - rh = 0.054).
    let want = Vector3::new((0.035 + 0.054) / 2.0, 0.0, 0.09 / 2.0);
    assert!((h.centre - want).norm() < 0.01, "{:?}", h.centre);
    assert!(h.axis.y.abs() > 0.95, "{:?}", h.axis);
    // The hole is a half disc of radius Rh - rh = 0.019 m between the wall
    // and the handle: the largest disc through it has diameter 0.019 m.
    assert!(
        (h.free_diameter - 0.019).abs() < 0.003,
        "{}",
        h.free_diameter
    );
}

#[test]
fn vase_has_a_neck_near_its_narrowest_height() {
    let v = builtins::builtin("vase").unwrap();
    let g = graph(&v, Vector3::z(), 64);
    let necks = g.necks(0.6);
    assert_eq!(necks.len(), 1, "{necks:?}");
    let c = mass::mass_properties(&v, 1.0).unwrap().center_of_mass;
    // The profile's narrowest knot: radius 0.014 m at z = 0.122 m (levels
    // 0.16/64 m apart).
    let z = c.z + necks[0].t;
    assert!((z - 0.122).abs() < 0.01, "{z}");
    assert!((necks[0].aperture - 0.028).abs() < 0.002, "{:?}", necks[0]);
    // Less than half the body (0.076 m across at its widest knot), and so
    // well within the 0.09 m a pinch of the PAMH spans.
    assert!(necks[0].aperture < 0.5 * 0.076);
}

#[test]
fn section_areas_of_a_box_are_exact_and_skeleton_is_a_chain() {
    let b = primitives::box_mesh(Vector3::new(3.0, 1.0, 0.5), 4).unwrap();
    let g = graph(&b, Vector3::x(), 16);
    for s in &g.sections {
        assert_eq!(s.loops.len(), 1);
        assert!((s.area() - 0.5).abs() < 1e-12);
    }
    let sk = g.skeleton();
    assert_eq!(sk.cycles, 0);
    assert_eq!(sk.edges.len(), 15);
}

#[test]
fn dumbbell_skeleton_is_a_chain_whose_radius_dips_to_03() {
    let m = dumbbell(64);
    let g = graph(&m, Vector3::z(), 64);
    let sk = g.skeleton();
    assert_eq!(sk.cycles, 0);
    // One loop per level, consecutive levels joined: a path.
    assert_eq!(sk.nodes.len(), 64);
    assert_eq!(sk.edges.len(), 63);
    let (lo, hi) = (
        sk.nodes
            .iter()
            .map(|n| n.radius)
            .fold(f64::INFINITY, f64::min),
        sk.nodes.iter().map(|n| n.radius).fold(0.0, f64::max),
    );
    assert!((lo - 0.3).abs() < 0.01, "{lo}");
    assert!((hi - 1.0).abs() < 0.02, "{hi}");
    for n in &sk.nodes {
        assert!(n.position.x.abs() < 1e-9 && n.position.y.abs() < 1e-9);
    }
}

#[test]
fn torus_skeleton_along_x_has_one_cycle_with_branch_points() {
    let t = primitives::torus(2.0, 0.5, 96, 32).unwrap();
    let sk = graph(&t, Vector3::x(), 64).skeleton();
    assert_eq!(sk.cycles, 1);
    assert_eq!(sk.nodes.iter().filter(|n| n.radius == 0.0).count(), 2);
}

#[test]
fn inscribed_radius_of_simple_polygons() {
    let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
    assert!((skeleton::inscribed_radius(&square) - 1.0).abs() < 1e-3);
    // A half disc of radius 1: the largest inside disc has radius 1/2.
    let mut half: Vec<[f64; 2]> = (0..=64)
        .map(|i| {
            let a = PI * i as f64 / 64.0;
            [a.cos(), a.sin()]
        })
        .collect();
    half.push([0.0, 0.0]);
    assert!((skeleton::inscribed_radius(&half) - 0.5).abs() < 5e-3);
    // An L shape 2 x 2 with a 1 x 1 notch: the disc in the corner touches
    // both outer sides and the reflex vertex, radius 2 - sqrt(2).
    let l = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [1.0, 2.0],
        [0.0, 2.0],
    ];
    let r = skeleton::inscribed_radius(&l);
    assert!((r - (2.0 - 2f64.sqrt())).abs() < 1e-3, "{r}");
}
