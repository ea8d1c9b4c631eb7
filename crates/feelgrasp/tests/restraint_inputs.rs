//! Bad input to the restraint engine: constructors refuse zero and
//! non-finite input, and every singular value decomposition answers (an
//! error or an unknown verdict, never a hang or NaN passed on).

use feelgrasp::closure::{compatible_twists, equilibrium, form_closure, ScrewScale, Verdict};
use feelgrasp::contact::ContactError;
use feelgrasp::linalg::{rank, row_and_null_space, singular_values, LinalgError};
use feelgrasp::screw::{contact_screw, Screw, ScrewError};
use feelgrasp::{analyze, AnalysisOptions, Contact, ContactModel, Grasp, QualityError};
use nalgebra::{DMatrix, UnitQuaternion, Vector3};

type V3 = Vector3<f64>;

// ---------------------------------------------------------------------------
// Constructors

#[test]
fn contact_new_refuses_zero_and_non_finite_input() {
    let p = V3::new(0.1, 0.2, 0.3);
    let n = V3::new(0.0, 0.0, -1.0);
    assert!(matches!(
        Contact::new(p, V3::zeros(), 0.5),
        Err(ContactError::ZeroNormal { .. })
    ));
    assert!(matches!(
        Contact::new(p, V3::new(1e-13, 0.0, 0.0), 0.5),
        Err(ContactError::ZeroNormal { .. })
    ));
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(
            Contact::new(p, V3::new(bad, 0.0, 1.0), 0.5),
            Err(ContactError::NonFinite { what: "normal" })
        );
        assert_eq!(
            Contact::new(V3::new(0.0, bad, 0.0), n, 0.5),
            Err(ContactError::NonFinite { what: "point" })
        );
        assert_eq!(
            Contact::new(p, n, bad),
            Err(ContactError::NonFinite { what: "mu" })
        );
    }
    assert_eq!(
        Contact::new(p, n, -0.1),
        Err(ContactError::NegativeFriction { value: -0.1 })
    );
    // A long normal is a direction like any other: normalised, no overflow.
    let c = Contact::new(p, V3::new(0.0, 3e300, -4e300), 0.0).unwrap();
    assert!((c.normal - V3::new(0.0, 0.6, -0.8)).norm() < 1e-15);
    let err = Contact::new(p, V3::zeros(), 0.5).unwrap_err().to_string();
    assert!(err.contains("normal"), "{err}");
}

#[test]
fn contact_screws_and_lines_refuse_zero_and_non_finite_input() {
    let p = V3::new(1.0, 0.0, 0.0);
    assert!(matches!(
        contact_screw(&p, &V3::zeros(), 1.0),
        Err(ScrewError::ZeroDirection { what: "normal", .. })
    ));
    assert_eq!(
        contact_screw(&p, &V3::new(f64::NAN, 0.0, 1.0), 1.0),
        Err(ScrewError::NonFinite { what: "normal" })
    );
    assert_eq!(
        contact_screw(&V3::new(f64::INFINITY, 0.0, 0.0), &V3::z(), 1.0),
        Err(ScrewError::NonFinite { what: "point" })
    );
    assert_eq!(
        contact_screw(&p, &V3::z(), f64::NAN),
        Err(ScrewError::NonFinite { what: "magnitude" })
    );
    assert!(Screw::line(p, V3::new(0.0, 1e-14, 0.0)).is_err());
    assert!(Screw::line(V3::new(f64::NAN, 0.0, 0.0), V3::z()).is_err());
    // A valid call: the normal is normalised, N = F (n; p x n).
    let n = contact_screw(&p, &V3::new(0.0, 0.0, 5.0), 2.0).unwrap();
    assert_eq!(n.s, V3::new(0.0, 0.0, 2.0));
    assert_eq!(n.s0, V3::new(0.0, -2.0, 0.0));
    assert!(ScrewScale::new(V3::zeros(), -1.0).is_err());
}

// ---------------------------------------------------------------------------
// Singular value decompositions

#[test]
fn decompositions_of_non_finite_matrices_are_errors() {
    for bad in [f64::NAN, f64::INFINITY] {
        let mut m = DMatrix::from_fn(6, 7, |i, j| (i as f64) - 0.5 * (j as f64));
        m[(2, 4)] = bad;
        let expected = LinalgError::NonFinite {
            rows: 6,
            cols: 7,
            row: 2,
            col: 4,
        };
        assert_eq!(rank(&m), Err(expected.clone()));
        assert_eq!(singular_values(&m), Err(expected.clone()));
        assert_eq!(row_and_null_space(&m).err(), Some(expected));
    }
}

#[test]
fn decompositions_of_huge_range_matrices_answer() {
    // diag(1e300, 1, 1e-300, 0, 1e-200, 1e200): the singular values are the
    // absolute diagonal; relative to 1e300 only 1e300 itself is above 1e-9,
    // so the rank is 1.
    let d = [1e300, 1.0, -1e-300, 0.0, 1e-200, 1e200];
    let m = DMatrix::from_fn(6, 6, |i, j| if i == j { d[i] } else { 0.0 });
    let s = singular_values(&m).unwrap();
    assert_eq!(s.len(), 6);
    for (a, b) in s.iter().zip([1e300, 1e200]) {
        assert!((a - b).abs() <= 1e-12 * b, "{s:?}");
    }
    // Relative to the largest, double precision resolves nothing below about
    // 1e-16 of it: those come back as tiny or zero, never NaN.
    assert!(
        s[2..].iter().all(|&x| (0.0..=1e-15 * 1e300).contains(&x)),
        "{s:?}"
    );
    assert_eq!(rank(&m), Ok(1));
    let (row, null) = row_and_null_space(&m).unwrap();
    assert_eq!((row.len(), null.len()), (1, 5));
    assert!((row[0][0].abs() - 1.0).abs() < 1e-12);
    // The same spread mixed by rotations: entries from 1e-300 to 1e300.
    let q = rotation_matrix(0.3, -1.2, 0.7);
    let mut m = DMatrix::zeros(6, 6);
    m.view_mut((0, 0), (3, 3))
        .copy_from(&(q * nalgebra::Matrix3::from_diagonal(&V3::new(1e300, 1e-300, 1.0))));
    m.view_mut((3, 3), (3, 3)).copy_from(&q);
    let s = singular_values(&m).unwrap();
    assert!((s[0] - 1e300).abs() <= 1e-12 * 1e300, "{s:?}");
    assert_eq!(rank(&m), Ok(1));
}

/// A rotation matrix from Euler angles.
fn rotation_matrix(r: f64, p: f64, y: f64) -> nalgebra::Matrix3<f64> {
    *UnitQuaternion::from_euler_angles(r, p, y)
        .to_rotation_matrix()
        .matrix()
}

#[test]
fn screw_analysis_of_non_finite_screws_is_unknown_not_a_hang() {
    let nan = Screw::new(V3::new(f64::NAN, 0.0, 1.0), V3::zeros());
    let screws = [nan, Screw::line(V3::x(), V3::y()).unwrap()];
    let scale = ScrewScale::of_points(&[V3::zeros(), V3::x()]);
    assert!(matches!(
        compatible_twists(&screws, &scale),
        Err(QualityError::Decomposition(LinalgError::NonFinite { .. }))
    ));
    assert_eq!(equilibrium(&screws, &scale), Verdict::Unknown);
    // A hand-built grasp with an overflowing contact point: the wrenches are
    // infinite, form closure is unknown rather than a hang or a "no".
    let contacts = vec![
        Contact::new_unchecked(
            V3::new(f64::MAX, f64::MAX, 0.0),
            V3::new(1.0, -1.0, 0.3),
            0.0,
        ),
        Contact::new_unchecked(V3::x(), -V3::x(), 0.0),
    ];
    let g = Grasp::new(contacts, ContactModel::Frictionless, 8, V3::zeros(), 1.0);
    assert_eq!(form_closure(&g).verdict, Verdict::Unknown);
}

/// The analysis report of a grasp whose wrenches overflow: the figures that
/// need a decomposition say why they are missing; nothing hangs.
#[test]
fn analysis_of_an_overflowing_grasp_reports_errors() {
    let contacts = vec![
        Contact::new_unchecked(
            V3::new(f64::MAX, f64::MAX, 0.0),
            V3::new(1.0, -1.0, 0.3),
            0.0,
        ),
        Contact::new_unchecked(V3::x(), -V3::x(), 0.0),
        Contact::new_unchecked(V3::y(), -V3::y(), 0.0),
    ];
    let g = Grasp::new(contacts, ContactModel::Frictionless, 8, V3::zeros(), 1.0);
    let options = AnalysisOptions {
        screw: true,
        rank: true,
        sigma: true,
        form_closure: true,
        force_closure: false,
        exact_cone: false,
        contact_plane: false,
        epsilon_l1: false,
        epsilon_linf: false,
        volume_l1: false,
        twist: None,
        limits: Default::default(),
    };
    let out = analyze(&g, &options);
    assert_eq!(out.rank, None);
    assert_eq!(out.singular_values, None);
    assert_eq!(out.repelling_rays, Some(None));
    assert_eq!(out.equilibrium, Some(Verdict::Unknown));
    assert_eq!(out.form_closure, Some(Verdict::Unknown));
    for figure in ["rank:", "singular_values:", "repelling_rays:"] {
        assert!(
            out.errors
                .iter()
                .any(|e| e.starts_with(figure) && e.contains("not finite")),
            "{figure} {:?}",
            out.errors
        );
    }
}
