//! The paper's frictionless screw analysis: contrary pairs, eq. (4) and the
//! compatible-twist cone, checked against derivations and against each other.

use feelgrasp::closure::{
    classify_twist, compatible_twists, equilibrium, mutually_contrary, reciprocal_matrix,
    ScrewScale, TwistRelation, Verdict,
};
use feelgrasp::screw::{contact_screw, reciprocal_product, Screw};
use nalgebra::Vector3;

/// The contact screws of `(point, normal)` pairs and the scale of their
/// points (centroid, largest distance).
fn screws(list: &[([f64; 3], [f64; 3])]) -> (Vec<Screw>, ScrewScale) {
    let screws = list
        .iter()
        .map(|(p, n)| contact_screw(&Vector3::from(*p), &Vector3::from(*n), 1.0).unwrap())
        .collect();
    let points: Vec<Vector3<f64>> = list.iter().map(|(p, _)| Vector3::from(*p)).collect();
    (screws, ScrewScale::of_points(&points))
}

/// Three lines that pairwise cross "the contrary way": the z axis, the x
/// direction through (0, 1, 0) and the y direction through (-1, 0, 1). By
/// g = (p2 - p1) . (n2 x n1): g12 = (0,1,0) . (x cross z) = (0,1,0) . (0,-1,0) = -1,
/// g13 = (-1,0,1) . (y cross z) = (-1,0,1) . (1,0,0) = -1,
/// g23 = (-1,-1,1) . (y cross x) = (-1,-1,1) . (0,0,-1) = -1.
#[test]
fn mutually_contrary_triplets_still_admit_a_repelling_twist() {
    let (n, scale) = screws(&[
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
        ([-1.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
    ]);
    let g = reciprocal_matrix(&n);
    for (i, j) in [(0, 1), (1, 2), (0, 2)] {
        let (p1, n1) = (n[i].s.cross(&n[i].s0), n[i].s);
        let (p2, n2) = (n[j].s.cross(&n[j].s0), n[j].s);
        // Independent formula for unit lines: g = (p2 - p1) . (n2 x n1), with
        // p the foot of the perpendicular from the origin, p = n x (p x n).
        assert!((g[(i, j)] - (p2 - p1).dot(&n2.cross(&n1))).abs() < 1e-12);
    }
    assert!(g[(0, 1)] < 0.0 && g[(1, 2)] < 0.0 && g[(0, 2)] < 0.0, "{g}");
    assert!(mutually_contrary(&n, &scale));
    // Eq. (4) does not restrain: T = -(N1 + N2 + N3), read as a twist, has
    // g(N_i, T) = -(g_i1 + g_i2 + g_i3) > 0 for every i (the diagonal of a
    // line is 0): it breaks all three contacts.
    let t = -(n[0] + n[1] + n[2]);
    assert_eq!(
        classify_twist(&n, &t, &scale),
        vec![TwistRelation::Repelling; 3]
    );
    let cone = compatible_twists(&n, &scale).unwrap();
    assert_eq!(cone.equilibrium, Verdict::No);
    assert!(!cone.repelling_rays.is_empty());
    assert_eq!(
        cone.reciprocal_basis.len(),
        3,
        "the reciprocal three-system"
    );
    // Each repelling ray breaks some contacts and keeps the rest.
    for ray in &cone.repelling_rays {
        let rel = classify_twist(&n, ray, &scale);
        assert!(!rel.contains(&TwistRelation::Contrary), "{rel:?}");
        assert!(rel.contains(&TwistRelation::Repelling), "{rel:?}");
    }
}

#[test]
fn repelling_rays_of_independent_contacts_are_the_dual_basis() {
    // Three contacts with independent screws: the pointed cone is simplicial,
    // its rays T_i satisfy g(N_j, T_i) = 0 for j != i and > 0 for j = i.
    let (n, scale) = screws(&[
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.3, -0.2, 0.0], [0.0, 1.0, 0.2]),
        ([1.0, 0.5, 0.1], [1.0, 0.0, 0.0]),
    ]);
    let cone = compatible_twists(&n, &scale).unwrap();
    assert_eq!(cone.rank, 3);
    assert_eq!(cone.repelling_rays.len(), 3);
    for ray in &cone.repelling_rays {
        let rel = classify_twist(&n, ray, &scale);
        let repel = rel
            .iter()
            .filter(|r| **r == TwistRelation::Repelling)
            .count();
        assert_eq!(repel, 1, "{rel:?}");
    }
    for t in &cone.reciprocal_basis {
        for s in &n {
            assert!(reciprocal_product(s, t).abs() < 1e-12);
        }
    }
}

/// Three contacts a hair (about 1e-10) off an exact equilibrium: the rank and
/// ray enumeration treat the off-plane part as zero, and the equilibrium LP
/// must make the same call rather than contradict them.
#[test]
fn nearly_balanced_triplet_gets_one_consistent_answer() {
    let (n, scale) = screws(&[
        (
            [
                0.15180737705183867,
                -0.37340202217151225,
                1.0553330872877684,
            ],
            [
                -0.13437951996925446,
                0.3305345588501439,
                -0.9341782752872033,
            ],
        ),
        (
            [
                -0.34939352551813685,
                -0.7471536326137339,
                -0.7719378796395462,
            ],
            [0.3092822971696293, 0.6613785729931103, 0.683317527832467],
        ),
        (
            [
                -0.12683660608965508,
                0.4529325927597976,
                -1.0271158738679047,
            ],
            [
                0.11227545497166136,
                -0.40093482605214786,
                0.9092004660521465,
            ],
        ),
    ]);
    let cone = compatible_twists(&n, &scale).unwrap();
    assert_eq!(cone.rank, 2);
    assert_eq!(
        cone.repelling_rays.is_empty(),
        cone.equilibrium == Verdict::Yes
    );
    assert_eq!(equilibrium(&n, &scale), cone.equilibrium);
}
