//! The screw analysis gives the same verdicts when the whole grasp is
//! translated (up to 1e5 L from the origin) and scaled (1e-3 to 1e3): contrary
//! pairs, eq. (4), twist classes and the compatible-twist structure, on
//! generic and exactly degenerate grasps (docs/screw-analysis.md, "Zero tests
//! and their units").

mod common;

use feelgrasp::closure::{
    classify_twist, compatible_twists, contrary_pairs, mutually_contrary, ScrewScale,
    TwistRelation, Verdict,
};
use feelgrasp::grasp::{ContactSpec, GraspSpec};
use feelgrasp::screw::{Screw, Twist};
use feelgrasp::{analyze, AnalysisOptions};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;

type V3 = Vector3<f64>;

// ---------------------------------------------------------------------------
// Invariance of the verdicts under translation and scaling

/// A small deterministic generator (SplitMix64), so the families are seeded.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }

    fn unit(&mut self) -> V3 {
        loop {
            let v = V3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }

    fn rotation(&mut self) -> UnitQuaternion<f64> {
        let u = self.unit();
        UnitQuaternion::from_quaternion(Quaternion::new(self.range(-1.0, 1.0), u.x, u.y, u.z))
    }
}

/// The rigid motion and uniform scaling `p -> s R p + t` applied to a whole
/// grasp and to its twists.
#[derive(Clone, Copy, Debug)]
struct Placement {
    s: f64,
    r: UnitQuaternion<f64>,
    t: V3,
}

impl Placement {
    fn identity() -> Self {
        Placement {
            s: 1.0,
            r: UnitQuaternion::identity(),
            t: V3::zeros(),
        }
    }

    fn point(&self, p: &V3) -> V3 {
        self.r * p * self.s + self.t
    }

    fn direction(&self, n: &V3) -> V3 {
        self.r * n
    }

    /// The twist with angular velocity `w` whose body point at `a` moves with
    /// velocity `v_a`, placed: `a -> s R a + t`, `w -> R w`, `v_a -> s R v_a`,
    /// as a twist about the origin (`v_0 = v_a + a x w`).
    fn twist(&self, a: &V3, w: &V3, v_a: &V3) -> Twist {
        let a = self.point(a);
        let w = self.direction(w);
        let v_a = self.direction(v_a) * self.s;
        Screw::twist(w, v_a + a.cross(&w))
    }
}

/// The identity, three hard cases (a grasp of size 1e-2 about 1e3 from the
/// origin, i.e. 1e5 L away; size 1e3 at 1e6; size 1 at 1e5), and `count`
/// random placements with scales log-uniform in [1e-3, 1e3] and offsets up
/// to 1e3 times the scale.
fn placements(seed: u64, count: usize) -> Vec<Placement> {
    let mut rng = Rng(seed);
    let mut out = vec![
        Placement::identity(),
        Placement {
            s: 1e-2,
            r: UnitQuaternion::identity(),
            t: V3::new(1e3, -2.0, 3.0),
        },
        Placement {
            s: 1e3,
            r: UnitQuaternion::identity(),
            t: V3::new(-4e5, 7e5, 5e5),
        },
        Placement {
            s: 1.0,
            r: UnitQuaternion::identity(),
            t: V3::new(3e4, -8e4, 5e4),
        },
    ];
    for _ in 0..count {
        let s = 10f64.powf(rng.range(-3.0, 3.0));
        let offset = s * 10f64.powf(rng.range(0.0, 3.0));
        let r = if rng.next() < 0.5 {
            UnitQuaternion::identity()
        } else {
            rng.rotation()
        };
        out.push(Placement {
            s,
            r,
            t: rng.unit() * offset,
        });
    }
    out
}

/// A twist given by a point `a` on its axis, the angular velocity `w` and
/// the velocity `v_a` of the body point at `a`.
type TwistSpec = (V3, V3, V3);

/// Everything the screw analysis decides about a grasp.
#[derive(Clone, Debug, PartialEq)]
struct Verdicts {
    contrary: Vec<(usize, usize)>,
    eq4: bool,
    rank: usize,
    reciprocal_dim: usize,
    rays: usize,
    equilibrium: Verdict,
    twists: Vec<Vec<TwistRelation>>,
}

/// The grasp `(point, inward normal)` placed by `pl`, built from its JSON
/// description (centre = centroid, L = largest distance: both move with the
/// grasp), and its verdicts.
fn verdicts(contacts: &[(V3, V3)], twists: &[TwistSpec], pl: &Placement) -> Verdicts {
    let spec = GraspSpec {
        contacts: contacts
            .iter()
            .map(|(p, n)| ContactSpec {
                point: pl.point(p).into(),
                normal: pl.direction(n).into(),
                mu: None,
            })
            .collect(),
        model: Some("frictionless".into()),
        ..GraspSpec::default()
    };
    let grasp = spec.build().unwrap();
    let scale = ScrewScale::of_grasp(&grasp);
    let screws = grasp.line_screws();
    let cone = compatible_twists(&screws, &scale).unwrap();
    // Every ray keeps or breaks each contact, and breaks one at least.
    for ray in &cone.repelling_rays {
        let rel = classify_twist(&screws, ray, &scale);
        assert!(!rel.contains(&TwistRelation::Contrary), "{pl:?}: {rel:?}");
        assert!(rel.contains(&TwistRelation::Repelling), "{pl:?}: {rel:?}");
    }
    Verdicts {
        contrary: contrary_pairs(&screws, &scale),
        eq4: mutually_contrary(&screws, &scale),
        rank: cone.rank,
        reciprocal_dim: cone.reciprocal_basis.len(),
        rays: cone.repelling_rays.len(),
        equilibrium: cone.equilibrium,
        twists: twists
            .iter()
            .map(|(a, w, v)| classify_twist(&screws, &pl.twist(a, w, v), &scale))
            .collect(),
    }
}

/// Checks `expected` in every placement of the seeded family.
fn same_in_every_placement(
    contacts: &[(V3, V3)],
    twists: &[TwistSpec],
    expected: &Verdicts,
    seed: u64,
) {
    for pl in placements(seed, 60) {
        assert_eq!(
            &verdicts(contacts, twists, &pl),
            expected,
            "placed by {pl:?}"
        );
    }
}

/// `g(N_i, T) = n_i . v(p_i)`, `v(p) = v_a + w x (p - a)`: how a twist meets
/// each contact, from the velocity of the contact point.
fn relations_from_velocities(contacts: &[(V3, V3)], twist: &TwistSpec) -> Vec<TwistRelation> {
    let (a, w, v_a) = twist;
    contacts
        .iter()
        .map(|(p, n)| {
            let g = n.normalize().dot(&(v_a + w.cross(&(p - a))));
            assert!(g.abs() > 1e-6, "the test twist is too close to reciprocal");
            if g > 0.0 {
                TwistRelation::Repelling
            } else {
                TwistRelation::Contrary
            }
        })
        .collect()
}

/// Three lines through the point `q` along non-coplanar directions: every
/// `g(N_i, N_j)` is exactly zero, so no pair is contrary; the rotations
/// about `q` are reciprocal to all three contacts. Small offsets of the
/// rotation axis (1e-4 of the grasp's size) must still be seen.
#[test]
fn concurrent_lines_stay_reciprocal_far_from_the_origin() {
    let q = V3::new(0.2, -0.1, 0.3);
    let dirs = [
        V3::new(0.0, 0.0, 1.0),
        V3::new(0.8, 0.0, 0.6),
        V3::new(0.0, -0.6, 0.8),
    ];
    let contacts: Vec<(V3, V3)> = dirs
        .iter()
        .zip([0.9, 0.5, 0.7])
        .map(|(n, r)| (q - n * r, *n))
        .collect();
    let w = V3::new(0.3, -0.5, 0.8);
    let delta = V3::new(1.0, 2.0, -0.5).normalize() * 1e-4;
    let offset = (q + delta, w, V3::zeros());
    let translation = (q, V3::zeros(), V3::new(0.2, 0.4, 0.1));
    let twists = [(q, w, V3::zeros()), offset, translation];
    let expected = Verdicts {
        contrary: vec![],
        eq4: false,
        rank: 3,
        reciprocal_dim: 3,
        rays: 3,
        equilibrium: Verdict::No,
        twists: vec![
            vec![TwistRelation::Reciprocal; 3],
            relations_from_velocities(&contacts, &offset),
            relations_from_velocities(&contacts, &translation),
        ],
    };
    same_in_every_placement(&contacts, &twists, &expected, 11);
}

/// Three coplanar lines through one point whose directions positively span
/// their plane (a great circle of a sphere): in strictly positive
/// equilibrium, so only the four-dimensional reciprocal subspace remains.
#[test]
fn balanced_concurrent_triplet_keeps_only_reciprocal_twists() {
    let q = V3::new(-0.3, 0.1, 0.2);
    let contacts: Vec<(V3, V3)> = [0.0f64, 110.0, 235.0]
        .iter()
        .map(|deg| {
            let u = V3::new(deg.to_radians().cos(), deg.to_radians().sin(), 0.0);
            (q + u, -u)
        })
        .collect();
    let expected = Verdicts {
        contrary: vec![],
        eq4: false,
        rank: 2,
        reciprocal_dim: 4,
        rays: 0,
        equilibrium: Verdict::Yes,
        twists: vec![vec![TwistRelation::Reciprocal; 3]],
    };
    // Rotation about the plane's normal through the meeting point.
    same_in_every_placement(&contacts, &[(q, V3::z(), V3::zeros())], &expected, 12);
}

/// The mutually contrary triplet of the paper's eq. (4) (tests/screw_analysis.rs:
/// g12 = g13 = g23 = -1): eq. (4) holds, and the twist `-(N1 + N2 + N3)`
/// about the origin breaks all three contacts.
#[test]
fn mutually_contrary_triplet_is_contrary_at_every_place_and_size() {
    let contacts = [
        (V3::new(0.0, 0.0, 0.0), V3::z()),
        (V3::new(0.0, 1.0, 0.0), V3::x()),
        (V3::new(-1.0, 0.0, 1.0), V3::y()),
    ];
    // T = -(N1 + N2 + N3) = (w; v_0) with w = -(x + y + z), v_0 = -(sum p x n).
    let w = -(V3::x() + V3::y() + V3::z());
    let v0 = -contacts.iter().map(|(p, n)| p.cross(n)).sum::<V3>();
    let witness = (V3::zeros(), w, v0);
    let expected = Verdicts {
        contrary: vec![(0, 1), (0, 2), (1, 2)],
        eq4: true,
        rank: 3,
        reciprocal_dim: 3,
        rays: 3,
        equilibrium: Verdict::No,
        twists: vec![relations_from_velocities(&contacts, &witness)],
    };
    assert_eq!(expected.twists[0], vec![TwistRelation::Repelling; 3]);
    same_in_every_placement(&contacts, &[witness], &expected, 13);
}

/// Two contacts on opposite faces of a box along one line (parallel lines,
/// `g = 0`) and a third on a side: `g13 = (p3 - p1) . (n3 x n1)`.
#[test]
fn parallel_lines_stay_reciprocal() {
    let contacts = [
        (V3::new(1.0, 0.3, 0.2), -V3::x()),
        (V3::new(-1.0, 0.3, 0.2), V3::x()),
        (V3::new(0.2, 1.0, -0.4), -V3::y()),
    ];
    // g13 = (-0.8, 0.7, -0.6) . ((-y) x (-x)) = (-0.8, 0.7, -0.6) . (0, 0, -1) = 0.6
    // g23 = (1.2, 0.7, -0.6) . ((-y) x x) = (1.2, 0.7, -0.6) . (0, 0, 1) = -0.6
    // The first two lines coincide with opposite senses, N2 = -N1: rank 2,
    // and the one repelling ray keeps both and breaks contact 3. No
    // equilibrium, since N3 is independent of N1.
    let expected = Verdicts {
        contrary: vec![(1, 2)],
        eq4: false,
        rank: 2,
        reciprocal_dim: 4,
        rays: 1,
        equilibrium: Verdict::No,
        // Translation along -y: contacts 1, 2 kept (n . v = 0), contact 3
        // broken (n3 . v = 1).
        twists: vec![vec![
            TwistRelation::Reciprocal,
            TwistRelation::Reciprocal,
            TwistRelation::Repelling,
        ]],
    };
    same_in_every_placement(
        &contacts,
        &[(V3::zeros(), V3::zeros(), -V3::y())],
        &expected,
        14,
    );
}

/// The seven form-closing contacts on the cube (T7): rank 6, nothing but the
/// zero twist is compatible. Dropping any contact leaves repelling twists;
/// their number is the same everywhere.
#[test]
fn form_closure_structure_does_not_depend_on_place_or_size() {
    let list: Vec<(V3, V3)> = common::cube_seven()
        .iter()
        .map(|(p, n)| (V3::from(*p), V3::from(*n)))
        .collect();
    let closed = Verdicts {
        contrary: verdicts(&list, &[], &Placement::identity()).contrary,
        eq4: false,
        rank: 6,
        reciprocal_dim: 0,
        rays: 0,
        equilibrium: Verdict::Yes,
        twists: vec![],
    };
    same_in_every_placement(&list, &[], &closed, 15);
    for drop in [0, 3, 6] {
        let mut fewer = list.clone();
        fewer.remove(drop);
        let base = verdicts(&fewer, &[], &Placement::identity());
        assert!(base.rays > 0 && base.equilibrium == Verdict::No, "{base:?}");
        same_in_every_placement(&fewer, &[], &base, 16 + drop as u64);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random triplets: the contrary pairs are those of the exact formula
    /// `g = (p2 - p1) . (n2 x n1)` in the original frame, and the
    /// compatible-twist structure is the same after any placement.
    #[test]
    fn random_triplets_keep_their_verdicts(
        coords in proptest::collection::vec(-1.0f64..1.0, 18),
        seed in 0u64..1_000_000,
    ) {
        let contacts: Vec<(V3, V3)> = (0..3)
            .map(|i| {
                let p = V3::new(coords[6 * i], coords[6 * i + 1], coords[6 * i + 2]);
                let n = V3::new(coords[6 * i + 3], coords[6 * i + 4], coords[6 * i + 5]);
                (p, n)
            })
            .collect();
        prop_assume!(contacts.iter().all(|(_, n)| n.norm() > 0.1));
        let mut exact = Vec::new();
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let (p1, n1) = (contacts[i].0, contacts[i].1.normalize());
            let (p2, n2) = (contacts[j].0, contacts[j].1.normalize());
            let g = (p2 - p1).dot(&n2.cross(&n1));
            prop_assume!(g.abs() > 1e-4);
            if g < 0.0 {
                exact.push((i, j));
            }
        }
        let base = verdicts(&contacts, &[], &Placement::identity());
        prop_assert_eq!(&base.contrary, &exact);
        prop_assert_eq!(base.eq4, exact.len() == 3);
        for pl in placements(seed, 8) {
            prop_assert_eq!(&verdicts(&contacts, &[], &pl), &base, "placed by {:?}", pl);
        }
    }
}

/// The analysis report (what the CLI prints) of the concurrent-lines grasp
/// and of the same grasp placed far away and small (size 1e-2 at 1e3): the
/// same screw verdicts, and a twist whose axis misses the meeting point by
/// 1e-4 of the grasp's size is still seen to move the contacts.
#[test]
fn analysis_report_verdicts_do_not_depend_on_place_or_size() {
    let q = V3::new(0.2, -0.1, 0.3);
    let contacts: Vec<(V3, V3)> = [
        V3::new(0.0, 0.0, 1.0),
        V3::new(0.8, 0.0, 0.6),
        V3::new(0.0, -0.6, 0.8),
    ]
    .iter()
    .zip([0.9, 0.5, 0.7])
    .map(|(n, r)| (q - n * r, *n))
    .collect();
    // A rotation about an axis 1e-4 of the grasp's size from the meeting point.
    let delta = V3::new(1.0, 2.0, -0.5).normalize() * 1e-4;
    let offset = (q + delta, V3::new(0.3, -0.5, 0.8), V3::zeros());
    let report = |pl: &Placement| {
        let spec = GraspSpec {
            contacts: contacts
                .iter()
                .map(|(p, n)| ContactSpec {
                    point: pl.point(p).into(),
                    normal: pl.direction(n).into(),
                    mu: None,
                })
                .collect(),
            model: Some("frictionless".into()),
            ..GraspSpec::default()
        };
        let options = AnalysisOptions {
            twist: Some(pl.twist(&offset.0, &offset.1, &offset.2)),
            ..AnalysisOptions::default()
        };
        let out = analyze(&spec.build().unwrap(), &options);
        (
            out.contrary_pairs,
            out.mutually_contrary,
            out.equilibrium,
            out.reciprocal_twist_basis.map(|b| b.len()),
            out.repelling_rays.map(|r| r.map(|r| r.len())),
            out.twist_relations,
            out.rank,
        )
    };
    let expected = (
        Some(Some(vec![])),
        Some(false),
        Some(Verdict::No),
        Some(3),
        Some(Some(3)),
        Some(relations_from_velocities(&contacts, &offset)),
        Some(3),
    );
    assert_eq!(report(&Placement::identity()), expected);
    let far = Placement {
        s: 1e-2,
        r: UnitQuaternion::from_euler_angles(0.4, -0.2, 1.0),
        t: V3::new(1e3, 500.0, -800.0),
    };
    assert_eq!(report(&far), expected);
}
