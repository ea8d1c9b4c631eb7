//! Throughput of the restraint engine on random 3-contact grasps.
//!
//! The grasp family matches `bench/peer/quality_vs_scipy.py`: contact points
//! uniform on the unit sphere, inward normal `n = normalize(-p + 0.6 u)` with
//! `u` uniform in the unit ball (so a good share is not force-closed), mu 0.5,
//! 8 cone edges, hard fingers, and the library's defaults for the centre (the
//! centroid of the contacts) and the torque scale (the largest distance from
//! the centre to a contact). Every figure is reported per grasp
//! (`Throughput::Elements`), one pass over a pre-built set per iteration.
//!
//! Run with `cargo bench -p feelgrasp --bench quality`; results are recorded
//! in docs/performance.md.

use std::hint::black_box;
use std::time::Duration;

#[path = "common/cpu_time.rs"]
mod cpu_time;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use feelgrasp::grasp::{ContactSpec, GraspSpec};
use feelgrasp::quality::{
    epsilon_l1_of, force_closure, origin_strictly_inside, volume_of, GraspWrenches,
};
use feelgrasp::Grasp;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Seed of the grasp generator.
const SEED: u64 = 1984;
/// Grasps in the mixed set.
const GRASPS: usize = 10_000;
/// Grasps in the samples for the slower measures (volume, LP, SOCP).
const SMALL: usize = 200;

/// A point uniform in the unit ball (rejection from the cube).
fn in_ball(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = [
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        ];
        let r2 = v.iter().map(|x| x * x).sum::<f64>();
        if r2 <= 1.0 {
            return v;
        }
    }
}

/// A point uniform on the unit sphere (a ball point pushed out to radius 1).
fn on_sphere(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v = in_ball(rng);
        let r = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if r > 1e-3 {
            return v.map(|x| x / r);
        }
    }
}

/// One random 3-contact grasp of the family above.
fn random_grasp(rng: &mut ChaCha8Rng) -> Grasp {
    let contacts = (0..3)
        .map(|_| {
            let p = on_sphere(rng);
            let u = in_ball(rng);
            let d: Vec<f64> = (0..3).map(|i| -p[i] + 0.6 * u[i]).collect();
            let len = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            ContactSpec {
                point: p,
                normal: [d[0] / len, d[1] / len, d[2] / len],
                mu: None,
            }
        })
        .collect();
    GraspSpec {
        contacts,
        mu: Some(0.5),
        edges: Some(8.0),
        ..Default::default()
    }
    .build()
    .expect("a valid random grasp")
}

/// A grasp and its primitive wrenches, built once.
struct Case<'g> {
    prepared: GraspWrenches<'g>,
    closed: bool,
}

fn grasps() -> Vec<Grasp> {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    (0..GRASPS).map(|_| random_grasp(&mut rng)).collect()
}

fn cases(grasps: &[Grasp]) -> Vec<Case<'_>> {
    grasps
        .iter()
        .map(|grasp| {
            let prepared = GraspWrenches::new(grasp);
            let closed = origin_strictly_inside(prepared.points()).expect("a verdict");
            Case { prepared, closed }
        })
        .collect()
}

fn quality(c: &mut Criterion<cpu_time::CpuTime>) {
    let grasps = grasps();
    let all = cases(&grasps);
    let closed: Vec<&Case> = all.iter().filter(|k| k.closed).collect();
    let mixed: Vec<&Case> = all.iter().collect();
    eprintln!(
        "quality bench: {} random 3-contact grasps (seed {SEED}, mu 0.5, 8 edges), {} force-closed ({:.1} %)",
        all.len(),
        closed.len(),
        100.0 * closed.len() as f64 / all.len() as f64
    );
    let small_mixed: Vec<&Case> = mixed.iter().copied().take(SMALL).collect();
    let small_closed: Vec<&Case> = closed.iter().copied().take(SMALL).collect();

    let mut g = c.benchmark_group("quality");
    g.sample_size(20)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1))
        .sampling_mode(SamplingMode::Flat);

    let mut run = |name: &str, set: &[&Case], f: &dyn Fn(&Case) -> f64| {
        g.throughput(Throughput::Elements(set.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for k in set {
                    acc += f(black_box(k));
                }
                acc
            })
        });
    };

    // The grasp-level measures, wrenches built beforehand: three hard
    // fingers go through the contact-plane test first.
    let eps = |k: &Case| k.prepared.epsilon_l1().unwrap_or(-1.0);
    run("epsilon_l1/mixed", &mixed, &eps);
    run("epsilon_l1/force_closed", &closed, &eps);
    run("verdict/mixed", &mixed, &|k| {
        f64::from(u8::from(force_closure(k.prepared.grasp()).unwrap_or(false)))
    });
    // The general 6-D method alone, on the same wrenches.
    let eps6 = |k: &Case| epsilon_l1_of(k.prepared.points()).unwrap_or(-1.0);
    run("epsilon_l1_6d/mixed", &mixed, &eps6);
    run("epsilon_l1_6d/force_closed", &closed, &eps6);
    run("verdict_6d/mixed", &mixed, &|k| {
        f64::from(u8::from(
            origin_strictly_inside(k.prepared.points()).unwrap_or(false),
        ))
    });
    run("epsilon_linf/mixed", &mixed, &|k| {
        feelgrasp::quality::epsilon_linf(k.prepared.grasp()).unwrap_or(-1.0)
    });
    run("volume_l1/force_closed", &small_closed, &|k| {
        volume_of(k.prepared.points()).unwrap_or(-1.0)
    });
    run("force_closure_lp/mixed", &small_mixed, &|k| {
        feelgrasp::closure::force_closure_lp(k.prepared.grasp()).margin
    });
    run("force_closure_socp/mixed", &small_mixed, &|k| {
        feelgrasp::closure::force_closure_socp(k.prepared.grasp()).margin
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // CPU time of the benchmark thread, not wall time (see common/cpu_time.rs).
    config = Criterion::default().with_measurement(cpu_time::CpuTime);
    targets = quality
}
criterion_main!(benches);
