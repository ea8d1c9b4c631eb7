//! Mass properties of the links for the URDF `<inertial>` elements: each
//! link is taken as a solid of uniform density filling its collision shapes
//! (which are assumed not to overlap), because the hand models carry no
//! masses of their own.
//!
//! Every shape contributes its volume integrals `V = ∫dV`, `∫x dV` and
//! `∫xx' dV` about the link origin; they add over the shapes, and
//! [`crate::object::mass::from_integrals`] turns the sums into the mass, the
//! centre of mass and the inertia tensor about it. Hulls use Kallay's exact
//! polyhedral integrals ([`crate::object::mass::integrals`]); capsules,
//! balls, cylinders and boxes their closed forms (below).

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};

use crate::hand::model::{HandModel, JointKind, Shape};
use crate::object::{mass, Mesh};

/// Density of the exported links: aluminium, 2700 kg/m^3 (the PAMH's digits
/// and palm are machined metal parts; the hand models hold no masses).
pub const ALUMINIUM_DENSITY: f64 = 2700.0;

/// Mass (kg) of a moving link that carries no geometry and has none welded
/// to it: MuJoCo rejects moving bodies of zero mass ("mass and inertia of
/// moving bodies must be larger than mjMINVAL"), so such a link gets one
/// milligram ...
pub const VIRTUAL_MASS: f64 = 1e-6;
/// ... and this moment about each axis (kg m^2), that of a milligram spread
/// over about a millimetre.
pub const VIRTUAL_INERTIA: f64 = 1e-12;

/// The volume integrals of a solid about a frame's origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// `∫dV` (m^3).
    pub volume: f64,
    /// `∫x dV` (m^4).
    pub first: Vector3<f64>,
    /// `∫xx' dV` (m^5).
    pub second: Matrix3<f64>,
}

impl Moments {
    /// No solid.
    pub fn zero() -> Self {
        Moments {
            volume: 0.0,
            first: Vector3::zeros(),
            second: Matrix3::zeros(),
        }
    }

    /// A solid centred on the origin with covariance `∫xx' dV = cov`.
    fn centred(volume: f64, cov: Matrix3<f64>) -> Self {
        Moments {
            volume,
            first: Vector3::zeros(),
            second: cov,
        }
    }

    /// The sum of two disjoint solids.
    pub fn add(&self, o: &Moments) -> Moments {
        Moments {
            volume: self.volume + o.volume,
            first: self.first + o.first,
            second: self.second + o.second,
        }
    }

    /// The same solid moved by `pose` (`x -> R x + t`): `∫x` becomes
    /// `R f + V t` and `∫xx'` becomes `R S R' + R f t' + t (R f)' + V t t'`.
    pub fn moved(&self, pose: &Isometry3<f64>) -> Moments {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        let t = pose.translation.vector;
        let rf = r * self.first;
        Moments {
            volume: self.volume,
            first: rf + self.volume * t,
            second: r * self.second * r.transpose()
                + rf * t.transpose()
                + t * rf.transpose()
                + self.volume * t * t.transpose(),
        }
    }
}

/// A ball of radius `r` about the origin: `V = 4/3 pi r^3`, `∫xx' = V r^2/5 I`.
pub fn ball(r: f64) -> Moments {
    let v = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    Moments::centred(v, Matrix3::identity() * (v * r * r / 5.0))
}

/// A box of half extents `h` about the origin: `∫x^2 = V h_x^2 / 3`, ...
pub fn cuboid(h: &Vector3<f64>) -> Moments {
    let v = 8.0 * h.x * h.y * h.z;
    Moments::centred(v, Matrix3::from_diagonal(&(h.component_mul(h) * (v / 3.0))))
}

/// A cylinder of radius `r` along z from `-h` to `h`:
/// `∫x^2 = ∫y^2 = V r^2 / 4`, `∫z^2 = V h^2 / 3`.
pub fn cylinder(r: f64, h: f64) -> Moments {
    let v = std::f64::consts::PI * r * r * 2.0 * h;
    Moments::centred(
        v,
        Matrix3::from_diagonal(&Vector3::new(
            v * r * r / 4.0,
            v * r * r / 4.0,
            v * h * h / 3.0,
        )),
    )
}

/// A capsule of radius `r` whose core runs along z from `-L/2` to `L/2`: the
/// cylinder `V_c = pi r^2 L` plus the two end caps, which together make a
/// ball `V_s = 4/3 pi r^3` split at its equator and moved apart by `L`. The
/// caps add `V_s r^2/5` to `∫x^2`, and to `∫z^2` each cap gives
/// `∫(z0 + L/2)^2 = V_s r^2/10 + L ∫z0 + V_s L^2/8` with
/// `∫z0 = (V_s/2)(3r/8)` over a half-ball (centroid 3r/8 from the flat face),
/// so `∫z^2 = V_c L^2/12 + V_s r^2/5 + pi r^4 L/2 + V_s L^2/4`. Equivalent
/// to the textbook form with the hemisphere's centroid `3r/8` and moment
/// `83/320 m r^2` about it (Meriam and Kraige, Engineering Mechanics:
/// Dynamics, table D/4) moved by the parallel-axis theorem:
/// `I_perp = m_c (L^2/12 + r^2/4) + 2 m_h (2r^2/5 + L^2/4 + 3Lr/8)`,
/// `I_axis = m_c r^2/2 + 2 m_h 2r^2/5`.
pub fn capsule(r: f64, length: f64) -> Moments {
    let pi = std::f64::consts::PI;
    let l = length;
    let vc = pi * r * r * l;
    let vs = 4.0 / 3.0 * pi * r.powi(3);
    let xx = vc * r * r / 4.0 + vs * r * r / 5.0;
    let zz = vc * l * l / 12.0 + vs * r * r / 5.0 + pi * r.powi(4) * l / 2.0 + vs * l * l / 4.0;
    Moments::centred(vc + vs, Matrix3::from_diagonal(&Vector3::new(xx, xx, zz)))
}

/// The exact integrals of a closed, outward-wound polyhedron (Kallay).
pub fn polyhedron(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> Moments {
    let mesh = Mesh {
        vertices: vertices.to_vec(),
        faces: triangles.to_vec(),
        name: "link hull".into(),
    };
    let (volume, first, second) = mass::integrals(&mesh);
    Moments {
        volume,
        first,
        second,
    }
}

/// The integrals of one shape in its link frame; `None` for a mesh file
/// that was not loaded (its solid is unknown).
pub fn shape_moments(s: &Shape) -> Option<Moments> {
    Some(match s {
        Shape::Capsule { a, b, radius } => {
            let d = b - a;
            let rot = UnitQuaternion::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
            let mid = (a + b) * 0.5;
            capsule(*radius, d.norm()).moved(&Isometry3::from_parts(mid.into(), rot))
        }
        Shape::Sphere { center, radius } => {
            ball(*radius).moved(&Isometry3::translation(center.x, center.y, center.z))
        }
        Shape::Cylinder {
            pose,
            half_length,
            radius,
        } => cylinder(*radius, *half_length).moved(pose),
        Shape::Cuboid { pose, half_extents } => cuboid(half_extents).moved(pose),
        Shape::Hull {
            vertices,
            triangles,
        } => polyhedron(vertices, triangles),
        Shape::Mesh { .. } => return None,
    })
}

/// The `<inertial>` of a link: mass, centre of mass and the inertia tensor
/// about the centre of mass, in the link's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub center_of_mass: Vector3<f64>,
    /// Inertia tensor about the centre of mass, link axes (kg m^2).
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// No mass (a frame without geometry).
    pub fn massless() -> Self {
        Inertial {
            mass: 0.0,
            center_of_mass: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }
}

/// The solid of a link's shapes at `density`; `None` when it has no volume
/// (no shapes, or only meshes that were not loaded).
pub fn link_inertial(shapes: &[Shape], density: f64) -> Option<Inertial> {
    let m = shapes
        .iter()
        .filter_map(shape_moments)
        .fold(Moments::zero(), |acc, s| acc.add(&s));
    let p = mass::from_integrals(m.volume, m.first, m.second, density)?;
    Some(Inertial {
        mass: p.mass,
        center_of_mass: p.center_of_mass,
        inertia: p.inertia,
    })
}

/// The inertials of every link of a hand, in the model's link order.
/// Links without geometry are massless, except a moving link (one whose
/// parent joint is not fixed) with no mass in it or in the links welded to
/// it by fixed joints: that one gets [`VIRTUAL_MASS`] and
/// [`VIRTUAL_INERTIA`] at its origin, the least that MuJoCo accepts
/// comfortably (PyBullet and URDF accept zero).
pub fn hand_inertials(hand: &HandModel, density: f64) -> Vec<Inertial> {
    let mut out: Vec<Inertial> = hand
        .links
        .iter()
        .map(|l| link_inertial(&l.shapes, density).unwrap_or_else(Inertial::massless))
        .collect();
    for (l, parent) in hand.parent_joint.iter().enumerate() {
        let moving = parent.is_some_and(|j| hand.joints[j].kind != JointKind::Fixed);
        if moving && welded_mass(hand, &out, l) <= 0.0 {
            out[l] = Inertial {
                mass: VIRTUAL_MASS,
                center_of_mass: Vector3::zeros(),
                inertia: Matrix3::identity() * VIRTUAL_INERTIA,
            };
        }
    }
    out
}

/// Mass of a link and of every link hanging from it by fixed joints only.
fn welded_mass(hand: &HandModel, inertials: &[Inertial], link: usize) -> f64 {
    let mut total = inertials[link].mass;
    for j in &hand.joints {
        if j.parent == link && j.kind == JointKind::Fixed {
            total += welded_mass(hand, inertials, j.child);
        }
    }
    total
}
