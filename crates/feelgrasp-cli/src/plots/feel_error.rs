//! The error of what touch learnt against the number of grasps: after
//! each grasp `k` of the exploration, the shape is learnt anew from the
//! contacts of grasps 1 to `k` (`feel::learn`, with the options `feel`
//! uses, so the last point is what `feel` reports) and compared with the
//! truth from the mesh (`feel::learn::compare`): the Chamfer distance (mm)
//! and the IoU of the fitted solid (the superquadric, or the ring when one
//! was chosen) and of the implicit surface.
//!
//! `feel_error.json` in the `--plots` folder keeps one curve per object
//! (by its source, `builtin:sphere` or the mesh path); a run replaces its
//! own object's curve and keeps the others, so several objects felt into
//! one folder share `feel_error.svg`: two panels, Chamfer and IoU, a
//! colour per object, filled dots for the solid, hollow ones for the
//! implicit surface.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use feelgrasp::feel::learn::{compare, learn, CompareOptions, LearnOptions, SupportPlane};
use feelgrasp::feel::ExploreStep;
use feelgrasp::object::Analysis;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

use super::{render, FONT, WIDTH};
use crate::exit::bad_input;

/// The data file in the `--plots` folder.
pub(super) const DATA_FILE: &str = "feel_error.json";

/// The errors after the first `grasps` grasps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Point {
    /// Grasps made.
    pub grasps: usize,
    /// Contacts felt in them.
    pub contacts: usize,
    /// The solid fitted: `superquadric` or `ring`.
    pub solid: Option<String>,
    /// The solid's Chamfer distance to the truth (mm).
    pub solid_chamfer_mm: Option<f64>,
    /// The solid's IoU with the truth.
    pub solid_iou: Option<f64>,
    /// The implicit surface's Chamfer distance (mm).
    pub implicit_chamfer_mm: Option<f64>,
    /// The implicit surface's IoU.
    pub implicit_iou: Option<f64>,
    /// Why nothing was learnt, when nothing was.
    pub error: Option<String>,
}

/// The file: every object's curve, by source.
#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Curves {
    pub objects: BTreeMap<String, Vec<Point>>,
}

/// The errors after each prefix of `steps`: learnt from their contacts
/// with `support` (the table) and `seed`, as `feel` learns.
pub(super) fn per_prefix(
    analysis: &Analysis,
    steps: &[ExploreStep],
    support: Option<&SupportPlane>,
    seed: u64,
) -> anyhow::Result<Vec<Point>> {
    let learn_opts = LearnOptions {
        seed,
        ..LearnOptions::default()
    };
    let compare_opts = CompareOptions {
        seed,
        ..CompareOptions::default()
    };
    let mut contacts = Vec::new();
    let mut points = Vec::with_capacity(steps.len());
    for (k, step) in steps.iter().enumerate() {
        contacts.extend(step.contacts.iter().copied());
        let mut point = Point {
            grasps: k + 1,
            contacts: contacts.len(),
            solid: None,
            solid_chamfer_mm: None,
            solid_iou: None,
            implicit_chamfer_mm: None,
            implicit_iou: None,
            error: None,
        };
        match learn(&contacts, support, &learn_opts) {
            Err(e) => point.error = Some(e.to_string()),
            Ok(estimate) => {
                let truth = compare(&estimate, analysis, &compare_opts)
                    .context("comparing what was learnt with the mesh")?;
                let solid = match (estimate.solid, &truth.ring) {
                    ("ring", Some(r)) => r,
                    _ => &truth.superquadric,
                };
                point.solid = Some(estimate.solid.to_string());
                point.solid_chamfer_mm = Some(solid.chamfer_mm);
                point.solid_iou = Some(solid.iou);
                point.implicit_chamfer_mm = truth.implicit.as_ref().map(|i| i.chamfer_mm);
                point.implicit_iou = truth.implicit.as_ref().map(|i| i.iou);
            }
        }
        points.push(point);
    }
    Ok(points)
}

/// The curves of `DIR/feel_error.json` (none if it is missing) with
/// `object`'s replaced by `points`.
pub(super) fn gather(dir: &Path, object: &str, points: Vec<Point>) -> anyhow::Result<Curves> {
    let file = dir.join(DATA_FILE);
    let mut curves = match std::fs::read_to_string(&file) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Curves::default(),
        Err(e) => {
            return Err(bad_input(format!(
                "--plots: cannot read {}: {e}",
                file.display()
            )))
        }
        Ok(text) => serde_json::from_str(crate::input::strip_bom(&text)).map_err(|e| {
            bad_input(format!(
                "--plots: {}: not a feel-error file ({e}); delete it to start afresh",
                file.display()
            ))
        })?,
    };
    curves.objects.insert(object.to_string(), points);
    Ok(curves)
}

/// The curves as the text of `feel_error.json`.
pub(super) fn data_json(curves: &Curves) -> anyhow::Result<String> {
    let mut s = serde_json::to_string_pretty(curves).context(DATA_FILE)?;
    s.push('\n');
    Ok(s)
}

/// The runs of consecutive known values of one curve, as `(grasps, value)`.
fn runs(points: &[Point], value: impl Fn(&Point) -> Option<f64>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for p in points {
        match value(p).filter(|v| v.is_finite()) {
            Some(v) => match out.last_mut() {
                Some(run) => run.push((p.grasps as f64, v)),
                None => out.push(vec![(p.grasps as f64, v)]),
            },
            None => out.push(Vec::new()),
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

type Value = fn(&Point) -> Option<f64>;

/// The Chamfer panel's label (its axis is logarithmic).
const CHAMFER_LABEL: &str = "Chamfer distance to the truth (mm, logarithmic)";

/// The Chamfer axis: from below the least known distance to above the
/// largest, in mm (both positive).
fn chamfer_range(curves: &Curves) -> (f64, f64) {
    let known = curves
        .objects
        .values()
        .flatten()
        .flat_map(|p| [p.solid_chamfer_mm, p.implicit_chamfer_mm])
        .flatten()
        .filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = known.fold((f64::INFINITY, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
    if hi > 0.0 {
        ((lo * 0.7).max(1e-3), hi * 1.5)
    } else {
        (0.1, 10.0)
    }
}

/// `feel_error.svg`: Chamfer (left, logarithmic) and IoU (right) against
/// grasps.
pub(super) fn svg(curves: &Curves) -> anyhow::Result<String> {
    let most = curves
        .objects
        .values()
        .map(Vec::len)
        .max()
        .unwrap_or(1)
        .max(1);
    let (lo, hi) = chamfer_range(curves);
    let title = format!(
        "feel error against grasps, {} object{} (filled: the solid; hollow: the implicit surface)",
        curves.objects.len(),
        if curves.objects.len() == 1 { "" } else { "s" }
    );
    let grasps = 0.5..most as f64 + 0.5;
    render("the feel error", (WIDTH + LEGEND, 520), |root| {
        let area = root.titled(&title, (FONT, 17))?;
        let (panels, legend) = area.split_horizontally(WIDTH);
        draw_legend(&legend, curves)?;
        let halves = panels.split_evenly((1, 2));
        let mut chamfer = ChartBuilder::on(&halves[0])
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(grasps.clone(), (lo..hi).log_scale())?;
        chamfer
            .configure_mesh()
            .x_labels(most.min(20))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y}"))
            .x_desc("grasps made")
            .y_desc(CHAMFER_LABEL)
            .axis_desc_style((FONT, 14))
            .draw()?;
        let solid: Value = |p| p.solid_chamfer_mm;
        let implicit: Value = |p| p.implicit_chamfer_mm;
        draw_curves(&mut chamfer, curves, solid, implicit, Some(lo))?;
        let mut iou = ChartBuilder::on(&halves[1])
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(grasps, 0.0..1.0)?;
        iou.configure_mesh()
            .x_labels(most.min(20))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .x_desc("grasps made")
            .y_desc("IoU with the truth")
            .axis_desc_style((FONT, 14))
            .draw()?;
        draw_curves(&mut iou, curves, |p| p.solid_iou, |p| p.implicit_iou, None)
    })
}

/// Every object's two curves on `chart`, a colour each: the solid's
/// (`solid`, thick, filled dots) and the implicit surface's (`implicit`,
/// thin, hollow dots). With `floor`, values are drawn at least there (a
/// log axis).
fn draw_curves<Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, Y>>,
    curves: &Curves,
    solid: Value,
    implicit: Value,
    floor: Option<f64>,
) -> super::DrawResult {
    for (i, points) in curves.objects.values().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        for (value, filled) in [(solid, true), (implicit, false)] {
            for run in runs(points, value) {
                let run: Vec<(f64, f64)> = run
                    .into_iter()
                    .map(|(x, y)| (x, floor.map_or(y, |f| y.max(f))))
                    .collect();
                let width = if filled { 2 } else { 1 };
                chart.draw_series(LineSeries::new(run.clone(), colour.stroke_width(width)))?;
                chart.draw_series(run.iter().map(|&xy| {
                    let style = if filled {
                        colour.filled()
                    } else {
                        colour.stroke_width(1)
                    };
                    Circle::new(xy, 4, style)
                }))?;
            }
        }
    }
    Ok(())
}

/// Width of the legend right of the panels (px).
const LEGEND: u32 = 340;

/// A swatch of each object's colour and its name, one per line.
fn draw_legend(area: &DrawingArea<SVGBackend<'_>, Shift>, curves: &Curves) -> super::DrawResult {
    for (i, object) in curves.objects.keys().enumerate() {
        let y = 40 + 22 * i as i32;
        let colour = Palette99::pick(i).to_rgba();
        area.draw(&Rectangle::new([(8, y - 6), (20, y + 6)], colour.filled()))?;
        let style = TextStyle::from((FONT, 12).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(object.as_str(), (28, y), style))?;
    }
    Ok(())
}
