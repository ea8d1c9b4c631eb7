//! The planner's elimination report on one object, for measuring:
//!
//! ```sh
//! cargo run --release -p feelgrasp --example plan_demo -- OBJECT [GOAL] [HAND] [OVERSAMPLE]
//! ```
//!
//! `OBJECT` is a built-in name (analysed at water density), `sphere20k`
//! (the benchmark's 20 480-triangle sphere, 6 cm, 400 kg/m^3) or
//! `sphere:R` (radius R m, 400 kg/m^3); `GOAL` feel,
//! hold or manipulate (default hold); `HAND` pamh or barrett (default
//! pamh); `OVERSAMPLE` the planner's `oversample` (0: every candidate
//! through every stage). Prints each stage's counts, seconds and commonest
//! reasons, then the grasps.

use feelgrasp::hand::{builtin::barrett_like, Pamh};
use feelgrasp::object::{analyze, builtins, primitives, AnalyzeOptions};
use feelgrasp::plan::{plan, Gripper, PlanConfig};
use feelgrasp::Goal;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("sphere", String::as_str);
    let goal: Goal = args
        .get(2)
        .map_or(Ok(Goal::Hold), |s| s.parse())
        .expect("goal");
    let hand = args.get(3).map_or("pamh", String::as_str);
    let start = std::time::Instant::now();
    let (mesh, density) = if name == "sphere20k" {
        (primitives::icosphere(0.03, 5).expect("sphere"), 400.0)
    } else if let Some(r) = name.strip_prefix("sphere:") {
        let r: f64 = r.parse().expect("a radius in metres");
        (primitives::icosphere(r, 3).expect("sphere"), 400.0)
    } else {
        (builtins::builtin(name).expect("a built-in object"), 1000.0)
    };
    let opts = AnalyzeOptions {
        density,
        ..AnalyzeOptions::default()
    };
    let object = analyze(&mesh, &opts).expect("analysis");
    eprintln!(
        "analysis {:.3} s, {} triangles, mass {:.3} kg",
        start.elapsed().as_secs_f64(),
        object.mesh.faces.len(),
        object.mass
    );
    let pamh = Pamh::builtin();
    let barrett = barrett_like();
    let gripper = match hand {
        "pamh" => Gripper::Pamh(&pamh),
        _ => Gripper::Model(&barrett),
    };
    let mut cfg = PlanConfig::new(goal);
    if let Some(o) = args.get(4) {
        cfg.oversample = o.parse().expect("oversample");
    }
    let p = plan(&object, gripper, &cfg).expect("plan");
    for s in &p.report.stages {
        let reasons: Vec<String> = s
            .reasons
            .iter()
            .take(3)
            .map(|r| format!("{} x{}", r.reason, r.count))
            .collect();
        eprintln!(
            "{:20} {:>7} {:16} -> {:>6}  (not tried {:>5}) {:.4} s {:?}",
            s.name,
            s.input,
            s.unit,
            s.output,
            s.not_tried,
            s.seconds.unwrap_or(0.0),
            reasons
        );
    }
    eprintln!(
        "total {:.3} s {}",
        p.report.seconds.unwrap_or(0.0),
        p.report.empty_because.as_deref().unwrap_or("")
    );
    for g in &p.grasps {
        let spots: Vec<String> = g
            .contacts
            .iter()
            .map(|c| {
                format!(
                    "{}:{}@{:?}",
                    c.finger,
                    c.spot,
                    c.point.map(|v| (v * 1000.0).round())
                )
            })
            .collect();
        eprintln!(
            "#{} score {:.3} margin {:.2} N approach {:?} {:?}",
            g.rank,
            g.score,
            g.verdict.margin,
            g.approach_on_table.map(|v| (v * 100.0).round() / 100.0),
            spots
        );
    }
}
