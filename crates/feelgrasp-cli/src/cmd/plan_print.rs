//! The readable summary of a plan: the object, the hand, the goal, the
//! elimination funnel stage by stage, why a plan is empty, and the best
//! grasps with their contacts.

use std::fmt::Write as _;

use feelgrasp::plan::{Plan, PlanConfig, StageReport};

/// The summary of `plan`, made with settings `cfg`.
pub fn summary(plan: &Plan, cfg: &PlanConfig) -> String {
    let mut s = String::new();
    let o = &plan.object;
    let _ = writeln!(
        s,
        "object {}: mass {:.3} kg, resting pose {} (probability {:.2})",
        o.source, o.mass, o.resting_pose, o.resting_pose_probability
    );
    let h = &plan.hand;
    let _ = writeln!(
        s,
        "hand {}: {} joints, palm link {}",
        h.name,
        h.joints.len(),
        h.root_link
    );
    let _ = writeln!(
        s,
        "goal {} (mu {}, {} contacts), seed {}",
        plan.goal.name(),
        cfg.mu,
        cfg.model.name(),
        cfg.seed
    );
    let _ = writeln!(s);
    funnel(&mut s, &plan.report.stages);
    if let Some(t) = plan.report.seconds {
        let _ = writeln!(s, "planned in {t:.2} s");
    }
    let _ = writeln!(s);
    if let Some(why) = &plan.report.empty_because {
        let _ = writeln!(s, "no grasp: {why}");
        return s;
    }
    let _ = writeln!(
        s,
        "best grasps ({} of --top {}; points in mm, object frame):",
        plan.grasps.len(),
        cfg.top
    );
    for g in &plan.grasps {
        let a = g
            .approach_on_table
            .map(|v| (v * 100.0).round() / 100.0 + 0.0);
        let _ = writeln!(
            s,
            "#{} score {:.3}, margin {:.2} N, approach ({:.2}, {:.2}, {:.2}) on the table",
            g.rank, g.score, g.verdict.margin, a[0], a[1], a[2]
        );
        for c in &g.contacts {
            // In mm to 0.1 mm; `+ 0.0` turns a negative zero into 0.
            let p = c.point.map(|v| (v * 1e4).round() / 10.0 + 0.0);
            let _ = writeln!(
                s,
                "    {:<10} {:<10} ({:7.1}, {:7.1}, {:7.1})",
                c.finger, c.spot, p[0], p[1], p[2]
            );
        }
    }
    s
}

/// One line per stage: name, items in and their unit, out, not tried,
/// seconds and the commonest reason of elimination.
fn funnel(s: &mut String, stages: &[StageReport]) {
    let _ = writeln!(
        s,
        "{:<18} {:>7} {:<14} {:>6} {:>9} {:>8}  commonest reason",
        "stage", "in", "", "out", "not tried", "seconds"
    );
    for st in stages {
        let secs = st
            .seconds
            .map_or_else(|| "-".to_string(), |t| format!("{t:.3}"));
        let reason = st
            .reasons
            .first()
            .map_or_else(String::new, |r| format!("{} ({})", r.reason, r.count));
        let _ = writeln!(
            s,
            "{:<18} {:>7} {:<14} {:>6} {:>9} {:>8}  {reason}",
            st.name, st.input, st.unit, st.output, st.not_tried, secs
        );
    }
    // The remarks say where the unit changes (tuples into assignments).
    for st in stages {
        if let Some(note) = &st.note {
            let _ = writeln!(s, "  {}: {note}", st.name);
        }
    }
}
