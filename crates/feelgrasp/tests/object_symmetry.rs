//! Symmetry of faceted meshes: a 10-tooth gear whose triangles do not
//! repeat tooth to tooth and with one chipped tooth, low-poly prisms, a
//! 12-triangle cube; no symmetry on asymmetric solids; the same answers
//! after a rigid motion.

use feelgrasp::object::symmetry::{self, AxisSymmetry, Symmetry};
use feelgrasp::object::topology::EdgeTable;
use feelgrasp::object::{analyze, primitives, AnalyzeOptions, Mesh};
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::PI;

/// A deterministic number in [-1, 1] from `k`.
fn jitter(k: usize) -> f64 {
    let x = ((k as f64 + 1.0) * 12.9898).sin() * 43758.5453;
    2.0 * (x - x.floor()) - 1.0
}

/// The prism of `thickness` along z over the outline `pts` (counter-
/// clockwise, star-shaped about the origin), caps fanned from the origin.
fn prism(name: &str, pts: &[[f64; 2]], thickness: f64) -> Mesh {
    let n = pts.len() as u32;
    let h = thickness / 2.0;
    let mut v: Vec<Vector3<f64>> = Vec::new();
    for z in [-h, h] {
        v.extend(pts.iter().map(|p| Vector3::new(p[0], p[1], z)));
    }
    v.push(Vector3::new(0.0, 0.0, -h));
    v.push(Vector3::new(0.0, 0.0, h));
    let (cb, ct) = (2 * n, 2 * n + 1);
    let mut f = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        f.push([i, j, n + j]);
        f.push([i, n + j, n + i]);
        f.push([cb, j, i]);
        f.push([ct, n + i, n + j]);
    }
    Mesh::new(name, v, f).unwrap()
}

/// A gear of `teeth` teeth (tip radius 20 mm, root 16 mm, 8 mm thick),
/// flanks of four facets, tip and root arcs of three: every vertex lies on
/// the smooth tooth outline, but at parameters that differ from tooth to
/// tooth, as a tessellator places them. When `chipped`, one tooth's tip has
/// a 0.8 mm deep notch.
fn gear(teeth: usize, chipped: bool) -> Mesh {
    let (r_tip, r_root) = (0.020, 0.016);
    let pitch = 2.0 * PI / teeth as f64;
    let (w_root, w_tip) = (0.25 * pitch, 0.14 * pitch);
    let flank = |u: f64| w_root - (w_root - w_tip) * (1.0 - (1.0 - u) * (1.0 - u));
    let radius = |u: f64| r_root + (r_tip - r_root) * u;
    let polar = |r: f64, a: f64| [r * a.cos(), r * a.sin()];
    let mut pts = Vec::new();
    let mut k = 0;
    let mut next = || {
        k += 1;
        jitter(k)
    };
    for t in 0..teeth {
        let c = t as f64 * pitch;
        // Left flank, root to tip (u = 0 at the root).
        for i in 0..4 {
            let u = if i == 0 {
                0.0
            } else {
                (i as f64 + 0.3 * next()) / 4.0
            };
            pts.push(polar(radius(u), c - flank(u)));
        }
        // Tip arc, with the notch on tooth 0 when chipped.
        let tip: Vec<f64> = (0..3)
            .map(|i| {
                let s = if i == 0 {
                    0.0
                } else {
                    (i as f64 + 0.3 * next()) / 3.0
                };
                c - w_tip + 2.0 * w_tip * s
            })
            .collect();
        for (i, &a) in tip.iter().enumerate() {
            pts.push(polar(r_tip, a));
            if chipped && t == 0 && i == 1 {
                let b = a + 0.5 * (c + w_tip - a);
                pts.push(polar(r_tip - 0.0008, b));
            }
        }
        // Right flank, tip to root.
        for i in (1..=4).rev() {
            let u = if i == 4 {
                1.0
            } else {
                (i as f64 + 0.3 * next()) / 4.0
            };
            pts.push(polar(radius(u), c + flank(u)));
        }
        // Root arc to the next tooth.
        let (a0, a1) = (c + w_root, c + pitch - w_root);
        for i in 1..3 {
            let s = (i as f64 + 0.3 * next()) / 3.0;
            pts.push(polar(r_root, a0 + (a1 - a0) * s));
        }
    }
    prism("gear", &pts, 0.008)
}

fn opts() -> AnalyzeOptions {
    AnalyzeOptions {
        density: 1.0,
        ..Default::default()
    }
}

/// The entry of the axis nearest `dir`.
fn about<'a>(s: &'a Symmetry, dir: &Vector3<f64>) -> &'a AxisSymmetry {
    s.axes
        .iter()
        .max_by(|a, b| a.axis.dot(dir).abs().total_cmp(&b.axis.dot(dir).abs()))
        .unwrap()
}

/// A 60 x 50 x 40 mm box whose top carries a 12 mm high bump over a
/// quarter of it, off both axes.
fn bumped_box() -> Mesh {
    let mut b = primitives::box_mesh(Vector3::new(0.06, 0.05, 0.04), 10).unwrap();
    for v in &mut b.vertices {
        let inside = v.x > -1e-9 && v.x < 0.0241 && v.y > -0.0201 && v.y < 1e-9;
        if v.z > 0.0199 && inside {
            v.z += 0.012;
        }
    }
    b.name = "bumped box".into();
    b
}

/// A tetrahedron with no two edges alike.
fn irregular_tetrahedron() -> Mesh {
    let v = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.05, 0.0, 0.0),
        Vector3::new(0.01, 0.03, 0.0),
        Vector3::new(0.015, 0.01, 0.04),
    ];
    let mut m = Mesh::new(
        "tetrahedron",
        v,
        vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    )
    .unwrap();
    if feelgrasp::object::mass::signed_volume(&m) < 0.0 {
        m.flip();
    }
    m
}

/// A 60 mm puck, 12 mm thick, whose rim is an `n`-gon with its corners at
/// irregular angles (on the circle): round, but no two facets alike.
fn coarse_puck(n: usize) -> Mesh {
    let pts: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = (i as f64 + 0.3 * jitter(100 + i)) * 2.0 * PI / n as f64;
            [0.03 * a.cos(), 0.03 * a.sin()]
        })
        .collect();
    prism("puck", &pts, 0.012)
}

fn moved(m: &Mesh) -> Mesh {
    let r = *Rotation3::from_euler_angles(0.7, -1.2, 2.1).matrix();
    m.transformed(&r, &Vector3::new(0.3, -0.1, 0.25))
}

/// Orders, revolutions and mirrors per axis (in axis order), and `central`.
fn flags(s: &Symmetry) -> (Vec<(u32, bool, bool)>, bool) {
    let axes = s
        .axes
        .iter()
        .map(|a| (a.rotational_order, a.revolution, a.mirror_plane))
        .collect();
    (axes, s.central)
}

#[test]
fn a_faceted_ten_tooth_gear_is_ten_fold_with_its_mirror_planes() {
    // With and without a chipped tooth, whatever the seed of the samples.
    for chipped in [false, true] {
        let g = gear(10, chipped);
        for seed in [0, 1, 7] {
            let a = analyze(&g, &AnalyzeOptions { seed, ..opts() }).unwrap();
            let s = &a.symmetry;
            let z = about(s, &Vector3::z());
            assert!(z.axis.z.abs() > 1.0 - 1e-9, "{s:?}");
            assert_eq!(
                z.rotational_order, 10,
                "chipped {chipped}, seed {seed}: {s:?}"
            );
            assert!(!z.revolution && z.mirror_plane, "{s:?}");
            // The in-plane axes lie on mirror planes through a tooth or a
            // gap (every 18°), so both are mirrors and half-turn axes; an
            // even order makes the centre a centre of inversion.
            for ax in s.axes.iter().filter(|x| x.axis.z.abs() < 1e-9) {
                assert!(ax.mirror_plane && ax.rotational_order == 2, "{s:?}");
                let angle = ax.axis.y.atan2(ax.axis.x).to_degrees();
                let k = (angle / 18.0).round();
                assert!((angle - 18.0 * k).abs() < 0.5, "{angle}");
            }
            assert!(s.central);
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_symmetry() {
    let g = gear(10, true);
    let a = analyze(&g, &AnalyzeOptions { seed: 3, ..opts() }).unwrap();
    let b = analyze(&g, &AnalyzeOptions { seed: 3, ..opts() }).unwrap();
    assert_eq!(a.symmetry, b.symmetry);
}

#[test]
fn the_facets_sagitta_of_a_polygonal_cylinder_is_that_of_its_chords() {
    // A regular n-gon of radius R stands R (1 - cos(π/n)) off its circle;
    // the side is 5/6 of the surface, so the 90th percentile is the side's.
    let r = 0.2;
    for n in [24, 64] {
        let c = primitives::cylinder(r, 1.0, n, 3).unwrap();
        let s = symmetry::faceting_sagitta(&c, &EdgeTable::new(&c));
        let exact = r * (1.0 - (PI / n as f64).cos());
        assert!((s - exact).abs() < 0.01 * exact, "{n}: {s} vs {exact}");
    }
    // A box's edges are features, not faceting.
    let b = primitives::box_mesh(Vector3::new(0.3, 0.2, 0.1), 3).unwrap();
    assert_eq!(symmetry::faceting_sagitta(&b, &EdgeTable::new(&b)), 0.0);
}

#[test]
fn gears_of_seven_and_twelve_teeth_show_their_own_order() {
    let a = analyze(&gear(7, true), &opts()).unwrap();
    let s = &a.symmetry;
    assert_eq!(about(s, &Vector3::z()).rotational_order, 7, "{s:?}");
    // Odd: no half turn about the gear's axis, so no centre of inversion,
    // and a mirror line of the gear has no mirror line at right angles.
    assert!(!s.central);
    let mirrors = s
        .axes
        .iter()
        .filter(|x| x.axis.z.abs() < 1e-9 && x.mirror_plane);
    assert_eq!(mirrors.count(), 1, "{s:?}");
    let a = analyze(&gear(12, false), &opts()).unwrap();
    assert_eq!(about(&a.symmetry, &Vector3::z()).rotational_order, 12);
    assert!(!about(&a.symmetry, &Vector3::z()).revolution);
}

#[test]
fn low_poly_prisms_are_n_fold_not_of_revolution() {
    for n in [5, 6, 8, 12] {
        let c = primitives::cylinder(0.02, 0.05, n, 1).unwrap();
        for m in [c.clone(), moved(&c)] {
            let a = analyze(&m, &opts()).unwrap();
            let s = &a.symmetry;
            let axis = if m.vertices == c.vertices {
                Vector3::z()
            } else {
                Rotation3::from_euler_angles(0.7, -1.2, 2.1) * Vector3::z()
            };
            let ax = about(s, &axis);
            assert!(ax.axis.dot(&axis).abs() > 1.0 - 1e-9);
            assert_eq!(ax.rotational_order, n as u32, "{n} sides: {s:?}");
            assert!(!ax.revolution && ax.mirror_plane, "{n} sides: {s:?}");
            assert_eq!(s.central, n % 2 == 0, "{n} sides");
            assert!(s.faceting < 1e-9, "sharp edges are not faceting");
        }
    }
}

#[test]
fn a_coarse_irregular_puck_is_round_within_its_faceting() {
    // The rim's facets (16 to 20 of them, turning by about 13° to 29°)
    // stand about 0.5 mm off the circle (1.5 % to 1.8 % of L = 30.6 mm) on
    // a quarter of the surface: more than the 1 % floor, so the tolerance
    // rises to twice the facets' sagitta. (Against the worst sample and
    // 2 % of L, the 16- and 18-gons were not round.)
    for n in [16, 18, 20] {
        let a = analyze(&coarse_puck(n), &opts()).unwrap();
        let s = &a.symmetry;
        let z = about(s, &Vector3::z());
        assert!(z.revolution && z.mirror_plane && s.central, "{n}: {s:?}");
        assert!(
            s.faceting > 0.01 && s.tolerance == 2.0 * s.faceting,
            "{n}: {s:?}"
        );
    }
}

#[test]
fn a_cube_of_twelve_triangles_is_four_fold_about_each_face_axis() {
    let r = Rotation3::from_euler_angles(0.7, -1.2, 2.1);
    let c = primitives::box_mesh(Vector3::new(0.05, 0.05, 0.05), 1).unwrap();
    assert_eq!(c.faces.len(), 12);
    for (m, rot) in [(c.clone(), Rotation3::identity()), (moved(&c), r)] {
        let a = analyze(&m, &opts()).unwrap();
        let s = &a.symmetry;
        for ax in &s.axes {
            assert_eq!(ax.rotational_order, 4, "{s:?}");
            assert!(ax.mirror_plane && !ax.revolution, "{s:?}");
            // Along a face normal of the (moved) cube.
            let local = rot.inverse() * ax.axis;
            assert!(local.abs().max() > 1.0 - 1e-6, "{local:?}");
        }
        assert!(s.central);
    }
}

#[test]
fn asymmetric_solids_have_no_symmetry() {
    for m in [bumped_box(), irregular_tetrahedron()] {
        for m in [m.clone(), moved(&m)] {
            let s = analyze(&m, &opts()).unwrap().symmetry;
            for ax in &s.axes {
                assert_eq!(ax.rotational_order, 1, "{}: {s:?}", m.name);
                assert!(!ax.mirror_plane && !ax.revolution, "{}: {s:?}", m.name);
            }
            assert!(!s.central, "{}", m.name);
        }
    }
}

#[test]
fn symmetry_is_invariant_under_rigid_motion() {
    let r = Rotation3::from_euler_angles(0.7, -1.2, 2.1);
    for m in [
        gear(10, true),
        gear(7, false),
        coarse_puck(18),
        primitives::cylinder(0.02, 0.05, 6, 1).unwrap(),
        primitives::box_mesh(Vector3::new(0.03, 0.02, 0.01), 1).unwrap(),
        bumped_box(),
    ] {
        let a = analyze(&m, &opts()).unwrap();
        let b = analyze(&moved(&m), &opts()).unwrap();
        assert_eq!(flags(&a.symmetry), flags(&b.symmetry), "{}", m.name);
        // An axis maps onto its image when its moment is apart from the
        // others or its symmetry is its own; within a pair of equal moments
        // the choice among equivalent mirror planes is free.
        let f = flags(&a.symmetry).0;
        let mo = a.principal_moments;
        for k in 0..3 {
            let apart = (0..3).all(|j| j == k || (mo[j] - mo[k]).abs() > 1e-3 * mo[2]);
            let unique = (0..3).all(|j| j == k || f[j] != f[k]);
            if apart || unique {
                let (x, y) = (a.symmetry.axes[k].axis, b.symmetry.axes[k].axis);
                assert!((r * x).dot(&y).abs() > 1.0 - 1e-6, "{} e{}", m.name, k + 1);
            }
        }
    }
}
