//! A ring (a torus) fitted to contacts, for objects the hole test says are
//! not convex about their centre: a superquadric cannot have a hole, the
//! ring torus — Barr's supertoroid with both exponents 1 (Barr,
//! "Superquadrics and angle-preserving transformations", IEEE CG&A 1(1),
//! 1981) — has one. Its surface is at the exact distance
//! `d(x) = sqrt((rho - R)^2 + h^2) - r` from a point `x` at height `h` along
//! the axis and `rho` from it, so the fit minimises, by Levenberg-Marquardt
//! over 7 parameters (centre, two angles tilting the axis, `R`, `r`),
//! the contacts' distances, with the same normal and table residuals as the
//! superquadric's. It starts from the superquadric's centre and from the
//! contacts' mean, with the axis along each of the superquadric's axes.

use nalgebra::{DVector, Matrix3, Rotation3, Vector3};
use serde::Serialize;

use super::superquadric::{Superquadric, SupportPlane};
use super::{lm, LearnError};
use crate::object::{primitives, Mesh};

const NP: usize = 7;

/// A ring torus in the object frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ring {
    /// Centre (m).
    pub centre: [f64; 3],
    /// Unit axis.
    pub axis: [f64; 3],
    /// Radius of the tube's centre circle (m).
    pub major: f64,
    /// Radius of the tube (m), below `major`.
    pub minor: f64,
}

impl Ring {
    /// A frame whose `z` is the axis (columns).
    pub fn frame(&self) -> Matrix3<f64> {
        let a = Vector3::from(self.axis);
        let r = Rotation3::rotation_between(&Vector3::z(), &a).unwrap_or_else(|| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        *r.matrix()
    }

    /// Signed distance to the surface (m, positive outside).
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        let d = p - Vector3::from(self.centre);
        let a = Vector3::from(self.axis);
        let h = d.dot(&a);
        let rho = (d - a * h).norm();
        ((rho - self.major).powi(2) + h * h).sqrt() - self.minor
    }

    /// Outward unit normal of the level set through `p` (zero on the
    /// tube's centre circle).
    pub fn normal(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let d = p - Vector3::from(self.centre);
        let a = Vector3::from(self.axis);
        let h = d.dot(&a);
        let radial = d - a * h;
        let rho = radial.norm();
        if rho < 1e-12 {
            return -a * h.signum();
        }
        let g = radial / rho * (rho - self.major) + a * h;
        let n = g.norm();
        if n > 0.0 {
            g / n
        } else {
            Vector3::zeros()
        }
    }

    /// `max u.(x - c)` over the solid, for a unit `u`.
    pub fn support(&self, u: &Vector3<f64>) -> f64 {
        let c = u.dot(&Vector3::from(self.axis)).clamp(-1.0, 1.0);
        self.major * (1.0 - c * c).sqrt() + self.minor
    }

    /// The solid's volume, `2 pi^2 R r^2` (m^3).
    pub fn volume(&self) -> f64 {
        2.0 * std::f64::consts::PI.powi(2) * self.major * self.minor.powi(2)
    }

    /// The surface as a triangle mesh, object frame.
    pub fn mesh(&self) -> Result<Mesh, LearnError> {
        let m = primitives::torus(self.major, self.minor, 64, 24)
            .map_err(|e| LearnError::Mesh(e.to_string()))?;
        let mut m = m.transformed(&self.frame(), &Vector3::from(self.centre));
        m.name = "ring".into();
        Ok(m)
    }
}

/// The ring fit and its uncertainty.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RingFit {
    /// The fitted ring.
    pub shape: Ring,
    /// Standard deviations of `[major, minor]` (m).
    pub radii_sd: [f64; 2],
    /// Of the centre (m).
    pub centre_sd: [f64; 3],
    /// Of the axis's direction (deg).
    pub axis_sd_deg: f64,
    /// Root mean square of the contacts' distances to it (m).
    pub rms_distance: f64,
}

struct Problem<'a> {
    points: &'a [Vector3<f64>],
    normals: &'a [Vector3<f64>],
    weight: f64,
    support: Option<(Vector3<f64>, f64, f64)>,
    base: Vector3<f64>,
    /// Two unit vectors across `base`: the axis tilts about them.
    across: [Vector3<f64>; 2],
    scale: f64,
}

impl Problem<'_> {
    fn ring(&self, x: &[f64; NP]) -> Ring {
        let turn = Rotation3::from_scaled_axis(self.across[0] * x[3] + self.across[1] * x[4]);
        let a = (turn * self.base).normalize();
        Ring {
            centre: [x[0], x[1], x[2]],
            axis: [a.x, a.y, a.z],
            major: x[5],
            minor: x[6],
        }
    }
}

impl lm::Model<NP> for Problem<'_> {
    fn residuals(&self, x: &[f64; NP]) -> DVector<f64> {
        let ring = self.ring(x);
        let n = self.points.len();
        let mut r = DVector::zeros(2 * n + self.support.is_some() as usize);
        for (i, (p, nf)) in self.points.iter().zip(self.normals).enumerate() {
            r[i] = ring.distance(p);
            r[n + i] = self.weight * ring.minor * (1.0 - ring.normal(p).dot(&(-nf)));
        }
        if let Some((up, height, w)) = self.support {
            let c = Vector3::from(ring.centre);
            r[2 * n] = w * (up.dot(&c) - ring.support(&(-up)) - height);
        }
        r
    }

    fn step(&self, k: usize) -> f64 {
        match k {
            3 | 4 => 1e-6,
            _ => 1e-6 * self.scale,
        }
    }

    fn clamp(&self, x: &mut [f64; NP]) {
        x[6] = x[6].clamp(5e-4, 10.0 * self.scale);
        x[5] = x[5].clamp(1.05 * x[6], 20.0 * self.scale);
    }
}

/// Two unit vectors across `a` (unit).
fn across(a: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = a.cross(&helper).normalize();
    [u, a.cross(&u)]
}

/// Fits a ring to the contacts (inward normals), starting from the
/// superquadric `sq`; `normal_weight` and `support_weight` as for it.
pub fn fit(
    points: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    sq: &Superquadric,
    support: Option<&SupportPlane>,
    weights: (f64, f64),
    iters: usize,
) -> Result<RingFit, LearnError> {
    if points.len() <= NP {
        return Err(LearnError::TooFewContacts {
            got: points.len(),
            need: NP + 1,
        });
    }
    let support = support.map(|s| {
        let up = Vector3::from(s.up);
        (up / up.norm(), s.height / up.norm(), weights.1)
    });
    let n = points.len() as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;
    let scale = sq.size.iter().cloned().fold(0.0, f64::max).max(1e-3);
    let mut best: Option<([f64; NP], f64, Vector3<f64>)> = None;
    for centre in [Vector3::from(sq.centre), mean] {
        for k in 0..3 {
            let axis: Vector3<f64> = sq.rotation.column(k).into();
            // Radii from the contacts' distances to the axis.
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for p in points {
                let d = p - centre;
                let rho = (d - axis * d.dot(&axis)).norm();
                lo = lo.min(rho);
                hi = hi.max(rho);
            }
            let minor = ((hi - lo) / 4.0).max(1e-3);
            let x = [
                centre.x,
                centre.y,
                centre.z,
                0.0,
                0.0,
                (hi + lo) / 2.0,
                minor,
            ];
            let prob = Problem {
                points,
                normals,
                weight: weights.0,
                support,
                base: axis,
                across: across(&axis),
                scale,
            };
            let (x, cost, _) = lm::minimise(&prob, x, iters);
            if cost.is_finite() && best.as_ref().is_none_or(|b| cost < b.1) {
                best = Some((x, cost, axis));
            }
        }
    }
    let (x, _, base) = best.ok_or_else(|| LearnError::Degenerate("no ring fits".into()))?;
    let prob = Problem {
        points,
        normals,
        weight: weights.0,
        support,
        base,
        across: across(&base),
        scale,
    };
    let shape = prob.ring(&x);
    let cov = lm::covariance(&prob, &x);
    let sd = |k: usize| cov.as_ref().map_or(f64::INFINITY, |c| c[(k, k)].sqrt());
    let axis_sd_deg = lm::angle_sd_deg(cov.as_ref(), 3, 2);
    let rms = lm::rms(points.iter().map(|p| shape.distance(p)));
    Ok(RingFit {
        axis_sd_deg,
        radii_sd: [sd(5), sd(6)],
        centre_sd: [sd(0), sd(1), sd(2)],
        rms_distance: rms,
        shape,
    })
}

/// Why a fitted ring is not evidence of a hole, or `None` when it is: its
/// tube's centre circle must fit inside what was felt (`2 R` at most the
/// contacts' largest distance apart: a ring far larger than the object, as
/// two contacts facing away from each other on a bottle's neck can give,
/// is a straight stretch of tube, not a ring), and at least `inner`
/// contacts must lie on its inner side (nearer the axis than `R`) from
/// distinct directions about the axis (two of them at least 90 deg apart
/// in azimuth: a hole is felt from across it).
pub fn implausible(ring: &Ring, points: &[Vector3<f64>], inner: usize) -> Option<String> {
    let mut spread: f64 = 0.0;
    for (i, p) in points.iter().enumerate() {
        for q in &points[i + 1..] {
            spread = spread.max((p - q).norm());
        }
    }
    if 2.0 * ring.major > spread {
        return Some(format!(
            "its circle ({:.0} mm across) is wider than the contacts ({:.0} mm apart at most)",
            2e3 * ring.major,
            1e3 * spread
        ));
    }
    let frame = ring.frame();
    let (u, v) = (frame.column(0), frame.column(1));
    let c = Vector3::from(ring.centre);
    let a = Vector3::from(ring.axis);
    let azimuths: Vec<f64> = points
        .iter()
        .map(|p| p - c)
        .filter(|d| (d - a * d.dot(&a)).norm() < ring.major)
        .map(|d| d.dot(&v).atan2(d.dot(&u)))
        .collect();
    let apart = |x: f64, y: f64| {
        let d = (x - y).abs() % std::f64::consts::TAU;
        d.min(std::f64::consts::TAU - d)
    };
    let across = azimuths.iter().enumerate().any(|(i, x)| {
        azimuths[i + 1..]
            .iter()
            .any(|y| apart(*x, *y) >= std::f64::consts::FRAC_PI_2)
    });
    if azimuths.len() < inner.max(2) || !across {
        return Some(format!(
            "{} contact(s) on its inner side, not {} from directions 90 deg apart",
            azimuths.len(),
            inner.max(2)
        ));
    }
    None
}
