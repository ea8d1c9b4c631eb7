//! `--plots DIR` of `plan` and `batch`: the SVG figures parse as XML, have
//! one bar per stage or bin, their axis labels, and bars whose sizes are
//! proportional to the counts — checked against the command's own output
//! for the same input (`plan --json`, the batch's `grasps.jsonl` and
//! plans), binned here by the documented rule; bad input exits with 2.

mod plan_support;
mod plots_svg;

use std::path::Path;

use plan_support::{run, scratch, write_cube};
use plots_svg::{assert_proportional, read, BAR};
use serde_json::Value;

/// Where the funnel's bars start on its log axis (docs/plots.md).
const FUNNEL_BASE: f64 = 0.5;

/// `(name, unit, output)` of every stage of a report as `plan --json` prints it.
fn stages(report: &Value) -> Vec<(String, String, u64)> {
    report["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let name = s["name"].as_str().unwrap().to_string();
            (
                name,
                s["unit"].as_str().unwrap().to_string(),
                s["output"].as_u64().unwrap(),
            )
        })
        .collect()
}

/// Checks a funnel against its stages: a bar per stage, first on top, each
/// as long as `ln(count / 0.5)` to scale, labelled with count and unit.
fn check_funnel(file: &Path, stages: &[(String, String, u64)]) {
    let svg = read(file);
    let mut bars = svg.filled(BAR);
    assert_eq!(bars.len(), stages.len(), "a bar per stage");
    bars.sort_by(|a, b| a.y.total_cmp(&b.y));
    let widths: Vec<f64> = bars.iter().map(|b| b.width).collect();
    let logs: Vec<f64> = stages
        .iter()
        .map(|s| (s.2 as f64).max(FUNNEL_BASE).ln() - FUNNEL_BASE.ln())
        .collect();
    assert_proportional(&widths, &logs, 2.0, "funnel bars");
    for (name, unit, output) in stages {
        assert!(svg.has_text(name), "stage label {name}");
        assert!(
            svg.has_text(&format!("{output} {unit}")),
            "count label of {name}"
        );
    }
    assert!(svg.has_text("items left after the stage (logarithmic)"));
    assert!(svg.has_text("stage"));
}

#[test]
fn the_plan_funnel_has_a_bar_per_stage_as_long_as_its_count() {
    let dir = scratch("plots-plan");
    let plots = dir.join("figs");
    let (code, out, err) = run(&[
        "plan",
        "builtin:vase",
        "--no-timings",
        "--json",
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let plan: Value = serde_json::from_str(&out).unwrap();
    let stages = stages(&plan["report"]);
    assert!(stages.len() >= 10 && stages.iter().any(|s| s.2 > 1000));
    check_funnel(&plots.join("funnel.svg"), &stages);
}

#[test]
fn an_empty_plan_draws_bars_of_no_length() {
    // A 30 cm box: the object stage lets nothing out (docs/cli.md).
    let dir = scratch("plots-empty");
    let mesh = dir.join("big.obj");
    write_cube(&mesh, 0.3);
    let plots = dir.join("figs");
    let (code, out, err) = run(&[
        "plan",
        mesh.to_str().unwrap(),
        "--json",
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let plan: Value = serde_json::from_str(&out).unwrap();
    let stages = stages(&plan["report"]);
    assert!(stages.iter().all(|s| s.2 == 0), "{stages:?}");
    let svg = read(&plots.join("funnel.svg"));
    let bars = svg.filled(BAR);
    assert_eq!(bars.len(), stages.len());
    assert!(bars.iter().all(|b| b.width == 0.0), "{bars:?}");
}

/// The documented bins: `ceil(sqrt(n))` (at most 40) of equal width from
/// the least to the largest value, the largest in the last; the counts.
fn bin_counts(values: &[f64]) -> Vec<f64> {
    let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if hi <= lo {
        return vec![values.len() as f64];
    }
    let bins = ((values.len() as f64).sqrt().ceil() as usize).clamp(1, 40);
    let mut counts = vec![0.0; bins];
    for v in values {
        let edge = |i: usize| lo + (hi - lo) * i as f64 / bins as f64;
        let i = (0..bins).rev().find(|&i| *v >= edge(i)).unwrap_or(0);
        counts[i] += 1.0;
    }
    counts
}

fn check_histogram(file: &Path, values: &[f64], label: &str) {
    let svg = read(file);
    let mut bars = svg.filled(BAR);
    let counts = bin_counts(values);
    assert_eq!(
        bars.len(),
        counts.len(),
        "{}: a bar per bin",
        file.display()
    );
    bars.sort_by(|a, b| a.x.total_cmp(&b.x));
    let heights: Vec<f64> = bars.iter().map(|b| b.height).collect();
    assert_proportional(&heights, &counts, 2.0, &file.display().to_string());
    assert!(svg.has_text(label), "{}: x label {label}", file.display());
    assert!(svg.has_text("grasps"), "{}: y label", file.display());
}

#[test]
fn batch_histograms_and_funnel_follow_the_batch_output() {
    let dir = scratch("plots-batch");
    let mut manifest = String::new();
    for k in 0..4 {
        let file = format!("cube{k}.obj");
        write_cube(&dir.join(&file), 0.045 + 0.006 * k as f64);
        manifest.push_str(&format!("{file}\n"));
    }
    manifest.push_str("builtin:sphere\nbuiltin:box\n");
    std::fs::write(dir.join("m.txt"), manifest).unwrap();
    let (out, plots) = (dir.join("out"), dir.join("figs"));
    let (code, _, err) = run(&[
        "batch",
        dir.join("m.txt").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--top",
        "8",
        "--jobs",
        "2",
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // The grasps' figures as the batch wrote them.
    let text = std::fs::read_to_string(out.join("grasps.jsonl")).unwrap();
    let rows: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(rows.len() >= 10, "enough grasps to bin: {}", rows.len());
    let of = |key: &str| -> Vec<f64> { rows.iter().map(|r| r[key].as_f64().unwrap()).collect() };
    check_histogram(
        &plots.join("score_histogram.svg"),
        &of("score"),
        "score of the grasp (the ranking's, 0 to 1)",
    );
    check_histogram(
        &plots.join("margin_histogram.svg"),
        &of("margin"),
        "goal margin (N)",
    );
    // Epsilon and the funnel from every object's plan.
    let mut epsilons = Vec::new();
    let mut total: Vec<(String, String, u64)> = Vec::new();
    for line in std::fs::read_to_string(out.join("objects.jsonl"))
        .unwrap()
        .lines()
    {
        let r: Value = serde_json::from_str(line).unwrap();
        assert_eq!(r["status"], "planned");
        let file = out
            .join("objects")
            .join(r["id"].as_str().unwrap())
            .join("plan.json");
        let plan: Value = serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        for g in plan["grasps"].as_array().unwrap() {
            epsilons.extend(g["quality"]["epsilon_l1"].as_f64());
        }
        for s in stages(&plan["report"]) {
            match total.iter_mut().find(|t| t.0 == s.0) {
                Some(t) => t.2 += s.2,
                None => total.push(s),
            }
        }
    }
    assert_eq!(epsilons.len(), rows.len(), "every grasp has an epsilon");
    check_histogram(
        &plots.join("epsilon_histogram.svg"),
        &epsilons,
        "epsilon L1 (Ferrari-Canny, wrenches scaled by the object's size)",
    );
    check_funnel(&plots.join("funnel.svg"), &total);
}

#[test]
fn a_plots_path_that_is_a_file_is_bad_input() {
    let dir = scratch("plots-bad");
    let file = dir.join("a_file");
    std::fs::write(&file, "not a folder").unwrap();
    let f = file.to_str().unwrap();
    let manifest = dir.join("m.txt");
    std::fs::write(&manifest, "builtin:sphere\n").unwrap();
    let out = dir.join("out");
    let cases: Vec<Vec<&str>> = vec![
        vec!["plan", "builtin:sphere", "--plots", f],
        vec!["feel", "builtin:sphere", "--plots", f],
        vec![
            "batch",
            manifest.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--plots",
            f,
        ],
    ];
    for args in cases {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("--plots") && err.contains("not a folder"),
            "{args:?}: {err}"
        );
    }
    assert!(!out.exists(), "the batch did not start");
}
