//! Force closure of three hard-finger contacts, decided in the plane of the
//! contacts — the case of a three-fingered hand such as the PAMH.
//!
//! Three point contacts at non-collinear points `p_0, p_1, p_2` can exert any
//! wrench, so their primitive wrenches span `R^6`, and the grasp is
//! force-closed exactly when some *internal* force (one with zero net
//! wrench) has every contact force strictly inside its friction cone. The
//! internal forces of three contacts are the squeezes along the sides of
//! their triangle (Yoshikawa and Nagai, IEEE TRA 7(1), 1991):
//!
//! `f_i = sum_{j != i} t_ij (p_j - p_i)`, `t_ij = t_ji`,
//!
//! three numbers `t = (t_01, t_02, t_12)` (net force and net moment vanish by
//! the antisymmetry of `p_j - p_i` and of `p_i x p_j`). So every contact force
//! lies in the contact plane, and contact `i` asks that plane to meet the
//! interior of its cone in a *wedge* (Li, Liu and Cai, IEEE TRA 19(1), 2003).
//! With the linearised cone of `m` edges (DESIGN conventions: edge angles
//! `a_k = 2 pi k / m`), `f` is strictly inside iff for every side `k`, at
//! mid-angle `phi_k = (2k + 1) pi / m`,
//!
//! `mu cos(pi / m) (f . n) - cos(phi_k) (f . t1) - sin(phi_k) (f . t2) > 0`.
//!
//! Written in the two numbers of `t` that contact `i` uses, these are `m`
//! half-planes through the origin of `R^2`; their intersection is a wedge
//! bounded by two of them, or empty (the plane misses the cone). The three
//! wedges give six half-spaces of `R^3`, and a strictly feasible `t` exists
//! iff the origin lies outside the hull of their unit normals (Gordan's
//! alternative), decided by the nearest point of that hull (Wolfe's method
//! in three dimensions), which is also the `t` of largest margin.
//!
//! The test answers in about a third of the time of the general 6-D inside
//! test and says *why* a grasp fails. It certifies closure only with a clear
//! margin (see [`CLOSED_MARGIN`]) and says [`ThreeContact::Undecided`] near
//! the boundary or for nearly collinear contacts, where the exact 6-D method
//! decides; so its answers agree with the epsilon's `> 0` (see
//! `quality::EPSILON_ZERO`).

// Index loops read as the formulas of these small dense kernels.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Vector2, Vector3};
use serde::Serialize;

use crate::restraint::cone::{cone_edges, tangent_basis};
use crate::restraint::contact::Contact;

type V2 = Vector2<f64>;
type V3 = Vector3<f64>;

/// Smallest margin certified as closed: the distance of each contact force
/// from its cone's boundary, over the largest contact force.
pub const CLOSED_MARGIN: f64 = 1e-4;
/// Smallest height of the contact triangle over its longest side, and over
/// the torque scale, for which the test certifies closure (below it the
/// wrenches are nearly 5-dimensional and the exact method decides).
pub const MIN_TRIANGLE_HEIGHT: f64 = 1e-3;
/// Sine of an angle below which a 2-D orientation counts as undecided.
const ORIENT_TOL: f64 = 1e-12;
/// Largest number of cone edges the test handles (more: undecided).
const MAX_EDGES: usize = 4096;

/// The answer of [`three_contact_closure`]. In JSON:
/// `{"verdict":"closed","margin":m}`, `{"verdict":"plane_misses_cone","contact":i}`,
/// `{"verdict":"no_internal_force"}` or `{"verdict":"undecided"}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum ThreeContact {
    /// Force-closed: an internal force holds every contact force inside its
    /// cone with this margin (distance to the cone's boundary over the
    /// largest contact force).
    Closed {
        /// The margin, at least [`CLOSED_MARGIN`].
        margin: f64,
    },
    /// Not force-closed: the plane of the three contacts meets this
    /// contact's friction cone only at its apex, so no force in the plane
    /// (and every internal force lies in it) is inside the cone.
    PlaneMissesCone {
        /// Index of the contact.
        contact: usize,
    },
    /// Not force-closed: each contact's wedge is open, but no internal force
    /// lies in all three at once.
    NoInternalForce,
    /// Too near the boundary, a degenerate triangle, a cone without
    /// interior, or not three contacts: use the general test.
    Undecided,
}

fn cross2(a: &V2, b: &V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The wedge `{x : h_k . x > 0 for all k}` of `R^2`.
enum Wedge {
    /// Bounded by the two constraints whose normals are given.
    Between(V2, V2),
    /// Empty.
    Empty,
    /// An orientation too close to call.
    Undecided,
}

/// The normals `h_k` positively span an arc of the circle of less than pi
/// exactly when the wedge is open; its ends bound the wedge. The arc
/// `lo -> hi` (counter-clockwise) grows one normal at a time.
fn wedge(mut h: impl Iterator<Item = V2>) -> Wedge {
    let Some(first) = h.next() else {
        return Wedge::Undecided;
    };
    let (mut lo, mut hi) = (first, first);
    // Squared lengths, kept with the ends for the parallel tests.
    let (mut ll, mut hh) = (first.norm_squared(), first.norm_squared());
    let tol2 = ORIENT_TOL * ORIENT_TOL;
    for g in h {
        let gg = g.norm_squared();
        let a = cross2(&lo, &g); // > 0: g counter-clockwise of lo
        let b = cross2(&g, &hi); // > 0: g clockwise of hi
                                 // A normal along an end of the arc repeats that constraint; one
                                 // opposite an end would close the arc to pi: too close to call.
                                 // (|a| <= tol |lo| |g|, without square roots.)
        if a * a <= tol2 * ll * gg {
            if lo.dot(&g) > 0.0 {
                continue;
            }
            return Wedge::Undecided;
        }
        if b * b <= tol2 * hh * gg {
            if hi.dot(&g) > 0.0 {
                continue;
            }
            return Wedge::Undecided;
        }
        if a > 0.0 && b > 0.0 {
            continue; // inside the arc
        }
        if a < 0.0 && b > 0.0 {
            (lo, ll) = (g, gg); // extends the arc clockwise, still under pi
        } else if a > 0.0 && b < 0.0 {
            (hi, hh) = (g, gg); // extends it counter-clockwise
        } else {
            return Wedge::Empty; // the arc would reach pi
        }
    }
    Wedge::Between(lo, hi)
}

/// The nearest point to the origin of the hull of a few 3-D points.
enum Nearest {
    /// The nearest point (not the origin).
    Point(V3),
    /// The origin is inside: four points hold it with positive weights.
    Origin,
    /// Degenerate or stalled.
    Unknown,
}

/// Wolfe's method (Wolfe 1976) in `R^3`: a corral of up to four points.
///
/// The points are unit vectors, so the search starts from the first. With
/// `first`, it stops at the first iterate that has every point on its
/// positive side (a separating direction, not the nearest point).
fn nearest_point(points: &[V3], first: bool) -> Nearest {
    let (mut corral, mut index, mut weight) = ([V3::zeros(); 4], [usize::MAX; 4], [0.0f64; 4]);
    corral[0] = points[0];
    index[0] = 0;
    weight[0] = 1.0;
    let mut k = 1;
    let mut x = corral[0];
    for _ in 0..64 {
        let xx = x.norm_squared();
        let (mut j, mut low) = (0, f64::INFINITY);
        for (i, p) in points.iter().enumerate() {
            let h = x.dot(p);
            if h < low {
                low = h;
                j = i;
            }
        }
        // x is nearest when no point lies below its plane (unit points: an
        // absolute tolerance), or when the lowest is already in the corral.
        if low >= xx - 1e-13 || index[..k].contains(&j) || (first && low > 0.0) {
            return Nearest::Point(x);
        }
        if k == 4 {
            return Nearest::Unknown;
        }
        corral[k] = points[j];
        index[k] = j;
        weight[k] = 0.0;
        k += 1;
        // Minor cycle: move to the corral's nearest affine point, dropping
        // points whose weights would turn negative.
        loop {
            let mut alpha = [0.0f64; 4];
            if !affine_nearest(&corral[..k], &mut alpha) {
                return Nearest::Unknown;
            }
            if alpha[..k].iter().all(|&a| a > 1e-14) {
                weight[..k].copy_from_slice(&alpha[..k]);
                break;
            }
            let mut theta = 1.0f64;
            for i in 0..k {
                if alpha[i] <= 1e-14 {
                    theta = theta.min(weight[i] / (weight[i] - alpha[i]));
                }
            }
            let before = k;
            let mut i = 0;
            while i < k {
                let w = (1.0 - theta) * weight[i] + theta * alpha[i];
                if w <= 1e-14 {
                    k -= 1;
                    corral[i] = corral[k];
                    index[i] = index[k];
                    weight[i] = weight[k];
                    alpha[i] = alpha[k];
                } else {
                    weight[i] = w;
                    i += 1;
                }
            }
            if k == before || k == 0 {
                return Nearest::Unknown;
            }
            let total: f64 = weight[..k].iter().sum();
            weight[..k].iter_mut().for_each(|w| *w /= total);
        }
        x = V3::zeros();
        for i in 0..k {
            x += corral[i] * weight[i];
        }
        if k == 4 {
            // Four affinely independent points with positive weights: their
            // affine nearest point is the origin itself.
            return if x.norm_squared() <= 1e-24 {
                Nearest::Origin
            } else {
                Nearest::Unknown
            };
        }
    }
    Nearest::Unknown
}

/// Weights (summing to 1) of the point of the affine hull of `c` nearest
/// the origin: `y = c_0 + D b` with `D^T D b = -D^T c_0`, `D = [c_i - c_0]`.
fn affine_nearest(c: &[V3], alpha: &mut [f64; 4]) -> bool {
    let n = c.len() - 1;
    let mut gram = nalgebra::Matrix3::<f64>::identity();
    let mut rhs = V3::zeros();
    let d = [c[1.min(n)] - c[0], c[2.min(n)] - c[0], c[3.min(n)] - c[0]];
    for i in 0..n {
        for j in 0..n {
            gram[(i, j)] = d[i].dot(&d[j]);
        }
        rhs[i] = -d[i].dot(&c[0]);
    }
    let Some(chol) = gram.cholesky() else {
        return false;
    };
    let b = chol.solve(&rhs);
    alpha[0] = 1.0 - b.iter().take(n).sum::<f64>();
    alpha[1..=n].copy_from_slice(&b.as_slice()[..n]);
    alpha.iter().all(|a| a.is_finite())
}

/// `cos` and `sin` of the half step `pi / m` and of the step `2 pi / m`.
#[derive(Clone, Copy)]
struct MidAngles {
    edges: usize,
    half: (f64, f64),
    step: (f64, f64),
}

impl MidAngles {
    fn compute(edges: usize) -> MidAngles {
        let m = edges as f64;
        let (s, c) = (std::f64::consts::PI / m).sin_cos();
        let (s2, c2) = (2.0 * std::f64::consts::PI / m).sin_cos();
        MidAngles {
            edges,
            half: (c, s),
            step: (c2, s2),
        }
    }

    /// The angles for `edges`, from a one-entry cache per thread (grasps
    /// come by the million with the same cone resolution, and two `sin_cos`
    /// cost more than the rest of a refutation).
    fn of(edges: usize) -> MidAngles {
        thread_local! {
            static LAST: std::cell::Cell<Option<MidAngles>> = const { std::cell::Cell::new(None) };
        }
        LAST.with(|last| match last.get() {
            Some(a) if a.edges == edges => a,
            _ => {
                let a = MidAngles::compute(edges);
                last.set(Some(a));
                a
            }
        })
    }
}

/// Contact `i`'s cone sides in its two coordinates of `t`: the side at
/// mid-angle `phi_k` has inward normal `nu_k = mu cos(pi/m) n - cos(phi_k) t1
/// - sin(phi_k) t2`, and `f = x u + y v` meets it in `(nu_k . u, nu_k . v)`.
struct Sides {
    /// `mu cos(pi / m) (u . n, v . n)`.
    normal: V2,
    /// `(u . t1, v . t1)` and `(u . t2, v . t2)`.
    t1: V2,
    t2: V2,
    /// `|nu_k|`, the same for every side.
    side_norm: f64,
}

impl Sides {
    fn of(c: &Contact, p: &[V3; 3], i: usize, angles: &MidAngles) -> Sides {
        let (_, (a, b)) = SLOTS[i];
        let (t1, t2) = tangent_basis(&c.normal);
        let (u, v) = (p[a] - p[i], p[b] - p[i]);
        let mc = c.mu * angles.half.0;
        Sides {
            normal: V2::new(u.dot(&c.normal), v.dot(&c.normal)) * mc,
            t1: V2::new(u.dot(&t1), v.dot(&t1)),
            t2: V2::new(u.dot(&t2), v.dot(&t2)),
            side_norm: (mc * mc + 1.0).sqrt(),
        }
    }

    /// The `m` side normals in `R^2`, the mid-angles turned by rotation.
    fn normals<'a>(&'a self, angles: &'a MidAngles) -> impl Iterator<Item = V2> + 'a {
        let (c2, s2) = angles.step;
        (0..angles.edges).scan(angles.half, move |(c, s), _| {
            let h = self.normal - self.t1 * *c - self.t2 * *s;
            (*c, *s) = (*c * c2 - *s * s2, *s * c2 + *c * s2);
            Some(h)
        })
    }
}

/// The two slots of `t = (t_01, t_02, t_12)` that contact `i` uses, and the
/// other two contacts, in order: `f_i = t[s.0] (p_a - p_i) + t[s.1] (p_b - p_i)`.
const SLOTS: [((usize, usize), (usize, usize)); 3] =
    [((0, 1), (1, 2)), ((0, 2), (0, 2)), ((1, 2), (0, 1))];

/// What the plane of the contacts says before any certificate of closure.
#[allow(clippy::large_enum_variant)] // lives on the stack for one call
enum Stage {
    /// Not force-closed ([`ThreeContact::PlaneMissesCone`] or
    /// [`ThreeContact::NoInternalForce`]), or [`ThreeContact::Undecided`].
    Answer(ThreeContact),
    /// A strictly feasible internal force `t` (of largest margin over the
    /// wedges' unit normals when asked for the best).
    Feasible {
        t: V3,
        sides: [Sides; 3],
        angles: MidAngles,
    },
}

/// The wedges and an internal force: the one of largest margin if `best`,
/// else the first found.
fn internal_force(contacts: &[Contact], edges: usize, best: bool) -> Stage {
    let [c0, c1, c2] = contacts else {
        return Stage::Answer(ThreeContact::Undecided);
    };
    let cs = [c0, c1, c2];
    let finite = |v: &V3| v.iter().all(|x| x.is_finite());
    if !(3..=MAX_EDGES).contains(&edges)
        || cs
            .iter()
            .any(|c| !(c.mu > 0.0 && c.mu.is_finite() && finite(&c.point) && finite(&c.normal)))
    {
        return Stage::Answer(ThreeContact::Undecided);
    }
    let p = [c0.point, c1.point, c2.point];
    let angles = MidAngles::of(edges);
    let sides = [0, 1, 2].map(|i| Sides::of(cs[i], &p, i, &angles));
    let mut bounds = [V3::zeros(); 6];
    for (i, s) in sides.iter().enumerate() {
        let (lo, hi) = match wedge(s.normals(&angles)) {
            Wedge::Between(lo, hi) => (lo, hi),
            Wedge::Empty => return Stage::Answer(ThreeContact::PlaneMissesCone { contact: i }),
            Wedge::Undecided => return Stage::Answer(ThreeContact::Undecided),
        };
        let slots = SLOTS[i].0;
        for (slot, w) in [(2 * i, lo), (2 * i + 1, hi)] {
            let mut g = V3::zeros();
            g[slots.0] = w.x;
            g[slots.1] = w.y;
            bounds[slot] = g / w.norm();
        }
    }
    // Often the mean of the six normals already has every one on its
    // positive side: a strictly feasible t without the nearest point.
    if !best {
        let mean: V3 = bounds.iter().sum();
        if bounds.iter().all(|g| g.dot(&mean) > 0.0) {
            return Stage::Feasible {
                t: mean,
                sides,
                angles,
            };
        }
    }
    match nearest_point(&bounds, !best) {
        Nearest::Point(t) => Stage::Feasible { t, sides, angles },
        Nearest::Origin => Stage::Answer(ThreeContact::NoInternalForce),
        Nearest::Unknown => Stage::Answer(ThreeContact::Undecided),
    }
}

/// Only the refutations of [`three_contact_closure`]: `true` when the plane
/// of the contacts shows the grasp is not force-closed. Cheaper (no
/// certificate is built), for callers that decide closed grasps otherwise.
pub fn three_contact_refutes(contacts: &[Contact], edges: usize) -> bool {
    matches!(
        internal_force(contacts, edges, false),
        Stage::Answer(ThreeContact::PlaneMissesCone { .. } | ThreeContact::NoInternalForce)
    )
}

/// The contact forces `f_i` of the internal force of largest margin, or
/// the answer when there is none: [`ThreeContact::PlaneMissesCone`],
/// [`ThreeContact::NoInternalForce`] or [`ThreeContact::Undecided`].
///
/// The forces are returned only once checked from first principles (see
/// [`confirms_internal_forces`]): net force and net moment zero, and each
/// force strictly inside every side of its pyramid. Near the boundary of
/// closure the nearest-point search can stop at a tiny iterate that is not
/// strictly feasible; such forces are not returned ([`ThreeContact::Undecided`]).
pub fn three_contact_internal_forces(
    contacts: &[Contact],
    edges: usize,
) -> Result<[V3; 3], ThreeContact> {
    match internal_force(contacts, edges, true) {
        Stage::Answer(answer) => Err(answer),
        Stage::Feasible { t, .. } => {
            let forces = contact_forces(contacts, &t);
            if confirms_internal_forces(contacts, &forces, edges) {
                Ok(forces)
            } else {
                Err(ThreeContact::Undecided)
            }
        }
    }
}

/// Relative tolerance of the net wrench, and smallest relative distance
/// inside a pyramid side, that [`confirms_internal_forces`] accepts.
const CONFIRM_TOL: f64 = 1e-10;

/// Whether `forces` are an internal force of `contacts` that squeezes every
/// contact strictly inside its pyramid of `edges` edges, checked without the
/// wedge construction: `|sum f_i|` and `|sum (p_i - c) x f_i|` (about the
/// centroid `c`) at most `CONFIRM_TOL` times the largest force (times the
/// largest `|p_i - c|`), and each force at a distance of more than
/// `CONFIRM_TOL` times the largest force inside every side of its pyramid,
/// the side through edges `e_k, e_k+1` (DESIGN conventions) having inward
/// normal `e_k x e_k+1`.
pub fn confirms_internal_forces(contacts: &[Contact], forces: &[V3; 3], edges: usize) -> bool {
    if contacts.len() != 3 || edges < 3 {
        return false;
    }
    let scale = forces.iter().map(|f| f.norm()).fold(0.0, f64::max);
    if !(scale.is_finite() && scale > 0.0) {
        return false;
    }
    let centroid: V3 = contacts.iter().map(|c| c.point).sum::<V3>() / 3.0;
    let reach = contacts
        .iter()
        .map(|c| (c.point - centroid).norm())
        .fold(0.0, f64::max);
    let net: V3 = forces.iter().sum();
    let moment: V3 = contacts
        .iter()
        .zip(forces)
        .map(|(c, f)| (c.point - centroid).cross(f))
        .sum();
    if !(net.norm() <= CONFIRM_TOL * scale && moment.norm() <= CONFIRM_TOL * scale * reach) {
        return false;
    }
    contacts.iter().zip(forces).all(|(c, f)| {
        let e = cone_edges(&c.normal, c.mu, edges);
        (0..edges).all(|k| {
            let side = e[k].cross(&e[(k + 1) % edges]);
            side.dot(f) > CONFIRM_TOL * scale * side.norm()
        })
    })
}

/// `f_i = t[s.0] (p_a - p_i) + t[s.1] (p_b - p_i)` for each contact.
fn contact_forces(contacts: &[Contact], t: &V3) -> [V3; 3] {
    [0, 1, 2].map(|i| {
        let (slots, (a, b)) = SLOTS[i];
        let p = |k: usize| contacts[k].point;
        (p(a) - p(i)) * t[slots.0] + (p(b) - p(i)) * t[slots.1]
    })
}

/// Decides force closure of three hard-finger contacts with linearised
/// cones of `edges` edges (see the module docs). `torque_scale` is the
/// grasp's `L`, used only to decide when the triangle is too thin to certify.
pub fn three_contact_closure(
    contacts: &[Contact],
    edges: usize,
    torque_scale: f64,
) -> ThreeContact {
    if !torque_scale.is_finite() {
        return ThreeContact::Undecided;
    }
    let (t, sides, angles) = match internal_force(contacts, edges, true) {
        Stage::Answer(answer) => return answer,
        Stage::Feasible { t, sides, angles } => (t, sides, angles),
    };
    match certificate(contacts, &t, &sides, &angles, torque_scale) {
        Some(margin) if margin >= CLOSED_MARGIN => ThreeContact::Closed { margin },
        _ => ThreeContact::Undecided,
    }
}

/// The margin of internal force `t`, or `None` for a triangle too thin to
/// certify: each contact force's distance from its cone's boundary (the
/// smallest side value over the side normal's length), over the largest
/// contact force.
fn certificate(
    contacts: &[Contact],
    t: &V3,
    sides: &[Sides; 3],
    angles: &MidAngles,
    torque_scale: f64,
) -> Option<f64> {
    let p = [contacts[0].point, contacts[1].point, contacts[2].point];
    // The triangle's height over its longest side, and over L.
    let longest = [p[1] - p[0], p[2] - p[0], p[2] - p[1]]
        .iter()
        .map(|e| e.norm())
        .fold(0.0, f64::max);
    let height = (p[1] - p[0]).cross(&(p[2] - p[0])).norm() / longest;
    // (A NaN height, from coincident points, is not well shaped either.)
    let well_shaped = height >= MIN_TRIANGLE_HEIGHT * longest.max(torque_scale);
    if !well_shaped {
        return None;
    }
    let largest = contact_forces(contacts, t)
        .iter()
        .map(|f| f.norm())
        .fold(0.0, f64::max);
    let mut slack = f64::INFINITY;
    for (i, s) in sides.iter().enumerate() {
        let (slots, _) = SLOTS[i];
        let (x, y) = (t[slots.0], t[slots.1]);
        for h in s.normals(angles) {
            slack = slack.min((h.x * x + h.y * y) / s.side_norm);
        }
    }
    let margin = slack / largest;
    margin.is_finite().then_some(margin)
}
