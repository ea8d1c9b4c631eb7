//! The internal forces of three hard fingers are returned only once
//! confirmed from first principles (net wrench zero, each force strictly
//! inside its pyramid).

use feelgrasp::closure::three_contact::confirms_internal_forces;
use feelgrasp::closure::{three_contact_internal_forces, ThreeContact};
use feelgrasp::Contact;
use nalgebra::Vector3;

type V = Vector3<f64>;

#[test]
fn three_contact_internal_forces_are_returned_only_when_confirmed() {
    // Just past the friction at which these three contacts become
    // force-closed, the nearest-point search used to stop at a tiny iterate
    // outside the cones and returned it: its forces leave contact 1's
    // pyramid by almost their own size. They are now refused.
    let p = [
        V::new(
            -0.22087704194020052,
            -0.9504613229685418,
            0.21871581077881957,
        ),
        V::new(-0.6808878596480573, -0.5247429595466737, 0.5109173602355722),
        V::new(0.9340513687859207, -0.07568661232196104, 0.3490266138625723),
    ];
    let n = [
        V::new(-0.59839308951228, 0.7031365880204112, -0.3840893763318159),
        V::new(
            0.43544713661088397,
            0.24121245191751794,
            -0.8672959957576889,
        ),
        V::new(-0.7357438845065429, 0.6567703602693233, 0.16532885496163774),
    ];
    let at = |mu: f64| -> Vec<Contact> {
        (0..3)
            .map(|i| Contact::new(p[i], n[i], mu).expect("a valid contact"))
            .collect()
    };
    let marginal = at(1.3561500554217492);
    match three_contact_internal_forces(&marginal, 8) {
        Ok(f) => assert!(confirms_internal_forces(&marginal, &f, 8), "{f:?}"),
        Err(e) => assert_eq!(e, ThreeContact::Undecided),
    }
    // Every answer near that friction is confirmed or refused, and well
    // inside (more friction) forces come back confirmed.
    for k in 0..200 {
        let mu = 1.356150055 + (k as f64 - 100.0) * 1e-11;
        if let Ok(f) = three_contact_internal_forces(&at(mu), 8) {
            assert!(confirms_internal_forces(&at(mu), &f, 8), "mu {mu}: {f:?}");
        }
    }
    let f = three_contact_internal_forces(&at(1.6), 8).unwrap();
    assert!(confirms_internal_forces(&at(1.6), &f, 8));
}

#[test]
fn the_confirmation_refuses_forces_off_balance_or_on_a_cone_side() {
    // Independent of the wedge construction: three contacts on an
    // equilateral triangle, normals toward the centre, squeezed equally.
    let contacts: Vec<Contact> = (0..3)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            let p = V::new(a.cos(), a.sin(), 0.0);
            Contact::new(p, -p, 0.5).expect("a unit normal")
        })
        .collect();
    let squeeze = [0, 1, 2].map(|i| -contacts[i].point);
    assert!(confirms_internal_forces(&contacts, &squeeze, 8));
    // Off balance.
    let mut off = squeeze;
    off[0] *= 1.01;
    assert!(!confirms_internal_forces(&contacts, &off, 8));
    // Zero forces are not strictly inside anything.
    assert!(!confirms_internal_forces(&contacts, &[V::zeros(); 3], 8));
    // A balanced triple of forces outside the cones: pulling.
    let pull = squeeze.map(|f| -f);
    assert!(!confirms_internal_forces(&contacts, &pull, 8));
}
