//! Mass properties of the links (the URDF `<inertial>`s): closed forms
//! against Kallay's polyhedral integrals of fine meshes and textbook values,
//! the half-disc palm, the massless and virtual links, and bad densities.

use feelgrasp::hand::inertia::{
    hand_inertials, link_inertial, Inertial, ALUMINIUM_DENSITY, VIRTUAL_INERTIA, VIRTUAL_MASS,
};
use feelgrasp::hand::mesh::{capsule_mesh_with, shape_mesh, TriMesh};
use feelgrasp::hand::urdf_in::from_urdf;
use feelgrasp::hand::urdf_out::{write_urdf, UrdfOptions};
use feelgrasp::hand::{HandError, Pamh, Shape, Workspace};
use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

fn hull(m: &TriMesh) -> Shape {
    Shape::Hull {
        vertices: m.vertices.clone(),
        triangles: m
            .triangles
            .iter()
            .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
            .collect(),
    }
}

fn close(a: &Inertial, b: &Inertial, rel: f64) {
    assert!(
        (a.mass - b.mass).abs() <= rel * b.mass,
        "{} vs {}",
        a.mass,
        b.mass
    );
    let scale = a.inertia.norm();
    assert!(
        (a.center_of_mass - b.center_of_mass).norm() <= rel * 0.1,
        "{:?} vs {:?}",
        a.center_of_mass,
        b.center_of_mass
    );
    assert!(
        (a.inertia - b.inertia).norm() <= rel * scale,
        "{} vs {}",
        a.inertia,
        b.inertia
    );
}

#[test]
fn a_tilted_capsule_matches_the_integrals_of_a_fine_mesh() {
    // Kallay's exact integrals of the inscribed polyhedron converge to the
    // capsule from below, with an error of order (2 pi / around)^2 / 6.
    let (a, b, r) = (
        Vector3::new(0.01, -0.02, 0.005),
        Vector3::new(0.04, 0.01, 0.03),
        0.007,
    );
    let closed = link_inertial(&[Shape::Capsule { a, b, radius: r }], 2700.0).unwrap();
    let fine = capsule_mesh_with(&a, &b, r, 512, 128);
    let mesh = link_inertial(&[hull(&fine)], 2700.0).unwrap();
    close(&mesh, &closed, 1e-4);
    assert!(mesh.mass < closed.mass, "inscribed");
    // The textbook form (hemispheres' centroid 3r/8, parallel axes) on the
    // capsule's own axes.
    let l = (b - a).norm();
    let mc = 2700.0 * PI * r * r * l;
    let mh = 2700.0 * 2.0 / 3.0 * PI * r.powi(3);
    let axis = mc * r * r / 2.0 + 2.0 * mh * 2.0 * r * r / 5.0;
    let perp = mc * (l * l / 12.0 + r * r / 4.0)
        + 2.0 * mh * (2.0 * r * r / 5.0 + l * l / 4.0 + 3.0 * l * r / 8.0);
    let w = (b - a) / l;
    assert!((w.dot(&(closed.inertia * w)) - axis).abs() < 1e-12 * axis);
    let u = w.cross(&Vector3::x()).normalize();
    assert!((u.dot(&(closed.inertia * u)) - perp).abs() < 1e-12 * perp);
    assert!((closed.center_of_mass - (a + b) / 2.0).norm() < 1e-15);
}

#[test]
fn boxes_cylinders_and_balls_match_the_textbook() {
    let pose = Isometry3::from_parts(
        Vector3::new(0.02, -0.01, 0.03).into(),
        UnitQuaternion::from_euler_angles(0.4, -0.7, 1.1),
    );
    let r = pose.rotation.to_rotation_matrix().into_inner();
    // A box, and the same box as a polyhedron (exact both ways).
    let h = Vector3::new(0.03, 0.02, 0.005);
    let cuboid = Shape::Cuboid {
        pose,
        half_extents: h,
    };
    let boxed = link_inertial(std::slice::from_ref(&cuboid), 1000.0).unwrap();
    let m = 1000.0 * 8.0 * h.x * h.y * h.z;
    let (x, y, z) = (2.0 * h.x, 2.0 * h.y, 2.0 * h.z);
    let local = Matrix3::from_diagonal(&Vector3::new(
        m * (y * y + z * z) / 12.0,
        m * (x * x + z * z) / 12.0,
        m * (x * x + y * y) / 12.0,
    ));
    let want = Inertial {
        mass: m,
        center_of_mass: pose.translation.vector,
        inertia: r * local * r.transpose(),
    };
    close(&boxed, &want, 1e-12);
    let poly = link_inertial(&[hull(&shape_mesh(&cuboid).unwrap())], 1000.0).unwrap();
    close(&poly, &want, 1e-12);
    // A cylinder of radius 10 mm and length 60 mm along its pose's z.
    let (rad, hl) = (0.01, 0.03);
    let cyl = link_inertial(
        &[Shape::Cylinder {
            pose,
            half_length: hl,
            radius: rad,
        }],
        1000.0,
    )
    .unwrap();
    let m = 1000.0 * PI * rad * rad * 2.0 * hl;
    let perp = m * (3.0 * rad * rad + 4.0 * hl * hl) / 12.0;
    let local = Matrix3::from_diagonal(&Vector3::new(perp, perp, m * rad * rad / 2.0));
    let want = Inertial {
        mass: m,
        center_of_mass: pose.translation.vector,
        inertia: r * local * r.transpose(),
    };
    close(&cyl, &want, 1e-12);
    // Two balls: 2/5 m r^2 each, plus m d^2 across the line joining them.
    let c = Vector3::new(0.0, 0.0, 0.05);
    let balls = link_inertial(
        &[
            Shape::Sphere {
                center: c,
                radius: 0.01,
            },
            Shape::Sphere {
                center: -c,
                radius: 0.01,
            },
        ],
        1000.0,
    )
    .unwrap();
    let m1 = 1000.0 * 4.0 / 3.0 * PI * 1e-6;
    let own = 2.0 / 5.0 * m1 * 1e-4;
    let want = Inertial {
        mass: 2.0 * m1,
        center_of_mass: Vector3::zeros(),
        inertia: Matrix3::from_diagonal(&Vector3::new(
            2.0 * (own + m1 * 0.0025),
            2.0 * (own + m1 * 0.0025),
            2.0 * own,
        )),
    };
    close(&balls, &want, 1e-12);
}

#[test]
fn the_pamh_palm_is_the_half_disc_plate() {
    let pamh = Pamh::builtin();
    let (rad, t) = (
        pamh.params.palm_radius,
        2.0 * pamh.params.palm_half_thickness,
    );
    let palm = hand_inertials(&pamh.model, ALUMINIUM_DENSITY)[0];
    // A half-disc plate: centroid 4R/(3 pi) from the diameter; about the
    // centroid, I_x = m (R^2/4 + t^2/12), I_y = m (R^2/4 + t^2/12 - d^2),
    // I_z = m (R^2/2 - d^2). The palm's arc is a 64-gon: 4e-4 short.
    let m = ALUMINIUM_DENSITY * PI * rad * rad / 2.0 * t;
    let d = 4.0 * rad / (3.0 * PI);
    let want = Inertial {
        mass: m,
        center_of_mass: Vector3::new(d, 0.0, -t / 2.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(
            m * (rad * rad / 4.0 + t * t / 12.0),
            m * (rad * rad / 4.0 + t * t / 12.0 - d * d),
            m * (rad * rad / 2.0 - d * d),
        )),
    };
    close(&palm, &want, 1e-3);
    assert!(palm.mass < m);
    // Not the 50 x 100 x 10 mm box it used to be (0.135 kg).
    assert!(palm.mass < 0.8 * ALUMINIUM_DENSITY * 0.05 * 0.1 * 0.01);
    // The workspace's palm volume is the half-disc too: a corner of the old
    // box lies outside, the arc's middle inside.
    let ws = Workspace::compute(&pamh.model, 0.002).unwrap();
    assert!(!ws.palm.contains(&Vector3::new(0.045, 0.045, -0.005)));
    assert!(!ws.palm.contains(&Vector3::new(0.04, -0.04, -0.005)));
    assert!(ws.palm.contains(&Vector3::new(0.048, 0.0, -0.005)));
    assert!(ws.palm.contains(&Vector3::new(0.001, 0.048, -0.005)));
    assert!(!ws.palm.contains(&Vector3::new(-0.004, 0.0, -0.005)));
    // Exactly the voxels whose centre lies in the half-disc plate, counted
    // here from its definition, give or take the few between the 64-gon and
    // the arc.
    let l = ws.palm.lattice;
    let mut inside = 0usize;
    for k in 0..l.dims[2] {
        for j in 0..l.dims[1] {
            for i in 0..l.dims[0] {
                let p = l.center(i, j, k);
                if p.x >= 0.0 && p.x.hypot(p.y) <= rad && p.z <= 0.0 && p.z >= -t {
                    inside += 1;
                    assert!(ws.palm.get(l.index(i, j, k)) || p.x.hypot(p.y) > 0.999 * rad);
                }
            }
        }
    }
    let got = ws.palm.count();
    assert!(
        got <= inside && got + inside / 100 >= inside,
        "{got} vs {inside}"
    );
}

#[test]
fn links_without_geometry_are_massless_unless_they_move_alone() {
    let pamh = Pamh::builtin().model;
    let inertials = hand_inertials(&pamh, ALUMINIUM_DENSITY);
    for (l, i) in pamh.links.iter().zip(&inertials) {
        if l.shapes.is_empty() {
            // The thumb's carriage f0_d0 moves but carries the fixed digit.
            assert_eq!(i.mass, 0.0, "{}", l.name);
        } else {
            assert!(i.mass > 0.0, "{}", l.name);
        }
    }
    let urdf = r#"<robot name="t">
  <link name="palm"/><link name="a"/><link name="b"/><link name="c"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="palm"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0.1 0 0"/></joint>
</robot>"#;
    let h = from_urdf(urdf, None).unwrap();
    let i = hand_inertials(&h, 1000.0);
    let idx = |n: &str| h.link_index(n).unwrap();
    assert_eq!(i[idx("palm")].mass, 0.0, "the root stays massless");
    assert_eq!(
        i[idx("a")].mass,
        VIRTUAL_MASS,
        "moves, nothing welded to it"
    );
    assert_eq!(i[idx("a")].inertia, Matrix3::identity() * VIRTUAL_INERTIA);
    assert_eq!(i[idx("b")].mass, 0.0, "moves with the ball welded to it");
    let ball = 1000.0 * 4.0 / 3.0 * PI * 1e-6;
    assert!((i[idx("c")].mass - ball).abs() < 1e-15);
}

#[test]
fn the_inertials_are_written_and_read_back_by_urdf_rs() {
    let pamh = Pamh::builtin().model;
    let opts = UrdfOptions {
        mesh_prefix: None,
        density: 1234.5,
    };
    let text = write_urdf(&pamh, &opts).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    let ours = hand_inertials(&pamh, 1234.5);
    assert_eq!(robot.links.len(), ours.len());
    for (l, i) in robot.links.iter().zip(&ours) {
        let got = &l.inertial;
        assert_eq!(got.mass.value, i.mass, "{}", l.name);
        assert_eq!(Vector3::from(got.origin.xyz.0), i.center_of_mass);
        assert_eq!(got.origin.rpy.0, [0.0; 3]);
        let t = &got.inertia;
        let m = &i.inertia;
        assert_eq!(
            [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
            [
                m[(0, 0)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 1)],
                m[(1, 2)],
                m[(2, 2)]
            ],
            "{}",
            l.name
        );
    }
    // The primitive-only URDF has no hulls: the palm is its bounding box.
    let back = from_urdf(&text, None).unwrap();
    match &back.links[0].shapes[0] {
        Shape::Cuboid { half_extents, .. } => {
            assert!((half_extents - Vector3::new(0.025, 0.05, 0.005)).norm() < 1e-15)
        }
        other => panic!("palm written as {other:?}"),
    }
}

#[test]
fn bad_densities_are_typed_errors() {
    let pamh = Pamh::builtin().model;
    for density in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let opts = UrdfOptions {
            mesh_prefix: None,
            density,
        };
        assert!(matches!(
            write_urdf(&pamh, &opts),
            Err(HandError::BadArgument(_))
        ));
    }
}
