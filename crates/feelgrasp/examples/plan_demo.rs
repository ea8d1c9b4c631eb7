use feelgrasp::object::{analyze, builtins, AnalyzeOptions};
use feelgrasp::plan::{plan, Gripper, PlanConfig};
use feelgrasp::{hand::Pamh, Goal};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("sphere");
    let goal: Goal = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(Goal::Hold);
    let hand = args.get(3).map(String::as_str).unwrap_or("pamh");
    let t = std::time::Instant::now();
    let object = analyze(&builtins::builtin(name).unwrap(), &AnalyzeOptions::default()).unwrap();
    eprintln!("analyze {:.3}s mass {:.3}", t.elapsed().as_secs_f64(), object.mass);
    let pamh = Pamh::builtin();
    let barrett = feelgrasp::hand::builtin::barrett_like();
    let g = if hand == "pamh" { Gripper::Pamh(&pamh) } else { Gripper::Model(&barrett) };
    let mut cfg = PlanConfig::new(goal);
    if let Some(o) = args.get(4) { cfg.oversample = o.parse().unwrap(); }
    let p = plan(&object, g, &cfg).unwrap();
    for s in &p.report.stages {
        eprintln!("{:20} {:>7} {:16} -> {:>6}  (not tried {:>5}) {:.4}s {:?}", s.name, s.input, s.unit, s.output, s.not_tried, s.seconds.unwrap_or(0.0), s.reasons.iter().take(3).map(|r| format!("{} x{}", r.reason, r.count)).collect::<Vec<_>>());
    }
    eprintln!("total {:.3}s  {:?}", p.report.seconds.unwrap_or(0.0), p.report.empty_because);
    for g in &p.grasps {
        eprintln!("#{} score {:.3} margin {:.2} eps {:?} err {:.2e}/{:.2e} approach {:?} spots {:?}", g.rank, g.score, g.verdict.margin, g.quality.epsilon_l1, g.touch_error.position, g.touch_error.normal, g.approach_on_table.map(|v| (v*100.0).round()/100.0), g.contacts.iter().map(|c| format!("{}:{}@{:?}", c.finger, c.spot, c.point.map(|v| (v*1000.0).round()))).collect::<Vec<_>>());
    }
}
