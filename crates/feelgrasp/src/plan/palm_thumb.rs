//! The PAMH's palm places at which the thumb's pad can touch its contact:
//! the part of the palm-pose family ([`super::palm_pamh::palm_poses`])
//! solved for all three digits, not for the opposed pair alone.
//!
//! With the palm's axes fixed and its place along `x` set by the fingers'
//! plane, two numbers are left: the place along the palm's `y` and its
//! height along `z`, `(o_y, o_z)`.
//!
//! - **The thumb's plane gives `o_y`.** The thumb turns about the palm's
//!   `z` axis (psi, eq. (13)'s `A_{0,0}`) and its digits flex in the plane
//!   through that axis, so a thumb pad touching the contact `(p, n)` has
//!   its foot `f = p - r n` in that plane, and the normal `n` in it too
//!   but for the turn of the round digit's side about its core (up to the
//!   pad's half width over the radius, about 60 degrees on the PAMH). For
//!   each tilt of `THUMB_TILTS`, `n . t(psi) = sin(tilt)` (`t` the
//!   track's tangent) gives psi, and the foot in the plane at psi, `f_y =
//!   f_x tan(psi)` with `f_x` fixed and `f_y = y.f - o_y`, gives `o_y`.
//! - **Each digit's touch gives heights.** Each digit then moves in a
//!   plane of its own, with a horizontal coordinate `a` (the palm's `y`
//!   for the fingers, the radial direction at psi for the thumb) and the
//!   height `b` along the palm's `z`; the foot's height is `z.f - o_z`. A
//!   digit-3 pad touching at `s` along the digit puts joint 3 at `f - s e`
//!   (`e` the digit's direction, square to the normal), and joint 2, fixed
//!   on the palm, must be `L2` from it: two heights `o_z` for each `s`
//!   (a quarter, half and three quarters of `L3`). A fingertip cap is the
//!   same with `s = L3` and `e` the normal, or turned from it by
//!   `CAP_TURNS`; a digit-2 pad puts joint 2 itself at `f - s e`, which
//!   fixes `s` and the height.
//! - **Cheap tests keep the heights worth the closed form.** A height is
//!   kept when the digit that made it is within its joint limits there and
//!   every other digit can touch there too, in its plane and within its
//!   joint limits: a digit-3 pad (joint 3 on the segment `f - s e`, `0 <=
//!   s <= L3`, at `L2` from joint 2) or the fingertip cap (its centre at
//!   the foot, the normal on the cap's half). The closed forms
//!   ([`crate::hand::Pamh::ik_pad_face`], [`crate::hand::Pamh::ik_surface`])
//!   decide at the poses that remain, out of the plane too.
//!
//! The same tests ([`DigitTest::passes`]) sift the places at which the
//! opposed pair touches and the thumb's cap is left free (the pair's
//! circles of [`super::palm_pamh`]): a cap touches with any tilt, which
//! leaves `o_y` free.

use nalgebra::Vector3;

use crate::hand::pamh::Pamh;

/// The palm's axes at one turn of the family (object frame) and its place
/// along `x`.
pub struct PalmAxes {
    /// The palm's `x` (the fingers' joint axes).
    pub x: Vector3<f64>,
    /// The palm's `y`.
    pub y: Vector3<f64>,
    /// The palm's `z` (its normal).
    pub z: Vector3<f64>,
    /// The palm origin's coordinate along `x`.
    pub o_x: f64,
}

/// Tilts of the thumb's contact normal out of the thumb's plane (rad): a
/// round digit touches with its side turned about its core by up to its
/// pad's half width over its radius (about 60 degrees on the PAMH).
const THUMB_TILTS: [f64; 7] = [0.0, 0.35, -0.35, 0.7, -0.7, 1.0, -1.0];

/// Places along digit 3's pad (fractions of `L3`), for these heights and
/// for the pair's circles of [`super::palm_pamh`].
pub(super) const PAD_PLACES: [f64; 3] = [0.25, 0.5, 0.75];

/// Turns (rad) of a fingertip cap's digit from the contact's normal at
/// which its heights are tried (a cap touches with its digit anywhere
/// within 90 degrees of the normal).
const CAP_TURNS: [f64; 3] = [0.0, 0.45, -0.45];

/// Slack on the joint limits of the cheap tests (rad): the closed forms
/// check the limits themselves.
const LIMIT_SLACK: f64 = 1e-6;

/// One digit in its plane, for a palm height `o_z` still to be chosen:
/// coordinates `(a, b)`, `b` along the palm's `z`.
#[derive(Debug, Clone, Copy)]
struct PlanarDigit {
    /// The foot's horizontal coordinate.
    foot_a: f64,
    /// The foot's `z.f`: its height is `foot_b - o_z`.
    foot_b: f64,
    /// The contact's normal in the plane (unit).
    normal: [f64; 2],
    /// Joint 2 (fixed on the palm).
    joint2: [f64; 2],
    /// `+1` when the digit flexes toward `-a`, `-1` toward `+a`.
    sigma: f64,
    /// Whether the normal leaves the plane by no more than a pad's side
    /// can turn (so a pad may touch; a cap always may).
    pad: bool,
}

impl PlanarDigit {
    /// The digit's direction at flex angle `phi` from the palm's normal:
    /// `(-sigma sin phi, cos phi)`; its pad faces `(-sigma cos phi, -sin
    /// phi)`, so a pad with normal `n` has the direction `sigma (n_b,
    /// -n_a)`.
    fn pad_direction(&self) -> [f64; 2] {
        [self.sigma * self.normal[1], -self.sigma * self.normal[0]]
    }

    /// The cosine and sine of the flex angle of a direction `d` (unit),
    /// from the palm's normal.
    fn cos_sin(&self, d: [f64; 2]) -> (f64, f64) {
        (d[1], -self.sigma * d[0])
    }

    /// Whether joint 3 at `j3` with digit 3 along `e` is within `limits`
    /// (theta2's and theta3's ranges; `theta3 = phi3 - phi2`).
    fn within(&self, j3: [f64; 2], e: [f64; 2], l2: f64, limits: &Limits) -> bool {
        let d2 = [(j3[0] - self.joint2[0]) / l2, (j3[1] - self.joint2[1]) / l2];
        let (c2, s2) = self.cos_sin(d2);
        let (c, s) = self.cos_sin(e);
        limits[0].contains(c2, s2) && limits[1].contains(c * c2 + s * s2, s * c2 - c * s2)
    }

    /// The heights `o_z` at which this digit touches: digit 3's pad at the
    /// [`PAD_PLACES`], the cap with its digit along the normal or turned
    /// from it by [`CAP_TURNS`], digit 2's pad; each within the joint
    /// limits.
    fn heights(&self, l2: f64, l3: f64, limits: &Limits, out: &mut Vec<f64>) {
        let pad = self.pad_direction();
        let mut joint3 = |e: [f64; 2], s: f64| {
            let a = self.foot_a - s * e[0];
            let da = a - self.joint2[0];
            let disc = l2 * l2 - da * da;
            if disc < 0.0 {
                return;
            }
            let root = disc.sqrt();
            for b in [self.joint2[1] + root, self.joint2[1] - root] {
                if self.within([a, b], e, l2, limits) {
                    // Joint 3's height b = foot_b - o_z - s e_b.
                    out.push(self.foot_b - s * e[1] - b);
                }
            }
        };
        if self.pad {
            for frac in PAD_PLACES {
                joint3(pad, frac * l3);
            }
        }
        // The cap, its centre at the foot, its digit turned from the
        // normal by each of CAP_TURNS.
        for turn in CAP_TURNS {
            let (c, s) = (turn.cos(), turn.sin());
            let n = self.normal;
            joint3([c * n[0] - s * n[1], s * n[0] + c * n[1]], l3);
        }
        if self.pad && pad[0].abs() > 1e-9 {
            let s = (self.foot_a - self.joint2[0]) / pad[0];
            let (c, sn) = self.cos_sin(pad);
            if (0.0..=l2).contains(&s) && limits[0].contains(c, sn) {
                out.push(self.foot_b - s * pad[1] - self.joint2[1]);
            }
        }
    }

    /// Whether this digit can touch at height `o_z`: digit 3's pad or the
    /// fingertip cap, within the joint limits (digit 2's pad touches only
    /// at the heights [`PlanarDigit::heights`] gives).
    fn may_touch(&self, o_z: f64, l2: f64, l3: f64, limits: &Limits) -> bool {
        let foot = [self.foot_a, self.foot_b - o_z];
        let w = [foot[0] - self.joint2[0], foot[1] - self.joint2[1]];
        let ww = w[0] * w[0] + w[1] * w[1];
        if ww > (l2 + l3) * (l2 + l3) {
            return false;
        }
        // The pad: joint 3 at foot - s e with |w - s e| = L2, that is
        // s^2 - 2 s (w.e) + |w|^2 - L2^2 = 0, and 0 <= s <= L3.
        let e = self.pad_direction();
        let we = w[0] * e[0] + w[1] * e[1];
        let disc = we * we - ww + l2 * l2;
        if self.pad && disc >= 0.0 {
            let root = disc.sqrt();
            for s in [we - root, we + root] {
                let j3 = [foot[0] - s * e[0], foot[1] - s * e[1]];
                if (0.0..=l3).contains(&s) && self.within(j3, e, l2, limits) {
                    return true;
                }
            }
        }
        // The cap: its centre at the foot, joint 3 where the circles of
        // radius L2 about joint 2 and L3 about the foot meet, and the
        // normal on the cap's half (n.e >= 0).
        let d = ww.sqrt();
        if d < (l2 - l3).abs() || d < 1e-12 {
            return false;
        }
        let along = (l2 * l2 - l3 * l3 + ww) / (2.0 * d);
        let h = (l2 * l2 - along * along).max(0.0).sqrt();
        let (ua, ub) = (w[0] / d, w[1] / d);
        [h, -h].into_iter().any(|h| {
            let j3 = [
                self.joint2[0] + along * ua - h * ub,
                self.joint2[1] + along * ub + h * ua,
            ];
            let e = [(foot[0] - j3[0]) / l3, (foot[1] - j3[1]) / l3];
            e[0] * self.normal[0] + e[1] * self.normal[1] >= 0.0 && self.within(j3, e, l2, limits)
        })
    }
}

/// A joint's range as a test on its angle's cosine and sine: `t` lies in
/// `[lo, hi]` (widened by [`LIMIT_SLACK`]) exactly when `cos(t - mid) >=
/// cos(half)`, `mid` and `half` the range's middle and half width (at most
/// pi): no arc tangent per test.
#[derive(Debug, Clone, Copy)]
struct AngleRange {
    cos_mid: f64,
    sin_mid: f64,
    cos_half: f64,
}

impl AngleRange {
    fn new(r: [f64; 2]) -> AngleRange {
        let mid = 0.5 * (r[0] + r[1]);
        let half = (0.5 * (r[1] - r[0]) + LIMIT_SLACK).min(std::f64::consts::PI);
        AngleRange {
            cos_mid: mid.cos(),
            sin_mid: mid.sin(),
            cos_half: half.cos(),
        }
    }

    fn contains(&self, cos: f64, sin: f64) -> bool {
        cos * self.cos_mid + sin * self.sin_mid >= self.cos_half
    }
}

/// The ranges of joints 2 and 3.
type Limits = [AngleRange; 2];

/// The digits' planar data at one turn of the family that do not depend
/// on the palm's place: built once, then asked for many places.
pub struct DigitTest {
    /// The thumb's normal in the palm frame.
    thumb_normal: Vector3<f64>,
    /// The thumb's foot along the palm's `x` and `y.f`, `z.f`.
    thumb_foot: [f64; 3],
    /// The fingers in their plane, `foot_a` holding `y.f` (the place along
    /// `y` still to subtract).
    fingers: [PlanarDigit; 2],
    /// `sin` of the largest turn of a pad's side about its core.
    max_out: f64,
    joint2: [f64; 2],
    thumb_range: AngleRange,
    /// psi's range as given (for the solved psi, not a direction).
    psi_range: [f64; 2],
    lengths: [f64; 2],
    limits: Limits,
}

impl DigitTest {
    /// The test at palm axes `axes` for contacts touched by finger 1,
    /// finger 2 and the thumb; `feet` the contacts' feet `p - r n`,
    /// `normals` their inward normals (object frame).
    pub fn new(
        pamh: &Pamh,
        axes: &PalmAxes,
        feet: &[Vector3<f64>; 3],
        normals: &[Vector3<f64>; 3],
    ) -> DigitTest {
        let prm = &pamh.params;
        let [l1, l2, l3] = prm.digit_lengths;
        let PalmAxes { x, y, z, o_x } = axes;
        // A pad's side turns about its core by up to its half width over
        // the digit's radius (ik_pad: phi = v half_width / r).
        let half_width = pamh
            .model
            .pads
            .iter()
            .find(|p| p.digit == 3)
            .map_or(0.0, |p| p.half_size[1]);
        let max_out = (half_width / prm.half_thickness)
            .min(std::f64::consts::FRAC_PI_2)
            .sin()
            + 1e-9;
        // Fingers 1 and 2 flex toward -y and +y in the plane x = b_x.
        let finger = |k: usize| {
            let b = prm.finger_bases[k];
            PlanarDigit {
                foot_a: y.dot(&feet[k]),
                foot_b: z.dot(&feet[k]),
                normal: unit([y.dot(&normals[k]), z.dot(&normals[k])]),
                joint2: [b[1], b[2] + l1],
                sigma: if k == 0 { 1.0 } else { -1.0 },
                pad: x.dot(&normals[k]).abs() <= max_out,
            }
        };
        DigitTest {
            thumb_normal: Vector3::new(x.dot(&normals[2]), y.dot(&normals[2]), z.dot(&normals[2])),
            thumb_foot: [x.dot(&feet[2]) - o_x, y.dot(&feet[2]), z.dot(&feet[2])],
            fingers: [finger(0), finger(1)],
            max_out,
            joint2: [prm.thumb_track_radius, l1],
            thumb_range: AngleRange::new(prm.thumb_range),
            psi_range: prm.thumb_range,
            lengths: [l2, l3],
            limits: [
                AngleRange::new(prm.theta2_range),
                AngleRange::new(prm.theta3_range),
            ],
        }
    }

    /// The three digits in their planes (the thumb first, then fingers 1
    /// and 2) for the palm's place `o_y` along `y`, or `None` when no psi
    /// within its range puts the thumb's plane through its foot.
    fn digits(&self, o_y: f64) -> Option<[PlanarDigit; 3]> {
        let [fx, yf, zf] = self.thumb_foot;
        let fy = yf - o_y;
        let rho = (fx * fx + fy * fy).sqrt();
        if rho < 1e-9 {
            return None;
        }
        // The side of the track within psi's range (the plane holds two).
        let (c, sn) = (fx / rho, fy / rho);
        let flip = if self.thumb_range.contains(c, sn) {
            1.0
        } else if self.thumb_range.contains(-c, -sn) {
            -1.0
        } else {
            return None;
        };
        let u = [flip * fx / rho, flip * fy / rho];
        let n = &self.thumb_normal;
        let thumb = PlanarDigit {
            foot_a: fx * u[0] + fy * u[1],
            foot_b: zf,
            normal: unit([n.x * u[0] + n.y * u[1], n.z]),
            joint2: self.joint2,
            sigma: 1.0,
            pad: (n.y * u[0] - n.x * u[1]).abs() <= self.max_out,
        };
        let at = |d: &PlanarDigit| PlanarDigit {
            foot_a: d.foot_a - o_y,
            ..*d
        };
        Some([thumb, at(&self.fingers[0]), at(&self.fingers[1])])
    }

    /// Whether at the palm's place `[o_y, o_z]` every digit can touch its
    /// contact in its plane, within its joint limits (the thumb, the
    /// likeliest to fail, first): the test for a place found another way
    /// (the pair's circles of [`super::palm_pamh::palm_poses`]).
    pub fn passes(&self, place: [f64; 2]) -> bool {
        let [l2, l3] = self.lengths;
        match self.digits(place[0]) {
            None => false,
            Some(d) => d
                .iter()
                .all(|d| d.may_touch(place[1], l2, l3, &self.limits)),
        }
    }
}

/// The palm's places `[o_y, o_z]` at which the thumb (contact 2) can
/// touch with a pad, solved, and fingers 1 and 2 (contacts 0 and 1) too,
/// by the cheap tests of `test` ([`DigitTest::new`]).
pub fn thumb_pad_places(test: &DigitTest) -> Vec<[f64; 2]> {
    let [l2, l3] = test.lengths;
    let limits = &test.limits;
    let n = &test.thumb_normal;
    // The thumb's foot along the palm's x (fixed by the fingers' plane).
    let [fx, yf, _] = test.thumb_foot;
    let m = n.x.hypot(n.y);
    if fx.abs() < 1e-9 || m < 1e-9 {
        return Vec::new();
    }
    let alpha = n.y.atan2(n.x);
    let pi = std::f64::consts::PI;
    let mut places = Vec::new();
    let mut heights = Vec::new();
    for tilt in THUMB_TILTS {
        let st = tilt.sin() / m;
        if st.abs() > 1.0 {
            continue;
        }
        // psi with n . t(psi) = sin(tilt), t = (-sin psi, cos psi, 0):
        // m sin(alpha - psi) = sin(tilt).
        let asin = st.asin();
        for psi in [alpha - asin, alpha - pi + asin] {
            let psi = wrap(psi);
            let r = test.psi_range;
            if !(r[0]..=r[1]).contains(&psi) || psi.cos().abs() < 1e-6 {
                continue;
            }
            // The foot in the thumb's plane: f_y = f_x tan(psi).
            let o_y = yf - fx * psi.tan();
            let Some(digits) = test.digits(o_y) else {
                continue;
            };
            for (i, d) in digits.iter().enumerate() {
                heights.clear();
                d.heights(l2, l3, limits, &mut heights);
                for &h in &heights {
                    let others = digits
                        .iter()
                        .enumerate()
                        .all(|(j, o)| j == i || o.may_touch(h, l2, l3, limits));
                    if others {
                        places.push([o_y, h]);
                    }
                }
            }
        }
    }
    places
}

/// An angle in `(-pi, pi]`.
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI {
        w - t
    } else {
        w
    }
}

/// `v` made unit, or `(0, 1)` (along the palm's normal) when it vanishes.
fn unit(v: [f64; 2]) -> [f64; 2] {
    let len = (v[0] * v[0] + v[1] * v[1]).sqrt();
    if len < 1e-9 {
        [0.0, 1.0]
    } else {
        [v[0] / len, v[1] / len]
    }
}
