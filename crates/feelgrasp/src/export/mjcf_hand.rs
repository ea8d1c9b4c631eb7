//! The hand as MJCF: one body per link, nested as the kinematic tree, with
//! the link's frame (a body's frame is its parent's times the joint origin,
//! the joint at the body origin, as in [`crate::hand::model::Joint`]), its
//! collision solids as geoms, its inertial, and position servos on the free
//! joints within their drives' torque limits. Mimic joints become joint
//! equality constraints. The pairs the planner's clearance check skips
//! (a link and its nearest ancestor with geometry, and the pairs the model
//! lets touch) are excluded from contact explicitly: MuJoCo's own
//! parent-child filter skips bodies welded to the world, as the palm is,
//! and does not look through links without geometry.

use std::fmt::Write as _;

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::error::{ExportError, Result};
use super::xml::{attr, num, quat, vec3};
use crate::hand::clearance::geometric_parent;
use crate::hand::inertia::{hand_inertials, Inertial};
use crate::hand::model::{HandModel, JointKind, Shape};
use crate::hand::urdf_out::hull_file_name;

/// The joint error at which a servo reaches its drive's torque limit (rad,
/// or m for a prismatic joint): the servo gain is `kp = tau_max / SERVO_SPAN`.
pub const SERVO_SPAN: f64 = 0.05;

/// `omega dt` of a joint's servo with its armature: well inside the
/// explicit stability bound 2 of the position gain, which MuJoCo's
/// `implicitfast` integrator does not treat implicitly.
const SERVO_OMEGA_DT: f64 = 0.25;

/// A servo of a free joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Servo {
    /// The joint (and actuator) name.
    pub joint: String,
    /// Position gain (N m / rad).
    pub kp: f64,
    /// Torque limit (N m).
    pub torque_limit: f64,
    /// Joint range.
    pub range: (f64, f64),
}

/// The hand's part of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct HandXml {
    /// `<mesh>` assets.
    pub assets: String,
    /// The palm body and everything under it.
    pub body: String,
    /// `<exclude>` elements.
    pub excludes: String,
    /// `<joint>` equality elements of mimic joints.
    pub equalities: String,
    /// `<position>` actuators.
    pub actuators: String,
    /// The servos, joint-vector order.
    pub servos: Vec<Servo>,
    /// Every joint in MuJoCo's qpos order (depth first), with its index in
    /// [`HandModel::joints`].
    pub qpos_joints: Vec<usize>,
    /// Mesh files to write: `(file name, binary STL)`.
    pub files: Vec<(String, Vec<u8>)>,
}

/// What the hand's XML depends on besides the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandXmlOptions<'a> {
    /// Palm pose in the world (table) frame.
    pub palm: Isometry3<f64>,
    /// Link density (kg/m^3).
    pub density: f64,
    /// Simulation time step (s).
    pub timestep: f64,
    /// Joint values of the grasp, joint-vector order (for the damping).
    pub joints: &'a [f64],
    /// Link pairs allowed to touch (names).
    pub allowed: &'a [(String, String)],
    /// Whether the taxels' skin is geometry: a plate per taxel, its outer
    /// face the taxel ([`skin_geoms`]).
    pub skin: bool,
}

pub use crate::hand::skin::SKIN_PLATE;

/// The skin over `link`'s taxels as box geoms, one per taxel: its outer
/// face the taxel's square (centre, normal and sides of
/// [`crate::hand::model::Taxel`], in the frame the taxel readings use,
/// [`crate::hand::model::Taxel::frame`]), [`SKIN_PLATE`] thick, massless.
/// The PAMH's planar arrays stand off its round digits at their sides, so
/// a grasp executed against the skin ([`fn@crate::feel::execute`]) touches
/// the object with these plates before the digit itself.
pub fn skin_geoms(hand: &HandModel, link: usize) -> String {
    let mut s = String::new();
    for t in hand.taxels.iter().filter(|t| t.link == link) {
        let frame = t.frame();
        let rot = nalgebra::UnitQuaternion::from_matrix(&frame);
        let centre = t.position - t.normal.into_inner() * (0.5 * SKIN_PLATE);
        let half = Vector3::new(0.5 * t.size[0], 0.5 * t.size[1], 0.5 * SKIN_PLATE);
        let _ = write!(
            s,
            "<geom name=\"{}\" type=\"box\" pos=\"{}\" quat=\"{}\" size=\"{}\" density=\"0\" \
             rgba=\"0.2 0.5 0.9 1\"/>",
            attr(&format!("{}_skin", t.name)),
            vec3(&centre),
            quat(&rot),
            vec3(&half)
        );
    }
    s
}

fn inertial_xml(i: &Inertial) -> String {
    let m = &i.inertia;
    format!(
        "<inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>",
        vec3(&i.center_of_mass),
        num(i.mass),
        num(m[(0, 0)]),
        num(m[(1, 1)]),
        num(m[(2, 2)]),
        num(m[(0, 1)]),
        num(m[(0, 2)]),
        num(m[(1, 2)])
    )
}

fn pose_attrs(p: &Isometry3<f64>) -> String {
    format!(
        "pos=\"{}\" quat=\"{}\"",
        vec3(&p.translation.vector),
        quat(&p.rotation)
    )
}

/// Geoms of one link; hull shapes add mesh assets and files.
fn link_geoms(hand: &HandModel, link: usize, out: &mut HandXml) -> Result<String> {
    let l = &hand.links[link];
    let mut s = String::new();
    let mut hulls = 0;
    for (k, shape) in l.shapes.iter().enumerate() {
        let name = attr(&format!("{}_geom{k}", l.name));
        let g = match shape {
            Shape::Capsule { a, b, radius } if (b - a).norm() > 1e-9 => format!(
                "<geom name=\"{name}\" type=\"capsule\" fromto=\"{} {}\" size=\"{}\"/>",
                vec3(a),
                vec3(b),
                num(*radius)
            ),
            Shape::Capsule { a, radius, .. } => format!(
                "<geom name=\"{name}\" type=\"sphere\" pos=\"{}\" size=\"{}\"/>",
                vec3(a),
                num(*radius)
            ),
            Shape::Sphere { center, radius } => format!(
                "<geom name=\"{name}\" type=\"sphere\" pos=\"{}\" size=\"{}\"/>",
                vec3(center),
                num(*radius)
            ),
            Shape::Cylinder {
                pose,
                half_length,
                radius,
            } => format!(
                "<geom name=\"{name}\" type=\"cylinder\" {} size=\"{} {}\"/>",
                pose_attrs(pose),
                num(*radius),
                num(*half_length)
            ),
            Shape::Cuboid { pose, half_extents } => format!(
                "<geom name=\"{name}\" type=\"box\" {} size=\"{}\"/>",
                pose_attrs(pose),
                vec3(half_extents)
            ),
            Shape::Hull {
                vertices,
                triangles,
            } => {
                let file = hull_file_name(&l.name, hulls);
                hulls += 1;
                let mesh = format!("hand_{}", file.trim_end_matches(".stl"));
                let tri = crate::hand::mesh::TriMesh {
                    vertices: vertices.clone(),
                    triangles: triangles
                        .iter()
                        .map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
                        .collect(),
                };
                out.files.push((file.clone(), tri.to_binary_stl(&mesh)));
                let _ = writeln!(
                    out.assets,
                    "    <mesh name=\"{}\" file=\"{}\"/>",
                    attr(&mesh),
                    attr(&file)
                );
                format!(
                    "<geom name=\"{name}\" type=\"mesh\" mesh=\"{}\"/>",
                    attr(&mesh)
                )
            }
            Shape::Mesh { filename, .. } => {
                return Err(ExportError::bad(
                    format!("link {}", l.name),
                    format!(
                        "its mesh {filename:?} was not loaded (not found or not STL), so the \
                         scene would lack its collision geometry"
                    ),
                ))
            }
        };
        s.push_str(&g);
    }
    Ok(s)
}

/// Moment of inertia about a world axis through `origin` of the links
/// below `link` (inclusive), posed at the grasp.
fn subtree_inertia(
    hand: &HandModel,
    inertials: &[Inertial],
    poses: &[Isometry3<f64>],
    link: usize,
    origin: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> f64 {
    let mut total = 0.0;
    let mut stack = vec![link];
    while let Some(l) = stack.pop() {
        let i = &inertials[l];
        let r: Matrix3<f64> = poses[l].rotation.to_rotation_matrix().into_inner();
        let c = poses[l] * nalgebra::Point3::from(i.center_of_mass);
        let d = c.coords - origin;
        let perp = d - axis * axis.dot(&d);
        total += i.mass * perp.norm_squared() + axis.dot(&(r * i.inertia * r.transpose() * axis));
        stack.extend(
            hand.joints
                .iter()
                .filter(|j| j.parent == l)
                .map(|j| j.child),
        );
    }
    total
}

/// The hand's MJCF.
pub fn hand_xml(hand: &HandModel, o: &HandXmlOptions) -> Result<HandXml> {
    let mut out = HandXml {
        assets: String::new(),
        body: String::new(),
        excludes: String::new(),
        equalities: String::new(),
        actuators: String::new(),
        servos: Vec::new(),
        qpos_joints: Vec::new(),
        files: Vec::new(),
    };
    let inertials = hand_inertials(hand, o.density);
    let poses = hand.link_poses(o.joints)?;
    // Bodies, depth first from the palm; `(link, depth)`.
    let mut text = String::new();
    let root = &hand.links[0];
    let _ = writeln!(
        text,
        "    <body name=\"{}\" mocap=\"true\" {}>",
        attr(&root.name),
        pose_attrs(&o.palm)
    );
    let geoms = link_geoms(hand, 0, &mut out)?;
    let _ = writeln!(text, "      {geoms}");
    // `(armature, damping)` of every joint; mimic and fixed joints have none.
    let mut drive = vec![(0.0, 0.0); hand.joints.len()];
    for &ji in &hand.free {
        let j = &hand.joints[ji];
        let origin = (poses[j.parent] * j.origin).translation.vector;
        let axis = (poses[j.child].rotation * j.axis.into_inner()).normalize();
        let inertia = subtree_inertia(hand, &inertials, &poses, j.child, &origin, &axis);
        let lim = j.actuator.joint_torque_limit;
        let kp = lim / SERVO_SPAN;
        let armature = kp * (o.timestep / SERVO_OMEGA_DT).powi(2);
        // Critical damping of the servo on the links it moves.
        drive[ji] = (armature, 2.0 * (kp * (inertia + armature)).sqrt());
        out.servos.push(Servo {
            joint: j.name.clone(),
            kp,
            torque_limit: lim,
            range: (j.lower, j.upper),
        });
    }
    let skin = o.skin;
    write_children(hand, 0, 3, &inertials, &drive, skin, &mut out, &mut text)?;
    let _ = writeln!(text, "    </body>");
    out.body = text;
    // The pairs the planner's clearance check skips: each link and its
    // nearest ancestor with geometry.
    for l in 1..hand.links.len() {
        if let Some(p) = geometric_parent(hand, l) {
            let _ = writeln!(
                out.excludes,
                "    <exclude body1=\"{}\" body2=\"{}\"/>",
                attr(&hand.links[p].name),
                attr(&hand.links[l].name)
            );
        }
    }
    for j in &hand.joints {
        if let Some(m) = &j.mimic {
            let _ = writeln!(
                out.equalities,
                "    <joint joint1=\"{}\" joint2=\"{}\" polycoef=\"{} {} 0 0 0\"/>",
                attr(&j.name),
                attr(&hand.joints[m.master].name),
                num(m.offset),
                num(m.multiplier)
            );
        }
    }
    for (a, b) in o.allowed {
        let _ = writeln!(
            out.excludes,
            "    <exclude body1=\"{}\" body2=\"{}\"/>",
            attr(a),
            attr(b)
        );
    }
    for s in &out.servos {
        let reach = s.torque_limit / s.kp;
        let _ = writeln!(
            out.actuators,
            "    <position name=\"{n}\" joint=\"{n}\" kp=\"{}\" forcelimited=\"true\" \
             forcerange=\"{} {}\" ctrllimited=\"true\" ctrlrange=\"{} {}\"/>",
            num(s.kp),
            num(-s.torque_limit),
            num(s.torque_limit),
            num(s.range.0 - reach),
            num(s.range.1 + reach),
            n = attr(&s.joint)
        );
    }
    Ok(out)
}

/// Writes the bodies of the links hanging from `link`; `drive` is each
/// joint's `(armature, damping)`; with `skin`, the taxels' plates.
#[allow(clippy::too_many_arguments)]
fn write_children(
    hand: &HandModel,
    link: usize,
    depth: usize,
    inertials: &[Inertial],
    drive: &[(f64, f64)],
    skin: bool,
    out: &mut HandXml,
    text: &mut String,
) -> Result<()> {
    let pad = "  ".repeat(depth);
    for (ji, j) in hand
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.parent == link)
    {
        let child = &hand.links[j.child];
        let _ = writeln!(
            text,
            "{pad}<body name=\"{}\" {}>",
            attr(&child.name),
            pose_attrs(&j.origin)
        );
        if inertials[j.child].mass > 0.0 {
            let _ = writeln!(text, "{pad}  {}", inertial_xml(&inertials[j.child]));
        }
        let kind = match j.kind {
            JointKind::Revolute => Some("hinge"),
            JointKind::Prismatic => Some("slide"),
            JointKind::Fixed => None,
        };
        if let Some(kind) = kind {
            out.qpos_joints.push(ji);
            let (armature, damping) = drive[ji];
            let _ = writeln!(
                text,
                "{pad}  <joint name=\"{}\" type=\"{kind}\" axis=\"{}\" range=\"{} {}\" \
                 armature=\"{}\" damping=\"{}\"/>",
                attr(&j.name),
                vec3(&j.axis.into_inner()),
                num(j.lower),
                num(j.upper),
                num(armature),
                num(damping)
            );
        }
        let mut geoms = link_geoms(hand, j.child, out)?;
        if skin {
            geoms.push_str(&skin_geoms(hand, j.child));
        }
        if !geoms.is_empty() {
            let _ = writeln!(text, "{pad}  {geoms}");
        }
        write_children(hand, j.child, depth + 1, inertials, drive, skin, out, text)?;
        let _ = writeln!(text, "{pad}</body>");
    }
    Ok(())
}
