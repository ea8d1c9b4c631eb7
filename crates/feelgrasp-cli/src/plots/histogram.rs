//! Histograms of a batch's grasps: their score and goal margin (from
//! `grasps.jsonl`) and their Ferrari-Canny epsilon L1 (from each object's
//! `plan.json`, `grasps[].quality.epsilon_l1`). The bins: `ceil(sqrt(n))`
//! of them (at most [`MAX_BINS`]) of equal width from the smallest value to
//! the largest, each `[lo, hi)` but the last, which holds the largest; a
//! single bin when every value is the same. One vertical bar per bin, its
//! height the number of grasps in it (linear axis).

use std::path::Path;

use anyhow::Context;
use plotters::prelude::*;
use serde_json::Value;

use super::{render, BAR, FONT, WIDTH};

/// Most bins of a histogram.
pub(super) const MAX_BINS: usize = 40;

/// Where a figure's values are read.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// A key of each line of `grasps.jsonl`.
    GraspsJsonl(&'static str),
    /// `quality.epsilon_l1` of each grasp of each `objects/ID/plan.json`.
    PlanEpsilon,
}

/// One histogram of the batch.
#[derive(Debug, Clone, Copy)]
pub(super) struct Figure {
    /// Its file is `KEY_histogram.svg`.
    pub key: &'static str,
    /// The x axis's label.
    label: &'static str,
    source: Source,
}

/// The histograms `batch --plots` draws.
pub(super) const FIGURES: [Figure; 3] = [
    Figure {
        key: "score",
        label: "score of the grasp (the ranking's, 0 to 1)",
        source: Source::GraspsJsonl("score"),
    },
    Figure {
        key: "margin",
        label: "goal margin (N)",
        source: Source::GraspsJsonl("margin"),
    },
    Figure {
        key: "epsilon",
        label: "epsilon L1 (Ferrari-Canny, wrenches scaled by the object's size)",
        source: Source::PlanEpsilon,
    },
];

/// The figure's value for every grasp of the batch folder `out`, in
/// manifest order; `None` where a grasp has none (`null`).
pub(super) fn values(out: &Path, figure: Figure) -> anyhow::Result<Vec<Option<f64>>> {
    let read = |file: &Path| {
        std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))
    };
    let lines = |file: &Path| -> anyhow::Result<Vec<Value>> {
        read(file)?
            .lines()
            .enumerate()
            .map(|(n, l)| {
                serde_json::from_str(l)
                    .with_context(|| format!("{} line {}: not JSON", file.display(), n + 1))
            })
            .collect()
    };
    match figure.source {
        Source::GraspsJsonl(key) => Ok(lines(&out.join("grasps.jsonl"))?
            .iter()
            .map(|g| g[key].as_f64())
            .collect()),
        Source::PlanEpsilon => {
            let mut all = Vec::new();
            for r in lines(&out.join("objects.jsonl"))? {
                let (Some(id), Some("planned")) = (r["id"].as_str(), r["status"].as_str()) else {
                    continue;
                };
                let file = out.join("objects").join(id).join("plan.json");
                let plan: Value = serde_json::from_str(&read(&file)?)
                    .with_context(|| format!("{}: not a plan", file.display()))?;
                let empty = Vec::new();
                let grasps = plan["grasps"].as_array().unwrap_or(&empty);
                all.extend(grasps.iter().map(|g| g["quality"]["epsilon_l1"].as_f64()));
            }
            Ok(all)
        }
    }
}

/// Bins of `values`: the edges (one more than the bins) and the counts.
pub(super) fn bin(values: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if values.is_empty() {
        return (vec![0.0, 1.0], vec![0]);
    }
    if hi <= lo {
        return (vec![lo - 0.5, lo + 0.5], vec![values.len()]);
    }
    let bins = ((values.len() as f64).sqrt().ceil() as usize).clamp(1, MAX_BINS);
    let width = (hi - lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|i| lo + width * i as f64).collect();
    let mut counts = vec![0; bins];
    for &v in values {
        let i = (((v - lo) / width) as usize).min(bins - 1);
        counts[i] += 1;
    }
    (edges, counts)
}

/// The histogram of `figure` over `values` as SVG.
pub(super) fn svg(figure: Figure, values: &[Option<f64>]) -> anyhow::Result<String> {
    let known: Vec<f64> = values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let missing = values.len() - known.len();
    let (edges, counts) = bin(&known);
    let tallest = counts.iter().copied().max().unwrap_or(0).max(1);
    let mut title = format!("{} grasps: {}", known.len(), figure.key);
    if missing > 0 {
        title.push_str(&format!(" ({missing} more without a value)"));
    }
    render("a histogram", (WIDTH, 520), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&title, (FONT, 18))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d(edges[0]..edges[edges.len() - 1], 0.0..tallest as f64 * 1.08)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc(figure.label)
            .y_desc("grasps")
            .axis_desc_style((FONT, 14))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()?;
        let bars = counts.iter().enumerate().map(|(i, &c)| {
            let mut bar = Rectangle::new([(edges[i], 0.0), (edges[i + 1], c as f64)], BAR.filled());
            bar.set_margin(0, 0, 1, 1);
            bar
        });
        chart.draw_series(bars)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::bin;

    #[test]
    fn bins_hold_every_value_once_the_largest_in_the_last() {
        // 9 values: 3 bins of width 1 over [0, 3].
        let (edges, counts) = bin(&[0.0, 0.5, 0.99, 1.0, 1.5, 2.0, 2.5, 2.9, 3.0]);
        assert_eq!(edges, vec![0.0, 1.0, 2.0, 3.0]);
        assert_eq!(counts, vec![3, 2, 4]);
    }

    #[test]
    fn equal_values_make_one_bin() {
        let (edges, counts) = bin(&[2.0, 2.0]);
        assert_eq!((edges, counts), (vec![1.5, 2.5], vec![2]));
    }
}
