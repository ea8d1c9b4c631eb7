//! Writes a hand model as URDF and its side file. Standard elements only,
//! so that any URDF tool loads it, plus MuJoCo's `<mujoco><compiler/>`
//! extension (which other tools ignore) so that MuJoCo keeps every link as
//! a body and finds the meshes. Capsules become a cylinder and two spheres;
//! link and joint names are the model's; every link has an `<inertial>` of
//! its collision solid (see [`crate::hand::inertia`]).

use std::fmt::Write as _;

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};

use crate::hand::error::{HandError, Result};
use crate::hand::inertia::{hand_inertials, Inertial, ALUMINIUM_DENSITY};
use crate::hand::model::{HandModel, JointKind, Shape};
use crate::hand::side::{SideFile, SideFinger, SidePad, SideTaxel};

/// What a URDF export writes besides the kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UrdfOptions<'a> {
    /// `Some(PREFIX)`: visuals are the link meshes `PREFIX{link}.stl` and
    /// hulls collide as the meshes `PREFIX{link}_hull{k}.stl` (the files of
    /// [`link_meshes`]); `None`: primitives only, a hull as its bounding box.
    pub mesh_prefix: Option<&'a str>,
    /// Density of the links' solids (kg/m^3).
    pub density: f64,
}

impl Default for UrdfOptions<'_> {
    fn default() -> Self {
        UrdfOptions {
            mesh_prefix: None,
            density: ALUMINIUM_DENSITY,
        }
    }
}

fn xyz(v: &Vector3<f64>) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

fn origin(p: &Isometry3<f64>) -> String {
    let (r, pi, y) = p.rotation.euler_angles();
    format!(
        "<origin xyz=\"{}\" rpy=\"{} {} {}\"/>",
        xyz(&p.translation.vector),
        r,
        pi,
        y
    )
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Geometry elements (origin, geometry) for a shape.
fn geometries(s: &Shape) -> Vec<(Isometry3<f64>, String)> {
    match s {
        Shape::Capsule { a, b, radius } => {
            let d = b - a;
            let len = d.norm();
            let mid = (a + b) * 0.5;
            let rot = if len > 0.0 {
                UnitQuaternion::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                })
            } else {
                UnitQuaternion::identity()
            };
            let mut out = Vec::new();
            if len > 0.0 {
                out.push((
                    Isometry3::from_parts(mid.into(), rot),
                    format!("<cylinder radius=\"{radius}\" length=\"{len}\"/>"),
                ));
            }
            out.push((
                Isometry3::translation(a.x, a.y, a.z),
                format!("<sphere radius=\"{radius}\"/>"),
            ));
            if len > 0.0 {
                out.push((
                    Isometry3::translation(b.x, b.y, b.z),
                    format!("<sphere radius=\"{radius}\"/>"),
                ));
            }
            out
        }
        Shape::Sphere { center, radius } => vec![(
            Isometry3::translation(center.x, center.y, center.z),
            format!("<sphere radius=\"{radius}\"/>"),
        )],
        Shape::Cylinder {
            pose,
            half_length,
            radius,
        } => vec![(
            *pose,
            format!(
                "<cylinder radius=\"{radius}\" length=\"{}\"/>",
                2.0 * half_length
            ),
        )],
        Shape::Cuboid { pose, half_extents } => {
            vec![(
                *pose,
                format!("<box size=\"{}\"/>", xyz(&(half_extents * 2.0))),
            )]
        }
        // URDF holds no hulls: their bounding box, unless written as meshes.
        Shape::Hull { vertices, .. } => {
            let Some(first) = vertices.first() else {
                return Vec::new();
            };
            let (lo, hi) = vertices
                .iter()
                .fold((*first, *first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
            let c = (lo + hi) * 0.5;
            vec![(
                Isometry3::translation(c.x, c.y, c.z),
                format!("<box size=\"{}\"/>", xyz(&(hi - lo))),
            )]
        }
        Shape::Mesh {
            pose,
            filename,
            scale,
        } => vec![(
            *pose,
            format!(
                "<mesh filename=\"{}\" scale=\"{}\"/>",
                esc(filename),
                xyz(scale)
            ),
        )],
    }
}

/// The URDF text of a hand, visuals and collisions as primitives, links of
/// aluminium.
pub fn to_urdf(hand: &HandModel) -> String {
    write_default(hand, UrdfOptions::default())
}

/// The URDF text of a hand whose visuals are the meshes `PREFIX{link}.stl`
/// (see [`link_meshes`]), links of aluminium; collisions stay primitives,
/// except hulls, which collide as their own meshes.
pub fn to_urdf_with_meshes(hand: &HandModel, prefix: &str) -> String {
    write_default(
        hand,
        UrdfOptions {
            mesh_prefix: Some(prefix),
            ..UrdfOptions::default()
        },
    )
}

fn write_default(hand: &HandModel, opts: UrdfOptions) -> String {
    // The default density is valid, so this cannot fail.
    write_urdf(hand, &opts).unwrap_or_else(|e| panic!("URDF export: {e}"))
}

/// Letters, digits, `_`, `-` and `.` of a link name; others become `_`.
fn safe_name(link: &str) -> String {
    link.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_-.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The file name of a link's mesh: `{link}.stl`, characters other than
/// letters, digits, `_`, `-` and `.` replaced by `_`.
pub fn mesh_file_name(link: &str) -> String {
    format!("{}.stl", safe_name(link))
}

/// The file name of the collision mesh of a link's hull, shape `k` of the
/// link: `{link}_hull{k}.stl`, the name made safe as in [`mesh_file_name`].
pub fn hull_file_name(link: &str, k: usize) -> String {
    format!("{}_hull{k}.stl", safe_name(link))
}

/// Binary STL files (name, bytes): the visual mesh of every link with
/// geometry, then the collision mesh of every hull.
pub fn link_meshes(hand: &HandModel) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = hand
        .links
        .iter()
        .filter_map(|l| {
            crate::hand::mesh::link_mesh(l)
                .map(|m| (mesh_file_name(&l.name), m.to_binary_stl(&l.name)))
        })
        .collect();
    for l in &hand.links {
        for (k, s) in l.shapes.iter().enumerate() {
            if let (Shape::Hull { .. }, Some(m)) = (s, crate::hand::mesh::shape_mesh(s)) {
                out.push((hull_file_name(&l.name, k), m.to_binary_stl(&l.name)));
            }
        }
    }
    out
}

/// The `<inertial>` element: mass, centre of mass as the origin (axes those
/// of the link) and the inertia tensor about it. Numbers in Rust's `{:?}`
/// form, which switches to exponents for tiny values (`1e-12`, not twelve
/// zeros); every URDF reader parses both.
fn inertial_element(i: &Inertial) -> String {
    let m: &Matrix3<f64> = &i.inertia;
    let c = &i.center_of_mass;
    format!(
        "<inertial><origin xyz=\"{:?} {:?} {:?}\" rpy=\"0 0 0\"/><mass value=\"{:?}\"/>\
         <inertia ixx=\"{:?}\" ixy=\"{:?}\" ixz=\"{:?}\" iyy=\"{:?}\" iyz=\"{:?}\" izz=\"{:?}\"/></inertial>",
        c.x,
        c.y,
        c.z,
        i.mass,
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 2)]
    )
}

/// The URDF text of a hand. Errors when the density is not a positive
/// number.
pub fn write_urdf(hand: &HandModel, opts: &UrdfOptions) -> Result<String> {
    if !(opts.density.is_finite() && opts.density > 0.0) {
        return Err(HandError::BadArgument(format!(
            "density must be a positive number of kg/m^3, got {}",
            opts.density
        )));
    }
    let inertials = hand_inertials(hand, opts.density);
    let mesh_prefix = opts.mesh_prefix;
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- Written by feelgrasp: palm frame z along the palm normal, SI units; \
         inertials of the collision solids at {} kg/m^3. -->",
        opts.density
    );
    let _ = writeln!(s, "<robot name=\"{}\">", esc(&hand.name));
    // MuJoCo: keep links joined by fixed joints as bodies of their own (its
    // default fuses them, and fuses the palm into the world, losing its
    // mass), keep the visual meshes, and look for meshes in their folder
    // (MuJoCo drops the folder from a URDF mesh's file name).
    let meshdir = mesh_prefix
        .and_then(|p| p.rfind('/').map(|k| &p[..=k]))
        .map(|d| format!(" meshdir=\"{}\"", esc(d)))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "  <mujoco><compiler fusestatic=\"false\" discardvisual=\"false\"{meshdir}/></mujoco>"
    );
    for (l, inertial) in hand.links.iter().zip(&inertials) {
        let _ = writeln!(s, "  <link name=\"{}\">", esc(&l.name));
        let _ = writeln!(s, "    {}", inertial_element(inertial));
        let meshed = mesh_prefix.filter(|_| crate::hand::mesh::link_mesh(l).is_some());
        if let Some(prefix) = meshed {
            let _ = writeln!(
                s,
                "    <visual>{}<geometry><mesh filename=\"{}{}\"/></geometry></visual>",
                origin(&Isometry3::identity()),
                esc(prefix),
                esc(&mesh_file_name(&l.name))
            );
        }
        let tags: &[&str] = if meshed.is_some() {
            &["collision"]
        } else {
            &["visual", "collision"]
        };
        for (k, shape) in l.shapes.iter().enumerate() {
            if let (Some(prefix), Shape::Hull { .. }) = (meshed, shape) {
                let _ = writeln!(
                    s,
                    "    <collision>{}<geometry><mesh filename=\"{}{}\"/></geometry></collision>",
                    origin(&Isometry3::identity()),
                    esc(prefix),
                    esc(&hull_file_name(&l.name, k))
                );
                continue;
            }
            for (pose, g) in geometries(shape) {
                for tag in tags {
                    let _ = writeln!(
                        s,
                        "    <{tag}>{}<geometry>{g}</geometry></{tag}>",
                        origin(&pose)
                    );
                }
            }
        }
        let _ = writeln!(s, "  </link>");
    }
    for j in &hand.joints {
        let kind = match j.kind {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        };
        let _ = writeln!(s, "  <joint name=\"{}\" type=\"{kind}\">", esc(&j.name));
        let _ = writeln!(
            s,
            "    <parent link=\"{}\"/>",
            esc(&hand.links[j.parent].name)
        );
        let _ = writeln!(
            s,
            "    <child link=\"{}\"/>",
            esc(&hand.links[j.child].name)
        );
        let _ = writeln!(s, "    {}", origin(&j.origin));
        if j.kind != JointKind::Fixed {
            let _ = writeln!(s, "    <axis xyz=\"{}\"/>", xyz(&j.axis));
            let effort = if j.actuator.joint_torque_limit.is_finite() {
                j.actuator.joint_torque_limit
            } else {
                0.0
            };
            let _ = writeln!(
                s,
                "    <limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"1\"/>",
                j.lower, j.upper, effort
            );
            if let Some(m) = j.mimic {
                let _ = writeln!(
                    s,
                    "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>",
                    esc(&hand.joints[m.master].name),
                    m.multiplier,
                    m.offset
                );
            }
        }
        let _ = writeln!(s, "  </joint>");
    }
    let _ = writeln!(s, "</robot>");
    Ok(s)
}

/// The side file of a hand (fingers, taxels, drives by name).
pub fn to_side_file(hand: &HandModel) -> SideFile {
    let name = |l: usize| hand.links[l].name.clone();
    SideFile {
        comment: format!(
            "feelgrasp side file of {}: fingers, taxels and drives",
            hand.name
        ),
        fingers: hand
            .fingers
            .iter()
            .map(|f| SideFinger {
                name: f.name.clone(),
                digits: f.digits.iter().map(|&d| name(d)).collect(),
                tip_link: name(f.tip_link),
                tip_point: f.tip_point.into(),
                tip_normal: f.tip_normal.into_inner().into(),
            })
            .collect(),
        taxels: hand
            .taxels
            .iter()
            .map(|t| SideTaxel {
                name: t.name.clone(),
                finger: t.finger,
                digit: t.digit,
                row: t.row,
                col: t.col,
                link: name(t.link),
                position: t.position.into(),
                normal: t.normal.into_inner().into(),
                size: t.size,
            })
            .collect(),
        pads: hand
            .pads
            .iter()
            .map(|p| SidePad {
                name: p.name.clone(),
                finger: p.finger,
                digit: p.digit,
                link: name(p.link),
                center: p.center.into(),
                normal: p.normal.into_inner().into(),
                along: p.along.into_inner().into(),
                half_size: p.half_size,
            })
            .collect(),
        actuators: hand
            .free_joints()
            .filter(|j| j.actuator.joint_torque_limit.is_finite())
            .map(|j| (j.name.clone(), j.actuator))
            .collect(),
    }
}
