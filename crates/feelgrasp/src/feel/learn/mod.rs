//! Learning the object from touch: from the contacts the lit taxels imply
//! (points and inward normals, object frame; [`super::ExploreStep::contacts`])
//! an estimate of the object's centre, principal axes, extents, gross class
//! (round, elongated or flat), whether it has a hole, and its surface, each
//! with an uncertainty. The object's mesh is not used; [`fn@compare`] sets the
//! estimate beside the truth computed from it.
//!
//! - [`superquadric`]: a superquadric fitted by Levenberg-Marquardt (Solina
//!   and Bajcsy 1990); its pose and sizes give the centre, axes and extents,
//!   its Gauss-Newton covariance their deviations, and its mesh the class by
//!   the object module's own rule ([`crate::object::shape::classify`]);
//! - [`implicit`]: a Gaussian-process implicit surface with the solid (the
//!   superquadric or the ring) as its prior mean, meshed by surface nets;
//!   its genus says whether there is a hole, its posterior deviation how
//!   sure the surface is;
//! - the hole test on the contacts themselves: see [`HoleEstimate`]; when it
//!   fires, a [`ring`] (a torus) is fitted too, and becomes the solid when
//!   it fits the contacts closer than the superquadric.

pub mod compare;
pub mod implicit;
mod lm;
pub mod ring;
pub mod superquadric;

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use thiserror::Error;

use crate::object::mass::mass_properties;
use crate::object::resting::RestingPose;
use crate::object::shape::{classify, GrossShape, ShapeDescription};
use crate::object::Mesh;
pub use compare::{compare, CompareOptions, Comparison};
pub use implicit::{ImplicitOptions, ImplicitSurface, Prior};
pub use ring::{Ring, RingFit};
pub use superquadric::{Superquadric, SuperquadricFit, SuperquadricOptions, SupportPlane};

/// Why no estimate could be made.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LearnError {
    /// Fewer contacts than the fit has parameters.
    #[error("{got} distinct contacts felt, at least {need} are needed to learn the shape")]
    TooFewContacts {
        /// Distinct contacts given.
        got: usize,
        /// Needed.
        need: usize,
    },
    /// The contacts do not span a solid (all in one spot, or on a line).
    #[error("the contacts are degenerate: {0}")]
    Degenerate(String),
    /// A non-finite point or normal, or a bad setting.
    #[error("bad input: {0}")]
    BadInput(String),
    /// A mesh could not be made or queried.
    #[error("mesh: {0}")]
    Mesh(String),
}

/// How to learn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LearnOptions {
    /// Contacts closer than this (m) with normals within 10 deg are one.
    pub merge_distance: f64,
    /// The superquadric fit.
    pub superquadric: SuperquadricOptions,
    /// The implicit surface.
    pub implicit: ImplicitOptions,
    /// How far (m) the centre must lie outside a contact's tangent plane for
    /// that contact to face away from it ([`HoleEstimate::facing_away`]).
    pub hole_margin: f64,
    /// Contacts facing away needed to call a hole.
    pub hole_contacts: usize,
    /// Draws of the superquadric from its uncertainty that give the class's
    /// probability.
    pub class_samples: usize,
    /// Seed of those draws.
    pub seed: u64,
}

impl Default for LearnOptions {
    fn default() -> Self {
        LearnOptions {
            merge_distance: 5e-4,
            superquadric: SuperquadricOptions::default(),
            implicit: ImplicitOptions::default(),
            hole_margin: 0.004,
            hole_contacts: 2,
            class_samples: 64,
            seed: 0,
        }
    }
}

/// Whether the object has a hole, and why. The evidence is the contacts
/// that **face away from the centre**: the estimated centre lies more
/// than `hole_margin` outside the contact's tangent plane, `(c - p).n <
/// -margin` with `n` the inward normal. On a convex object every contact
/// has the centre on its inner side; a contact on the inside of a ring (the
/// torus's inner rim, the inside of a mug's handle) has it outside, and so
/// does one on the inner wall of a cavity (a cup): the test finds "a hole
/// or a hollow at the centre", which is what a hand feeling a ring or a mug
/// can tell apart from a solid. A hole is called when at least
/// `hole_contacts` contacts face away and either
/// - a ring fits them ([`ring::implausible`] says it is one: its circle
///   within what was felt, contacts on its inner side from across it), or
/// - they agree, every two normals within 60 deg: one concave side felt,
///   the inside of a handle or a cavity's wall;
///
/// or when the implicit surface has genus 1 or more and at least one
/// contact faces away. Contacts facing away from each other with no ring
/// to explain them (two sides of a bottle's neck under its lip), or a genus
/// the contacts do not back (the implicit surface closing a handle between
/// sparse contacts on a convex vase), call no hole.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoleEstimate {
    /// The verdict.
    pub found: bool,
    /// The implicit surface's genus, when it was meshed as a closed manifold.
    pub genus: Option<i64>,
    /// Contacts facing away from the centre.
    pub facing_away: usize,
    /// Whether those contacts agree (every two normals within 60 deg).
    pub facing_away_agree: bool,
    /// Why the ring fitted to them was refused, when it was.
    pub ring_refused: Option<String>,
}

/// What touch says about the object, object frame, metres.
#[derive(Debug, Clone, Serialize)]
pub struct ShapeEstimate {
    /// Distinct contacts used (after merging repeats).
    pub contacts: usize,
    /// The solid the figures below come from, and the implicit surface's
    /// prior: `superquadric`, or `ring` when the hole test fired and a ring
    /// fits the contacts closer ([`ring`]).
    pub solid: &'static str,
    /// The centre (the solid's).
    pub centre: [f64; 3],
    /// Its standard deviation per coordinate.
    pub centre_sd: [f64; 3],
    /// Principal axes, longest extent first (unit vectors).
    pub axes: [[f64; 3]; 3],
    /// Standard deviation of their directions (deg).
    pub axes_sd_deg: f64,
    /// Extents along the axes (m): the solid's full sizes.
    pub extents: [f64; 3],
    /// Their standard deviations (m).
    pub extents_sd: [f64; 3],
    /// The gross class, by the object module's rule on the solid.
    pub class: GrossShape,
    /// The figures it came from.
    pub shape: ShapeDescription,
    /// The share of draws of the solid from its uncertainty that fall in
    /// the same class.
    pub class_probability: f64,
    /// The volume the solid encloses (m^3).
    pub volume: f64,
    /// Hole or not.
    pub hole: HoleEstimate,
    /// The superquadric fit.
    pub superquadric: SuperquadricFit,
    /// The implicit surface, when it could be meshed.
    pub implicit: Option<ImplicitSurface>,
    /// Why it could not.
    pub implicit_error: Option<String>,
    /// The superquadric's mesh. Not serialised.
    #[serde(skip)]
    pub superquadric_mesh: Mesh,
    /// The ring, when it is the solid.
    pub ring: Option<RingFit>,
    /// Its mesh. Not serialised.
    #[serde(skip)]
    pub ring_mesh: Option<Mesh>,
}

/// Points and their unit inward normals.
type Cloud = (Vec<Vector3<f64>>, Vec<Vector3<f64>>);

/// Contacts as points and unit inward normals, repeats merged (the same
/// taxel felt in two grasps, or two taxels implying the same point).
fn distinct(contacts: &[([f64; 3], [f64; 3])], merge: f64) -> Result<Cloud, LearnError> {
    let (mut ps, mut ns): (Vec<Vector3<f64>>, Vec<Vector3<f64>>) = (Vec::new(), Vec::new());
    for (k, (p, n)) in contacts.iter().enumerate() {
        let (p, n) = (Vector3::from(*p), Vector3::from(*n));
        let len = n.norm();
        if !(p.iter().all(|c| c.is_finite()) && len.is_finite() && len > 0.5) {
            return Err(LearnError::BadInput(format!(
                "contact {k}: point {p:?} normal {n:?}"
            )));
        }
        let n = n / len;
        let seen = ps
            .iter()
            .zip(&ns)
            .any(|(q, m)| (q - p).norm() < merge && m.dot(&n) > 10f64.to_radians().cos());
        if !seen {
            ps.push(p);
            ns.push(n);
        }
    }
    Ok((ps, ns))
}

/// The class of a solid's mesh, by the object module's rule.
fn class_of(m: &Mesh) -> Result<ShapeDescription, LearnError> {
    let mp = mass_properties(m, 1.0)
        .ok_or_else(|| LearnError::Degenerate("the fitted solid has no volume".into()))?;
    Ok(classify(&mp))
}

/// A standard normal draw (Box-Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.gen_range(f64::EPSILON..1.0);
    let v: f64 = rng.gen_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// The share of `n` draws of a solid from its uncertainty (`draw` makes
/// one's mesh) whose class is `class`.
fn class_probability(
    class: GrossShape,
    n: usize,
    seed: u64,
    mut draw: impl FnMut(&mut ChaCha8Rng) -> Result<Mesh, LearnError>,
) -> Result<f64, LearnError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut same = 0;
    for _ in 0..n {
        if class_of(&draw(&mut rng)?)?.category == class {
            same += 1;
        }
    }
    Ok(same as f64 / n.max(1) as f64)
}

/// The figures of the estimate that come from its solid.
struct Figures {
    centre: [f64; 3],
    centre_sd: [f64; 3],
    axes: [[f64; 3]; 3],
    axes_sd_deg: f64,
    extents: [f64; 3],
    extents_sd: [f64; 3],
    shape: ShapeDescription,
    class_probability: f64,
    volume: f64,
}

/// From the superquadric: its axes and full sizes, longest first; the
/// class probability from draws of its sizes and exponents (each from its
/// deviation, independently).
fn superquadric_figures(
    fit: &SuperquadricFit,
    mesh: &Mesh,
    opts: &LearnOptions,
) -> Result<Figures, LearnError> {
    let s = &fit.shape;
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| s.size[j].total_cmp(&s.size[i]));
    let shape = class_of(&s.mesh(32, 16)?)?;
    let n = if fit.covariance_defined {
        opts.class_samples
    } else {
        0
    };
    let p = class_probability(shape.category, n, opts.seed, |rng| {
        let mut d = s.clone();
        for k in 0..3 {
            d.size[k] = (d.size[k] + fit.size_sd[k] * gaussian(rng)).max(1e-4);
        }
        for k in 0..2 {
            d.exponents[k] = (d.exponents[k] + fit.exponents_sd[k] * gaussian(rng)).clamp(0.1, 1.9);
        }
        d.mesh(32, 16)
    })?;
    Ok(Figures {
        centre: s.centre,
        centre_sd: fit.centre_sd,
        axes: order.map(|k| {
            let c = s.rotation.column(k);
            [c[0], c[1], c[2]]
        }),
        axes_sd_deg: fit.rotation_sd_deg,
        extents: order.map(|k| 2.0 * s.size[k]),
        extents_sd: order.map(|k| 2.0 * fit.size_sd[k]),
        // Without a covariance nothing can be drawn: the class is a guess.
        class_probability: match (n, fit.covariance_defined) {
            (0, false) => 0.0,
            (0, true) => 1.0,
            _ => p,
        },
        shape,
        volume: crate::object::mass::signed_volume(mesh),
    })
}

/// From the ring: `2 (R + r)` across in its plane, `2 r` along its axis.
fn ring_figures(fit: &RingFit, mesh: &Mesh, opts: &LearnOptions) -> Result<Figures, LearnError> {
    let r = &fit.shape;
    let frame = r.frame();
    let shape = class_of(mesh)?;
    let defined = fit.radii_sd.iter().all(|v| v.is_finite());
    let n = if defined { opts.class_samples } else { 0 };
    let p = class_probability(shape.category, n, opts.seed, |rng| {
        let mut d = r.clone();
        d.minor = (d.minor + fit.radii_sd[1] * gaussian(rng)).max(1e-4);
        d.major = (d.major + fit.radii_sd[0] * gaussian(rng)).max(1.05 * d.minor);
        d.mesh()
    })?;
    let across = 2.0 * (r.major + r.minor);
    let across_sd = 2.0 * fit.radii_sd[0].hypot(fit.radii_sd[1]);
    let col = |k: usize| [frame[(0, k)], frame[(1, k)], frame[(2, k)]];
    Ok(Figures {
        centre: r.centre,
        centre_sd: fit.centre_sd,
        axes: [col(0), col(1), col(2)],
        axes_sd_deg: fit.axis_sd_deg,
        extents: [across, across, 2.0 * r.minor],
        extents_sd: [across_sd, across_sd, 2.0 * fit.radii_sd[1]],
        shape,
        class_probability: if !defined {
            0.0
        } else if n == 0 {
            1.0
        } else {
            p
        },
        volume: r.volume(),
    })
}

impl SupportPlane {
    /// The table of a resting pose, in the object frame: the pose takes
    /// object coordinates `x` to table ones `R x + t` with the table at
    /// `z = 0`, so up is `R`'s last row and the height `-t_z`.
    pub fn from_pose(pose: &RestingPose) -> SupportPlane {
        SupportPlane {
            up: pose.rotation[2],
            height: -pose.translation.z,
        }
    }
}

/// Learns the object from `contacts` (points and inward normals, object
/// frame), as [`super::ExploreStep::contacts`] gives them, and from the
/// table it rests on when `support` is given (the hand knows where the
/// table is: the object lies above it and touches it).
pub fn learn(
    contacts: &[([f64; 3], [f64; 3])],
    support: Option<&SupportPlane>,
    opts: &LearnOptions,
) -> Result<ShapeEstimate, LearnError> {
    let length = |v: f64| v.is_finite() && v >= 0.0;
    if !(length(opts.merge_distance) && length(opts.hole_margin)) {
        return Err(LearnError::BadInput(format!("bad options {opts:?}")));
    }
    let (points, normals) = distinct(contacts, opts.merge_distance)?;
    let fit = superquadric::fit(&points, &normals, support, &opts.superquadric)?;
    let superquadric_mesh = fit.shape.mesh(64, 32)?;
    // The hole test on the contacts, about the superquadric's centre.
    let c = Vector3::from(fit.shape.centre);
    let facing_away = points
        .iter()
        .zip(&normals)
        .filter(|(p, n)| (c - *p).dot(n) < -opts.hole_margin)
        .count();
    let away: Vec<&Vector3<f64>> = points
        .iter()
        .zip(&normals)
        .filter(|(p, n)| (c - *p).dot(n) < -opts.hole_margin)
        .map(|(_, n)| n)
        .collect();
    let agree = away.iter().enumerate().all(|(i, m)| {
        away[i + 1..]
            .iter()
            .all(|n| m.dot(n) >= 60f64.to_radians().cos())
    });
    let enough = facing_away >= opts.hole_contacts.max(1);
    let mut ring_refused = None;
    // Not convex about the centre: a ring may fit better.
    let ring = if enough {
        let w = (
            opts.superquadric.normal_weight,
            opts.superquadric.support_weight,
        );
        ring::fit(
            &points,
            &normals,
            &fit.shape,
            support,
            w,
            opts.superquadric.max_iterations,
        )
        .ok()
        .filter(|r| r.rms_distance < fit.rms_distance)
        .filter(
            |r| match ring::implausible(&r.shape, &points, opts.hole_contacts) {
                Some(why) => {
                    ring_refused = Some(why);
                    false
                }
                None => true,
            },
        )
    } else {
        None
    };
    let ring_mesh = match &ring {
        Some(r) => Some(r.shape.mesh()?),
        None => None,
    };
    let (figures, prior, solid_mesh) = match (&ring, &ring_mesh) {
        (Some(r), Some(m)) => (ring_figures(r, m, opts)?, Prior::Ring(r.shape.clone()), m),
        _ => (
            superquadric_figures(&fit, &superquadric_mesh, opts)?,
            Prior::Superquadric(fit.shape.clone()),
            &superquadric_mesh,
        ),
    };
    // The implicit surface, in the box of the solid and the contacts.
    let (mut lo, mut hi) = solid_mesh.bounds();
    for p in &points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let pad = Vector3::repeat(2.0 * opts.implicit.offset + opts.implicit.cell);
    let implicit = implicit::condition(&points, &normals, &prior, &opts.implicit)
        .and_then(|gp| implicit::mesh(&gp, lo - pad, hi + pad));
    let (implicit, implicit_error) = match implicit {
        Ok(i) => (Some(i), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let genus = implicit.as_ref().and_then(|i| i.genus);
    let hole = HoleEstimate {
        found: (enough && (ring.is_some() || agree))
            || (genus.is_some_and(|g| g >= 1) && facing_away >= 1),
        genus,
        facing_away,
        facing_away_agree: facing_away > 0 && agree,
        ring_refused,
    };
    let f = figures;
    Ok(ShapeEstimate {
        contacts: points.len(),
        solid: if ring.is_some() {
            "ring"
        } else {
            "superquadric"
        },
        centre: f.centre,
        centre_sd: f.centre_sd,
        axes: f.axes,
        axes_sd_deg: f.axes_sd_deg,
        extents: f.extents,
        extents_sd: f.extents_sd,
        class: f.shape.category,
        shape: f.shape,
        class_probability: f.class_probability,
        volume: f.volume,
        hole,
        implicit,
        implicit_error,
        superquadric_mesh,
        superquadric: fit,
        ring,
        ring_mesh,
    })
}
