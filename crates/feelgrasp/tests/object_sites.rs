//! Patch curvature and contact sites on low-poly and finely tessellated
//! meshes: flat faces are flat however few triangles they have, curved
//! patches keep `1/r`, and sites cover every patch at the requested spacing.

use feelgrasp::object::{analyze, builtins, check, primitives, Analysis, AnalyzeOptions, Mesh};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// The default pad radius: 15 mm pads.
const PAD: f64 = 0.0075;

/// A box of 12 triangles, centred at the origin.
fn block(x: f64, y: f64, z: f64) -> Mesh {
    let m = primitives::box_mesh(Vector3::new(x, y, z), 1).unwrap();
    assert_eq!(m.faces.len(), 12);
    m
}

/// Splits every face at a pseudo-random interior point, `rounds` times:
/// the same surface on many irregular (and skinny) triangles.
fn irregular(mesh: &Mesh, rounds: usize) -> Mesh {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        0.05 + 0.9 * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let (mut v, mut f) = (mesh.vertices.clone(), mesh.faces.clone());
    for _ in 0..rounds {
        let mut out = Vec::new();
        for [a, b, c] in f {
            let w = [next(), next(), next()];
            let s = w[0] + w[1] + w[2];
            let p = (v[a as usize] * w[0] + v[b as usize] * w[1] + v[c as usize] * w[2]) / s;
            v.push(p);
            let m = (v.len() - 1) as u32;
            out.extend([[a, b, m], [b, c, m], [c, a, m]]);
        }
        f = out;
    }
    Mesh::new("irregular", v, f).unwrap()
}

/// Repairs `mesh` (as `analyze` does) and analyses it, so that the sites'
/// face indices refer to the returned mesh.
fn analysed(mesh: &Mesh, spacing: f64, max_sites: usize) -> (Mesh, Analysis) {
    let (m, _) = check::repair(mesh, 1e-9).unwrap();
    let mut opts = AnalyzeOptions::default();
    opts.sites.spacing = spacing;
    opts.sites.max_sites = max_sites;
    let a = analyze(&m, &opts).unwrap();
    (m, a)
}

#[test]
fn flat_faces_of_low_poly_boxes_have_zero_curvature_and_the_planar_score() {
    for (size, mesh) in [
        ([0.05, 0.05, 0.05], block(0.05, 0.05, 0.05)),
        ([0.075, 0.025, 0.015], block(0.075, 0.025, 0.015)),
        ([0.15, 0.05, 0.03], block(0.15, 0.05, 0.03)),
        ([0.10, 0.06, 0.04], builtins::builtin("box").unwrap()),
        ([0.15, 0.15, 0.15], irregular(&block(0.15, 0.15, 0.15), 3)),
    ] {
        let (_, a) = analysed(&mesh, 0.02, 200);
        assert_eq!(a.patches.len(), 6, "{size:?}");
        for p in &a.patches {
            assert!(p.usable, "{size:?}");
            assert!(p.curvature < 1e-6, "{size:?}: curvature {}", p.curvature);
            assert!(p.mean_curvature < 1e-6, "{size:?}: {}", p.mean_curvature);
            // Vertex curvature at the slivers of the irregular split is
            // rounding amplified by their huge cotangents: a kilometre radius.
            assert!(p.max_curvature < 1e-3, "{size:?}: {}", p.max_curvature);
        }
        // Planar score: 1 / (1 + 0 * r_pad) times min(1, face area / 4 pads),
        // the face area from the box's dimensions and the site's normal.
        assert!(!a.contact_sites.is_empty());
        for s in &a.contact_sites {
            let axis = s.normal.iamax();
            let face_area: f64 = (0..3).filter(|&k| k != axis).map(|k| size[k]).product();
            let expected = (face_area / (4.0 * (2.0 * PAD).powi(2))).min(1.0);
            assert!(
                (s.score - expected).abs() < 1e-9,
                "{size:?}: score {} on a face of {face_area} m^2, want {expected}",
                s.score
            );
        }
    }
}

#[test]
fn curved_patches_keep_the_curvature_of_the_sphere_and_the_cylinder() {
    // Sphere: both principal curvatures 1/r.
    let r = 0.04;
    let (_, a) = analysed(&primitives::icosphere(r, 5).unwrap(), 0.02, 200);
    let usable: Vec<_> = a.patches.iter().filter(|p| p.usable).collect();
    assert!(!usable.is_empty());
    for p in usable {
        assert!((p.curvature * r - 1.0).abs() < 0.05, "{}", p.curvature);
        assert!(
            (p.mean_curvature * r - 1.0).abs() < 0.05,
            "{}",
            p.mean_curvature
        );
        assert!(p.max_curvature >= p.curvature && p.max_curvature * r < 1.1);
    }
    // Cylinder: the side's larger principal curvature is 1/r (the mean
    // 1/(2r)); the caps are flat.
    let r = 0.03;
    let (_, a) = analysed(&primitives::cylinder(r, 0.2, 256, 32).unwrap(), 0.02, 200);
    let (mut side, mut caps) = (0, 0);
    for p in a.patches.iter().filter(|p| p.usable) {
        if p.normal.z.abs() < 0.1 {
            side += 1;
            assert!((p.curvature * r - 1.0).abs() < 0.05, "{}", p.curvature);
            assert!((p.mean_curvature * 2.0 * r - 1.0).abs() < 0.05);
        } else if p.normal.z.abs() > 0.999 {
            caps += 1;
            assert!(p.curvature < 1e-6, "cap curvature {}", p.curvature);
        }
    }
    assert!(side >= 9, "{side} side patches");
    assert_eq!(caps, 2);
}

/// In-plane coordinates `(a, b)` of a point on the face of an axis-aligned
/// box whose normal is along `axis`.
fn in_plane(p: &Vector3<f64>, axis: usize) -> (f64, f64) {
    let k: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
    (p[k[0]], p[k[1]])
}

#[test]
fn sites_cover_a_150_mm_face_at_the_spacing_however_it_is_triangulated() {
    let (side, spacing) = (0.15, 0.01);
    let half = side / 2.0;
    let rot = *Rotation3::from_euler_angles(0.3, -0.7, 1.1).matrix();
    let shift = Vector3::new(0.2, -0.1, 0.05);
    let cube = block(side, side, side);
    let cases: Vec<(&str, Mesh, Matrix3<f64>)> = vec![
        ("12 triangles", cube.clone(), Matrix3::identity()),
        (
            "subdivided",
            primitives::box_mesh(Vector3::repeat(side), 12).unwrap(),
            Matrix3::identity(),
        ),
        ("irregular", irregular(&cube, 3), Matrix3::identity()),
        ("turned", cube.transformed(&rot, &shift), rot),
    ];
    let mut counts = Vec::new();
    for (name, mesh, r) in &cases {
        let (_, a) = analysed(mesh, spacing, 100_000);
        assert_eq!(a.patches.len(), 6, "{name}");
        let mut total = 0;
        for p in &a.patches {
            // Back in the cube's own frame.
            let pts: Vec<Vector3<f64>> = a
                .contact_sites
                .iter()
                .filter(|s| s.patch == p.id)
                .map(|s| {
                    if *name == "turned" {
                        r.transpose() * (s.point - shift)
                    } else {
                        s.point
                    }
                })
                .collect();
            let axis = (r.transpose() * p.normal).iamax();
            let n = pts.len();
            total += n;
            // On the order of (150 / 10)^2 less the margin: the inner
            // 135 mm square at 10 mm holds between (135/10)^2 and (150/10)^2.
            assert!(
                (182..=225).contains(&n),
                "{name}: {n} sites on a 150 mm face at 10 mm"
            );
            for q in &pts {
                let (x, y) = in_plane(q, axis);
                // A 15 mm pad fits: 7.5 mm from every edge of the face.
                assert!(
                    x.abs() <= half - PAD + 1e-9 && y.abs() <= half - PAD + 1e-9,
                    "{name}: site ({x}, {y}) within the pad's radius of an edge"
                );
            }
            // At least the spacing apart.
            for i in 0..n {
                for j in 0..i {
                    assert!((pts[i] - pts[j]).norm() >= spacing * (1.0 - 1e-9), "{name}");
                }
            }
            // Covering: every point of the face, less the margin, within
            // one spacing of a site (1 mm test grid).
            let inner = half - PAD;
            let steps = (2.0 * inner / 0.001).round() as i64;
            for i in 0..=steps {
                for j in 0..=steps {
                    let (x, y) = (
                        -inner + 2.0 * inner * i as f64 / steps as f64,
                        -inner + 2.0 * inner * j as f64 / steps as f64,
                    );
                    let near = pts
                        .iter()
                        .map(|q| {
                            let (a, b) = in_plane(q, axis);
                            (a - x).hypot(b - y)
                        })
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        near <= spacing,
                        "{name}: ({x}, {y}) is {near} m from a site"
                    );
                }
            }
        }
        counts.push(total);
    }
    // The same count however many triangles the faces have (2% tolerance).
    for (c, (name, _, _)) in counts.iter().zip(&cases) {
        let d = (*c as f64 - counts[0] as f64).abs() / counts[0] as f64;
        assert!(d <= 0.02, "{name}: {c} sites against {}", counts[0]);
    }
}

#[test]
fn every_site_lies_on_its_face_and_pushes_along_the_inward_face_normal() {
    let mut meshes: Vec<Mesh> = builtins::NAMES
        .iter()
        .map(|n| builtins::builtin(n).unwrap())
        .collect();
    meshes.push(block(0.075, 0.025, 0.015));
    meshes.push(irregular(&block(0.15, 0.1, 0.05), 2));
    meshes.push(primitives::cylinder(0.03, 0.2, 64, 8).unwrap());
    for mesh in &meshes {
        let (m, a) = analysed(mesh, 0.01, 5000);
        assert!(!a.contact_sites.is_empty(), "{}", m.name);
        for s in &a.contact_sites {
            let f = m.faces[s.face];
            let [p0, p1, p2] = f.map(|v| m.vertices[v as usize]);
            let n = (p1 - p0).cross(&(p2 - p0));
            let n = n / n.norm();
            // In the face's plane...
            assert!(
                (s.point - p0).dot(&n).abs() < 1e-12,
                "{}: off the plane",
                m.name
            );
            // ...and inside the triangle: all three edge tests agree.
            for (a, b) in [(p0, p1), (p1, p2), (p2, p0)] {
                let side = (b - a).cross(&(s.point - a)).dot(&n);
                assert!(
                    side >= -1e-12 * (b - a).norm(),
                    "{}: site outside face {}",
                    m.name,
                    s.face
                );
            }
            // The inward normal is minus the face's outward normal.
            assert!((s.normal + n).norm() < 1e-9, "{}", m.name);
        }
    }
}

#[test]
fn narrow_faces_keep_their_sites_in_the_middle() {
    // Jenga block, x 75, y 25, z 15 mm, at 10 mm spacing.
    let (hx, hy, hz) = (0.0375, 0.0125, 0.0075);
    let (_, a) = analysed(&block(0.075, 0.025, 0.015), 0.01, 1000);
    let on = |axis: usize| -> Vec<Vector3<f64>> {
        a.contact_sites
            .iter()
            .filter(|s| s.normal.iamax() == axis)
            .map(|s| s.point)
            .collect()
    };
    // The 75 x 25 faces: the pad's radius from every edge, and covering.
    let top = on(2);
    for p in &top {
        assert!(p.x.abs() <= hx - PAD + 1e-12 && p.y.abs() <= hy - PAD + 1e-12);
    }
    for i in 0..=60 {
        let x = -0.03 + 0.001 * i as f64;
        for y in [-0.005, 0.0, 0.005] {
            let near = top
                .iter()
                .filter(|p| p.z > 0.0)
                .map(|p| (p.x - x).hypot(p.y - y))
                .fold(f64::INFINITY, f64::min);
            assert!(near <= 0.01, "({x}, {y}): {near}");
        }
    }
    // The 75 x 15 faces are exactly a pad wide: one row along the middle,
    // covering its length.
    let side = on(1);
    assert!(!side.is_empty());
    for p in &side {
        assert!(p.z.abs() < 1e-12, "off the middle row: {p:?}");
        assert!(p.x.abs() <= hx - PAD + 1e-12);
    }
    for i in 0..=60 {
        let x = -0.03 + 0.001 * i as f64;
        let near = side
            .iter()
            .filter(|p| p.y > 0.0)
            .map(|p| (p.x - x).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(near <= 0.01, "x = {x}: {near}");
    }
    // The 25 x 15 ends: in the middle row too.
    let ends = on(0);
    assert!(!ends.is_empty());
    for p in &ends {
        assert!(p.z.abs() < 1e-12 && p.y.abs() <= hy - PAD + 1e-12, "{p:?}");
    }
    let _ = hz;
}

#[test]
fn max_sites_caps_the_list_shared_by_equally_good_faces() {
    let cube = block(0.15, 0.15, 0.15);
    let (_, a) = analysed(&cube, 0.01, 60);
    let (_, b) = analysed(&cube, 0.01, 60);
    assert_eq!(a.contact_sites, b.contact_sites, "same input, same sites");
    assert_eq!(a.contact_sites.len(), 60);
    for w in a.contact_sites.windows(2) {
        assert!(w[0].score >= w[1].score, "best first");
    }
    // All six faces score alike, so they share the list, and each face's
    // ten sites spread over it rather than around its centre.
    for p in &a.patches {
        let pts: Vec<_> = a
            .contact_sites
            .iter()
            .filter(|s| s.patch == p.id)
            .map(|s| s.point)
            .collect();
        assert_eq!(pts.len(), 10, "patch {}", p.id);
        let axis = p.normal.iamax();
        let reach = pts
            .iter()
            .map(|q| {
                let (x, y) = in_plane(q, axis);
                x.abs().max(y.abs())
            })
            .fold(0.0, f64::max);
        assert!(
            reach > 0.05,
            "the sites reach only {reach} m from the centre"
        );
    }
}
