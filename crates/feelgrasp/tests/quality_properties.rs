//! Invariances and independent cross-checks of the closure and quality code.

mod common;

use feelgrasp::closure::{force_closure_lp, force_closure_socp, Verdict};
use feelgrasp::quality::{epsilon_l1, epsilon_l1_of, force_closure, support::V6};
use feelgrasp::{Contact, ContactModel, Grasp};
use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn unit(v: [f64; 3]) -> Option<Vector3<f64>> {
    let v = Vector3::from(v);
    (v.norm() > 1e-3).then(|| v.normalize())
}

/// Random hard-finger grasps: points on the unit sphere, inward normals
/// tilted by up to about 35 degrees.
fn grasp_strategy(k: std::ops::Range<usize>) -> impl Strategy<Value = Grasp> {
    prop::collection::vec(
        (
            prop::array::uniform3(-1.0..1.0f64),
            prop::array::uniform3(-0.6..0.6f64),
        ),
        k,
    )
    .prop_filter_map("degenerate sample", |raw| {
        let mut contacts = Vec::new();
        for (p, tilt) in raw {
            let p = unit(p)?;
            let n = unit((-p + Vector3::from(tilt)).into())?;
            contacts.push(Contact::new(p, n, 0.5).expect("a valid contact"));
        }
        let c = contacts.iter().map(|c| c.point).sum::<Vector3<f64>>() / contacts.len() as f64;
        let l = feelgrasp::grasp::default_torque_scale(&contacts, &c);
        Some(Grasp::new(contacts, ContactModel::Hard, 8, c, l))
    })
}

fn pose_strategy() -> impl Strategy<Value = Isometry3<f64>> {
    (
        prop::array::uniform3(-3.0..3.0f64),
        prop::array::uniform3(-3.2..3.2f64),
    )
        .prop_map(|(t, r)| {
            Isometry3::from_parts(
                Translation3::new(t[0], t[1], t[2]),
                UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
            )
        })
}

fn moved(g: &Grasp, pose: &Isometry3<f64>) -> Grasp {
    let mut out = g.clone();
    for c in &mut out.contacts {
        c.point = pose.transform_point(&c.point.into()).coords;
        c.normal = pose.rotation * c.normal;
    }
    out.center = pose.transform_point(&g.center.into()).coords;
    out
}

/// Epsilon L1 by brute force over every 6-subset of the points: a subset
/// spans a facet when its hyperplane has every point on one side. This is
/// an independent (and slow) exact method for small sets.
fn brute_force_epsilon(points: &[V6]) -> f64 {
    let n = points.len();
    let mut best = f64::INFINITY;
    let mut idx = [0usize, 1, 2, 3, 4, 5];
    loop {
        // Hyperplane through the six points: null vector of the 5 x 6 differences.
        let d = nalgebra::DMatrix::from_fn(6, 6, |r, c| {
            if r < 5 {
                points[idx[r + 1]][c] - points[idx[0]][c]
            } else {
                0.0
            }
        });
        let svd = d.svd(false, true);
        let s = &svd.singular_values;
        let (imin, smin) =
            s.iter().enumerate().fold(
                (0, f64::INFINITY),
                |a, (i, &v)| if v < a.1 { (i, v) } else { a },
            );
        let second = s
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != imin)
            .fold(f64::INFINITY, |a, (_, &v)| a.min(v));
        if smin < 1e-12 && second > 1e-9 {
            let v_t = svd.v_t.as_ref().unwrap();
            let u = V6::from_iterator(v_t.row(imin).iter().copied());
            let off = u.dot(&points[idx[0]]);
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
                    let h = u.dot(p) - off;
                    (a.0.min(h), a.1.max(h))
                });
            if hi <= 1e-10 {
                best = best.min(off); // u outward, origin at distance `off`
            } else if lo >= -1e-10 {
                best = best.min(-off);
            }
        }
        // Next 6-subset.
        let mut i = 6;
        while i > 0 && idx[i - 1] == i - 1 + n - 6 {
            i -= 1;
        }
        if i == 0 {
            break;
        }
        idx[i - 1] += 1;
        for j in i..6 {
            idx[j] = idx[j - 1] + 1;
        }
    }
    best.max(0.0)
}

#[test]
fn epsilon_matches_brute_force_facet_enumeration() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut closed = 0;
    for _ in 0..60 {
        let contacts: Vec<Contact> = (0..3)
            .map(|_| loop {
                let p = Vector3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                );
                let t = Vector3::new(
                    rng.gen_range(-0.5..0.5),
                    rng.gen_range(-0.5..0.5),
                    rng.gen_range(-0.5..0.5),
                );
                if p.norm() > 0.1 {
                    let p = p.normalize();
                    break Contact::new(p, -p + t, 0.6).expect("a valid contact");
                }
            })
            .collect();
        let c = contacts.iter().map(|c| c.point).sum::<Vector3<f64>>() / 3.0;
        let g = Grasp::new(contacts, ContactModel::Hard, 4, c, 1.0);
        let w = g.all_primitive_wrenches();
        let fast = epsilon_l1_of(&w).unwrap();
        let slow = brute_force_epsilon(&w);
        assert!(
            (fast - slow).abs() < 1e-9,
            "fast {fast} brute {slow} for {g:?}"
        );
        closed += (fast > 0.0) as usize;
    }
    assert!(
        closed > 5,
        "the sample should hold closed grasps ({closed})"
    );
}

#[test]
fn fast_verdict_agrees_with_the_lp_and_the_exact_cone_is_no_stricter() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut yes, mut no) = (0, 0);
    for _ in 0..150 {
        let contacts: Vec<Contact> = (0..3)
            .map(|_| {
                let p = Vector3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0f64),
                )
                .normalize();
                let t = Vector3::new(
                    rng.gen_range(-0.7..0.7),
                    rng.gen_range(-0.7..0.7),
                    rng.gen_range(-0.7..0.7),
                );
                Contact::new(p, -p + t, 0.5).expect("a valid contact")
            })
            .collect();
        let c = contacts.iter().map(|c| c.point).sum::<Vector3<f64>>() / 3.0;
        let g = Grasp::new(contacts, ContactModel::Hard, 8, c, 1.0);
        let fast = force_closure(&g).unwrap();
        let lp = force_closure_lp(&g).verdict;
        if lp != Verdict::Unknown {
            assert_eq!(Verdict::from(fast), lp, "{g:?}");
        }
        // The linearised cone is inscribed in the exact one.
        if fast {
            assert_ne!(force_closure_socp(&g).verdict, Verdict::No, "{g:?}");
            yes += 1;
        } else {
            no += 1;
        }
    }
    assert!(yes > 10 && no > 10, "yes {yes} no {no}");
}

#[test]
fn nearly_flat_and_degenerate_sets_give_an_answer() {
    // Two contacts span only 5 dimensions: epsilon 0, never a crash.
    let g = common::sphere(&[0.0, 180.0], ContactModel::Hard, 0.5, 8);
    let mut w = g.all_primitive_wrenches();
    assert_eq!(epsilon_l1_of(&w).unwrap(), 0.0);
    // Squash one coordinate to 1e-13: a numerically flat set.
    let g3 = common::sphere(&[0.0, 120.0, 240.0], ContactModel::Hard, 0.5, 8);
    w = g3.all_primitive_wrenches();
    for p in &mut w {
        p[5] *= 1e-13;
    }
    let e = epsilon_l1_of(&w);
    assert!(matches!(e, Ok(x) if x < 1e-12) || e.is_err(), "{e:?}");
    // Duplicated points and a point at the origin.
    w = g3.all_primitive_wrenches();
    let dup = w.clone();
    w.extend(dup);
    w.push(V6::zeros());
    let e = epsilon_l1_of(&w).unwrap();
    assert!((e - epsilon_l1(&g3).unwrap()).abs() < 1e-12);
}

#[test]
fn a_grasp_without_contacts_is_refused_politely() {
    let g = Grasp::new(Vec::new(), ContactModel::Hard, 8, Vector3::zeros(), 1.0);
    assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
    assert_eq!(feelgrasp::quality::epsilon_linf(&g).unwrap(), 0.0);
    assert_eq!(feelgrasp::quality::volume_l1(&g).unwrap(), 0.0);
    assert!(!force_closure(&g).unwrap());
    assert_eq!(force_closure_lp(&g).verdict, Verdict::No);
    assert_eq!(force_closure_socp(&g).verdict, Verdict::No);
    let report = feelgrasp::analyze(&g, &feelgrasp::AnalysisOptions::default());
    assert_eq!(report.force_closure, Some(Verdict::No));
    let nan = vec![V6::from_element(f64::NAN); 8];
    assert!(epsilon_l1_of(&nan).is_err());
    assert!(feelgrasp::quality::volume_of(&nan).is_err());
}

#[test]
fn volume_of_a_simplex_and_a_cross_polytope() {
    use feelgrasp::quality::volume_of;
    // The standard simplex conv(0, e_1..e_6) has volume 1/720.
    let mut pts = vec![V6::zeros()];
    for i in 0..6 {
        let mut e = V6::zeros();
        e[i] = 1.0;
        pts.push(e);
    }
    assert!((volume_of(&pts).unwrap() - 1.0 / 720.0).abs() < 1e-15);
    // The cross-polytope conv(+-e_i) has volume 2^6 / 6! and inradius 1/sqrt(6).
    let mut cross = Vec::new();
    for i in 0..6 {
        for s in [1.0, -1.0] {
            let mut e = V6::zeros();
            e[i] = s;
            cross.push(e);
        }
    }
    assert!((volume_of(&cross).unwrap() - 64.0 / 720.0).abs() < 1e-14);
    assert!((epsilon_l1_of(&cross).unwrap() - 1.0 / 6f64.sqrt()).abs() < 1e-14);
    // A linear map scales the volume by its determinant.
    let a = Matrix6::from_fn(|r, c| {
        if r == c {
            1.0 + r as f64
        } else {
            0.1 * (r + 2 * c) as f64 / 7.0
        }
    });
    let mapped: Vec<V6> = cross.iter().map(|p| a * p).collect();
    let ratio = volume_of(&mapped).unwrap() / volume_of(&cross).unwrap();
    assert!((ratio - a.determinant().abs()).abs() < 1e-9 * ratio);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn exact_cone_verdict_is_invariant_under_rigid_motion(g in grasp_strategy(2..5), pose in pose_strategy()) {
        let a = force_closure_socp(&g);
        let b = force_closure_socp(&moved(&g, &pose));
        if a.verdict != Verdict::Unknown && b.verdict != Verdict::Unknown && (a.margin - 1e-7).abs() > 1e-5 {
            prop_assert_eq!(a.verdict, b.verdict);
        }
        prop_assert_eq!(a.rank, b.rank);
    }

    #[test]
    fn linearised_results_are_invariant_under_translation(g in grasp_strategy(2..5), t in prop::array::uniform3(-5.0..5.0f64)) {
        let mut h = g.clone();
        let t = Vector3::from(t);
        h.contacts.iter_mut().for_each(|c| c.point += t);
        h.center += t;
        let (a, b) = (epsilon_l1(&g).unwrap(), epsilon_l1(&h).unwrap());
        prop_assert!((a - b).abs() < 1e-9, "{} vs {}", a, b);
        prop_assert_eq!(force_closure(&g).unwrap(), force_closure(&h).unwrap());
    }

    #[test]
    fn epsilon_is_invariant_under_permutation(g in grasp_strategy(3..6), seed in 0u64..1000) {
        let mut h = g.clone();
        let k = h.contacts.len();
        for i in (1..k).rev() {
            h.contacts.swap(i, (seed as usize * 31 + i * 17) % (i + 1));
        }
        let (a, b) = (epsilon_l1(&g).unwrap(), epsilon_l1(&h).unwrap());
        prop_assert!((a - b).abs() < 1e-9, "{} vs {}", a, b);
    }

    #[test]
    fn adding_a_contact_never_lowers_epsilon(g in grasp_strategy(3..5), extra in grasp_strategy(1..2)) {
        let mut h = g.clone();
        h.contacts.push(extra.contacts[0]);
        let (a, b) = (epsilon_l1(&g).unwrap(), epsilon_l1(&h).unwrap());
        prop_assert!(b >= a - 1e-9, "{} then {}", a, b);
    }

    #[test]
    fn epsilon_lies_between_the_inscribed_and_circumscribed_cones(g in grasp_strategy(3..4), mexp in 2u32..6) {
        let m = 1usize << mexp; // 4 .. 32, all dividing 256
        let with = |edges: usize, mu: f64| {
            let mut h = g.clone();
            h.edges = edges;
            h.contacts.iter_mut().for_each(|c| c.mu = mu);
            epsilon_l1(&h).unwrap()
        };
        let e_m = with(m, 0.5);
        let upper = with(256, 0.5);
        let lower = with(256, 0.5 * (std::f64::consts::PI / m as f64).cos());
        prop_assert!(e_m <= upper + 1e-9, "{} > {}", e_m, upper);
        prop_assert!(e_m >= lower - 1e-9, "{} < {}", e_m, lower);
    }
}
