//! The variance strategy of exploration (docs/feel.md, "Exploring"): the
//! implicit surface's posterior deviation against the Gaussian-process
//! formulas' known values (the prior amplitude far from every contact, the
//! noise level at a contact, the conditioned process's own deviation
//! whatever its prior), and exploration by it on a sphere and a box: every
//! grasp carried out, the choice not always the planner's first, and the
//! object classed and learnt as well as by the unexplored-area strategy.

use feelgrasp::feel::learn::implicit::{condition, uncertainty, ImplicitOptions, Prior};
use feelgrasp::feel::learn::{
    compare, learn, CompareOptions, LearnOptions, Superquadric, SupportPlane,
};
use feelgrasp::feel::{explore, ExploreOptions, Strategy};
use feelgrasp::goal::Goal;
use feelgrasp::hand::Pamh;
use feelgrasp::object::{analyze, builtins, primitives, AnalyzeOptions, Mesh};
use feelgrasp::plan::{Gripper, PlanConfig};
use nalgebra::{Matrix3, Vector3};

#[test]
fn the_deviation_is_the_amplitude_far_away_and_small_at_a_contact() {
    let o = ImplicitOptions::default();
    let points = [Vector3::new(0.03, 0.0, 0.0), Vector3::new(-0.03, 0.0, 0.0)];
    let normals = [Vector3::new(-1.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let u = uncertainty(&points, &normals, &o).unwrap();
    let far = u.sd(&Vector3::new(0.0, 5.0, 0.0));
    assert!((far - o.amplitude).abs() < 1e-12 * o.amplitude, "{far}");
    // At an observed place the deviation is about the noise: sd^2 <= noise^2.
    let at = u.sd(&points[0]);
    assert!(
        at <= o.noise * (1.0 + 1e-6),
        "{at} against noise {}",
        o.noise
    );
    // Between the two it lies in between, and grows away from them.
    let mid = u.sd(&Vector3::new(0.0, 0.0, 0.0));
    let farther = u.sd(&Vector3::new(0.0, 0.0, 0.03));
    assert!(
        at < mid && mid < farther && farther < far,
        "{at} {mid} {farther} {far}"
    );
}

/// A ball as a superquadric.
fn ball(centre: [f64; 3], r: f64) -> Superquadric {
    Superquadric {
        size: [r; 3],
        exponents: [1.0, 1.0],
        centre,
        rotation: Matrix3::identity(),
    }
}

#[test]
fn the_deviation_does_not_depend_on_the_prior_or_the_targets() {
    let o = ImplicitOptions::default();
    let points: Vec<Vector3<f64>> = (0..12)
        .map(|i| {
            let t = i as f64 * 0.5;
            Vector3::new(0.03 * t.cos(), 0.03 * t.sin(), 0.004 * i as f64)
        })
        .collect();
    let normals: Vec<Vector3<f64>> = points.iter().map(|p| -p.normalize()).collect();
    let u = uncertainty(&points, &normals, &o).unwrap();
    for prior in [
        Prior::Superquadric(ball([0.0, 0.0, 0.0], 0.03)),
        Prior::Superquadric(ball([0.01, 0.0, 0.0], 0.05)),
    ] {
        let gp = condition(&points, &normals, &prior, &o).unwrap();
        for x in [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.04, 0.01, 0.02),
            points[3] + Vector3::new(0.001, 0.0, 0.0),
        ] {
            assert!((gp.sd(&x) - u.sd(&x)).abs() < 1e-12, "at {x:?}");
        }
    }
}

/// Six grasps by `strategy`: the contacts, how many steps chose other than
/// the planner's first, and the superquadric's Chamfer error (mm) with the
/// class agreement.
fn explore_with(mesh: &Mesh, strategy: Strategy) -> (usize, f64, bool) {
    let a = analyze(mesh, &AnalyzeOptions::default()).unwrap();
    let pamh = Pamh::builtin();
    let mut cfg = PlanConfig::new(Goal::Feel);
    cfg.timings = false;
    let opts = ExploreOptions {
        grasps: 6,
        strategy,
        ..ExploreOptions::default()
    };
    let steps = explore(&a, Gripper::Pamh(&pamh), &cfg, &opts).unwrap();
    for s in &steps {
        assert!(s.execution.is_some(), "step {}: {:?}", s.step, s.reason);
    }
    let contacts: Vec<([f64; 3], [f64; 3])> = steps
        .iter()
        .flat_map(|s| s.contacts.iter().copied())
        .collect();
    let support = a
        .default_pose
        .map(|i| SupportPlane::from_pose(&a.resting_poses[i]));
    let est = learn(&contacts, support.as_ref(), &LearnOptions::default()).unwrap();
    let c = compare(&est, &a, &CompareOptions::default()).unwrap();
    (contacts.len(), c.superquadric.chamfer_mm, c.class_agrees)
}

#[test]
fn exploring_by_variance_learns_a_sphere_and_a_box() {
    let variance = Strategy::Variance { candidates: 8 };
    for (name, mesh) in [
        ("sphere", builtins::builtin("sphere").unwrap()),
        (
            "box",
            primitives::box_mesh(Vector3::new(0.08, 0.07, 0.03), 6).unwrap(),
        ),
    ] {
        let (n, chamfer, agrees) = explore_with(&mesh, variance);
        assert!(n >= 6, "{name}: {n} contacts");
        assert!(agrees, "{name}: class");
        assert!(chamfer < 3.0, "{name}: Chamfer {chamfer} mm");
    }
}

#[test]
fn the_variance_strategy_chooses_and_refuses_no_candidates() {
    // It does not simply take the planner's first: on the sphere its
    // contacts differ from the unexplored-area strategy's.
    let sphere = builtins::builtin("sphere").unwrap();
    let a = analyze(&sphere, &AnalyzeOptions::default()).unwrap();
    let pamh = Pamh::builtin();
    let mut cfg = PlanConfig::new(Goal::Feel);
    cfg.timings = false;
    let run = |strategy| {
        let opts = ExploreOptions {
            grasps: 3,
            strategy,
            ..ExploreOptions::default()
        };
        explore(&a, Gripper::Pamh(&pamh), &cfg, &opts).unwrap()
    };
    let area = run(Strategy::UnexploredArea);
    let variance = run(Strategy::Variance { candidates: 8 });
    // The first grasp has nothing felt to go by: the same.
    assert_eq!(area[0].contacts, variance[0].contacts);
    assert!(
        area.iter()
            .zip(&variance)
            .any(|(a, v)| a.contacts != v.contacts),
        "the variance strategy chose as the planner did at every step"
    );
    let opts = ExploreOptions {
        strategy: Strategy::Variance { candidates: 0 },
        ..ExploreOptions::default()
    };
    let e = explore(&a, Gripper::Pamh(&pamh), &cfg, &opts).unwrap_err();
    assert!(e.to_string().contains("candidates"), "{e}");
}
