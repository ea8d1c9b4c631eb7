//! Closing the hand onto the object, for any hand but the PAMH: the palm
//! is placed over a contact tuple with the hand open, and every finger
//! closes until it touches, as GraspIt!'s planners make their grasps
//! (Miller and Allen, "GraspIt!", IEEE Robot. Autom. Mag. 11(4), 2004:
//! approach, then close the fingers until contact). The contacts are then
//! where the fingers stopped, not where the tuple put them; the tuple
//! chooses where the hand goes and the closing says what it touches.
//!
//! - **Placement.** The palm's normal (its `z` axis, the approach of the
//!   plan's conventions) points along the tuple's contact plane into the
//!   object, from the side away from the table. About that axis the palm
//!   is turned, and the spread joints set, so that the fingertips of the
//!   quarter-closed hand seen along the axis best match the contacts in
//!   the finger order of the assignment (Kabsch's fit in the plane, over a
//!   grid of spreads). The palm then comes in along its normal until the
//!   open hand is `STANDOFFS` from the object (conservative advancement:
//!   a translation moves every point by its length, so each step is the
//!   hand's distance from the object less the standoff).
//! - **Closing.** Spread joints (axis within 25 degrees of the palm
//!   normal, the rule of [`super::approach`]) stay as placed; every
//!   flexing joint runs from its lower limit (open) toward its upper limit.
//!   Each finger closes on its own by conservative advancement (Mirtich,
//!   1996): a step moves no point of the finger farther than its distance
//!   from the object, so nothing thicker than `MIN_STEP` is passed
//!   through; the touch is then found to a micrometre by bisection. The
//!   contact is the closest pair of points between the touching link and
//!   the mesh, with the direction between them as its inward normal.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::candidates::{patch_score, Candidate, Source};
use super::touch::{Configuration, Touch};
use crate::hand::collision::{prepare_links, LinkShape};
use crate::hand::link_object::object_separation;
use crate::hand::model::{HandModel, Shape};
use crate::hand::Result;
use crate::object::queries::MeshQuery;
use crate::object::Analysis;

/// A joint whose axis lies this close to the palm normal is a spread joint
/// (as in [`super::approach`]).
const SPREAD_AXIS_COS: f64 = 0.9;
/// Spreads tried, as fractions of every spread joint's range.
const SPREADS: [f64; 7] = [0.0, 1.0 / 6.0, 1.0 / 3.0, 0.5, 2.0 / 3.0, 5.0 / 6.0, 1.0];
/// How far the flexing joints are closed in the open hand, as fractions of
/// their ranges, tried in turn (0: every flexing joint at its lower limit).
const OPENINGS: [f64; 3] = [0.0, 0.25, 0.5];
/// How far the open hand stops from the object (m), tried in turn.
const STANDOFFS: [f64; 2] = [0.003, 0.015];
/// Smallest step of the guarded close (m of finger travel).
const MIN_STEP: f64 = 0.0005;
/// The closing's touch is found to this (m).
const TOUCH_TOLERANCE: f64 = 1e-6;
/// Below this bound on a shape's distance (m) its exact distance is found.
const EXACT_WITHIN: f64 = 0.004;

/// A hand prepared for closing.
pub struct ClosingHand<'a> {
    hand: &'a HandModel,
    shapes: Vec<Vec<LinkShape>>,
    /// Each shape's bounding capsule (the shape itself when it is round):
    /// its distance from the mesh, a lower bound on the shape's, is found
    /// in closed form from the core ([`crate::hand::segment_mesh`]).
    bounds: Vec<Vec<LinkShape>>,
    /// Per finger, the link whose origin is the finger's base: the child
    /// of its flexing joint nearest the palm.
    bases: Vec<usize>,
    /// Per free joint: a spread joint (`None`) or the finger it flexes.
    flexes: Vec<Option<usize>>,
    /// Per finger, its links (digits and tip link).
    links: Vec<Vec<usize>>,
    /// Patch of every face of the analysed mesh (`usize::MAX`: none).
    face_patch: Vec<usize>,
    /// The object's largest radius, a bound on its size (m).
    bound: f64,
    /// The object frame in the table frame (the table is z = 0).
    on_table: Isometry3<f64>,
}

/// Where the palm goes and how the hand is open before it closes.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The palm in the object frame.
    pub palm: Isometry3<f64>,
    /// The open hand (joint vector).
    pub open: Vec<f64>,
    /// RMS miss of the fingertips' fit to the contacts in the plane (m).
    pub fit_error: f64,
}

/// A placement's fit: misfit, open hand, palm turn and the point of the
/// contact plane the palm comes in toward.
type Fit = (f64, Vec<f64>, Rotation3<f64>, Vector3<f64>);

/// What a closing made: the configuration and the contact of every finger,
/// in the assignment's order.
#[derive(Debug, Clone)]
pub struct Closed {
    /// Palm, joints and touches.
    pub config: Configuration,
    /// The contacts made, one per assigned finger.
    pub contacts: [Candidate; 3],
}

impl<'a> ClosingHand<'a> {
    /// Prepares `hand` for closing onto the object of `analysis`.
    pub fn new(
        hand: &'a HandModel,
        analysis: &Analysis,
        on_table: &Isometry3<f64>,
    ) -> Result<Self> {
        let shapes = prepare_links(hand)?;
        let bounds = hand
            .links
            .iter()
            .zip(&shapes)
            .map(|(l, ps)| {
                l.shapes
                    .iter()
                    .zip(ps)
                    .map(|(s, p)| bounding_capsule(s, p))
                    .collect()
            })
            .collect();
        let q = hand.mid_joints();
        let poses = hand.link_poses(&q)?;
        let owner = hand.free_joint_fingers();
        let flexes: Vec<Option<usize>> = hand
            .free
            .iter()
            .zip(&owner)
            .map(|(&j, o)| {
                let axis = poses[hand.joints[j].child].rotation * hand.joints[j].axis.into_inner();
                if axis.z.abs() >= SPREAD_AXIS_COS {
                    None
                } else {
                    *o
                }
            })
            .collect();
        let links = (0..hand.fingers.len())
            .map(|f| hand.finger_links(f))
            .collect();
        let bases = (0..hand.fingers.len())
            .map(|f| {
                let mut base = hand.fingers[f].tip_link;
                let mut link = base;
                while let Some(j) = hand.parent_joint[link] {
                    let k = hand.free.iter().position(|&x| x == j);
                    let master = hand.joints[j].mimic.as_ref().map(|m| m.master);
                    let kk =
                        k.or_else(|| master.and_then(|m| hand.free.iter().position(|&x| x == m)));
                    if kk.is_some_and(|k| flexes[k].is_some()) {
                        base = link;
                    }
                    link = hand.joints[j].parent;
                }
                base
            })
            .collect();
        let mut face_patch = vec![usize::MAX; analysis.mesh.faces.len()];
        for p in &analysis.patches {
            for &f in &p.faces {
                if let Some(slot) = face_patch.get_mut(f) {
                    *slot = p.id;
                }
            }
        }
        Ok(ClosingHand {
            hand,
            shapes,
            bounds,
            bases,
            flexes,
            links,
            face_patch,
            bound: analysis.max_radius.max(0.01),
            on_table: *on_table,
        })
    }

    /// The joints with spread joints at `spread` of their ranges and
    /// flexing joints at `closure` of theirs.
    fn joints(&self, spread: f64, closure: f64) -> Vec<f64> {
        self.hand
            .limits()
            .iter()
            .zip(&self.flexes)
            .map(|((lo, hi), f)| match f {
                None => lo + spread * (hi - lo),
                Some(_) => lo + closure * (hi - lo),
            })
            .collect()
    }

    /// The placements of the palm for contacts `pts` (inward normals `nrm`)
    /// touched by `fingers`, an opening at a time, best fit first; `com` is
    /// the centre of mass.
    pub fn placements(
        &self,
        pts: &[Vector3<f64>; 3],
        nrm: &[Vector3<f64>; 3],
        fingers: &[usize; 3],
        com: &Vector3<f64>,
        object: &MeshQuery,
    ) -> Result<Vec<Placement>> {
        let up = self.on_table.inverse().rotation * Vector3::z();
        let c = (pts[0] + pts[1] + pts[2]) / 3.0;
        let m = (pts[1] - pts[0]).cross(&(pts[2] - pts[0]));
        if m.norm() < 1e-9 {
            return Ok(Vec::new());
        }
        let mut m = m.normalize();
        // From the side away from the table; a vertical contact plane from
        // the side away from the centre of mass.
        let lean = m.dot(&up);
        if lean < 0.0 || (lean.abs() < 0.1 && m.dot(&(c - com)) < 0.0) {
            m = -m;
        }
        // The plane's basis (w1, w2) with w1 x w2 = -m: the palm frame's
        // (x, y, z) goes to (w1, w2, -m).
        let (w1, _) = super::candidates::perpendiculars(&m);
        let w2 = (-m).cross(&w1);
        let plane = |v: &Vector3<f64>| [v.dot(&w1), v.dot(&w2)];
        let targets: Vec<([f64; 2], [f64; 2])> = pts
            .iter()
            .zip(nrm)
            .map(|(p, n)| (plane(&(p - c)), plane(n)))
            .collect();
        let spread_count = self.flexes.iter().filter(|f| f.is_none()).count();
        let spreads: &[f64] = if spread_count == 0 { &[0.0] } else { &SPREADS };
        let mut out = Vec::new();
        for opening in OPENINGS {
            // The best fit so far: misfit, open hand, palm turn, line centre.
            let mut best: Option<Fit> = None;
            for &s in spreads {
                let open = self.joints(s, opening);
                let lines = self.closing_lines(&open, fingers)?;
                let Some((th, t, err)) = fit_lines(&lines, &targets) else {
                    continue;
                };
                if best.as_ref().is_some_and(|b| b.0 <= err) {
                    continue;
                }
                let (sn, cs) = th.sin_cos();
                // Palm x and y in the object frame.
                let x = w1 * cs + w2 * sn;
                let y = -w1 * sn + w2 * cs;
                let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, -m]));
                best = Some((err, open, rot, c + w1 * t[0] + w2 * t[1]));
            }
            let Some((err, open, rot, centre)) = best else {
                continue;
            };
            for standoff in STANDOFFS {
                if let Some(palm) = self.come_in(&open, &rot, &centre, &m, standoff, object)? {
                    out.push(Placement {
                        palm,
                        open: open.clone(),
                        fit_error: err,
                    });
                }
            }
        }
        Ok(out)
    }

    /// Per finger of `fingers`, at joints `q`, the line it closes along in
    /// the palm's plane: its base and the unit direction its fingertip
    /// moves in when its flexing joints close.
    fn closing_lines(&self, q: &[f64], fingers: &[usize; 3]) -> Result<Vec<([f64; 2], [f64; 2])>> {
        let poses = self.hand.link_poses(q)?;
        let mut out = Vec::with_capacity(3);
        for &f in fingers {
            let fi = &self.hand.fingers[f];
            let tip = |p: &[Isometry3<f64>]| p[fi.tip_link] * Point3::from(fi.tip_point);
            let moved = self.finger_at(q, q, f, 0.02);
            let ahead = self.hand.link_poses(&moved)?;
            let v = tip(&ahead) - tip(&poses);
            let len = v.x.hypot(v.y);
            let base = poses[self.bases[f]].translation.vector;
            out.push((
                [base.x, base.y],
                if len > 1e-12 {
                    [v.x / len, v.y / len]
                } else {
                    [0.0, 0.0]
                },
            ));
        }
        Ok(out)
    }

    /// The smallest signed distances of the links `links` at joints `q`,
    /// palm `palm`, from the object and from the table (the latter a lower
    /// bound, from the bounding capsules).
    fn distance(
        &self,
        q: &[f64],
        palm: &Isometry3<f64>,
        links: impl Iterator<Item = usize>,
        object: &MeshQuery,
    ) -> Result<(f64, f64)> {
        let poses = self.hand.link_poses(q)?;
        let (mut d, mut table) = (f64::INFINITY, f64::INFINITY);
        let to_table = self.on_table * palm;
        for l in links {
            let w = palm * poses[l];
            for (s, b) in self.shapes[l].iter().zip(&self.bounds[l]) {
                let lower = object_separation(&w, b, object)?.signed_distance;
                d = d.min(if lower > EXACT_WITHIN || b.core == s.core {
                    lower
                } else {
                    object_separation(&w, s, object)?.signed_distance
                });
                if let Some((p, q, r)) = b.core {
                    let t = to_table * poses[l];
                    let low = (t * Point3::from(p)).z.min((t * Point3::from(q)).z);
                    table = table.min(low - r);
                }
            }
        }
        Ok((d, table))
    }

    /// The palm, turned `rot`, on the line through `centre` along `m`,
    /// brought in from afar until the open hand is `standoff` from the
    /// object; `None` if it is in the object even from afar.
    fn come_in(
        &self,
        open: &[f64],
        rot: &Rotation3<f64>,
        centre: &Vector3<f64>,
        m: &Vector3<f64>,
        standoff: f64,
        object: &MeshQuery,
    ) -> Result<Option<Isometry3<f64>>> {
        let reach = self.reach();
        let bound = self.bound;
        let mut h = 2.0 * bound + reach;
        let q = UnitQuaternion::from_rotation_matrix(rot);
        let at = |h: f64| Isometry3::from_parts(Translation3::from(centre + m * h), q);
        let all = || 0..self.hand.links.len();
        let gap = |h: f64| -> Result<f64> {
            let (d, table) = self.distance(open, &at(h), all(), object)?;
            Ok(d.min(table))
        };
        let mut d = gap(h)?;
        if d <= standoff {
            return Ok(None);
        }
        for _ in 0..200 {
            if d - standoff < 1e-4 {
                break;
            }
            h -= d - standoff;
            if h < -2.0 * bound - reach {
                // Passed by the object without touching it.
                return Ok(None);
            }
            d = gap(h)?;
        }
        Ok((d >= standoff - 1e-9 && d - standoff < 1e-3).then(|| at(h)))
    }

    /// The farthest any point of the hand can be from the palm's origin (m).
    fn reach(&self) -> f64 {
        let mut r: f64 = 0.0;
        for f in &self.hand.fingers {
            let mut lever = f.tip_point.norm();
            let mut link = f.tip_link;
            while let Some(j) = self.hand.parent_joint[link] {
                lever += self.hand.joints[j].origin.translation.vector.norm();
                link = self.hand.joints[j].parent;
            }
            r = r.max(lever);
        }
        r + self.extent()
    }

    /// How far any shape reaches from its link's origin (m).
    fn extent(&self) -> f64 {
        self.hand
            .links
            .iter()
            .flat_map(|l| l.shapes.iter())
            .filter_map(|s| s.core())
            .map(|(a, b, r)| a.norm().max(b.norm()) + r)
            .fold(0.0, f64::max)
    }

    /// Finger `f`'s joints at `s` of its closing (0 open, 1 shut), the rest
    /// as in `q`.
    fn finger_at(&self, q: &[f64], open: &[f64], f: usize, s: f64) -> Vec<f64> {
        let limits = self.hand.limits();
        let mut out = q.to_vec();
        for (k, fl) in self.flexes.iter().enumerate() {
            if *fl == Some(f) {
                out[k] = open[k] + s * (limits[k].1 - open[k]);
            }
        }
        out
    }

    /// A bound on how fast a point of finger `f` moves per unit of its
    /// closing (m): its travel in radians times the longest lever.
    fn speed(&self, open: &[f64], f: usize) -> f64 {
        let limits = self.hand.limits();
        let turn: f64 = (0..open.len())
            .filter(|&k| self.flexes[k] == Some(f))
            .map(|k| (limits[k].1 - open[k]).abs())
            .sum();
        (self.reach()) * turn
    }

    /// Closes every finger of `fingers` from placement `p` until it
    /// touches; `None` when one of them closes without touching.
    pub fn close(
        &self,
        p: &Placement,
        fingers: &[usize; 3],
        object: &MeshQuery,
        analysis: &Analysis,
        pad_radius: f64,
    ) -> Result<std::result::Result<Closed, &'static str>> {
        let mut q = p.open.clone();
        let mut touched: Vec<usize> = Vec::with_capacity(3);
        for &f in fingers {
            let speed = self.speed(&p.open, f).max(1e-12);
            let dist = |s: f64| -> Result<f64> {
                let qs = self.finger_at(&q, &p.open, f, s);
                let (d, table) =
                    self.distance(&qs, &p.palm, self.links[f].iter().copied(), object)?;
                Ok(d.min(table))
            };
            let mut s = 0.0;
            let mut free = 0.0;
            let mut hit = None;
            loop {
                let d = dist(s)?;
                if d <= 0.0 {
                    hit = Some(s);
                    break;
                }
                free = s;
                if s >= 1.0 {
                    break;
                }
                s = (s + d.max(MIN_STEP) / speed).min(1.0);
            }
            let Some(mut inside) = hit else {
                return Ok(Err("a finger closes without touching the object"));
            };
            for _ in 0..60 {
                if (inside - free) * speed < TOUCH_TOLERANCE {
                    break;
                }
                let mid = 0.5 * (free + inside);
                if dist(mid)? <= 0.0 {
                    inside = mid;
                } else {
                    free = mid;
                }
            }
            q = self.finger_at(&q, &p.open, f, free);
            let (d, _) = self.distance(&q, &p.palm, self.links[f].iter().copied(), object)?;
            if d > 10.0 * TOUCH_TOLERANCE {
                return Ok(Err("a finger closes onto the table"));
            }
            touched.push(f);
        }
        let poses = self.hand.link_poses(&q)?;
        let mut made: Vec<Candidate> = Vec::with_capacity(3);
        let mut ts: Vec<Touch> = Vec::with_capacity(3);
        let mut position_error: f64 = 0.0;
        for &f in &touched {
            // The finger's link nearest the object, and its witnesses.
            let mut best: Option<(f64, usize, Vector3<f64>, Vector3<f64>)> = None;
            for &l in &self.links[f] {
                let w = p.palm * poses[l];
                for s in &self.shapes[l] {
                    let sep = object_separation(&w, s, object)?;
                    if best.is_none_or(|b| sep.signed_distance < b.0) {
                        best = Some((sep.signed_distance, l, sep.point_a, sep.point_b));
                    }
                }
            }
            let Some((d, link, on_link, on_object)) = best else {
                return Ok(Err("a finger has no geometry to touch with"));
            };
            position_error = position_error.max(d.abs());
            let near = object.closest_point(&on_object);
            let gap = on_object - on_link;
            let normal = if gap.norm() > 1e-9 {
                gap.normalize()
            } else {
                // Touching to within a nanometre: the face's inward normal.
                let Some(v) = analysis.mesh.faces.get(near.face) else {
                    return Ok(Err("a finger touches a face the mesh does not have"));
                };
                let x = |i: usize| analysis.mesh.vertices[v[i] as usize];
                let out = (x(1) - x(0)).cross(&(x(2) - x(0)));
                if out.norm() < 1e-18 {
                    return Ok(Err("a finger touches a degenerate face"));
                }
                -out.normalize()
            };
            let (patch, surface, curvature) =
                match self.face_patch.get(near.face).filter(|&&k| k != usize::MAX) {
                    Some(&k) => {
                        let patch = &analysis.patches[k];
                        (Some(k), patch_score(patch, pad_radius), patch.curvature)
                    }
                    None => (None, 0.3, 0.0),
                };
            made.push(Candidate {
                point: on_object,
                normal,
                face: near.face,
                patch,
                source: Source::Closing,
                surface,
                curvature,
            });
            let local = ((p.palm * poses[link]).inverse() * Point3::from(on_link)).coords;
            ts.push(self.touch(f, link, &local));
        }
        let config = Configuration {
            palm: p.palm,
            joints: q,
            touches: ts,
            position_error,
            normal_error: 0.0,
        };
        Ok(Ok(Closed {
            config,
            contacts: [made[0], made[1], made[2]],
        }))
    }

    /// The touch of finger `f` with `link` at `local` (link frame): the pad
    /// whose face holds the point, or the link's bare surface.
    fn touch(&self, f: usize, link: usize, local: &Vector3<f64>) -> Touch {
        let finger = &self.hand.fingers[f];
        let digit = finger
            .digits
            .iter()
            .position(|&l| l == link)
            .map_or(finger.digits.len(), |k| k + 1);
        let pad = self.hand.pads.iter().find(|pad| {
            if pad.link != link {
                return false;
            }
            let d = local - pad.center;
            let along = pad.along.into_inner();
            let across = pad.normal.into_inner().cross(&along);
            d.dot(&along).abs() <= pad.half_size[0] + 1e-9
                && d.dot(&across).abs() <= pad.half_size[1] + 1e-9
                && d.dot(&pad.normal) > -0.5 * pad.half_size[1].max(0.002)
        });
        Touch {
            finger: f,
            link,
            local: *local,
            spot: pad.map_or_else(|| "surface".to_string(), |p| p.name.clone()),
            digit,
        }
    }
}

/// The capsule about a link shape `s` (prepared as `p`) that contains it
/// ([`Shape::core`]: a cylinder's axis with its radius, a box's or hull's
/// longest axis); a mesh not loaded as it is.
fn bounding_capsule(s: &Shape, p: &LinkShape) -> LinkShape {
    LinkShape {
        core: s.core().or(p.core),
        ..p.clone()
    }
}

/// The turn `theta` and shift `t` of the palm's plane that best put each
/// contact of `targets` (place and in-plane inward normal, centred) on its
/// finger's closing line of `lines` (base and direction): the turn lines
/// the closing directions up with the normals (Wahba's problem in the
/// plane), the shift then puts the contacts on the lines in the least
/// squares. The misfit is the mean `1 - cos` of the directions plus the
/// RMS distance of the contacts from their lines over 2 cm; `None` when no
/// finger closes in the plane.
fn fit_lines(
    lines: &[([f64; 2], [f64; 2])],
    targets: &[([f64; 2], [f64; 2])],
) -> Option<(f64, [f64; 2], f64)> {
    let (mut sc, mut ss) = (0.0, 0.0);
    for ((_, d), (_, n)) in lines.iter().zip(targets) {
        sc += d[0] * n[0] + d[1] * n[1];
        ss += d[0] * n[1] - d[1] * n[0];
    }
    if sc.hypot(ss) < 1e-9 {
        return None;
    }
    let th = ss.atan2(sc);
    let (sn, cs) = th.sin_cos();
    let turn = |v: &[f64; 2]| [cs * v[0] - sn * v[1], sn * v[0] + cs * v[1]];
    // Normal equations of sum ((c - (R b + t)) . p)^2 over t, p square to R d.
    let (mut a, mut r) = ([[0.0; 2]; 2], [0.0; 2]);
    let mut rows = Vec::with_capacity(lines.len());
    for ((b, d), (c, _)) in lines.iter().zip(targets) {
        let (rb, rd) = (turn(b), turn(d));
        let p = [-rd[1], rd[0]];
        let rhs = (c[0] - rb[0]) * p[0] + (c[1] - rb[1]) * p[1];
        for i in 0..2 {
            for j in 0..2 {
                a[i][j] += p[i] * p[j];
            }
            r[i] += p[i] * rhs;
        }
        rows.push((p, rhs));
    }
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if det.abs() < 1e-12 {
        return None;
    }
    let t = [
        (r[0] * a[1][1] - r[1] * a[0][1]) / det,
        (a[0][0] * r[1] - a[1][0] * r[0]) / det,
    ];
    let n = rows.len() as f64;
    let miss = (rows
        .iter()
        .map(|(p, rhs)| (p[0] * t[0] + p[1] * t[1] - rhs).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let turned: f64 = lines
        .iter()
        .zip(targets)
        .map(|((_, d), (_, nn))| {
            let rd = turn(d);
            let len = nn[0].hypot(nn[1]);
            if len < 1e-9 {
                1.0
            } else {
                1.0 - (rd[0] * nn[0] + rd[1] * nn[1]) / len
            }
        })
        .sum::<f64>()
        / n;
    Some((th, t, turned + miss / 0.02))
}
