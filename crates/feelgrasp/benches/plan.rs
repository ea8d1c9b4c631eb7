//! The planner end to end: a 20 480-triangle sphere (6 cm, 400 kg/m^3),
//! the PAMH, goal hold, top 5 — once best first (the default), once with
//! every candidate through every stage (the throughput of checked grasps).
//! The object's analysis is done once, outside the measurement.

use criterion::{criterion_group, criterion_main, Criterion};
use feelgrasp::hand::Pamh;
use feelgrasp::object::{analyze, primitives, AnalyzeOptions};
use feelgrasp::plan::{plan, Gripper, PlanConfig};
use feelgrasp::Goal;

fn bench(c: &mut Criterion) {
    let mesh = primitives::icosphere(0.03, 5).unwrap();
    assert_eq!(mesh.faces.len(), 20_480);
    let opts = AnalyzeOptions {
        density: 400.0,
        ..AnalyzeOptions::default()
    };
    let object = analyze(&mesh, &opts).unwrap();
    let pamh = Pamh::builtin();
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for (name, oversample) in [
        ("sphere_20480_hold_top5", 8usize),
        ("sphere_20480_hold_exhaustive", 0),
    ] {
        let mut cfg = PlanConfig::new(Goal::Hold);
        cfg.oversample = oversample;
        let p = plan(&object, Gripper::Pamh(&pamh), &cfg).unwrap();
        let grasps = p
            .report
            .stages
            .iter()
            .find(|s| s.name == "forces")
            .map_or(0, |s| s.output);
        eprintln!(
            "{name}: {} grasps returned, {grasps} complete checked grasps",
            p.grasps.len()
        );
        g.bench_function(name, |b| {
            b.iter(|| plan(&object, Gripper::Pamh(&pamh), &cfg).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
