//! The contact-plane test for three hard fingers, checked against the exact
//! 6-D hull (epsilon L1) and the LP, on random families chosen to reach its
//! limits: friction from 0.05 to 3, cones of 3 to 64 edges, thin triangles,
//! extreme torque scales and far reference points, and grasps on the
//! boundary of closure.

use feelgrasp::closure::{
    cone_edges, force_closure_lp, three_contact_closure, three_contact_internal_forces,
    ThreeContact,
};
use feelgrasp::quality::{epsilon_l1, epsilon_l1_of, force_closure, GraspWrenches};
use feelgrasp::{grasp::default_torque_scale, Contact, ContactModel, Grasp};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type V = Vector3<f64>;

fn ball(rng: &mut ChaCha8Rng) -> V {
    loop {
        let v = V::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        if v.norm() < 1.0 {
            return v;
        }
    }
}

fn sphere(rng: &mut ChaCha8Rng) -> V {
    loop {
        let v = ball(rng);
        if v.norm() > 0.1 {
            return v.normalize();
        }
    }
}

/// A hard-finger grasp; `l_factor` scales the default torque scale and
/// `offset` moves the reference point off the centroid.
fn grasp(
    points: [V; 3],
    normals: [V; 3],
    mu: f64,
    edges: usize,
    l_factor: f64,
    offset: V,
) -> Grasp {
    let contacts: Vec<Contact> = (0..3)
        .map(|i| Contact::new(points[i], normals[i], mu).expect("a valid contact"))
        .collect();
    let center = contacts.iter().map(|c| c.point).sum::<V>() / 3.0 + offset;
    let l = default_torque_scale(&contacts, &center) * l_factor;
    Grasp::new(contacts, ContactModel::Hard, edges, center, l)
}

/// Points on the unit sphere, normals inward with a random tilt.
fn random_grasp(rng: &mut ChaCha8Rng, mu: f64, edges: usize) -> Grasp {
    let p = [sphere(rng), sphere(rng), sphere(rng)];
    let n = p.map(|q| -q + ball(rng) * 0.6);
    grasp(p, n, mu, edges, 1.0, V::zeros())
}

#[derive(Default, Debug)]
struct Tally {
    closed: usize,
    open: usize,
    undecided: usize,
}

/// Every decided answer must match the exact hull: closed iff epsilon > 0.
fn check(g: &Grasp, tally: &mut Tally) {
    let exact = epsilon_l1_of(&g.all_primitive_wrenches());
    let outcome = three_contact_closure(&g.contacts, g.edges, g.torque_scale);
    match (outcome, exact) {
        (ThreeContact::Closed { margin }, Ok(e)) => {
            assert!(
                e > 0.0,
                "closed with margin {margin} but epsilon {e}: {g:?}"
            );
            // The margin bounds epsilon from below with room to spare: with
            // the certified margin of 1e-4, epsilon stays above 1e-8, far
            // from the zero threshold of 1e-10.
            assert!(e / margin > 1e-4, "epsilon {e} for margin {margin}: {g:?}");
            tally.closed += 1;
        }
        (ThreeContact::PlaneMissesCone { .. } | ThreeContact::NoInternalForce, Ok(e)) => {
            assert_eq!(e, 0.0, "{outcome:?} but epsilon {e}: {g:?}");
            tally.open += 1;
        }
        (ThreeContact::Undecided, _) => tally.undecided += 1,
        (_, Err(e)) => {
            // The exact method refuses only absurd scalings; the test must
            // not claim closure where it cannot be checked.
            assert!(
                !matches!(outcome, ThreeContact::Closed { .. }),
                "closed where the exact method failed ({e})"
            );
        }
    }
}

#[test]
fn agrees_with_the_exact_hull_on_the_benchmark_family() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut tally = Tally::default();
    for _ in 0..3000 {
        check(&random_grasp(&mut rng, 0.5, 8), &mut tally);
    }
    // Both answers occur and almost nothing is left to the general method.
    assert!(tally.closed > 300 && tally.open > 1500, "{tally:?}");
    assert!(tally.undecided < 30, "{tally:?}");
}

#[test]
fn agrees_across_friction_and_cone_resolution() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for mu in [0.05, 0.2, 1.0, 3.0] {
        for edges in [3, 4, 5, 16, 64] {
            let mut tally = Tally::default();
            for _ in 0..150 {
                check(&random_grasp(&mut rng, mu, edges), &mut tally);
            }
            assert!(tally.undecided < 5, "mu {mu}, {edges} edges: {tally:?}");
        }
    }
}

#[test]
fn thin_triangles_are_left_to_the_exact_method_when_it_matters() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for height in [1e-1, 1e-2, 1e-3, 1e-4, 1e-6, 1e-9] {
        let mut tally = Tally::default();
        for _ in 0..600 {
            let (a, b) = (sphere(&mut rng), sphere(&mut rng));
            let across = ball(&mut rng).cross(&(b - a)).normalize();
            let c = (a + b) / 2.0 + across * height * (b - a).norm();
            let p = [a, b, c];
            let n = p.map(|q| -q + ball(&mut rng) * 0.6);
            check(&grasp(p, n, 0.5, 8, 1.0, V::zeros()), &mut tally);
        }
        if height < 1e-3 {
            assert_eq!(tally.closed, 0, "height {height}: {tally:?}");
        }
    }
}

#[test]
fn torque_scale_and_reference_point_do_not_mislead_it() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    for l_factor in [1e-4, 1e-2, 1e2, 1e4] {
        let mut tally = Tally::default();
        for _ in 0..600 {
            let p = [sphere(&mut rng), sphere(&mut rng), sphere(&mut rng)];
            let n = p.map(|q| -q + ball(&mut rng) * 0.6);
            let offset = ball(&mut rng) * 3.0;
            check(&grasp(p, n, 0.5, 8, l_factor, offset), &mut tally);
        }
        assert!(tally.open > 300, "L x {l_factor}: {tally:?}");
    }
}

/// Contacts at `angles` (degrees) on the unit sphere's equator, normals
/// inward and tilted by `tilt` (a rise along z per unit inward).
fn equator(angles: [f64; 3], tilt: [f64; 3], mu: f64) -> Grasp {
    let p = angles.map(|a: f64| V::new(a.to_radians().cos(), a.to_radians().sin(), 0.0));
    let n = [0, 1, 2].map(|i| -p[i] + V::z() * tilt[i]);
    grasp(p, n, mu, 8, 1.0, V::zeros())
}

#[test]
fn the_reference_cases() {
    // 0/120/240 deg: closed for every mu > 0.
    for mu in [0.01, 0.1, 0.5, 1.0] {
        let g = equator([0.0, 120.0, 240.0], [0.0; 3], mu);
        assert!(
            matches!(
                three_contact_closure(&g.contacts, 8, g.torque_scale),
                ThreeContact::Closed { .. }
            ),
            "mu {mu}"
        );
        assert!(force_closure(&g).unwrap());
    }
    // 0/60/120 deg at mu 0.5: rank 6, but the three inward pushes cannot
    // balance (their wedges are open, no internal force fits all three).
    let g = equator([0.0, 60.0, 120.0], [0.0; 3], 0.5);
    assert_eq!(
        three_contact_closure(&g.contacts, 8, g.torque_scale),
        ThreeContact::NoInternalForce
    );
    assert!(!force_closure(&g).unwrap());
    assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
}

#[test]
fn names_the_contact_whose_cone_the_plane_misses() {
    // Contact 1's normal rises at atan(0.8) = 38.7 deg out of the contact
    // plane, beyond its friction angle atan(0.5) = 26.6 deg: no force in the
    // plane is inside its cone.
    let g = equator([0.0, 120.0, 240.0], [0.0, 0.8, 0.0], 0.5);
    assert_eq!(
        three_contact_closure(&g.contacts, 8, g.torque_scale),
        ThreeContact::PlaneMissesCone { contact: 1 }
    );
    // Within the friction angle it still closes.
    let g = equator([0.0, 120.0, 240.0], [0.0, 0.3, 0.0], 0.5);
    assert!(force_closure(&g).unwrap());
    assert!(epsilon_l1(&g).unwrap() > 0.0);
}

/// Every edge of contact `i`'s cone lies strictly on one side of the plane
/// through the three contacts: the plane meets the cone only at its apex.
fn plane_misses_cone(g: &Grasp, i: usize) -> bool {
    let p: Vec<V> = g.contacts.iter().map(|c| c.point).collect();
    let normal = (p[1] - p[0]).cross(&(p[2] - p[0]));
    let c = &g.contacts[i];
    let sides: Vec<f64> = cone_edges(&c.normal, c.mu, g.edges)
        .iter()
        .map(|e| normal.dot(e))
        .collect();
    sides.iter().all(|&s| s > 0.0) || sides.iter().all(|&s| s < 0.0)
}

#[test]
fn permuting_or_translating_the_contacts_changes_nothing_but_names() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..300 {
        let g = random_grasp(&mut rng, 0.5, 8);
        let base = three_contact_closure(&g.contacts, 8, g.torque_scale);
        let order = [2usize, 0, 1];
        let permuted: Vec<Contact> = order.iter().map(|&i| g.contacts[i]).collect();
        let other = three_contact_closure(&permuted, 8, g.torque_scale);
        match (base, other) {
            (
                ThreeContact::PlaneMissesCone { contact: a },
                ThreeContact::PlaneMissesCone { contact: b },
            ) => {
                // Several cones may be missed and the first found is named;
                // each named one must be missed, checked independently.
                assert!(plane_misses_cone(&g, a));
                assert!(plane_misses_cone(&g, order[b]));
            }
            (ThreeContact::Closed { margin: a }, ThreeContact::Closed { margin: b }) => {
                assert!((a - b).abs() < 1e-9 * a.max(1.0))
            }
            (a, b) => assert_eq!(a, b),
        }
        let shift = V::new(3.0, -2.0, 5.0);
        let moved: Vec<Contact> = g
            .contacts
            .iter()
            .map(|c| Contact::new(c.point + shift, c.normal, c.mu).expect("a valid contact"))
            .collect();
        let m = three_contact_closure(&moved, 8, g.torque_scale);
        assert_eq!(std::mem::discriminant(&m), std::mem::discriminant(&base));
    }
}

#[test]
fn closed_grasps_are_closed_for_the_lp_too() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut checked = 0;
    for _ in 0..200 {
        let g = random_grasp(&mut rng, 0.5, 8);
        match three_contact_closure(&g.contacts, 8, g.torque_scale) {
            ThreeContact::Closed { .. } => {
                assert!(force_closure_lp(&g).verdict.is_yes());
                checked += 1;
            }
            ThreeContact::PlaneMissesCone { .. } | ThreeContact::NoInternalForce => {
                assert!(!force_closure_lp(&g).verdict.is_yes());
            }
            ThreeContact::Undecided => {}
        }
    }
    assert!(checked > 20);
}

#[test]
fn grasp_level_measures_agree_with_the_wrench_level_ones() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..500 {
        let g = random_grasp(&mut rng, 0.5, 8);
        let w = GraspWrenches::new(&g);
        let exact = epsilon_l1_of(w.points()).unwrap();
        assert_eq!(w.epsilon_l1().unwrap(), exact);
        assert_eq!(epsilon_l1(&g).unwrap(), exact);
        assert_eq!(w.force_closure().unwrap(), exact > 0.0);
        assert_eq!(force_closure(&g).unwrap(), exact > 0.0);
    }
}

#[test]
fn leaves_what_it_does_not_handle_to_the_general_test() {
    let g = equator([0.0, 120.0, 240.0], [0.0; 3], 0.5);
    let undecided = |contacts: &[Contact], edges| {
        three_contact_closure(contacts, edges, 1.0) == ThreeContact::Undecided
    };
    assert!(undecided(&g.contacts[..2], 8));
    assert!(undecided(&g.contacts, 2));
    let mut frictionless = g.contacts.clone();
    frictionless[0].mu = 0.0;
    assert!(undecided(&frictionless, 8));
    let mut nan = g.contacts.clone();
    nan[2].point.x = f64::NAN;
    assert!(undecided(&nan, 8));
    // Collinear contacts: a rank-5 set.
    let p = [
        V::new(-1.0, 0.0, 0.0),
        V::new(0.0, 0.0, 0.0),
        V::new(1.0, 0.0, 0.0),
    ];
    let n = [V::x(), V::y(), -V::x()];
    let line = grasp(p, n, 0.5, 8, 1.0, V::zeros());
    assert!(!matches!(
        three_contact_closure(&line.contacts, 8, line.torque_scale),
        ThreeContact::Closed { .. }
    ));
    assert!(!force_closure(&line).unwrap());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]
    /// Arbitrary contacts, friction and cone resolution: every decided
    /// answer matches the exact hull (and none panics).
    #[test]
    fn arbitrary_grasps_agree_with_the_exact_hull(
        points in proptest::array::uniform3(proptest::array::uniform3(-1.0f64..1.0)),
        normals in proptest::array::uniform3(proptest::array::uniform3(-1.0f64..1.0)),
        mu in 0.01f64..3.0,
        edges in 3usize..17,
    ) {
        let p = points.map(|q| V::new(q[0], q[1], q[2]));
        let n = normals.map(|q| V::new(q[0], q[1], q[2]));
        proptest::prop_assume!(n.iter().all(|v| v.norm() > 1e-3));
        let mut tally = Tally::default();
        check(&grasp(p, n, mu, edges, 1.0, V::zeros()), &mut tally);
    }
}

#[test]
fn internal_forces_balance_and_sit_inside_their_cones() {
    // Checked from first principles: net force and moment (about any point)
    // vanish, and each force is on the inner side of every side of its
    // pyramid, the side through edges e_k, e_k+1 having normal e_k x e_k+1.
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut found = 0;
    for _ in 0..400 {
        let g = random_grasp(&mut rng, 0.5, 8);
        let Ok(forces) = three_contact_internal_forces(&g.contacts, 8) else {
            continue;
        };
        found += 1;
        let scale = forces.iter().map(|f| f.norm()).fold(0.0, f64::max);
        let net: V = forces.iter().sum();
        let moment: V = g
            .contacts
            .iter()
            .zip(&forces)
            .map(|(c, f)| c.point.cross(f))
            .sum();
        assert!(net.norm() < 1e-12 * scale && moment.norm() < 1e-12 * scale);
        for (c, f) in g.contacts.iter().zip(&forces) {
            let e = cone_edges(&c.normal, c.mu, 8);
            for k in 0..8 {
                assert!(e[k].cross(&e[(k + 1) % 8]).dot(f) > 0.0, "{g:?}");
            }
        }
        // The grasp these forces hold is force-closed by the exact method.
        assert!(epsilon_l1_of(&g.all_primitive_wrenches()).unwrap() > 0.0);
    }
    assert!(found > 50, "{found}");
}
