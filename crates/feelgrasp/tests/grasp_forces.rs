//! Grasp forces (the SOCP of `closure::grasp_forces` and its hand-side
//! coupling) against analytic answers, first principles, invariances and
//! the force-closure SOCP.

use feelgrasp::closure::grasp_forces::{
    grasp_forces, ContactForce, ForceContact, ForceError, ForceProblem, ForceVerdict,
};
use feelgrasp::closure::{force_closure_socp, Verdict};
use feelgrasp::hand::force_feasibility::{
    hand_grasp_forces, HandContact, HandForceProblem, HandForces,
};
use feelgrasp::hand::{FingerForce, Pamh};
use feelgrasp::{grasp::default_torque_scale, Contact, ContactModel, Grasp};
use nalgebra::{DMatrix, Rotation3, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type V = Vector3<f64>;
const G: f64 = 9.81;

fn contact(point: V, normal: V, mu: f64, torsion: f64) -> ForceContact {
    ForceContact {
        point,
        normal: normal.normalize(),
        mu,
        torsion,
    }
}

/// Weight `m g` along `-z` at the origin, the reference.
fn weight(m: f64) -> Vector6<f64> {
    Vector6::new(0.0, 0.0, -m * G, 0.0, 0.0, 0.0)
}

fn margin(v: ForceVerdict) -> f64 {
    match v {
        ForceVerdict::Feasible { margin } => margin,
        other => panic!("not feasible: {other:?}"),
    }
}

/// Checks the forces from first principles: the net wrench with the
/// external one vanishes within 1e-8, each force lies in its exact cone
/// with its normal force in the limits, the torsion within its bound; and
/// returns the margin recomputed from them.
fn verify(p: &ForceProblem, forces: &[ContactForce]) -> f64 {
    assert_eq!(forces.len(), p.contacts.len());
    let mut net_f = V::new(p.external[0], p.external[1], p.external[2]);
    let mut net_m = V::new(p.external[3], p.external[4], p.external[5]);
    let mut t = f64::INFINITY;
    for (c, f) in p.contacts.iter().zip(forces) {
        let n = c.normal.normalize();
        net_f += f.force;
        net_m += (c.point - p.reference).cross(&f.force) + n * f.torsion;
        let f_n = f.force.dot(&n);
        assert!((f_n - f.normal).abs() < 1e-12 * p.max_normal);
        let f_t = (f.force - n * f_n).norm();
        assert!(f_t <= c.mu * f_n + 1e-12, "{f_t} > {} {f_n}", c.mu);
        assert!(f.torsion.abs() <= c.torsion * f_n + 1e-12);
        assert!(f_n >= p.min_normal - 1e-12 && f_n <= p.max_normal + 1e-12);
        t = t.min(f_n - p.min_normal).min(p.max_normal - f_n);
        if c.mu > 0.0 {
            t = t.min(f_n - f_t / c.mu);
        }
        if c.torsion > 0.0 {
            t = t.min(f_n - f.torsion.abs() / c.torsion);
        }
    }
    assert!(
        net_f.norm() < 1e-8 && net_m.norm() < 1e-8,
        "{net_f} {net_m}"
    );
    t
}

#[test]
fn antipodal_squeeze_holds_the_weight_above_mg_over_2mu() {
    // Two fingers on a 5 cm sphere at +-x, squeezing horizontally, holding
    // 0.2 kg against gravity: each carries m g / 2 by friction, so each
    // needs f_n >= m g / (2 mu). With at most F per finger the best margin
    // is (F - m g / (2 mu)) / 2 (f_n at the middle of [m g/(2 mu), F]),
    // soft or hard.
    let (r, m, mu) = (0.05, 0.2, 0.5);
    let need = m * G / (2.0 * mu);
    for torsion in [0.0, 0.01] {
        let contacts = vec![
            contact(V::new(r, 0.0, 0.0), -V::x(), mu, torsion),
            contact(V::new(-r, 0.0, 0.0), V::x(), mu, torsion),
        ];
        for f_max in [1.05 * need, 1.5 * need, 4.0 * need] {
            let p = ForceProblem {
                contacts: contacts.clone(),
                reference: V::zeros(),
                external: weight(m),
                min_normal: 0.1,
                max_normal: f_max,
            };
            let ans = grasp_forces(&p).unwrap();
            let t = margin(ans.verdict);
            assert!((t - (f_max - need) / 2.0).abs() < 1e-6 * need, "{t}");
            assert!((verify(&p, &ans.forces) - t).abs() < 1e-12 * need);
        }
        for f_max in [0.5 * need, 0.95 * need] {
            let p = ForceProblem {
                contacts: contacts.clone(),
                reference: V::zeros(),
                external: weight(m),
                min_normal: 0.1,
                max_normal: f_max,
            };
            let ans = grasp_forces(&p).unwrap();
            assert_eq!(ans.verdict, ForceVerdict::Infeasible);
            assert!(ans.forces.is_empty());
        }
    }
}

#[test]
fn three_fingers_on_the_equator_need_mg_over_3mu() {
    // Three contacts 120 degrees apart on the equator, weight along the
    // axis: each carries f_t = m g / 3 upward, so f_n >= m g / (3 mu), and
    // the best margin with at most F is (F - m g / (3 mu)) / 2.
    let (r, m, mu) = (0.04, 0.3, 0.4);
    let need = m * G / (3.0 * mu);
    let contacts: Vec<ForceContact> = (0..3)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            let p = V::new(a.cos(), a.sin(), 0.0) * r;
            contact(p, -p, mu, 0.0)
        })
        .collect();
    for (f_max, feasible) in [(0.9 * need, false), (1.2 * need, true), (3.0 * need, true)] {
        let p = ForceProblem {
            contacts: contacts.clone(),
            reference: V::zeros(),
            external: weight(m),
            min_normal: 0.05,
            max_normal: f_max,
        };
        let ans = grasp_forces(&p).unwrap();
        if feasible {
            let t = margin(ans.verdict);
            assert!((t - (f_max - need) / 2.0).abs() < 1e-6 * need, "{t}");
            verify(&p, &ans.forces);
            for f in &ans.forces {
                // Each tangential force carries a third of the weight.
                assert!((f.force.z - m * G / 3.0).abs() < 1e-6 * m * G);
            }
        } else {
            assert_eq!(ans.verdict, ForceVerdict::Infeasible);
        }
    }
}

#[test]
fn a_wrench_the_contacts_cannot_span_is_infeasible() {
    // Two frictionless fingers along x cannot hold any weight.
    let contacts = vec![
        contact(V::new(0.05, 0.0, 0.0), -V::x(), 0.0, 0.0),
        contact(V::new(-0.05, 0.0, 0.0), V::x(), 0.0, 0.0),
    ];
    let mut p = ForceProblem {
        contacts,
        reference: V::zeros(),
        external: weight(0.1),
        min_normal: 0.1,
        max_normal: 10.0,
    };
    assert_eq!(grasp_forces(&p).unwrap().verdict, ForceVerdict::Infeasible);
    // ... but they squeeze: f_n in [0.1, 10], best margin (10 - 0.1) / 2.
    p.external = Vector6::zeros();
    let ans = grasp_forces(&p).unwrap();
    assert!((margin(ans.verdict) - 4.95).abs() < 1e-6);
    verify(&p, &ans.forces);
}

fn random_contacts(rng: &mut ChaCha8Rng, k: usize, soft: bool) -> Vec<ForceContact> {
    (0..k)
        .map(|_| {
            let p = loop {
                let v = V::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                );
                if v.norm() > 0.2 && v.norm() < 1.0 {
                    break v.normalize() * 0.05;
                }
            };
            let tilt = V::new(
                rng.gen_range(-0.5..0.5),
                rng.gen_range(-0.5..0.5),
                rng.gen_range(-0.5..0.5),
            );
            let torsion = if soft { 0.005 } else { 0.0 };
            contact(
                p,
                (-p.normalize() + tilt).normalize(),
                rng.gen_range(0.2..1.0),
                torsion,
            )
        })
        .collect()
}

fn random_wrench(rng: &mut ChaCha8Rng, force: f64, moment: f64) -> Vector6<f64> {
    Vector6::from_fn(|r, _| rng.gen_range(-1.0..1.0) * if r < 3 { force } else { moment })
}

#[test]
fn forces_balance_sit_in_their_cones_and_do_not_depend_on_frame_or_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut feasible = 0;
    for trial in 0..60 {
        let k = 2 + trial % 4;
        let p = ForceProblem {
            contacts: random_contacts(&mut rng, k, trial % 2 == 0),
            reference: V::new(0.0, 0.0, 0.01),
            external: random_wrench(&mut rng, 1.0, 0.02),
            min_normal: 0.2,
            max_normal: 20.0,
        };
        let ans = grasp_forces(&p).unwrap();
        // A rigid motion of everything, wrench included.
        let rot = Rotation3::from_scaled_axis(V::new(0.3, -1.1, 0.7) * (1.0 + trial as f64 * 0.1));
        let shift = V::new(0.4, -0.2, 1.5);
        let moved = ForceProblem {
            contacts: p
                .contacts
                .iter()
                .map(|c| contact(rot * c.point + shift, rot * c.normal, c.mu, c.torsion))
                .collect(),
            reference: rot * p.reference + shift,
            external: {
                let f = rot * p.external.fixed_rows::<3>(0);
                let m = rot * p.external.fixed_rows::<3>(3);
                Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
            },
            ..p.clone()
        };
        // The contacts in reverse order.
        let mut reversed = p.clone();
        reversed.contacts.reverse();
        let others = [
            grasp_forces(&moved).unwrap(),
            grasp_forces(&reversed).unwrap(),
        ];
        match ans.verdict {
            ForceVerdict::Feasible { margin: t } => {
                feasible += 1;
                assert!((verify(&p, &ans.forces) - t).abs() < 1e-9);
                for o in &others {
                    assert!(
                        o.verdict.is_feasible(),
                        "trial {trial}: {t} {:?}",
                        o.verdict
                    );
                    let u = margin(o.verdict);
                    assert!((u - t).abs() < 1e-6 * p.max_normal, "{t} {u}");
                }
                verify(&moved, &others[0].forces);
                verify(&reversed, &others[1].forces);
            }
            v => {
                for o in &others {
                    assert_eq!(o.verdict, v, "trial {trial}");
                }
            }
        }
    }
    assert!(feasible > 15 && feasible < 60, "{feasible}");
}

fn grasp_of(contacts: &[ForceContact], model: ContactModel) -> Grasp {
    let cs: Vec<Contact> = contacts
        .iter()
        .map(|c| Contact::new(c.point, c.normal, c.mu).expect("a valid contact"))
        .collect();
    let center = cs.iter().map(|c| c.point).sum::<V>() / cs.len() as f64;
    let l = default_torque_scale(&cs, &center);
    Grasp::new(cs, model, 8, center, l)
}

#[test]
fn force_closed_grasps_resist_small_wrenches_and_others_cannot_squeeze() {
    // Force closure (the exact SOCP of closure::force) holds exactly when
    // some internal force lies strictly inside every cone; then every small
    // enough wrench is balanced too.
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (mut closed, mut open) = (0, 0);
    for trial in 0..80 {
        let soft = trial % 2 == 1;
        let k = if soft { 2 + trial % 3 } else { 3 + trial % 2 };
        let contacts = random_contacts(&mut rng, k, soft);
        let model = if soft {
            ContactModel::Soft { torsion: 0.005 }
        } else {
            ContactModel::Hard
        };
        let g = grasp_of(&contacts, model);
        let fc = force_closure_socp(&g);
        let squeeze = ForceProblem {
            reference: g.center,
            ..ForceProblem::squeeze(contacts.clone(), 0.05, 10.0)
        };
        let ans = grasp_forces(&squeeze).unwrap();
        match fc.verdict {
            Verdict::Yes if fc.margin > 1e-4 => {
                closed += 1;
                verify(&squeeze, &ans.forces);
                assert!(ans.verdict.is_feasible());
                for _ in 0..3 {
                    let held = ForceProblem {
                        external: random_wrench(&mut rng, 1e-3, 1e-5),
                        ..squeeze.clone()
                    };
                    let a = grasp_forces(&held).unwrap();
                    assert!(a.verdict.is_feasible(), "trial {trial}: {a:?}");
                    verify(&held, &a.forces);
                }
            }
            Verdict::No if fc.rank == 6 => {
                open += 1;
                assert!(!ans.verdict.is_feasible(), "trial {trial}: {ans:?}");
            }
            _ => {}
        }
    }
    assert!(closed > 10 && open > 10, "{closed} {open}");
}

#[test]
fn bad_input_is_a_typed_error_naming_the_field() {
    let good = ForceProblem::squeeze(
        vec![
            contact(V::new(0.05, 0.0, 0.0), -V::x(), 0.5, 0.0),
            contact(V::new(-0.05, 0.0, 0.0), V::x(), 0.5, 0.0),
        ],
        0.1,
        5.0,
    );
    let mut p = good.clone();
    p.contacts[1].point.y = f64::NAN;
    assert_eq!(
        grasp_forces(&p).unwrap_err(),
        ForceError::NonFinite {
            field: "contacts[1].point".into()
        }
    );
    let mut p = good.clone();
    p.contacts[0].normal = V::zeros();
    assert!(matches!(
        grasp_forces(&p),
        Err(ForceError::BadContact { index: 0, .. })
    ));
    let mut p = good.clone();
    p.contacts[0].mu = -0.1;
    assert!(matches!(
        grasp_forces(&p),
        Err(ForceError::BadContact { index: 0, .. })
    ));
    for (min, max) in [
        (1.0, 0.5),
        (-1.0, 2.0),
        (0.0, f64::INFINITY),
        (0.0, f64::NAN),
    ] {
        let p = ForceProblem {
            min_normal: min,
            max_normal: max,
            ..good.clone()
        };
        assert!(matches!(
            grasp_forces(&p),
            Err(ForceError::BadLimits { .. })
        ));
    }
    let p = ForceProblem {
        contacts: vec![],
        ..good.clone()
    };
    assert_eq!(grasp_forces(&p).unwrap_err(), ForceError::NoContacts);
    let hp = HandForceProblem {
        contacts: good
            .contacts
            .iter()
            .map(|c| HandContact {
                contact: *c,
                jacobian: DMatrix::zeros(3, 2),
            })
            .collect(),
        reference: V::zeros(),
        external: Vector6::zeros(),
        min_normal: 0.1,
        max_normal: 5.0,
        torque_limits: vec![1.0, 1.0, 1.0],
    };
    assert!(matches!(
        hand_grasp_forces(&hp),
        Err(ForceError::BadJacobian {
            index: 0,
            cols: 2,
            joints: 3,
            ..
        })
    ));
    let hp = HandForceProblem {
        torque_limits: vec![1.0, 0.0],
        ..hp
    };
    assert!(matches!(
        hand_grasp_forces(&hp),
        Err(ForceError::BadTorqueLimit { joint: 1, .. })
    ));
}

/// Two prismatic fingers, each pushing along its contact normal: joint k's
/// force is contact k's normal force, `tau_k = n_k . f_k`.
fn gripper(r: f64, mu: f64, m: f64, tau_max: f64, f_max: f64) -> HandForceProblem {
    let cs = [
        contact(V::new(r, 0.0, 0.0), -V::x(), mu, 0.0),
        contact(V::new(-r, 0.0, 0.0), V::x(), mu, 0.0),
    ];
    let contacts = cs
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let mut jacobian = DMatrix::zeros(3, 2);
            jacobian.set_column(k, &c.normal);
            HandContact {
                contact: *c,
                jacobian,
            }
        })
        .collect();
    HandForceProblem {
        contacts,
        reference: V::zeros(),
        external: weight(m),
        min_normal: 0.05,
        max_normal: f_max,
        torque_limits: vec![tau_max; 2],
    }
}

#[test]
fn a_torque_limited_gripper_holds_the_weight_only_above_mg_over_2mu() {
    // The drive limits each normal force to tau_max; the margin t solves
    // tau_max (1 - t / F) - t = m g / (2 mu) (normal force at its torque
    // limit, t inside the friction cone).
    let (mu, m, f_max) = (0.6, 0.15, 100.0);
    let need = m * G / (2.0 * mu);
    for tau_max in [1.1 * need, 2.0 * need] {
        let ans = hand_grasp_forces(&gripper(0.03, mu, m, tau_max, f_max)).unwrap();
        let t = margin(ans.verdict);
        let want = (tau_max - need) / (1.0 + tau_max / f_max);
        assert!((t - want).abs() < 1e-6 * need, "{t} {want}");
        for k in 0..2 {
            assert!((ans.torques[k] - ans.forces[k].normal).abs() < 1e-12);
        }
        assert!((ans.torque_margin - (tau_max - ans.torques[0].max(ans.torques[1]))).abs() < 1e-12);
    }
    for tau_max in [0.5 * need, 0.9 * need] {
        let ans: HandForces = hand_grasp_forces(&gripper(0.03, mu, m, tau_max, f_max)).unwrap();
        assert_eq!(ans.verdict, ForceVerdict::Infeasible);
        assert!(ans.forces.is_empty() && ans.torques.is_empty());
    }
}

#[test]
fn pamh_torques_are_the_transposed_jacobian_of_the_fingertips() {
    // The PAMH with bent fingers; its three fingertips hold a light object
    // at their centroid, normals toward it. The torques are checked against
    // finite differences of the fingertip positions (tau_k = f . dp/dq_k)
    // and against check_forces, and lie within the drive limits.
    let h = Pamh::builtin();
    let model = &h.model;
    let q = vec![0.0, 0.2, 0.6, 0.3, 0.2, 0.6, 0.3];
    let tips: Vec<V> = (0..3).map(|f| model.fingertip(&q, f).unwrap()).collect();
    let centroid = tips.iter().sum::<V>() / 3.0;
    let contacts: Vec<HandContact> = (0..3)
        .map(|f| {
            let finger = &model.fingers[f];
            model
                .hand_contact(
                    &q,
                    finger.tip_link,
                    &finger.tip_point,
                    &(centroid - tips[f]),
                    0.8,
                    0.0,
                )
                .unwrap()
        })
        .collect();
    for (c, tip) in contacts.iter().zip(&tips) {
        assert!((c.contact.point - tip).norm() < 1e-15);
    }
    let p = HandForceProblem {
        contacts,
        reference: centroid,
        external: weight(0.02),
        min_normal: 0.05,
        max_normal: 3.0,
        torque_limits: model.drive_torque_limits(),
    };
    let ans = hand_grasp_forces(&p).unwrap();
    assert!(ans.verdict.is_feasible(), "{ans:?}");
    let mut want = vec![0.0; model.dof()];
    let h_step = 1e-6;
    for (f, cf) in ans.forces.iter().enumerate() {
        for k in 0..model.dof() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h_step;
            qm[k] -= h_step;
            let d = (model.fingertip(&qp, f).unwrap() - model.fingertip(&qm, f).unwrap())
                / (2.0 * h_step);
            want[k] += cf.force.dot(&d);
        }
    }
    for (t, w) in ans.torques.iter().zip(&want) {
        assert!((t - w).abs() < 1e-7, "{:?} {want:?}", ans.torques);
    }
    let finger_forces: Vec<FingerForce> = (0..3)
        .map(|f| FingerForce {
            link: model.fingers[f].tip_link,
            point: model.fingers[f].tip_point,
            force: ans.forces[f].force,
        })
        .collect();
    let check = model.check_forces(&q, &finger_forces).unwrap();
    for (a, b) in ans.torques.iter().zip(&check.torques) {
        assert!((a - b).abs() < 1e-12);
    }
    assert!((ans.torque_margin - check.margin).abs() < 1e-12);
    assert_eq!(ans.critical_joint, check.critical_joint);
    let object = feelgrasp::closure::grasp_forces::ForceProblem {
        contacts: p.contacts.iter().map(|c| c.contact).collect(),
        reference: p.reference,
        external: p.external,
        min_normal: p.min_normal,
        max_normal: p.max_normal,
    };
    verify(&object, &ans.forces);
    // Tight drives: a tenth of the torque cannot hold it.
    let weak = HandForceProblem {
        torque_limits: p.torque_limits.iter().map(|l| l * 1e-3).collect(),
        ..p.clone()
    };
    let ans: HandForces = hand_grasp_forces(&weak).unwrap();
    assert!(!ans.verdict.is_feasible(), "{ans:?}");
}

#[test]
fn answers_read_as_json() {
    let p = ForceProblem::squeeze(
        vec![
            contact(V::new(0.05, 0.0, 0.0), -V::x(), 0.5, 0.0),
            contact(V::new(-0.05, 0.0, 0.0), V::x(), 0.5, 0.0),
        ],
        1.0,
        3.0,
    );
    let ans = grasp_forces(&p).unwrap();
    let json = serde_json::to_value(&ans).unwrap();
    assert_eq!(json["verdict"], "feasible");
    assert!((json["margin"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    assert_eq!(json["forces"].as_array().unwrap().len(), 2);
    assert!((json["forces"][0]["normal"].as_f64().unwrap() - 2.0).abs() < 1e-6);
    let none = ForceProblem {
        external: weight(10.0),
        ..p
    };
    let json = serde_json::to_value(grasp_forces(&none).unwrap()).unwrap();
    assert_eq!(
        json,
        serde_json::json!({"verdict": "infeasible", "forces": []})
    );
}
