//! A grasp to analyse: contacts, contact model, cone resolution, and the
//! reference point and torque scale of its wrenches.

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::restraint::cone::cone_edges;
use crate::restraint::contact::{Contact, ContactModel};
use crate::restraint::error::GraspError;
use crate::restraint::screw::Screw;

/// Default friction coefficient.
pub const DEFAULT_MU: f64 = 0.5;
/// Default number of friction-cone edges.
pub const DEFAULT_EDGES: usize = 8;

/// The most friction-cone edges a grasp description may ask for. With 64
/// edges the inscribed linear cone already reaches `cos(pi / 64) = 0.9988`
/// of the exact cone's radius (the exact cone is `force_closure_exact`),
/// and the cost of every closure and quality figure grows with the edges.
pub const MAX_EDGES: usize = 64;

/// The most primitive wrenches (contacts times wrenches per contact) a grasp
/// description may make. Every hull figure stops at its own limits and
/// reports proven bounds (`quality::Limits`), and the pairwise screw figures
/// stop at 1 000 contacts, so what is left to bound is the memory and time of
/// the wrenches themselves and of the programs that grow linearly with them:
/// at 200 000 (25 000 hard contacts with 8 edges) the full analysis took
/// 7.5 s and 210 MB on one core.
pub const MAX_PRIMITIVE_WRENCHES: usize = 200_000;

/// The largest coordinate (m) of a contact point or center. A million
/// kilometres: beyond any object in any unit mistake, and small enough that
/// moments, their squares and the hull volumes (sixth powers of the scaled
/// wrenches) stay far inside double precision.
pub const MAX_COORDINATE: f64 = 1e9;

/// The largest friction coefficient. Real ones are below about 2; at 1000
/// the cone's half-angle is within 0.06 degrees of a half-space, and larger
/// values make cone edges whose squares swamp the analysis.
pub const MAX_FRICTION: f64 = 1e3;

/// The widest ratio, either way, between a contact's distance from the
/// center and the torque scale `L` (and between the torsion length and
/// `L`): beyond it the moments of the scaled wrenches are a million times
/// the forces or a millionth of them, and the smaller part is lost in the
/// rounding of the closure and quality solvers.
pub const MAX_SCALE_RATIO: f64 = 1e6;

/// A validated grasp.
///
/// Wrenches for closure and quality are `w = (f; (p - c) x f / L)` with `c`
/// the [`center`](Grasp::center) and `L` the
/// [`torque_scale`](Grasp::torque_scale) (DESIGN conventions).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Grasp {
    /// The contacts (inward unit normals), each with its friction coefficient.
    pub contacts: Vec<Contact>,
    /// The friction coefficient given for contacts without their own.
    pub mu: f64,
    /// How every contact transmits force.
    pub model: ContactModel,
    /// Edges of each linearised friction cone.
    pub edges: usize,
    /// Reference point of moments (the object's centre of mass when known).
    pub center: Vector3<f64>,
    /// Length that turns moments into forces, `L > 0`.
    pub torque_scale: f64,
}

/// A grasp as written in JSON; every field but `contacts` is optional.
///
/// `{"contacts":[{"point":[x,y,z],"normal":[x,y,z],"mu":0.5}], "mu":0.5,
/// "edges":8, "model":"hard", "torsion":0.0, "center":[x,y,z],
/// "torque_scale":L}`. Defaults: mu 0.5, edges 8, hard fingers, torsion 0,
/// center = centroid of the contacts, L = the largest distance from the
/// center to a contact (1 if all contacts sit on the center).
///
/// [`build`](GraspSpec::build) refuses, naming the field, anything that
/// would make a non-finite or meaningless number later: coordinates beyond
/// [`MAX_COORDINATE`], friction beyond [`MAX_FRICTION`], more than
/// [`MAX_EDGES`] edges or [`MAX_PRIMITIVE_WRENCHES`] primitive wrenches, and
/// a torque scale (or torsion) out of scale with the contacts by more than
/// [`MAX_SCALE_RATIO`].
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GraspSpec {
    /// Contacts.
    pub contacts: Vec<ContactSpec>,
    /// Friction coefficient for contacts that give none.
    pub mu: Option<f64>,
    /// Number of friction-cone edges (a whole number, 3 to [`MAX_EDGES`]).
    pub edges: Option<f64>,
    /// `frictionless`, `hard` or `soft`.
    pub model: Option<String>,
    /// Torsional friction coefficient of soft fingers, metres.
    pub torsion: Option<f64>,
    /// Reference point of moments.
    pub center: Option<[f64; 3]>,
    /// Torque scale `L`.
    pub torque_scale: Option<f64>,
}

/// One contact as written in JSON.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Contact point.
    pub point: [f64; 3],
    /// Inward normal (normalised on reading).
    pub normal: [f64; 3],
    /// Friction coefficient of this contact.
    pub mu: Option<f64>,
}

fn finite3(v: [f64; 3], field: impl Fn() -> String) -> Result<Vector3<f64>, GraspError> {
    if !v.iter().all(|x| x.is_finite()) {
        return Err(GraspError::NonFinite { field: field() });
    }
    Ok(Vector3::from(v))
}

/// A point: finite and within [`MAX_COORDINATE`] of the origin on each axis.
fn point3(v: [f64; 3], field: impl Fn() -> String) -> Result<Vector3<f64>, GraspError> {
    let p = finite3(v, &field)?;
    match p.iter().find(|x| x.abs() > MAX_COORDINATE) {
        Some(x) => Err(GraspError::OutOfRange {
            field: field(),
            reason: format!(
                "has a coordinate of {x:e} m, beyond the {MAX_COORDINATE:e} m the analysis accepts (moments and their squares would overflow); are the numbers in metres?"
            ),
        }),
        None => Ok(p),
    }
}

/// The unit vector along `v`, or `None` for a (numerically) zero vector.
/// Scaling by the largest component first keeps the length from
/// overflowing or underflowing.
fn unit(v: &Vector3<f64>) -> Option<Vector3<f64>> {
    let big = v.amax();
    if !(big.is_finite() && big > 0.0) {
        return None;
    }
    let s = v / big;
    (big * s.norm() > 1e-12).then(|| s / s.norm())
}

fn friction(mu: f64, field: impl Fn() -> String) -> Result<f64, GraspError> {
    if !mu.is_finite() {
        Err(GraspError::NonFinite { field: field() })
    } else if mu < 0.0 {
        Err(GraspError::Negative {
            field: field(),
            value: mu,
        })
    } else if mu > MAX_FRICTION {
        Err(GraspError::OutOfRange {
            field: field(),
            reason: format!(
                "is {mu:e}, more than the {MAX_FRICTION} accepted (real friction coefficients are below about 2)"
            ),
        })
    } else {
        Ok(mu)
    }
}

/// Checks a given torque scale against the contacts' largest distance
/// `arm` from the center (contact `far`): the ratio must lie within
/// [`MAX_SCALE_RATIO`] either way.
fn check_scale(l: f64, arm: f64, far: usize) -> Result<(), GraspError> {
    if arm == 0.0 {
        return Ok(());
    }
    let ratio = arm / l;
    if !(1.0 / MAX_SCALE_RATIO..=MAX_SCALE_RATIO).contains(&ratio) {
        return Err(GraspError::OutOfRange {
            field: "torque_scale".into(),
            reason: format!(
                "({l:e} m) is out of scale with the grasp: contacts[{far}].point lies {arm:e} m from `center`, and that distance over the torque scale must lie between {:e} and {MAX_SCALE_RATIO:e} (the object's largest radius is the usual choice)",
                1.0 / MAX_SCALE_RATIO
            ),
        });
    }
    Ok(())
}

impl GraspSpec {
    /// Validates the description and fills in the defaults.
    pub fn build(&self) -> Result<Grasp, GraspError> {
        if self.contacts.is_empty() {
            return Err(GraspError::NoContacts);
        }
        let mu = friction(self.mu.unwrap_or(DEFAULT_MU), || "mu".into())?;
        let mut contacts = Vec::with_capacity(self.contacts.len());
        for (i, c) in self.contacts.iter().enumerate() {
            let point = point3(c.point, || format!("contacts[{i}].point"))?;
            let normal = finite3(c.normal, || format!("contacts[{i}].normal"))?;
            let normal = unit(&normal).ok_or_else(|| GraspError::ZeroNormal {
                field: format!("contacts[{i}].normal"),
            })?;
            let mu_i = match c.mu {
                Some(m) => friction(m, || format!("contacts[{i}].mu"))?,
                None => mu,
            };
            contacts.push(Contact {
                point,
                normal,
                mu: mu_i,
            });
        }
        let edges = match self.edges {
            None => DEFAULT_EDGES,
            Some(e)
                if e.is_finite() && e.fract() == 0.0 && (3.0..=MAX_EDGES as f64).contains(&e) =>
            {
                e as usize
            }
            Some(e) => return Err(GraspError::BadEdges { value: e }),
        };
        let torsion = match self.torsion {
            None => 0.0,
            Some(t) => friction(t, || "torsion".into())?,
        };
        let model = match self.model.as_deref() {
            None | Some("hard") => ContactModel::Hard,
            Some("frictionless") => ContactModel::Frictionless,
            Some("soft") => ContactModel::Soft { torsion },
            Some(other) => {
                return Err(GraspError::UnknownModel {
                    value: other.to_string(),
                })
            }
        };
        let per_contact = match model {
            ContactModel::Frictionless => 1,
            ContactModel::Hard => edges,
            ContactModel::Soft { torsion } if torsion > 0.0 => 2 * edges,
            ContactModel::Soft { .. } => edges,
        };
        let count = contacts.len().saturating_mul(per_contact);
        if count > MAX_PRIMITIVE_WRENCHES {
            return Err(GraspError::TooManyWrenches {
                contacts: contacts.len(),
                per_contact,
                count,
                limit: MAX_PRIMITIVE_WRENCHES,
            });
        }
        let center = match self.center {
            Some(c) => point3(c, || "center".into())?,
            None => contacts.iter().map(|c| c.point).sum::<Vector3<f64>>() / contacts.len() as f64,
        };
        // The contact farthest from the center, and its distance.
        let (far, arm) = contacts
            .iter()
            .enumerate()
            .map(|(i, c)| (i, (c.point - center).norm()))
            .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        let torque_scale = match self.torque_scale {
            Some(l) if !l.is_finite() => {
                return Err(GraspError::NonFinite {
                    field: "torque_scale".into(),
                })
            }
            Some(l) if l <= 0.0 => {
                return Err(GraspError::NotPositive {
                    field: "torque_scale".into(),
                    value: l,
                })
            }
            Some(l) => {
                check_scale(l, arm, far)?;
                l
            }
            None => default_torque_scale(&contacts, &center),
        };
        if let ContactModel::Soft { torsion } = model {
            if torsion / torque_scale > MAX_SCALE_RATIO {
                return Err(GraspError::OutOfRange {
                    field: "torsion".into(),
                    reason: format!(
                        "({torsion:e} m) is more than {MAX_SCALE_RATIO:e} times the torque scale {torque_scale:e} m"
                    ),
                });
            }
        }
        Ok(Grasp {
            contacts,
            mu,
            model,
            edges,
            center,
            torque_scale,
        })
    }
}

/// The largest distance from `center` to a contact, or 1 when every contact
/// sits on the center.
pub fn default_torque_scale(contacts: &[Contact], center: &Vector3<f64>) -> f64 {
    let l = contacts
        .iter()
        .map(|c| (c.point - center).norm())
        .fold(0.0, f64::max);
    if l > 0.0 {
        l
    } else {
        1.0
    }
}

impl Grasp {
    /// A grasp with the given contacts and model, `m` cone edges, moments about
    /// `center` scaled by `1 / torque_scale`; its [`mu`](Grasp::mu) is the
    /// first contact's. Inputs are trusted; use [`GraspSpec::build`] for
    /// unchecked data.
    pub fn new(
        contacts: Vec<Contact>,
        model: ContactModel,
        edges: usize,
        center: Vector3<f64>,
        torque_scale: f64,
    ) -> Self {
        let mu = contacts.first().map_or(DEFAULT_MU, |c| c.mu);
        Grasp {
            contacts,
            mu,
            model,
            edges,
            center,
            torque_scale,
        }
    }

    /// The line screws `N_i = (n_i; p_i x n_i)` of the contacts about the
    /// origin of the object frame (paper eq. 1, unit force).
    pub fn line_screws(&self) -> Vec<Screw> {
        self.contacts
            .iter()
            .map(|c| Screw::line_unchecked(c.point, c.normal))
            .collect()
    }

    /// The scaled wrench `(f; (p - c) x f / L)` of force `f` at `p`.
    pub fn wrench_of(&self, p: &Vector3<f64>, f: &Vector3<f64>) -> Vector6<f64> {
        let m = (p - self.center).cross(f) / self.torque_scale;
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// The primitive wrenches of each contact, grouped by contact: the unit
    /// normal push when frictionless; the `m` cone edges for hard fingers;
    /// each edge with torsion `+-torsion * n` for soft fingers. Every one has
    /// normal component 1, so their convex hull is the L1 wrench space.
    pub fn primitive_wrenches(&self) -> Vec<Vec<Vector6<f64>>> {
        self.contacts
            .iter()
            .map(|c| match self.model {
                ContactModel::Frictionless => vec![self.wrench_of(&c.point, &c.normal)],
                ContactModel::Hard => cone_edges(&c.normal, c.mu, self.edges)
                    .iter()
                    .map(|f| self.wrench_of(&c.point, f))
                    .collect(),
                ContactModel::Soft { torsion } => {
                    let mut out = Vec::with_capacity(2 * self.edges);
                    for f in cone_edges(&c.normal, c.mu, self.edges) {
                        let w = self.wrench_of(&c.point, &f);
                        if torsion > 0.0 {
                            let t = c.normal * (torsion / self.torque_scale);
                            for sign in [1.0, -1.0] {
                                let mut v = w;
                                v[3] += sign * t.x;
                                v[4] += sign * t.y;
                                v[5] += sign * t.z;
                                out.push(v);
                            }
                        } else {
                            out.push(w);
                        }
                    }
                    out
                }
            })
            .collect()
    }

    /// The primitive wrenches of all contacts in one list.
    pub fn all_primitive_wrenches(&self) -> Vec<Vector6<f64>> {
        self.primitive_wrenches().into_iter().flatten().collect()
    }

    /// The grasp matrix `G` (6 x columns): per contact the scaled wrench of
    /// a unit force along the normal (frictionless), along `n, t1, t2` (hard),
    /// plus a unit torsion about the normal (soft with torsion > 0).
    pub fn grasp_matrix(&self) -> nalgebra::DMatrix<f64> {
        let mut cols: Vec<Vector6<f64>> = Vec::new();
        for c in &self.contacts {
            let (t1, t2) = crate::restraint::closure::tangent_basis(&c.normal);
            match self.model {
                ContactModel::Frictionless => cols.push(self.wrench_of(&c.point, &c.normal)),
                ContactModel::Hard | ContactModel::Soft { .. } => {
                    for d in [c.normal, t1, t2] {
                        cols.push(self.wrench_of(&c.point, &d));
                    }
                    if let ContactModel::Soft { torsion } = self.model {
                        if torsion > 0.0 {
                            let t = c.normal / self.torque_scale;
                            cols.push(Vector6::new(0.0, 0.0, 0.0, t.x, t.y, t.z));
                        }
                    }
                }
            }
        }
        nalgebra::DMatrix::from_fn(6, cols.len(), |r, c| cols[c][r])
    }
}
