//! The Pennsylvania Articulated Mechanical Hand (PAMH) after the paper:
//! three fingers of three digits on a planar palm; frames `Pamh_{i,j}`
//! (`i` = 0 thumb, 1, 2 fingers; `j` = 0 .. 3) related by Paul's A matrices,
//! eqs. (10)-(13), `Pamh_{0,0} = A_{i,0} A_{i,1} A_{i,2} A_{i,3} Pamh_{i,3}`
//! with `A_{1,0} = A_{2,0} = I` and `A_{0,0}` the thumb's palm rotation; 63
//! taxels by eqs. (14)-(16). The dimensions are not published: the
//! parameter set in `data/hands/pamh.json` is documented in docs/pamh.md.

use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};
use serde::{Deserialize, Serialize};

use super::actuation::Actuator;
use super::dh::{a_matrix, rot_z};
use super::error::{check_index, HandError, Result};
use super::model::{Finger, HandModel, Joint, JointKind, Link, Pad, Shape, Taxel};

/// The built-in parameter file.
pub const PAMH_JSON: &str = include_str!("../../data/hands/pamh.json");

/// PAMH dimensions (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PamhParams {
    /// Free text.
    #[serde(default)]
    pub comment: String,
    /// Model name.
    pub name: String,
    /// Radius of the half-disc palm (arc on the +x side).
    pub palm_radius: f64,
    /// Half thickness of the palm plate (below z = 0).
    pub palm_half_thickness: f64,
    /// Bases of fingers 1 and 2 on the palm (m).
    pub finger_bases: [[f64; 3]; 2],
    /// Radius of the thumb's semicircular track.
    pub thumb_track_radius: f64,
    /// Range of the thumb's palm rotation psi (rad).
    pub thumb_range: [f64; 2],
    /// Lengths of digits 1 (fixed to the palm or carriage), 2 and 3.
    pub digit_lengths: [f64; 3],
    /// Range of joint 2 (rad).
    pub theta2_range: [f64; 2],
    /// Range of joint 3 (rad).
    pub theta3_range: [f64; 2],
    /// Half thickness of the digits (capsule radius), also the taxel height.
    pub half_thickness: f64,
    /// Spacing of the taxel columns across a digit.
    pub taxel_pitch_across: f64,
    /// Taxel side lengths.
    pub taxel_size: [f64; 2],
    /// Drive of every joint.
    pub actuator: Actuator,
}

impl PamhParams {
    /// The built-in parameters.
    pub fn builtin() -> Self {
        // The built-in file is checked by a test; a failure here is a bug.
        Self::from_json(PAMH_JSON).unwrap_or_else(|e| panic!("built-in pamh.json: {e}"))
    }

    /// Parses and checks a parameter file's text; errors name the field.
    pub fn from_json(text: &str) -> Result<Self> {
        // A leading byte-order mark, which some editors write, is skipped.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let p: PamhParams = serde_json::from_str(text)
            .map_err(|e| super::error::json_error("PAMH parameters", text, &e))?;
        p.validate()?;
        Ok(p)
    }

    /// Reads, parses and checks a parameter file; errors
    /// ([`HandError::InFile`]) name the file and the field.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| HandError::Invalid(format!("cannot read: {e}")).in_file(path))?;
        Self::from_json(&text).map_err(|e| e.in_file(path))
    }

    /// Checks that every length is positive and every range ordered.
    pub fn validate(&self) -> Result<()> {
        let pos = [
            ("palm_radius", self.palm_radius),
            ("palm_half_thickness", self.palm_half_thickness),
            ("thumb_track_radius", self.thumb_track_radius),
            ("digit_lengths[0]", self.digit_lengths[0]),
            ("digit_lengths[1]", self.digit_lengths[1]),
            ("digit_lengths[2]", self.digit_lengths[2]),
            ("half_thickness", self.half_thickness),
            ("taxel_pitch_across", self.taxel_pitch_across),
            ("taxel_size[0]", self.taxel_size[0]),
            ("taxel_size[1]", self.taxel_size[1]),
            ("actuator.ratio", self.actuator.ratio),
            ("actuator.lead_angle", self.actuator.lead_angle),
            (
                "actuator.joint_torque_limit",
                self.actuator.joint_torque_limit,
            ),
        ];
        for (name, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(HandError::Invalid(format!(
                    "{name} must be positive, got {v}"
                )));
            }
        }
        let fr = self.actuator.friction_angle;
        if !(fr.is_finite()
            && fr >= 0.0
            && self.actuator.lead_angle + fr < std::f64::consts::FRAC_PI_2)
        {
            return Err(HandError::Invalid(format!(
                "actuator.friction_angle must be non-negative and actuator.lead_angle + \
                 actuator.friction_angle less than pi/2, got {} and {}",
                fr, self.actuator.lead_angle
            )));
        }
        for (name, r) in [
            ("thumb_range", self.thumb_range),
            ("theta2_range", self.theta2_range),
            ("theta3_range", self.theta3_range),
        ] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
                return Err(HandError::Invalid(format!(
                    "{name} must be an ordered pair"
                )));
            }
            if r[0] < -std::f64::consts::PI || r[1] > std::f64::consts::PI {
                return Err(HandError::Invalid(format!(
                    "{name} must lie within [-pi, pi]"
                )));
            }
        }
        if self.finger_bases.iter().flatten().any(|v| !v.is_finite()) {
            return Err(HandError::Invalid("finger_bases must be finite".into()));
        }
        Ok(())
    }
}

/// The PAMH's fingers: 0 the thumb, 1 and 2.
pub const FINGERS: std::ops::Range<usize> = 0..3;

/// The digits `j` of a finger that have a joint angle and a taxel pad
/// (digit 1 is fixed to the palm).
pub const MOVING_DIGITS: std::ops::Range<usize> = 2..4;

/// Which joints of the joint vector belong to finger `i`: the thumb has
/// (psi, theta2, theta3) at 0..3, finger 1 (theta2, theta3) at 3..5, finger 2 at 5..7.
///
/// # Panics
/// When `i` is not a finger (see [`try_finger_joint_range`]).
pub fn finger_joint_range(i: usize) -> std::ops::Range<usize> {
    try_finger_joint_range(i).unwrap_or_else(|e| panic!("{e}"))
}

/// [`finger_joint_range`], with [`HandError::IndexOutOfRange`] for a
/// finger index outside [`FINGERS`].
pub fn try_finger_joint_range(i: usize) -> Result<std::ops::Range<usize>> {
    check_index("finger", i, FINGERS)?;
    Ok(match i {
        0 => 0..3,
        1 => 3..5,
        _ => 5..7,
    })
}

/// The PAMH: its parameters and the hand model built from them.
#[derive(Debug, Clone, PartialEq)]
pub struct Pamh {
    /// Dimensions.
    pub params: PamhParams,
    /// The general model (links `palm`, `f{i}_d{j}`, `f{i}_tip`).
    pub model: HandModel,
    /// `A_{i,1}` for i = 0, 1, 2.
    a1: [Isometry3<f64>; 3],
}

/// The palm plate: the half-disc of radius `palm_radius` (arc on the +x
/// side, centre at the origin) and thickness `2 palm_half_thickness` below
/// z = 0, as the convex hull of its prism
/// ([`super::mesh::half_disc_prism`]).
pub fn palm_shape(p: &PamhParams) -> Shape {
    let m = super::mesh::half_disc_prism(
        p.palm_radius,
        2.0 * p.palm_half_thickness,
        super::mesh::HALF_DISC_SEGMENTS,
    );
    Shape::Hull {
        vertices: m.vertices,
        triangles: m
            .triangles
            .iter()
            .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
            .collect(),
    }
}

/// Rotation whose columns are the finger axes `x_f`, `y_f`, `z_f`.
fn frame_rotation(x: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>) -> UnitQuaternion<f64> {
    let m = Matrix3::from_columns(&[x, y, z]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

impl Pamh {
    /// The built-in PAMH.
    pub fn builtin() -> Self {
        Self::new(PamhParams::builtin()).unwrap_or_else(|e| panic!("built-in PAMH: {e}"))
    }

    /// Builds the PAMH from (checked) parameters.
    pub fn new(params: PamhParams) -> Result<Self> {
        params.validate()?;
        let p = &params;
        let l = p.digit_lengths;
        let (xp, yp, zp) = (Vector3::x(), Vector3::y(), Vector3::z());
        let b1 = Vector3::from(p.finger_bases[0]);
        let b2 = Vector3::from(p.finger_bases[1]);
        let bt = Vector3::new(p.thumb_track_radius, 0.0, 0.0);
        // x_f along the palm normal; each finger flexes toward +y_f.
        let rots = [
            frame_rotation(zp, -xp, -yp),
            frame_rotation(zp, -yp, xp),
            frame_rotation(zp, yp, -xp),
        ];
        let bases = [bt, b1, b2];
        let a1: [Isometry3<f64>; 3] = std::array::from_fn(|i| {
            Isometry3::from_parts(Translation3::from(bases[i]), rots[i])
                * a_matrix(0.0, 0.0, l[0], 0.0)
        });
        let t = p.half_thickness;
        let mut links = vec![Link {
            name: "palm".into(),
            shapes: vec![palm_shape(p)],
        }];
        let mut joints = Vec::new();
        let mut fingers = Vec::new();
        let mut taxels = Vec::new();
        let revolute = |name: String, parent, child, origin, lo: f64, hi: f64| Joint {
            name,
            kind: JointKind::Revolute,
            parent,
            child,
            origin,
            axis: Vector3::z_axis(),
            lower: lo,
            upper: hi,
            mimic: None,
            actuator: p.actuator,
        };
        let fixed = |name: String, parent, child, origin| Joint {
            name,
            kind: JointKind::Fixed,
            parent,
            child,
            origin,
            axis: Vector3::z_axis(),
            lower: 0.0,
            upper: 0.0,
            mimic: None,
            actuator: Actuator::direct(0.0),
        };
        let capsule = |a: Vector3<f64>, b: Vector3<f64>| Shape::Capsule { a, b, radius: t };
        for (i, a1_i) in a1.iter().enumerate() {
            let base = links.len();
            let names = ["d0", "d1", "d2", "d3", "tip"];
            for n in names {
                links.push(Link {
                    name: format!("f{i}_{n}"),
                    shapes: Vec::new(),
                });
            }
            links[base + 1]
                .shapes
                .push(capsule(Vector3::new(-l[0], 0.0, 0.0), Vector3::zeros()));
            links[base + 2]
                .shapes
                .push(capsule(Vector3::zeros(), Vector3::new(l[1], 0.0, 0.0)));
            links[base + 3]
                .shapes
                .push(capsule(Vector3::zeros(), Vector3::new(l[2], 0.0, 0.0)));
            if i == 0 {
                joints.push(revolute(
                    format!("f{i}_j0"),
                    0,
                    base,
                    Isometry3::identity(),
                    p.thumb_range[0],
                    p.thumb_range[1],
                ));
            } else {
                joints.push(fixed(format!("f{i}_j0"), 0, base, Isometry3::identity()));
            }
            joints.push(fixed(format!("f{i}_j1"), base, base + 1, *a1_i));
            joints.push(revolute(
                format!("f{i}_j2"),
                base + 1,
                base + 2,
                Isometry3::identity(),
                p.theta2_range[0],
                p.theta2_range[1],
            ));
            joints.push(revolute(
                format!("f{i}_j3"),
                base + 2,
                base + 3,
                Isometry3::translation(l[1], 0.0, 0.0),
                p.theta3_range[0],
                p.theta3_range[1],
            ));
            joints.push(fixed(
                format!("f{i}_jtip"),
                base + 3,
                base + 4,
                Isometry3::translation(l[2], 0.0, 0.0),
            ));
            fingers.push(Finger {
                name: if i == 0 {
                    "thumb".into()
                } else {
                    format!("finger{i}")
                },
                digits: vec![base + 1, base + 2, base + 3],
                tip_link: base + 4,
                tip_point: Vector3::zeros(),
                tip_normal: Vector3::x_axis(),
            });
            // Pads on digits 2 and 3 (3x3), then the fingertip (3x1): eq. (14).
            for j in 2..=3 {
                let len = l[j - 1];
                for r in 0..3 {
                    for c in 0..3 {
                        taxels.push(Taxel {
                            name: format!("f{i}_d{j}_r{r}_c{c}"),
                            finger: i,
                            digit: j,
                            row: r,
                            col: c,
                            link: base + j,
                            position: Vector3::new(
                                (r as f64 + 0.5) * len / 3.0,
                                t,
                                p.taxel_pitch_across * (c as f64 - 1.0),
                            ),
                            normal: Vector3::y_axis(),
                            size: p.taxel_size,
                        });
                    }
                }
            }
            for c in 0..3 {
                taxels.push(Taxel {
                    name: format!("f{i}_tip_c{c}"),
                    finger: i,
                    digit: 3,
                    row: 3,
                    col: c,
                    link: base + 4,
                    position: Vector3::new(t, 0.0, p.taxel_pitch_across * (c as f64 - 1.0)),
                    normal: Vector3::x_axis(),
                    size: p.taxel_size,
                });
            }
        }
        // Contact surfaces: the ventral pads of digits 2 and 3 (covering the
        // taxel arrays) and the fingertip cap.
        let mut pads = Vec::new();
        for i in 0..3 {
            let base = 1 + 5 * i;
            for j in 2..=3 {
                let len = l[j - 1];
                pads.push(Pad {
                    name: format!("f{i}_d{j}_pad"),
                    finger: i,
                    digit: j,
                    link: base + j,
                    center: Vector3::new(0.5 * len, t, 0.0),
                    normal: Vector3::y_axis(),
                    along: Vector3::x_axis(),
                    half_size: [0.5 * len, 1.5 * p.taxel_pitch_across],
                });
            }
            pads.push(Pad {
                name: format!("f{i}_tip_pad"),
                finger: i,
                digit: 3,
                link: base + 4,
                center: Vector3::new(t, 0.0, 0.0),
                normal: Vector3::x_axis(),
                along: Vector3::y_axis(),
                half_size: [t, 1.5 * p.taxel_pitch_across],
            });
        }
        let model =
            HandModel::new(p.name.clone(), links, joints, fingers, taxels)?.with_pads(pads)?;
        Ok(Pamh { params, model, a1 })
    }

    /// `A_{i,0}`: the identity for fingers 1 and 2, the thumb's palm rotation
    /// `Rot_z(psi)` for the thumb (eq. (13) and the text after it).
    ///
    /// # Panics
    /// When `i` is not a finger (see [`Pamh::try_a0`]).
    pub fn a0(&self, i: usize, psi: f64) -> Isometry3<f64> {
        self.try_a0(i, psi).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Pamh::a0`], with [`HandError::IndexOutOfRange`] for a finger
    /// index outside [`FINGERS`].
    pub fn try_a0(&self, i: usize, psi: f64) -> Result<Isometry3<f64>> {
        check_index("finger", i, FINGERS)?;
        Ok(if i == 0 {
            rot_z(psi)
        } else {
            Isometry3::identity()
        })
    }

    /// `A_{i,1}` (eq. (10)): the constant frame at the distal end of the
    /// fixed digit 1, `z` along joint 2's axis, `x` along the digit.
    ///
    /// # Panics
    /// When `i` is not a finger (see [`Pamh::try_a1`]).
    pub fn a1(&self, i: usize) -> Isometry3<f64> {
        self.try_a1(i).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Pamh::a1`], with [`HandError::IndexOutOfRange`] for a finger
    /// index outside [`FINGERS`].
    pub fn try_a1(&self, i: usize) -> Result<Isometry3<f64>> {
        check_index("finger", i, FINGERS)?;
        Ok(self.a1[i])
    }

    /// `A_{i,j}` for `j` = 2, 3 (eqs. (11), (12)): `A(theta, 0, L_j, 0)`.
    ///
    /// # Panics
    /// When `j` is not 2 or 3 (see [`Pamh::try_a_j`]).
    pub fn a_j(&self, j: usize, theta: f64) -> Isometry3<f64> {
        self.try_a_j(j, theta).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Pamh::a_j`], with [`HandError::IndexOutOfRange`] for a digit
    /// outside [`MOVING_DIGITS`].
    pub fn try_a_j(&self, j: usize, theta: f64) -> Result<Isometry3<f64>> {
        check_index("digit", j, MOVING_DIGITS)?;
        let len = self.params.digit_lengths[j - 1];
        Ok(a_matrix(theta, 0.0, len, 0.0))
    }

    /// The joint angles of finger `i`: (psi, theta2, theta3), psi = 0 for
    /// fingers 1, 2; `q` must have 7 values and `i` be a finger.
    pub(crate) fn finger_angles(q: &[f64], i: usize) -> [f64; 3] {
        let k = finger_joint_range(i).start;
        if i == 0 {
            [q[0], q[1], q[2]]
        } else {
            [0.0, q[k], q[k + 1]]
        }
    }

    /// The frames `Pamh_{i,j}` (j = 0..3) of finger `i` in the palm frame by
    /// the products of eq. (13), from the finger's own angles.
    ///
    /// # Panics
    /// When `i` is not a finger (see [`Pamh::try_finger_frames`]).
    pub fn finger_frames(&self, i: usize, angles: [f64; 3]) -> [Isometry3<f64>; 4] {
        self.try_finger_frames(i, angles)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Pamh::finger_frames`], with [`HandError::IndexOutOfRange`] for a
    /// finger index outside [`FINGERS`].
    pub fn try_finger_frames(&self, i: usize, angles: [f64; 3]) -> Result<[Isometry3<f64>; 4]> {
        let f0 = self.try_a0(i, angles[0])?;
        let f1 = f0 * self.try_a1(i)?;
        let f2 = f1 * self.try_a_j(2, angles[1])?;
        let f3 = f2 * self.try_a_j(3, angles[2])?;
        Ok([f0, f1, f2, f3])
    }

    /// All frames `Pamh_{i,j}` for a (checked) joint vector.
    pub fn frames(&self, q: &[f64]) -> Result<[[Isometry3<f64>; 4]; 3]> {
        self.model.check_joints(q)?;
        Ok(std::array::from_fn(|i| {
            self.finger_frames(i, Self::finger_angles(q, i))
        }))
    }

    /// The taxel matrix `S^{i,j}` of eq. (14): the taxel centres of digit `j`
    /// (pads of j = 2, 3 and, for `tip`, the fingertip array) in the paper's
    /// frame `Pamh_{i,j}` (at the digit's distal end).
    ///
    /// # Panics
    /// When `j` is not 2 or 3 (see [`Pamh::try_s_matrix`]).
    pub fn s_matrix(&self, j: usize, tip: bool) -> Vec<Vector3<f64>> {
        self.try_s_matrix(j, tip).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Pamh::s_matrix`], with [`HandError::IndexOutOfRange`] for a digit
    /// outside [`MOVING_DIGITS`].
    pub fn try_s_matrix(&self, j: usize, tip: bool) -> Result<Vec<Vector3<f64>>> {
        check_index("digit", j, MOVING_DIGITS)?;
        let p = &self.params;
        let t = p.half_thickness;
        let len = p.digit_lengths[j - 1];
        let mut out = Vec::new();
        if tip {
            for c in 0..3 {
                out.push(Vector3::new(
                    t,
                    0.0,
                    p.taxel_pitch_across * (c as f64 - 1.0),
                ));
            }
        } else {
            for r in 0..3 {
                for c in 0..3 {
                    out.push(Vector3::new(
                        -len + (r as f64 + 0.5) * len / 3.0,
                        t,
                        p.taxel_pitch_across * (c as f64 - 1.0),
                    ));
                }
            }
        }
        Ok(out)
    }

    /// The 63 taxel centres in the palm frame by eq. (15),
    /// `S^p = A_{i,0} A_{i,1} ... A_{i,j} S^{i,j}`, in the model's taxel order.
    pub fn taxels_eq15(&self, q: &[f64]) -> Result<Vec<Vector3<f64>>> {
        let frames = self.frames(q)?;
        let mut out = Vec::with_capacity(63);
        for fr in frames.iter() {
            for (j, tip) in [(2, false), (3, false), (3, true)] {
                for s in self.s_matrix(j, tip) {
                    out.push((fr[j] * Point3::from(s)).coords);
                }
            }
        }
        Ok(out)
    }

    /// Half-disc palm membership of a point of the plane z = 0.
    pub fn on_palm(&self, x: f64, y: f64) -> bool {
        x >= 0.0 && x * x + y * y <= self.params.palm_radius.powi(2)
    }

    /// The digit's rotation axis frame (`Pamh_{i,1}`) for a thumb angle.
    pub(crate) fn plane_frame(&self, i: usize, psi: f64) -> Isometry3<f64> {
        self.a0(i, psi) * self.a1(i)
    }

    /// Unit outward normal of the fingertip of finger `i`.
    ///
    /// # Panics
    /// When `i` is not a finger (see [`Pamh::try_tip_normal`]).
    pub fn tip_normal(&self, i: usize, angles: [f64; 3]) -> Unit<Vector3<f64>> {
        self.try_tip_normal(i, angles)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Pamh::tip_normal`], with [`HandError::IndexOutOfRange`] for a
    /// finger index outside [`FINGERS`].
    pub fn try_tip_normal(&self, i: usize, angles: [f64; 3]) -> Result<Unit<Vector3<f64>>> {
        let f = self.try_finger_frames(i, angles)?[3];
        Ok(Unit::new_normalize(f.rotation * Vector3::x()))
    }
}
