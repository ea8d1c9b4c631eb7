//! The limits of the hull figures: many contacts return promptly with
//! bounded figures and an error naming each, the bounds hold, and a run that
//! finishes under the limits is exact (checked against analytic values).

use std::time::Duration;

use feelgrasp::quality::support::V6;
use feelgrasp::quality::{epsilon_l1_within, volume_within, Budget, Limit, Limits};
use feelgrasp::{analyze, AnalysisOptions, Contact, ContactModel, Grasp, QualityError};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};

/// `k` contacts uniform on the unit sphere, normals to its centre, hard
/// fingers, mu 0.5, 8 edges (seeded).
fn sphere_grasp(k: usize, seed: u64) -> Grasp {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let contacts = (0..k)
        .map(|_| loop {
            let v = Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0f64),
            );
            let r = v.norm();
            if r > 1e-3 && r <= 1.0 {
                let p = v / r;
                break Contact::new(p, -p, 0.5).expect("a unit normal");
            }
        })
        .collect();
    Grasp::new(contacts, ContactModel::Hard, 8, Vector3::zeros(), 1.0)
}

/// The product of three regular `n`-gons of circumradius 1, one in each
/// coordinate plane `(x1, x2)`, `(x3, x4)`, `(x5, x6)`: `n^3` points.
/// Its volume is the cube of the polygon's area, `(n/2 sin(2 pi/n))^3`, and
/// the distance from the origin to its boundary is the polygon's inradius
/// `cos(pi/n)` (each facet is an edge of one polygon times the other two).
fn polygon_product(n: usize) -> Vec<V6> {
    let corner = |k: usize| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64 + 0.1;
        (a.cos(), a.sin())
    };
    let mut points = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let (a, b, c) = (corner(i), corner(j), corner(k));
                points.push(V6::new(a.0, a.1, b.0, b.1, c.0, c.1));
            }
        }
    }
    points
}

fn polygon_area(n: usize) -> f64 {
    n as f64 / 2.0 * (2.0 * std::f64::consts::PI / n as f64).sin()
}

fn facets(max_facets: usize) -> Budget {
    Budget::start(Limits {
        max_facets,
        ..Limits::default()
    })
}

#[test]
fn a_thousand_contacts_return_with_bounded_figures_and_errors() {
    let g = sphere_grasp(1000, 3);
    let r = analyze(&g, &AnalysisOptions::default());
    // Epsilon L1 needs only the hull near the origin: exact, and near the
    // value of the continuous sphere grasp (below 1 / sqrt(2) for any).
    let eps = r.epsilon_l1.flatten().expect("epsilon L1 is exact");
    assert!(eps > 0.3 && eps < 0.71, "{eps}");
    assert!(r.epsilon_l1_bounds.is_none());
    // The whole hull of 8 000 wrenches is past the limits: null, bounds, and
    // an error naming the figure and the limit.
    assert_eq!(r.volume_l1, Some(None));
    let [lo, hi] = r.volume_l1_bounds.expect("volume bounds");
    assert!(lo > 0.0 && lo < hi && hi.is_finite(), "{lo} {hi}");
    let named = |name: &str| {
        r.errors
            .iter()
            .find(|e| e.starts_with(&format!("{name}: ")))
            .cloned()
    };
    let volume_error = named("volume_l1").expect("an error for the volume");
    assert!(volume_error.contains("limit of"), "{volume_error}");
    // Epsilon Linf: exact or bounded, never missing without a reason.
    match (r.epsilon_linf, r.epsilon_linf_bounds) {
        (Some(Some(v)), None) => assert!(v > 0.0),
        (Some(None), Some([lo, hi])) => {
            assert!(0.0 < lo && lo <= hi, "{lo} {hi}");
            assert!(named("epsilon_linf").unwrap().contains("limit of"));
        }
        other => panic!("epsilon_linf: {other:?}"),
    }
    // The combinatorial screw figures are refused by name, the rest is there.
    assert_eq!(r.repelling_rays, Some(None));
    assert!(named("repelling_rays").is_some());
    assert_eq!(r.reciprocal.as_ref().map(Option::is_some), Some(true));
    assert_eq!(r.force_closure, Some(feelgrasp::closure::Verdict::Yes));
    assert!(r.sigma_min.is_some() && r.force_closure_exact.is_some());
    assert_eq!(r.contacts.len(), 1000);
}

#[test]
fn more_contacts_than_the_pairwise_limit_list_no_pairs() {
    let k = feelgrasp::analysis::MAX_PAIRWISE_CONTACTS + 1;
    let g = sphere_grasp(k, 5);
    let opts = AnalysisOptions {
        screw: true,
        ..AnalysisOptions::none()
    };
    let r = analyze(&g, &opts);
    assert_eq!(r.reciprocal, Some(None));
    assert_eq!(r.contrary_pairs, Some(None));
    for name in ["reciprocal: ", "contrary_pairs: "] {
        assert!(
            r.errors.iter().any(|e| e.starts_with(name)),
            "{:?}",
            r.errors
        );
    }
    // Eq. (4) is still decided without the list: false here, since the
    // exact product of two unit lines, g = (p2 - p1) . (n2 x n1), is zero
    // for any two contacts on the sphere (their normals meet at its centre).
    let c = &g.contacts;
    let g01 = (c[1].point - c[0].point).dot(&c[1].normal.cross(&c[0].normal));
    assert!(g01.abs() < 1e-12, "{g01}");
    assert_eq!(r.mutually_contrary, Some(false));
}

#[test]
fn a_product_of_polygons_is_exact_under_the_limits() {
    // 512 points, a hull with many coplanar points: the exact values.
    let points = polygon_product(8);
    let volume = volume_within(&points, &Budget::default()).unwrap();
    let expected = polygon_area(8).powi(3);
    assert!(
        (volume - expected).abs() < 1e-9 * expected,
        "{volume} {expected}"
    );
    let eps = epsilon_l1_within(&points, &Budget::default()).unwrap();
    let inradius = (std::f64::consts::PI / 8.0).cos();
    assert!((eps - inradius).abs() < 1e-9, "{eps} {inradius}");
}

#[test]
fn stopped_figures_bracket_the_exact_value() {
    let points = polygon_product(7);
    let volume = polygon_area(7).powi(3);
    let inradius = (std::f64::consts::PI / 7.0).cos();
    for max_facets in [0, 10, 100, 1000, 10_000] {
        match volume_within(&points, &facets(max_facets)) {
            Err(QualityError::Stopped {
                limit,
                lower,
                upper,
            }) => {
                assert_eq!(limit, Limit::Facets(max_facets));
                assert!(lower <= volume * (1.0 + 1e-9), "{lower} > {volume}");
                assert!(upper >= volume * (1.0 - 1e-9), "{upper} < {volume}");
            }
            other => panic!("{max_facets} facets: {other:?}"),
        }
    }
    for max_facets in [0, 20, 200, 2000] {
        match epsilon_l1_within(&points, &facets(max_facets)) {
            Err(QualityError::Stopped { lower, upper, .. }) => {
                assert!(lower <= inradius + 1e-9 && upper >= inradius - 1e-9);
                assert!(lower >= 0.0 && upper.is_finite());
            }
            Ok(eps) => assert!((eps - inradius).abs() < 1e-9),
            Err(e) => panic!("{e}"),
        }
    }
    // The work limit stops the volume the same way.
    let budget = Budget::start(Limits {
        max_work: 10_000,
        ..Limits::default()
    });
    match volume_within(&points, &budget) {
        Err(QualityError::Stopped {
            limit,
            lower,
            upper,
        }) => {
            assert_eq!(limit, Limit::Work(10_000));
            assert!(lower <= volume && volume <= upper);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_zero_time_limit_stops_every_hull_figure_and_keeps_the_rest() {
    let g = sphere_grasp(40, 9);
    let opts = AnalysisOptions {
        limits: Limits {
            time_limit: Some(Duration::ZERO),
            ..Limits::default()
        },
        ..AnalysisOptions::default()
    };
    let r = analyze(&g, &opts);
    let exact = analyze(&g, &AnalysisOptions::default());
    for (name, value, bounds, reference) in [
        (
            "epsilon_l1",
            r.epsilon_l1,
            r.epsilon_l1_bounds,
            exact.epsilon_l1,
        ),
        (
            "epsilon_linf",
            r.epsilon_linf,
            r.epsilon_linf_bounds,
            exact.epsilon_linf,
        ),
        (
            "volume_l1",
            r.volume_l1,
            r.volume_l1_bounds,
            exact.volume_l1,
        ),
    ] {
        assert_eq!(value, Some(None), "{name}");
        let [lo, hi] = bounds.unwrap_or_else(|| panic!("{name}: no bounds"));
        let v = reference.flatten().unwrap();
        assert!(
            lo <= v * (1.0 + 1e-9) && v <= hi * (1.0 + 1e-9),
            "{name}: {lo} {v} {hi}"
        );
        let e = r.errors.iter().find(|e| e.starts_with(name)).unwrap();
        assert!(e.contains("the time limit of 0 s"), "{e}");
    }
    // A positive lower bound of epsilon still proves force closure.
    assert_eq!(r.force_closure, exact.force_closure);
    assert_eq!(r.sigma_min, exact.sigma_min);
    assert_eq!(r.rank, exact.rank);
}

#[test]
fn the_report_echoes_the_grasp_with_its_defaults() {
    let spec: feelgrasp::GraspSpec = serde_json::from_str(
        r#"{"contacts":[{"point":[1,0,0],"normal":[-2,0,0]},{"point":[-1,0,0],"normal":[1,0,0],"mu":0.2}],
            "model":"soft","torsion":0.1}"#,
    )
    .unwrap();
    let g = spec.build().unwrap();
    let r = analyze(&g, &AnalysisOptions::none());
    let echo = serde_json::to_value(&r).unwrap();
    assert_eq!(
        echo["contacts"][0]["normal"],
        serde_json::json!([-1.0, 0.0, 0.0])
    );
    assert_eq!(echo["contacts"][0]["mu"], 0.5);
    assert_eq!(echo["contacts"][1]["mu"], 0.2);
    assert_eq!(echo["model"], "soft");
    assert_eq!(echo["torsion"], 0.1);
    assert_eq!(echo["edges"], 8);
    assert_eq!(echo["center"], serde_json::json!([0.0, 0.0, 0.0]));
    assert_eq!(echo["torque_scale"], 1.0);
    // Read back as input, the echo is the same grasp.
    let mut back = serde_json::Map::new();
    for key in [
        "contacts",
        "mu",
        "edges",
        "model",
        "torsion",
        "center",
        "torque_scale",
    ] {
        back.insert(key.into(), echo[key].clone());
    }
    let again: feelgrasp::GraspSpec = serde_json::from_value(back.into()).unwrap();
    assert_eq!(again.build().unwrap(), g);
}
