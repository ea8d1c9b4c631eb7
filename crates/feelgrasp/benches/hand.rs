//! Hand benchmarks: analytic IK of one PAMH finger, FK of all 7 joints with
//! the 63 taxels, workspace at 2 mm, the full clearance of a posed PAMH. Run with `cargo bench -p feelgrasp --bench hand`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use feelgrasp::hand::{Pamh, TaxelPose, Workspace};
use nalgebra::{Isometry3, Vector3};

fn bench(c: &mut Criterion) {
    let pamh = Pamh::builtin();
    let tip = Vector3::new(0.035, 0.0, 0.0);
    let q = vec![0.3, 0.4, 0.5, 0.2, 0.7, 0.9, 0.1];
    let thumb_target = pamh
        .digit_point(0, [0.3, 0.4, 0.5], 3, &tip, &Vector3::x())
        .0;
    let finger_target = pamh
        .digit_point(1, [0.0, 0.2, 0.7], 3, &tip, &Vector3::x())
        .0;
    c.bench_function("hand/ik_analytic_thumb_4_branches", |b| {
        b.iter(|| pamh.ik_branches(0, 3, black_box(&tip), black_box(&thumb_target)))
    });
    c.bench_function("hand/ik_analytic_finger_2_branches", |b| {
        b.iter(|| pamh.ik_branches(1, 3, black_box(&tip), black_box(&finger_target)))
    });
    let mut links = vec![Isometry3::identity(); pamh.model.links.len()];
    let mut taxels = vec![
        TaxelPose {
            position: Vector3::zeros(),
            normal: Vector3::zeros()
        };
        pamh.model.taxels.len()
    ];
    c.bench_function("hand/fk_7_joints_63_taxels", |b| {
        b.iter(|| pamh.model.fk_into(black_box(&q), &mut links, &mut taxels))
    });
    // Full clearance of the PAMH over a 20 000-triangle sphere resting on the
    // table: every link against the mesh and the table, 36 link pairs.
    let sphere = feelgrasp::object::primitives::icosphere(0.04, 0).unwrap();
    let mut sphere = sphere;
    while sphere.faces.len() < 20_000 {
        sphere = sphere.subdivided();
    }
    let obj = feelgrasp::object::queries::MeshQuery::new(&sphere).unwrap();
    let checker = feelgrasp::hand::HandClearance::new(&pamh.model).unwrap();
    let scene = feelgrasp::hand::Scene {
        // From the side, palm normal along +x, 160 mm from the centre: the
        // fingers around the sphere, some touching it.
        palm_pose: Isometry3::new(
            Vector3::new(-0.16, 0.0, 0.0),
            Vector3::y() * std::f64::consts::FRAC_PI_2,
        ),
        object: Some(&obj),
        resting_pose: Some(Isometry3::translation(0.0, 0.0, 0.04)),
    };
    c.bench_function(
        &format!("hand/clearance_pamh_{}_triangles", sphere.faces.len()),
        |b| b.iter(|| checker.check(black_box(&q), &scene, 0.5e-3)),
    );
    let mut g = c.benchmark_group("hand/workspace");
    g.sample_size(10);
    g.bench_function("pamh_2mm", |b| {
        b.iter(|| Workspace::compute(black_box(&pamh.model), 0.002))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
