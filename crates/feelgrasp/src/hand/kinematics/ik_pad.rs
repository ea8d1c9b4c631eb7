//! PAMH pads touching a contact anywhere on their face, in closed form:
//! the point `(u, v)` of the pad is unknown with the joints.
//!
//! A pad is laid on its digit's capsule ([`crate::hand::contact_point`]): its
//! point `(u, v)` is `foot + r m`, with `foot` on the core at `s` along it
//! and `m` the outward normal, turned by `phi = v half_width / r` about the
//! core from the pad normal. Touching the contact `p` with inward normal
//! `n` needs `m = n`, so the core foot is `f = p - r n`. The digit's core
//! lies in the finger's plane and the joints turn about the plane's normal
//! `z_f`, hence:
//!
//! 1. `f` lies in the plane: fingers 1 and 2 need `f . z_f = 0`; the
//!    thumb's plane contains the palm's `z` axis, so `psi = phi_f` or
//!    `phi_f + pi` (`phi_f` the azimuth of `f`).
//! 2. Off the plane the normal is not turned by the joints:
//!    `n . z_f = sin(phi) (across . z)` gives `phi`, so `v`.
//! 3. In the plane the normal's angle fixes the digit's orientation
//!    `Phi = atan2(n_y, n_x) - atan2(N_y, N_x)` (`N` the pad normal in the
//!    link frame): `Phi = theta2` (digit 2) or `theta2 + theta3` (digit 3).
//! 4. The foot on the core: `f = J + R(Phi) (a + s e)` with `J` the joint
//!    of the digit. Digit 2 (`J = 0`): `s = (R(-Phi) f - a) . e`, the
//!    component across the core must vanish. Digit 3 (`J = L2 (cos
//!    theta2, sin theta2)`): with `g = f - R(Phi) a` and `e' = R(Phi) e`,
//!    `|g - s e'| = L2` is `s^2 - 2 s (g . e') + |g|^2 - L2^2 = 0`, two
//!    roots `s`; then `J = g - s e'`, `theta2 = atan2(J_y, J_x)`,
//!    `theta3 = Phi - theta2`.
//! 5. `u = (s - s_c) / half_length` (`s_c` the pad centre's place on the
//!    core) must lie in `[-1, 1]`, `v` too, and the joints in their limits.
//!
//! Every candidate is checked by forward kinematics of the pad point
//! `(u, v)` against both tolerances before it is reported.

use nalgebra::{Isometry3, Point3, Vector2, Vector3};

use crate::hand::contact_point::SurfaceSpot;
use crate::hand::error::{HandError, Result};
use crate::hand::ik_dls::angle_between;
use crate::hand::ik_pamh::IkBranch;
use crate::hand::ik_pamh::{within, wrap};
use crate::hand::ik_surface::{SurfaceAnswer, SurfaceRequest, SurfaceSolution};
use crate::hand::model::Shape;
use crate::hand::pamh::{finger_joint_range, Pamh};

fn rot2(a: f64, v: Vector2<f64>) -> Vector2<f64> {
    let (s, c) = a.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

impl Pamh {
    /// Every configuration (within limits) in which pad `pad` of finger
    /// `req.finger` touches the contact at some point of its face, with the
    /// point's `(u, v)` in [`SurfaceSolution::uv`]. `req.spot` is ignored.
    pub fn ik_pad_face(
        &self,
        req: &SurfaceRequest,
        pad: usize,
        rest: &[f64],
    ) -> Result<SurfaceAnswer> {
        let m = &self.model;
        m.check_joints(rest)?;
        // Checks the request as for a pad point (the pad's centre).
        let probe = SurfaceRequest {
            spot: SurfaceSpot::Pad {
                pad,
                u: 0.0,
                v: 0.0,
            },
            ..*req
        };
        crate::hand::ik_surface::prepare(m, &probe)?;
        let n = req.normal.normalize();
        let i = req.finger;
        let pd = &m.pads[pad];
        let f = &m.fingers[i];
        if pd.link == f.tip_link {
            return self.ik_tip_pad_face(req, pad, rest);
        }
        let digit = (2..=3)
            .find(|&j| f.digits[j - 1] == pd.link)
            .ok_or_else(|| {
                HandError::BadArgument(format!("pad {} is not on digit 2 or 3", pd.name))
            })?;
        let Some((a, e, r)) = m.links[pd.link].shapes.iter().find_map(|s| match s {
            Shape::Capsule { a, b, radius } => Some((*a, (b - a).normalize(), *radius)),
            _ => None,
        }) else {
            return Err(HandError::Invalid(format!("pad {}: no capsule", pd.name)));
        };
        let normal_l = pd.normal.into_inner();
        let across_l = normal_l.cross(&pd.along);
        let p = &self.params;
        let s_c = (pd.center - a).dot(&e);
        let foot = req.contact - n * r;
        let thumb_psis: [f64; 2];
        let psis: &[f64] = if i == 0 {
            let phi_f = foot.y.atan2(foot.x);
            thumb_psis = [wrap(phi_f), wrap(phi_f + std::f64::consts::PI)];
            &thumb_psis
        } else {
            &[0.0]
        };
        let mut sols: Vec<SurfaceSolution> = Vec::new();
        for (pb, &psi) in psis.iter().enumerate() {
            if i == 0 && !within(psi, p.thumb_range) {
                continue;
            }
            let frame = self.plane_frame(i, psi);
            let fl = frame.inverse_transform_point(&Point3::from(foot)).coords;
            let nl = frame.rotation.inverse() * n;
            if fl.z.abs() > req.tolerance.max(1e-9) || across_l.z.abs() < 1e-12 {
                continue;
            }
            let sphi = nl.z / across_l.z;
            if sphi.abs() > 1.0 {
                continue;
            }
            let phi = sphi.asin();
            let v = phi * r / pd.half_size[1];
            let big_phi = nl.y.atan2(nl.x) - normal_l.y.atan2(normal_l.x);
            let g2 = Vector2::new(fl.x, fl.y);
            let (a2, e2) = (Vector2::new(a.x, a.y), Vector2::new(e.x, e.y));
            // At most two candidates (s, theta2, theta3, elbow).
            let mut cands = [(0.0, 0.0, 0.0, 0i8); 2];
            let mut count = 0;
            if digit == 2 {
                let loc = rot2(-big_phi, g2) - a2;
                let s = loc.dot(&e2);
                let t3 = 0.0f64.clamp(p.theta3_range[0], p.theta3_range[1]);
                cands[0] = (s, wrap(big_phi), t3, 1);
                count = 1;
            } else {
                let l2 = p.digit_lengths[1];
                let g = g2 - rot2(big_phi, a2);
                let ee = rot2(big_phi, e2);
                let ge = g.dot(&ee);
                let disc = ge * ge - g.norm_squared() + l2 * l2;
                // A contact just past the reach is tried at the tangent root.
                let root = disc.max(0.0).sqrt();
                for (sgn, elbow) in [(1.0, 1i8), (-1.0, -1i8)] {
                    if root == 0.0 && sgn < 0.0 {
                        break;
                    }
                    let s = ge + sgn * root;
                    let j = g - ee * s;
                    let t2 = j.y.atan2(j.x);
                    cands[count] = (s, wrap(t2), wrap(big_phi - t2), elbow);
                    count += 1;
                }
            }
            for &(s, t2, t3, elbow) in &cands[..count] {
                let u = (s - s_c) / pd.half_size[0];
                let ok = u.abs() <= 1.0 + 1e-9
                    && v.abs() <= 1.0 + 1e-9
                    && within(t2, p.theta2_range)
                    && (digit == 2 || within(t3, p.theta3_range));
                if !ok {
                    continue;
                }
                let (u, v) = (u.clamp(-1.0, 1.0), v.clamp(-1.0, 1.0));
                let angles = [psi, t2, t3];
                let sp = m.pad_surface_point(pad, u, v)?;
                let (pos, nn) = self.digit_point(i, angles, digit, &sp.local, &sp.normal);
                let position_error = (pos - req.contact).norm();
                let normal_error = angle_between(&nn, &n);
                if position_error > req.tolerance.max(1e-9) {
                    continue;
                }
                let mut q = rest.to_vec();
                let vals: &[f64] = if i == 0 { &angles } else { &angles[1..] };
                for (k, val) in finger_joint_range(i).zip(vals) {
                    let jt = &m.joints[m.free[k]];
                    q[k] = val.clamp(jt.lower, jt.upper);
                }
                sols.push(SurfaceSolution {
                    joints: q,
                    branch: Some(IkBranch {
                        angles,
                        psi_branch: pb as u8,
                        elbow,
                        within_limits: true,
                    }),
                    point: sp,
                    uv: Some([u, v]),
                    position_error,
                    normal_error,
                });
            }
        }
        if sols.is_empty() {
            return Ok(SurfaceAnswer::NoPadPoint);
        }
        Ok(crate::hand::ik_surface::by_normal(
            sols,
            req.normal_tolerance,
        ))
    }

    /// The fingertip pad anywhere: the cap touches, then the touching
    /// direction `d` (tip link frame) gives `(u, v)`:
    /// `sin(beta) = d . across`, `alpha = atan2(d . along, d . normal)`,
    /// `u = alpha r / half_length`, `v = beta r / half_width`.
    fn ik_tip_pad_face(
        &self,
        req: &SurfaceRequest,
        pad: usize,
        rest: &[f64],
    ) -> Result<SurfaceAnswer> {
        let m = &self.model;
        let pd = &m.pads[pad];
        let tip = SurfaceRequest {
            spot: SurfaceSpot::Tip,
            ..*req
        };
        let cap = m.tip_cap(req.finger)?;
        let rel: Isometry3<f64> = match m.fixed_offset(cap.link, pd.link) {
            Some(offset) => offset.inverse(),
            None => {
                let poses = m.link_poses(&m.mid_joints())?;
                poses[pd.link].inverse() * poses[cap.link]
            }
        };
        let (nrm, al) = (pd.normal.into_inner(), pd.along.into_inner());
        let ac = nrm.cross(&al);
        let to_uv = |s: &mut SurfaceSolution| -> bool {
            let d: Vector3<f64> = rel.rotation * s.point.normal.into_inner();
            let beta = d.dot(&ac).clamp(-1.0, 1.0).asin();
            let alpha = d.dot(&al).atan2(d.dot(&nrm));
            let (u, v) = (
                alpha * cap.radius / pd.half_size[0],
                beta * cap.radius / pd.half_size[1],
            );
            s.uv = Some([u, v]);
            u.abs() <= 1.0 + 1e-9 && v.abs() <= 1.0 + 1e-9
        };
        Ok(match self.ik_surface(&tip, rest)? {
            SurfaceAnswer::Reached(mut s) => {
                let all = s.len();
                s.retain_mut(to_uv);
                if s.is_empty() && all > 0 {
                    SurfaceAnswer::NoPadPoint
                } else {
                    SurfaceAnswer::Reached(s)
                }
            }
            other => other,
        })
    }
}
