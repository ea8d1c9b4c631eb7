//! Loads a hand from URDF (links, joints, limits, mimic joints, collision
//! primitives and meshes) and an optional side file naming fingers, taxels
//! and drives. Without a side file every leaf link ends a finger whose
//! fingertip is the leaf's origin. Every malformed input is a typed error.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::hand::actuation::Actuator;
use crate::hand::error::{HandError, Result};
use crate::hand::model::{Finger, HandModel, Joint, JointKind, Link, Mimic, Pad, Shape, Taxel};
use crate::hand::side::SideFile;

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn pose(p: &urdf_rs::Pose, what: &str) -> Result<Isometry3<f64>> {
    if !(finite3(&p.xyz.0) && finite3(&p.rpy.0)) {
        return Err(HandError::Invalid(format!("{what}: non-finite origin")));
    }
    let [x, y, z] = p.xyz.0;
    let [r, pi, yaw] = p.rpy.0;
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, yaw),
    ))
}

/// Loads a mesh file by its URDF name: `Ok(None)` when it cannot be found
/// or is not STL.
type MeshLoader<'a> = &'a dyn Fn(&str) -> Result<Option<Vec<Vector3<f64>>>>;

/// The convex hull of points as a [`Shape::Hull`] (`None` if degenerate).
fn hull_of(points: &[Vector3<f64>]) -> Option<Shape> {
    use parry3d_f64::math::Vector;
    let pts: Vec<Vector> = points.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    let (v, t) = catch_unwind(AssertUnwindSafe(|| {
        parry3d_f64::transformation::try_convex_hull(&pts)
    }))
    .ok()?
    .ok()?;
    if t.len() < 4 {
        return None;
    }
    let vertices: Vec<Vector3<f64>> = v.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect();
    // A hull needs a volume.
    let c = vertices.iter().fold(Vector3::zeros(), |a, b| a + b) / vertices.len() as f64;
    let vol: f64 = t
        .iter()
        .map(|f| {
            let (a, b, d) = (
                vertices[f[0] as usize] - c,
                vertices[f[1] as usize] - c,
                vertices[f[2] as usize] - c,
            );
            a.dot(&b.cross(&d)).abs() / 6.0
        })
        .sum();
    if vol.is_nan() || vol <= 1e-18 {
        return None;
    }
    Some(Shape::Hull {
        vertices,
        triangles: t,
    })
}

fn shape(c: &urdf_rs::Collision, link: &str, meshes: Option<MeshLoader>) -> Result<Shape> {
    let at = pose(&c.origin, &format!("collision of link {link}"))?;
    let bad = |m: &str| HandError::Invalid(format!("collision of link {link}: {m}"));
    let positive = |v: f64| v.is_finite() && v > 0.0;
    Ok(match &c.geometry {
        urdf_rs::Geometry::Box { size } => {
            if !size.0.iter().all(|v| positive(*v)) {
                return Err(bad("box sizes must be positive"));
            }
            Shape::Cuboid {
                pose: at,
                half_extents: Vector3::from(size.0) * 0.5,
            }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            if !(positive(*radius) && positive(*length)) {
                return Err(bad("cylinder radius and length must be positive"));
            }
            Shape::Cylinder {
                pose: at,
                half_length: 0.5 * length,
                radius: *radius,
            }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            if !(positive(*radius) && length.is_finite() && *length >= 0.0) {
                return Err(bad("radius must be positive and length non-negative"));
            }
            let h = at.rotation * Vector3::new(0.0, 0.0, 0.5 * length);
            let c0 = at.translation.vector;
            Shape::Capsule {
                a: c0 - h,
                b: c0 + h,
                radius: *radius,
            }
        }
        urdf_rs::Geometry::Sphere { radius } => {
            if !positive(*radius) {
                return Err(bad("sphere radius must be positive"));
            }
            Shape::Sphere {
                center: at.translation.vector,
                radius: *radius,
            }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let s = scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]);
            if !finite3(&s) {
                return Err(bad("mesh scale must be finite"));
            }
            if let Some(loader) = meshes {
                if let Some(points) = loader(filename)? {
                    let scaled: Vec<Vector3<f64>> = points
                        .iter()
                        .map(|p| {
                            (at * nalgebra::Point3::from(p.component_mul(&Vector3::from(s)))).coords
                        })
                        .collect();
                    if let Some(hull) = hull_of(&scaled) {
                        return Ok(hull);
                    }
                    return Err(bad(&format!(
                        "mesh {filename} has no volume (flat or degenerate)"
                    )));
                }
            }
            Shape::Mesh {
                pose: at,
                filename: filename.clone(),
                scale: Vector3::from(s),
            }
        }
    })
}

/// Loads a URDF file, resolving its STL collision meshes relative to the
/// file (`package://NAME/REST` is looked up as `REST` and `NAME/REST` in the
/// file's folder and its parents); each mesh becomes its convex hull.
/// Returns the hand and the mesh names that could not be found or are not
/// STL (those links keep the mesh by reference only).
pub fn from_urdf_file(
    path: &std::path::Path,
    side: Option<&SideFile>,
) -> Result<(HandModel, Vec<String>)> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| HandError::Invalid(format!("cannot read {}: {e}", path.display())))?;
    let robot = catch_unwind(AssertUnwindSafe(|| urdf_rs::read_from_string(&text)))
        .map_err(|_| HandError::Invalid("URDF parser failed".into()))?
        .map_err(|e| HandError::Invalid(format!("URDF: {e}")))?;
    let base = path.parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let missing = std::cell::RefCell::new(Vec::new());
    let loader = |name: &str| -> Result<Option<Vec<Vector3<f64>>>> {
        let found = resolve_mesh(&base, name).filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("stl"))
        });
        match found {
            Some(p) => {
                let bytes = std::fs::read(&p).map_err(|e| {
                    HandError::Invalid(format!("cannot read mesh {}: {e}", p.display()))
                })?;
                Ok(Some(crate::hand::stl::read_stl(&bytes).map_err(|e| {
                    HandError::Invalid(format!("{}: {e}", p.display()))
                })?))
            }
            None => {
                missing.borrow_mut().push(name.to_string());
                Ok(None)
            }
        }
    };
    let model = build(&robot, side, Some(&loader))?;
    Ok((model, missing.into_inner()))
}

/// Where a URDF mesh name points, if the file exists.
fn resolve_mesh(base: &std::path::Path, name: &str) -> Option<std::path::PathBuf> {
    let name = name.strip_prefix("file://").unwrap_or(name);
    let mut candidates = Vec::new();
    if let Some(rest) = name.strip_prefix("package://") {
        let (pkg, tail) = rest.split_once('/').unwrap_or((rest, ""));
        for dir in base.ancestors() {
            candidates.push(dir.join(tail));
            candidates.push(dir.join(pkg).join(tail));
        }
    } else {
        let p = std::path::Path::new(name);
        candidates.push(if p.is_absolute() {
            p.to_path_buf()
        } else {
            base.join(p)
        });
    }
    candidates.into_iter().find(|p| p.is_file())
}

/// Parses URDF text into a hand, with an optional side file.
pub fn from_urdf(text: &str, side: Option<&SideFile>) -> Result<HandModel> {
    let robot = catch_unwind(AssertUnwindSafe(|| urdf_rs::read_from_string(text)))
        .map_err(|_| HandError::Invalid("URDF parser failed".into()))?
        .map_err(|e| HandError::Invalid(format!("URDF: {e}")))?;
    from_robot(&robot, side)
}

/// Builds a hand from a parsed URDF robot (meshes kept by reference).
pub fn from_robot(robot: &urdf_rs::Robot, side: Option<&SideFile>) -> Result<HandModel> {
    build(robot, side, None)
}

fn build(
    robot: &urdf_rs::Robot,
    side: Option<&SideFile>,
    meshes: Option<MeshLoader>,
) -> Result<HandModel> {
    if robot.links.is_empty() {
        return Err(HandError::Invalid("URDF has no links".into()));
    }
    let mut by_name: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if by_name.insert(l.name.as_str(), i).is_some() {
            return Err(HandError::Invalid(format!("duplicate link {}", l.name)));
        }
    }
    let mut jnames: HashMap<&str, usize> = HashMap::new();
    let mut is_child = vec![false; robot.links.len()];
    for (k, j) in robot.joints.iter().enumerate() {
        if jnames.insert(j.name.as_str(), k).is_some() {
            return Err(HandError::Invalid(format!("duplicate joint {}", j.name)));
        }
        let Some(&c) = by_name.get(j.child.link.as_str()) else {
            return Err(HandError::Invalid(format!(
                "joint {}: missing child link {}",
                j.name, j.child.link
            )));
        };
        if !by_name.contains_key(j.parent.link.as_str()) {
            return Err(HandError::Invalid(format!(
                "joint {}: missing parent link {}",
                j.name, j.parent.link
            )));
        }
        is_child[c] = true;
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| !is_child[i]).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(HandError::Invalid(
                "no root link: the joints form a cycle".into(),
            ))
        }
        many => {
            return Err(HandError::Invalid(format!(
                "{} links have no parent joint ({}, ...): a hand has one root",
                many.len(),
                robot.links[many[1]].name
            )))
        }
    };
    // Root first, others in file order.
    let order: Vec<usize> = std::iter::once(root)
        .chain((0..robot.links.len()).filter(|&i| i != root))
        .collect();
    let mut index = vec![0; robot.links.len()];
    for (new, &old) in order.iter().enumerate() {
        index[old] = new;
    }
    let mut links = Vec::new();
    for &old in &order {
        let l = &robot.links[old];
        let shapes = l
            .collision
            .iter()
            .map(|c| shape(c, &l.name, meshes))
            .collect::<Result<Vec<_>>>()?;
        links.push(Link {
            name: l.name.clone(),
            shapes: merge_capsules(shapes),
        });
    }
    let mut joints = Vec::new();
    for j in &robot.joints {
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(HandError::Unsupported(format!(
                    "joint {} of type {other:?}",
                    j.name
                )));
            }
        };
        let (lower, upper) = if j.joint_type == urdf_rs::JointType::Continuous {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else if kind == JointKind::Fixed {
            (0.0, 0.0)
        } else {
            (j.limit.lower, j.limit.upper)
        };
        if kind != JointKind::Fixed && !(lower.is_finite() && upper.is_finite() && lower <= upper) {
            return Err(HandError::Invalid(format!(
                "joint {}: bad limits [{lower}, {upper}]",
                j.name
            )));
        }
        let axis = Vector3::from(j.axis.xyz.0);
        let axis = if kind == JointKind::Fixed {
            Vector3::x_axis()
        } else {
            if !(finite3(&j.axis.xyz.0) && axis.norm() > 1e-12) {
                return Err(HandError::Invalid(format!(
                    "joint {}: zero or non-finite axis",
                    j.name
                )));
            }
            Unit::new_normalize(axis)
        };
        let mimic = match &j.mimic {
            Some(m) if kind != JointKind::Fixed => {
                let Some(&master) = jnames.get(m.joint.as_str()) else {
                    return Err(HandError::Invalid(format!(
                        "joint {} mimics missing joint {}",
                        j.name, m.joint
                    )));
                };
                Some(Mimic {
                    master,
                    multiplier: m.multiplier.unwrap_or(1.0),
                    offset: m.offset.unwrap_or(0.0),
                })
            }
            _ => None,
        };
        let effort = j.limit.effort;
        let limit = if effort.is_finite() && effort > 0.0 {
            effort
        } else {
            f64::INFINITY
        };
        let actuator = match side.and_then(|s| s.actuators.get(&j.name).copied()) {
            Some(a) => {
                a.validate().map_err(|e| {
                    from_side(HandError::Invalid(format!("actuators.{}: {e}", j.name)))
                })?;
                a
            }
            None => Actuator::direct(limit),
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent: index[by_name[j.parent.link.as_str()]],
            child: index[by_name[j.child.link.as_str()]],
            origin: pose(&j.origin, &format!("joint {}", j.name))?,
            axis,
            lower,
            upper,
            mimic,
            actuator,
        });
    }
    // From here on everything but the leaf-link fingers comes from the side
    // file: its errors say so.
    if let Some(s) = side {
        if let Some(name) = s
            .actuators
            .keys()
            .find(|n| !jnames.contains_key(n.as_str()))
        {
            return Err(from_side(HandError::Invalid(format!(
                "actuators: the URDF has no joint {name}"
            ))));
        }
    }
    let link_of = |name: &str, what: &str| -> Result<usize> {
        by_name.get(name).map(|&i| index[i]).ok_or_else(|| {
            from_side(HandError::Invalid(format!(
                "{what}: the URDF has no link {name}"
            )))
        })
    };
    let unit = |v: [f64; 3], what: &str| -> Result<Unit<Vector3<f64>>> {
        let v = Vector3::from(v);
        if !(v.iter().all(|x| x.is_finite()) && v.norm() > 1e-12) {
            return Err(from_side(HandError::Invalid(format!(
                "{what}: zero or non-finite direction"
            ))));
        }
        Ok(Unit::new_normalize(v))
    };
    let mut fingers = Vec::new();
    let mut taxels = Vec::new();
    match side {
        Some(s) if !s.fingers.is_empty() => {
            for f in &s.fingers {
                if !finite3(&f.tip_point) {
                    return Err(from_side(HandError::Invalid(format!(
                        "finger {}: non-finite tip",
                        f.name
                    ))));
                }
                fingers.push(Finger {
                    name: f.name.clone(),
                    digits: f
                        .digits
                        .iter()
                        .map(|d| link_of(d, &format!("finger {} digits", f.name)))
                        .collect::<Result<Vec<_>>>()?,
                    tip_link: link_of(&f.tip_link, &format!("finger {} tip_link", f.name))?,
                    tip_point: Vector3::from(f.tip_point),
                    tip_normal: unit(f.tip_normal, &format!("finger {} tip_normal", f.name))?,
                });
            }
        }
        _ => {
            // Convention: each leaf link ends a finger.
            let mut has_child = vec![false; links.len()];
            let mut parent_of = vec![None; links.len()];
            for j in &joints {
                has_child[j.parent] = true;
                parent_of[j.child] = Some(j.parent);
            }
            for leaf in (1..links.len()).filter(|&l| !has_child[l]) {
                let mut digits = Vec::new();
                let mut cur = leaf;
                let mut guard = 0;
                while cur != 0 && guard <= links.len() {
                    if !links[cur].shapes.is_empty() {
                        digits.push(cur);
                    }
                    cur = match parent_of[cur] {
                        Some(p) => p,
                        None => break,
                    };
                    guard += 1;
                }
                digits.reverse();
                fingers.push(Finger {
                    name: links[leaf].name.clone(),
                    digits,
                    tip_link: leaf,
                    tip_point: Vector3::zeros(),
                    tip_normal: Vector3::x_axis(),
                });
            }
        }
    }
    if let Some(s) = side {
        for t in &s.taxels {
            if !(finite3(&t.position) && t.size.iter().all(|v| v.is_finite() && *v >= 0.0)) {
                return Err(from_side(HandError::Invalid(format!(
                    "taxel {}: non-finite position or size",
                    t.name
                ))));
            }
            if t.finger >= fingers.len() {
                return Err(from_side(HandError::Invalid(format!(
                    "taxel {}: finger {} does not exist ({} fingers)",
                    t.name,
                    t.finger,
                    fingers.len()
                ))));
            }
            taxels.push(Taxel {
                name: t.name.clone(),
                finger: t.finger,
                digit: t.digit,
                row: t.row,
                col: t.col,
                link: link_of(&t.link, &format!("taxel {} link", t.name))?,
                position: Vector3::from(t.position),
                normal: unit(t.normal, &format!("taxel {} normal", t.name))?,
                size: t.size,
            });
        }
    }
    let mut pads = Vec::new();
    if let Some(s) = side {
        for p in &s.pads {
            if !finite3(&p.center) {
                return Err(from_side(HandError::Invalid(format!(
                    "pad {}: non-finite centre",
                    p.name
                ))));
            }
            pads.push(Pad {
                name: p.name.clone(),
                finger: p.finger,
                digit: p.digit,
                link: link_of(&p.link, &format!("pad {} link", p.name))?,
                center: Vector3::from(p.center),
                normal: unit(p.normal, &format!("pad {} normal", p.name))?,
                along: unit(p.along, &format!("pad {} along", p.name))?,
                half_size: p.half_size,
            });
        }
    }
    HandModel::new(robot.name.clone(), links, joints, fingers, taxels)?
        .with_pads(pads)
        .map_err(from_side)
}

/// An error in what the side file says.
fn from_side(e: HandError) -> HandError {
    HandError::Side(Box::new(e))
}

/// A cylinder capped by two balls of its radius is a capsule (how capsules
/// are written to standard URDF): merge them back.
fn merge_capsules(shapes: Vec<Shape>) -> Vec<Shape> {
    let mut used = vec![false; shapes.len()];
    let mut out = Vec::new();
    for (i, s) in shapes.iter().enumerate() {
        let Shape::Cylinder {
            pose,
            half_length,
            radius,
        } = s
        else {
            continue;
        };
        let a = (pose * nalgebra::Point3::new(0.0, 0.0, -half_length)).coords;
        let b = (pose * nalgebra::Point3::new(0.0, 0.0, *half_length)).coords;
        let find = |p: &Vector3<f64>, used: &[bool]| {
            shapes.iter().enumerate().position(|(k, t)| {
                !used[k]
                    && matches!(t, Shape::Sphere { center, radius: r }
                        if (center - p).norm() < 1e-9 && (r - radius).abs() < 1e-12)
            })
        };
        let Some(ka) = find(&a, &used) else { continue };
        used[ka] = true;
        let Some(kb) = find(&b, &used) else {
            used[ka] = false;
            continue;
        };
        used[kb] = true;
        used[i] = true;
        out.push(Shape::Capsule {
            a,
            b,
            radius: *radius,
        });
    }
    out.extend(
        shapes
            .into_iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(_, s)| s),
    );
    out
}

/// Parses a side file (JSON); a leading byte-order mark is skipped.
pub fn side_from_json(text: &str) -> Result<SideFile> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    serde_json::from_str(text).map_err(|e| crate::hand::error::json_error("side file", text, &e))
}

/// Reads and parses a side file; errors ([`HandError::InFile`]) name the
/// file and the field.
pub fn side_from_file(path: &std::path::Path) -> Result<SideFile> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| HandError::Invalid(format!("cannot read: {e}")).in_file(path))?;
    side_from_json(&text).map_err(|e| e.in_file(path))
}
