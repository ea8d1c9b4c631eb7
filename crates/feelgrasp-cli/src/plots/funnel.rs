//! The elimination funnel: one horizontal bar per stage of the planner,
//! first stage on top, its length the items the stage let out, on a
//! logarithmic axis (the counts run from tens of thousands of palm poses
//! down to a handful of grasps). Each bar is labelled with its count and
//! unit, which changes along the funnel (contacts, pairs, tuples, palm
//! poses, configurations, grasps).

use std::path::Path;

use anyhow::Context;
use feelgrasp::plan::Plan;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde_json::Value;

use super::{render, BAR, FONT, WIDTH};

/// Where the bars start: counts are drawn from here on the log axis, so a
/// stage that let out one item still shows a bar and one that let out none
/// a bar of no length.
pub(super) const BASE: f64 = 0.5;

/// One stage's bar.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Stage {
    /// The stage's name, e.g. `restraint`.
    pub name: String,
    /// What it counts, e.g. `tuples`.
    pub unit: String,
    /// Items it let out.
    pub output: u64,
}

/// The stages of a plan's report.
pub(super) fn stages_of_plan(planned: &Plan) -> anyhow::Result<Vec<Stage>> {
    let report = serde_json::to_value(&planned.report).context("the plan's report")?;
    stages_of_report(&report).context("the plan's report")
}

/// The stages of a report as `plan --json` prints it (`report.stages`).
fn stages_of_report(report: &Value) -> anyhow::Result<Vec<Stage>> {
    let stages = report["stages"]
        .as_array()
        .context("no `stages` list in the report")?;
    stages
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let text = |key: &str| {
                s[key]
                    .as_str()
                    .map(str::to_string)
                    .with_context(|| format!("stages[{i}].{key}: not a string"))
            };
            Ok(Stage {
                name: text("name")?,
                unit: text("unit")?,
                output: s["output"]
                    .as_u64()
                    .with_context(|| format!("stages[{i}].output: not a count"))?,
            })
        })
        .collect()
}

/// The stages summed over the plans of the batch folder `out` (its
/// `objects.jsonl` names them; failed objects have none), matched by
/// name in the order they first appear; the number of plans.
pub(super) fn stages_of_batch(out: &Path) -> anyhow::Result<(Vec<Stage>, usize)> {
    let list = out.join("objects.jsonl");
    let text = std::fs::read_to_string(&list)
        .with_context(|| format!("cannot read {}", list.display()))?;
    let mut total: Vec<Stage> = Vec::new();
    let mut plans = 0;
    for (n, line) in text.lines().enumerate() {
        let result: Value = serde_json::from_str(line)
            .with_context(|| format!("{} line {}: not JSON", list.display(), n + 1))?;
        let (Some(id), Some("planned")) = (result["id"].as_str(), result["status"].as_str()) else {
            continue;
        };
        let file = out.join("objects").join(id).join("plan.json");
        let plan: Value = std::fs::read_to_string(&file)
            .with_context(|| format!("cannot read {}", file.display()))
            .and_then(|t| serde_json::from_str(&t).context("not JSON"))
            .with_context(|| format!("{}: not a plan", file.display()))?;
        let stages =
            stages_of_report(&plan["report"]).with_context(|| format!("{}", file.display()))?;
        plans += 1;
        for s in stages {
            match total.iter_mut().find(|t| t.name == s.name) {
                Some(t) => t.output += s.output,
                None => total.push(s),
            }
        }
    }
    Ok((total, plans))
}

/// The funnel of `stages` as SVG.
pub(super) fn svg(title: &str, stages: &[Stage]) -> anyhow::Result<String> {
    let n = stages.len();
    let most = stages.iter().map(|s| s.output).max().unwrap_or(1).max(1) as f64;
    let height = 120 + 34 * n.max(1) as u32;
    render("the funnel", (WIDTH, height), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 18))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(140)
            // Room right of the longest bar for its label.
            .build_cartesian_2d(
                (BASE..most * 40.0).log_scale(),
                // An integer range holds both ends: 0..=n-1 makes n segments.
                (0..n.max(1) - 1).into_segmented(),
            )?;
        // Segment k from the bottom holds stage n - 1 - k: the first on top.
        let stage_at = |v: &SegmentValue<usize>| match v {
            SegmentValue::CenterOf(k) if *k < n => stages[n - 1 - k].name.clone(),
            _ => String::new(),
        };
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(n.max(1))
            .y_label_formatter(&stage_at)
            .x_label_formatter(&|x| count_label(*x))
            .x_desc("items left after the stage (logarithmic)")
            .y_desc("stage")
            .axis_desc_style((FONT, 14))
            .draw()?;
        let bars = stages.iter().enumerate().map(|(i, s)| {
            let k = n - 1 - i;
            let end = (s.output as f64).max(BASE);
            let mut bar = Rectangle::new(
                [
                    (BASE, SegmentValue::Exact(k)),
                    (end, SegmentValue::Exact(k + 1)),
                ],
                BAR.filled(),
            );
            bar.set_margin(5, 5, 0, 0);
            bar
        });
        chart.draw_series(bars)?;
        let labels = stages.iter().enumerate().map(|(i, s)| {
            let end = (s.output as f64).max(BASE);
            Text::new(
                format!("{} {}", s.output, s.unit),
                (end * 1.15, SegmentValue::CenterOf(n - 1 - i)),
                (FONT, 13)
                    .into_font()
                    .into_text_style(root)
                    .pos(Pos::new(HPos::Left, VPos::Center)),
            )
        });
        chart.draw_series(labels)?;
        Ok(())
    })
}

/// An axis count: plain up to 10 000, else as a power of ten (`1e5`).
fn count_label(x: f64) -> String {
    if x < 1e4 {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
