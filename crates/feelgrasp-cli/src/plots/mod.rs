//! The figures of `--plots DIR` (docs/plots.md): SVG files a user would
//! otherwise draw by hand, made with `plotters` (its SVG backend only).
//!
//! - [`funnel`]: the elimination funnel, the items left after each stage
//!   of a plan (`plan`, `feel`), or summed over a batch's plans (`batch`);
//! - [`histogram`]: the batch's grasps' score, goal margin and epsilon;
//! - [`taxels`]: per grasp of `feel`, the 63 taxels laid out per finger,
//!   digit, row and column, coloured by the pressure they read;
//! - [`feel_error`]: the error of what touch learnt (Chamfer distance, IoU)
//!   against the number of grasps, for every object felt into `DIR`.
//!
//! Each command calls one function here ([`write_plan`], [`write_feel`],
//! [`write_batch`]) after its own work; every file is written whole or not
//! at all. [`prepare`] checks the folder before the work starts.

mod feel_error;
mod funnel;
mod histogram;
mod taxels;

use std::path::Path;

use feelgrasp::feel::learn::SupportPlane;
use feelgrasp::feel::ExploreStep;
use feelgrasp::object::Analysis;
use feelgrasp::plan::Plan;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, IntoDrawingArea, SVGBackend, WHITE};

use crate::exit::bad_input;
use crate::output::write_atomically;

/// Width of every figure (px).
const WIDTH: u32 = 900;
/// The fill of every bar (funnel and histograms): docs/plots.md names it.
const BAR: plotters::style::RGBColor = plotters::style::RGBColor(0x4C, 0x72, 0xB0);
/// The font of every label.
const FONT: &str = "sans-serif";

/// Makes the `--plots` folder if it is missing; one that is a file is bad
/// input. Called before the command's work, so that it fails at once.
pub fn prepare(dir: &Path) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(bad_input(format!(
            "--plots {}: exists and is not a folder",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        bad_input(format!(
            "--plots {}: cannot create the folder: {e}",
            dir.display()
        ))
    })
}

/// `plan --plots DIR`: `funnel.svg`.
pub fn write_plan(dir: &Path, planned: &Plan) -> anyhow::Result<()> {
    let stages = funnel::stages_of_plan(planned)?;
    let title = format!(
        "{}: candidates left after each stage (goal {})",
        planned.object.source,
        planned.goal.name()
    );
    write(dir, "funnel.svg", &funnel::svg(&title, &stages)?)
}

/// `feel --plots DIR`: the first plan's `funnel.svg`, `taxels_grasp_K.svg`
/// per grasp, and `feel_error.svg` with its data `feel_error.json` (this
/// object's curve added to those of the objects felt into `DIR` before).
pub fn write_feel(
    dir: &Path,
    planned: &Plan,
    analysis: &Analysis,
    steps: &[ExploreStep],
    support: Option<&SupportPlane>,
    seed: u64,
) -> anyhow::Result<()> {
    write_plan(dir, planned)?;
    let scale = taxels::scale_of(steps);
    for step in steps {
        if let Some(e) = &step.execution {
            let svg = taxels::svg(&planned.object.source, step.step, &e.taxels, scale)?;
            write(dir, &format!("taxels_grasp_{}.svg", step.step), &svg)?;
        }
    }
    let points = feel_error::per_prefix(analysis, steps, support, seed)?;
    let all = feel_error::gather(dir, &planned.object.source, points)?;
    write(dir, feel_error::DATA_FILE, &feel_error::data_json(&all)?)?;
    write(dir, "feel_error.svg", &feel_error::svg(&all)?)
}

/// `batch --plots DIR` on the batch folder `out`: `funnel.svg` (the stages
/// summed over its plans) and `score_histogram.svg`,
/// `margin_histogram.svg`, `epsilon_histogram.svg` of its grasps.
pub fn write_batch(dir: &Path, out: &Path) -> anyhow::Result<()> {
    let (stages, plans) = funnel::stages_of_batch(out)?;
    let title = format!(
        "{plans} plans of {}: candidates left after each stage, summed",
        out.display()
    );
    write(dir, "funnel.svg", &funnel::svg(&title, &stages)?)?;
    for figure in histogram::FIGURES {
        let values = histogram::values(out, figure)?;
        let svg = histogram::svg(figure, &values)?;
        write(dir, &format!("{}_histogram.svg", figure.key), &svg)?;
    }
    Ok(())
}

fn write(dir: &Path, name: &str, svg: &str) -> anyhow::Result<()> {
    write_atomically(&dir.join(name), svg.as_bytes())
}

/// The drawing errors of plotters' SVG backend.
type DrawResult = Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// Draws a figure of `size` (px) on a white SVG canvas with `draw`; the
/// SVG text. `what` names the figure in an error.
fn render(
    what: &str,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> DrawResult,
) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)
            .and_then(|_| draw(&root))
            .and_then(|_| root.present())
            .map_err(|e| anyhow::anyhow!("drawing {what}: {e}"))?;
    }
    Ok(svg)
}
