//! Building grasps from untrusted input never panics, and every refusal
//! names the field at fault.

use feelgrasp::grasp::{ContactSpec, GraspSpec, MAX_EDGES, MAX_PRIMITIVE_WRENCHES};
use proptest::prelude::*;

fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0..10.0f64,
        Just(0.0),
        Just(-0.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e-300),
        Just(1e300),
    ]
}

fn spec() -> impl Strategy<Value = GraspSpec> {
    let contact = (
        prop::array::uniform3(any_number()),
        prop::array::uniform3(any_number()),
        prop::option::of(any_number()),
    )
        .prop_map(|(point, normal, mu)| ContactSpec { point, normal, mu });
    (
        prop::collection::vec(contact, 0..5),
        prop::option::of(any_number()),
        prop::option::of(any_number()),
        prop::option::of(prop::sample::select(vec![
            "hard",
            "soft",
            "frictionless",
            "glue",
        ])),
        prop::option::of(any_number()),
        prop::option::of(prop::array::uniform3(any_number())),
        prop::option::of(any_number()),
    )
        .prop_map(
            |(contacts, mu, edges, model, torsion, center, torque_scale)| GraspSpec {
                contacts,
                mu,
                edges,
                model: model.map(str::to_string),
                torsion,
                center,
                torque_scale,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    #[test]
    fn build_refuses_with_a_field_or_analyses_without_panic(s in spec()) {
        match s.build() {
            Ok(g) => {
                prop_assert!(g.torque_scale > 0.0 && g.torque_scale.is_finite());
                prop_assert!(g.edges >= 3 && g.edges <= MAX_EDGES);
                // Every number the closure and quality code start from is finite.
                for w in g.all_primitive_wrenches() {
                    prop_assert!(w.iter().all(|x| x.is_finite()), "{:?}", w);
                }
                prop_assert!(g.grasp_matrix().iter().all(|x| x.is_finite()));
                let opts = feelgrasp::AnalysisOptions { volume_l1: false, ..Default::default() };
                let _ = feelgrasp::analyze(&g, &opts);
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("field `"), "{}", msg);
            }
        }
    }
}

fn contact(point: [f64; 3], normal: [f64; 3]) -> ContactSpec {
    ContactSpec {
        point,
        normal,
        mu: None,
    }
}

/// Three hard fingers 120 degrees apart on the equator of a sphere of
/// radius `r`: force-closed with mu 0.5.
fn tripod(r: f64) -> GraspSpec {
    let contacts = (0..3)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            let p = [r * a.cos(), r * a.sin(), 0.0];
            contact(p, [-a.cos(), -a.sin(), 0.0])
        })
        .collect();
    GraspSpec {
        contacts,
        ..Default::default()
    }
}

fn refusal(s: &GraspSpec) -> String {
    s.build().expect_err("should be refused").to_string()
}

/// Coordinates whose distances overflow (1e154 squared is beyond double
/// precision) are refused naming the contact, instead of an infinite torque
/// scale and a "not force-closed" verdict.
#[test]
fn coordinates_that_would_overflow_are_refused_naming_the_contact() {
    let e = refusal(&tripod(1e154));
    assert!(e.contains("field `contacts[0].point`"), "{e}");
    assert!(e.contains("1e154"), "{e}");
    let mut s = tripod(1.0);
    s.contacts[2].point[1] = -3e9;
    let e = refusal(&s);
    assert!(e.contains("field `contacts[2].point`"), "{e}");
    let mut s = tripod(1.0);
    s.center = Some([0.0, 0.0, 2e9]);
    assert!(refusal(&s).contains("field `center`"));
}

/// Within the limits a grasp is scale invariant with the default torque
/// scale: the tripod of radius 1e8 m has the wrenches, verdict and epsilon
/// of the unit tripod.
#[test]
fn large_but_accepted_grasps_are_scale_invariant() {
    let opts = feelgrasp::AnalysisOptions::default();
    let small = feelgrasp::analyze(&tripod(1.0).build().unwrap(), &opts);
    let g = tripod(1e8).build().unwrap();
    assert!((g.torque_scale / 1e8 - 1.0).abs() < 1e-12);
    let big = feelgrasp::analyze(&g, &opts);
    let (a, b) = (
        serde_json::to_value(&small).unwrap(),
        serde_json::to_value(&big).unwrap(),
    );
    assert_eq!(a["force_closure"], true);
    assert_eq!(b["force_closure"], true);
    let (ea, eb) = (
        a["epsilon_l1"].as_f64().unwrap(),
        b["epsilon_l1"].as_f64().unwrap(),
    );
    assert!(ea > 0.0 && (ea - eb).abs() < 1e-9, "{ea} vs {eb}");
}

/// A normal given with huge components is a direction, not a zero vector.
#[test]
fn huge_normals_are_directions() {
    let mut s = tripod(1.0);
    s.contacts[0].normal = [-1e300, 0.0, 0.0];
    let g = s.build().unwrap();
    assert_eq!(g.contacts[0].normal, nalgebra::Vector3::new(-1.0, 0.0, 0.0));
    s.contacts[0].normal = [0.0, 0.0, 0.0];
    assert!(refusal(&s).contains("field `contacts[0].normal` is a zero vector"));
}

/// The message states the real bounds of `edges`, and the bound holds.
#[test]
fn edges_message_states_the_bounds() {
    let mut s = tripod(1.0);
    s.edges = Some(1e9);
    let e = refusal(&s);
    assert!(
        e.contains("from 3 to 64") && e.contains("1000000000"),
        "{e}"
    );
    s.edges = Some(MAX_EDGES as f64);
    assert_eq!(s.build().unwrap().edges, 64);
    s.edges = Some(MAX_EDGES as f64 + 1.0);
    assert!(refusal(&s).contains("field `edges`"));
}

/// Contacts times wrenches per contact is bounded, so that no grasp file
/// can make the analysis exhaust memory.
#[test]
fn primitive_wrench_count_is_bounded() {
    let many = |n: usize, model: &str, edges: f64| GraspSpec {
        contacts: (0..n)
            .map(|i| contact([i as f64 * 1e-3, 0.0, 0.0], [0.0, 0.0, 1.0]))
            .collect(),
        edges: Some(edges),
        model: Some(model.into()),
        torsion: Some(0.01),
        ..Default::default()
    };
    let per = MAX_PRIMITIVE_WRENCHES / 8;
    assert!(many(per, "hard", 8.0).build().is_ok());
    let e = refusal(&many(per + 1, "hard", 8.0));
    assert!(
        e.contains("fields `contacts` and `edges`") && e.contains(&(8 * (per + 1)).to_string()),
        "{e}"
    );
    // Soft fingers with torsion have two wrenches per edge.
    assert!(many(per / 2, "soft", 8.0).build().is_ok());
    assert!(refusal(&many(per / 2 + 1, "soft", 8.0)).contains(&(16 * (per / 2 + 1)).to_string()));
    assert!(many(MAX_PRIMITIVE_WRENCHES, "frictionless", 8.0)
        .build()
        .is_ok());
}

/// Friction and the torque scale out of all proportion are refused, naming
/// the field.
#[test]
fn friction_and_torque_scale_out_of_scale_are_refused() {
    let mut s = tripod(1.0);
    s.mu = Some(1e5);
    assert!(refusal(&s).contains("field `mu`"));
    let mut s = tripod(1.0);
    s.contacts[1].mu = Some(2e3);
    assert!(refusal(&s).contains("field `contacts[1].mu`"));
    for l in [1e-9, 1e9] {
        let mut s = tripod(1.0);
        s.torque_scale = Some(l);
        let e = refusal(&s);
        assert!(
            e.contains("field `torque_scale`") && e.contains("].point lies"),
            "{e}"
        );
    }
    let mut s = tripod(1.0);
    s.torque_scale = Some(1e-5);
    assert!(s.build().is_ok());
    s.model = Some("soft".into());
    s.torsion = Some(100.0);
    assert!(refusal(&s).contains("field `torsion`"));
}
