//! The reference cases of the restraint engine (unit sphere or cube, L = 1,
//! m = 8, L1 unless stated). Epsilon values were computed independently with
//! scipy/qhull (theory notes, section 8) or derived by hand below.

mod common;

use common::{cube_seven, frictionless, sphere};
use feelgrasp::closure::{
    compatible_twists, force_closure_lp, force_closure_socp, form_closure, mutually_contrary,
    reciprocal_matrix, ScrewScale, Verdict,
};
use feelgrasp::quality::{epsilon_l1, epsilon_linf, force_closure, volume_l1};
use feelgrasp::ContactModel;

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} != {b} (tol {tol})");
}

#[test]
fn t1_sphere_three_frictionless_contacts() {
    let g = sphere(&[0.0, 120.0, 240.0], ContactModel::Frictionless, 0.0, 8);
    let screws = g.line_screws();
    let fc = form_closure(&g);
    assert_eq!(fc.rank, 2);
    assert_eq!(fc.verdict, Verdict::No);
    let m = reciprocal_matrix(&screws);
    assert!(m.iter().all(|g| g.abs() < 1e-12));
    assert!(!mutually_contrary(&screws, &ScrewScale::of_grasp(&g)));
    assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
    // Normals meet at the centre and span a plane: three independent
    // rotations about the centre plus z translation keep every contact.
    let cone = compatible_twists(&screws, &ScrewScale::of_grasp(&g)).unwrap();
    assert_eq!(cone.rank, 2);
    assert_eq!(cone.reciprocal_basis.len(), 4);
    // The three normals balance with equal weights: only reciprocal twists.
    assert_eq!(cone.equilibrium, Verdict::Yes);
    assert!(cone.repelling_rays.is_empty());
}

#[test]
fn t2_sphere_three_hard_contacts() {
    for (mu, eps) in [
        (0.1, 0.0488),
        (0.5, 0.2759),
        (1.0, 0.5547),
        (0.01, f64::NAN),
    ] {
        let g = sphere(&[0.0, 120.0, 240.0], ContactModel::Hard, mu, 8);
        assert!(force_closure(&g).unwrap(), "mu {mu}");
        assert_eq!(force_closure_lp(&g).verdict, Verdict::Yes, "mu {mu}");
        assert_eq!(force_closure_socp(&g).verdict, Verdict::Yes, "mu {mu}");
        let e = epsilon_l1(&g).unwrap();
        if eps.is_nan() {
            assert!(e > 0.0);
        } else {
            close(e, eps, 5e-5);
        }
    }
    for (m, eps) in [(4, 0.2579), (16, 0.2849), (64, 0.2874)] {
        let g = sphere(&[0.0, 120.0, 240.0], ContactModel::Hard, 0.5, m);
        close(epsilon_l1(&g).unwrap(), eps, 5e-5);
    }
    let g = sphere(&[0.0, 120.0, 240.0], ContactModel::Hard, 0.5, 8);
    close(volume_l1(&g).unwrap(), 0.07888, 5e-6);
    close(epsilon_linf(&g).unwrap(), 0.6708, 5e-5);
}

#[test]
fn t3_t4_two_antipodal_contacts() {
    let g = sphere(&[0.0, 180.0], ContactModel::Hard, 0.5, 8);
    let lp = force_closure_lp(&g);
    assert_eq!(lp.rank, 5);
    assert_eq!(lp.verdict, Verdict::No);
    assert_eq!(force_closure_socp(&g).verdict, Verdict::No);
    assert!(!force_closure(&g).unwrap());
    assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
    let soft = sphere(&[0.0, 180.0], ContactModel::Soft { torsion: 0.1 }, 0.5, 8);
    assert_eq!(force_closure_lp(&soft).verdict, Verdict::Yes);
    assert_eq!(force_closure_socp(&soft).verdict, Verdict::Yes);
    assert!(force_closure(&soft).unwrap());
    // Soft fingers with |f_t| <= mu f_n and |tau| <= torsion f_n (the product
    // of the two cones): twisting about the contact axis is resisted by
    // torsion alone, so epsilon = torsion / L = 0.1 exactly (scipy/qhull on
    // the same 32 wrenches agrees). The often-quoted 0.0977 belongs to the
    // smaller combined cone |f_t| / mu + |tau| / torsion <= f_n.
    close(epsilon_l1(&soft).unwrap(), 0.1, 1e-12);
}

#[test]
fn t5_contacts_on_one_side_are_not_closed() {
    let g = sphere(&[0.0, 60.0, 120.0], ContactModel::Hard, 0.5, 8);
    let lp = force_closure_lp(&g);
    assert_eq!(lp.rank, 6);
    assert_eq!(lp.verdict, Verdict::No);
    assert_eq!(force_closure_socp(&g).verdict, Verdict::No);
    assert!(!force_closure(&g).unwrap());
    assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
    let g = sphere(&[0.0, 90.0, 180.0], ContactModel::Hard, 0.5, 8);
    assert!(force_closure(&g).unwrap());
    close(epsilon_l1(&g).unwrap(), 0.1325, 5e-5);
}

#[test]
fn t6_cube_face_centres_are_not_form_closed() {
    let g = frictionless(&[
        ([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([0.0, 1.0, 0.0], [0.0, -1.0, 0.0]),
        ([0.0, -1.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
        ([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]),
    ]);
    let fc = form_closure(&g);
    assert_eq!(fc.rank, 3);
    assert_eq!(fc.verdict, Verdict::No);
    assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
}

#[test]
fn t7_seven_contacts_form_close_the_cube() {
    let list = cube_seven();
    let g = frictionless(&list);
    let fc = form_closure(&g);
    assert_eq!(fc.rank, 6);
    assert_eq!(fc.verdict, Verdict::Yes);
    assert!(force_closure(&g).unwrap());
    close(epsilon_l1(&g).unwrap(), 0.0629, 5e-5);
    let cone = compatible_twists(&g.line_screws(), &ScrewScale::of_grasp(&g)).unwrap();
    assert_eq!(cone.equilibrium, Verdict::Yes);
    assert!(cone.reciprocal_basis.is_empty() && cone.repelling_rays.is_empty());
    for drop in 0..7 {
        let mut fewer = list.clone();
        fewer.remove(drop);
        let g = frictionless(&fewer);
        assert_eq!(
            form_closure(&g).verdict,
            Verdict::No,
            "without contact {drop}"
        );
        assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
        // Six contacts leave repelling twists.
        let cone = compatible_twists(&g.line_screws(), &ScrewScale::of_grasp(&g)).unwrap();
        assert!(!cone.repelling_rays.is_empty());
    }
    // With friction mu = 0.3, hard fingers: epsilon 0.2164 (qhull).
    let mut hard = g.clone();
    hard.contacts = frictionless(&list).contacts;
    hard.contacts.iter_mut().for_each(|c| c.mu = 0.3);
    hard.model = ContactModel::Hard;
    close(epsilon_l1(&hard).unwrap(), 0.2164, 5e-5);
}

#[test]
fn t7_prime_moved_contact_breaks_closure() {
    let mut list = cube_seven();
    list[3].0[2] = -0.5;
    let g = frictionless(&list);
    assert_eq!(form_closure(&g).verdict, Verdict::No);
    assert_eq!(epsilon_l1(&g).unwrap(), 0.0);
}

/// Twelve frictionless contacts on the cube [-1, 1]^3 (the `cube-twelve`
/// example), two per face at offset a = 1/2: on x = +-1 at (+-1, +-a, 0), on y = +-1 at (0, +-1, +-a),
/// on z = +-1 at (+-a, 0, +-1).
///
/// By hand: a contact on x = +1 at (1, s a, 0) with normal -x has wrench
/// (-1, 0, 0; 0, 0, s a); on x = -1 it is (1, 0, 0; 0, 0, -s a). So the x
/// faces give the rectangle {(+-1, +-a)} in the (f_x, m_z) plane, and by the
/// cyclic symmetry the y faces the same rectangle in (f_y, m_x), the z faces
/// in (f_z, m_y): three rectangles in mutually orthogonal planes. The hull of
/// their union is their free sum, whose support function is
/// h(u) = max_i |u_i| h_i(u_i / |u_i|) with u_i the part of u in plane i; each
/// rectangle's inradius is r = min(1, a), so the smallest h over unit u is
/// reached with |u_i| = 1/sqrt(3) along each rectangle's nearest edge normal:
/// epsilon = min(1, a) / sqrt(3) = 1 / (2 sqrt 3) = 0.288675...
#[test]
fn twelve_contacts_on_the_cube_by_hand() {
    let a: f64 = 0.5;
    let g = feelgrasp::examples::example("cube-twelve")
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(g.contacts.len(), 12);
    assert_eq!(form_closure(&g).verdict, Verdict::Yes);
    let expected = a.min(1.0) / 3f64.sqrt();
    close(epsilon_l1(&g).unwrap(), expected, 1e-12);
    // Linf: the Minkowski sum of the 12 segments [0, w_i]. In the (f_x, m_z)
    // plane the four segments end at (-1, a), (-1, -a), (1, -a), (1, a);
    // opposite pairs add up to the centred segments [-(1, a), (1, a)] and
    // [-(1, -a), (1, -a)], whose sum is the rhombus with vertices (+-2, 0),
    // (0, +-2a). Its inradius is 2a / sqrt(1 + a^2). The three planes are
    // orthogonal, so the sum is the product of three such rhombi and epsilon
    // is their common inradius: 1 / sqrt(1.25) = 0.894427... for a = 1/2.
    close(
        epsilon_linf(&g).unwrap(),
        2.0 * a / (1.0 + a * a).sqrt(),
        1e-12,
    );
}
