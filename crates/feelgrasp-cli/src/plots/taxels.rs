//! A taxel map per grasp of `feel`: one panel per finger, side by side;
//! in each, one cell per taxel, its column across the digit left to right
//! and its row along the finger bottom to top (digit by digit, the
//! fingertip's row last, so the palm is below and the tip above). A lit
//! cell is shaded from light to dark red by its pressure over the largest
//! pressure of the whole exploration (so the maps of one run compare) and
//! carries the pressure in kPa; a cell that read nothing is grey.

use feelgrasp::feel::{ExploreStep, TaxelReading};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{render, FONT, WIDTH};

/// The fill of a taxel that read nothing (docs/plots.md names it).
pub(super) const UNLIT: RGBColor = RGBColor(0xE0, 0xE0, 0xE0);
/// The fills of the lightest and the darkest lit taxel.
const LIGHT: (f64, f64, f64) = (254.0, 224.0, 210.0);
const DARK: (f64, f64, f64) = (165.0, 15.0, 21.0);

/// The largest pressure any taxel read in the exploration (Pa), at least 1.
pub(super) fn scale_of(steps: &[ExploreStep]) -> f64 {
    steps
        .iter()
        .filter_map(|s| s.execution.as_ref())
        .flat_map(|e| e.taxels.iter().map(|t| t.pressure))
        .fold(1.0, f64::max)
}

/// The fill of a taxel that read `pressure` (Pa) on the scale `scale`.
fn fill(pressure: f64, scale: f64) -> RGBColor {
    if pressure <= 0.0 {
        return UNLIT;
    }
    let t = (pressure / scale).clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(
        mix(LIGHT.0, DARK.0),
        mix(LIGHT.1, DARK.1),
        mix(LIGHT.2, DARK.2),
    )
}

/// A row's label: the taxel's name without its finger and column, e.g.
/// `d2_r0` for `f0_d2_r0_c1`, `tip` for `f0_tip_c1`.
fn row_label(name: &str) -> String {
    let parts: Vec<&str> = name.split('_').collect();
    match parts.len() {
        n if n > 2 => parts[1..n - 1].join("_"),
        _ => name.to_string(),
    }
}

/// One finger's taxels: its rows bottom to top, as `(digit, row, label)`.
fn rows_of(taxels: &[&TaxelReading]) -> Vec<(usize, usize, String)> {
    let mut rows: Vec<(usize, usize, String)> = taxels
        .iter()
        .map(|t| (t.digit, t.row, row_label(&t.name)))
        .collect();
    rows.sort();
    rows.dedup_by(|a, b| (a.0, a.1) == (b.0, b.1));
    rows
}

/// The taxel map of grasp `step` of `object` as SVG; pressures shaded on
/// `scale` (Pa).
pub(super) fn svg(
    object: &str,
    step: usize,
    taxels: &[TaxelReading],
    scale: f64,
) -> anyhow::Result<String> {
    let mut fingers: Vec<usize> = taxels.iter().map(|t| t.finger).collect();
    fingers.sort();
    fingers.dedup();
    let cols = taxels.iter().map(|t| t.col + 1).max().unwrap_or(1);
    let lit = taxels.iter().filter(|t| t.pressure > 0.0).count();
    let title = format!(
        "{object}, grasp {step}: {lit} of {} taxels lit (pressure in kPa; darkest {:.1} kPa)",
        taxels.len(),
        scale / 1000.0
    );
    render("a taxel map", (WIDTH, 460), |root| {
        let area = root.titled(&title, (FONT, 17))?;
        let panels = area.split_evenly((1, fingers.len().max(1)));
        for (panel, &finger) in panels.iter().zip(&fingers) {
            let mine: Vec<&TaxelReading> = taxels.iter().filter(|t| t.finger == finger).collect();
            let rows = rows_of(&mine);
            let name = mine[0]
                .name
                .split('_')
                .next()
                .unwrap_or("finger")
                .to_string();
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("finger {finger} ({name})"), (FONT, 15))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(50)
                // An integer range holds both ends: 0..=k-1 makes k segments.
                .build_cartesian_2d(
                    (0..cols - 1).into_segmented(),
                    (0..rows.len().max(1) - 1).into_segmented(),
                )?;
            let row_name = |v: &SegmentValue<usize>| match v {
                SegmentValue::CenterOf(r) if *r < rows.len() => rows[*r].2.clone(),
                _ => String::new(),
            };
            let col_name = |v: &SegmentValue<usize>| match v {
                SegmentValue::CenterOf(c) => format!("c{c}"),
                _ => String::new(),
            };
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(cols)
                .y_labels(rows.len())
                .x_label_formatter(&col_name)
                .y_label_formatter(&row_name)
                .draw()?;
            let cell = |t: &TaxelReading| {
                let r = rows
                    .iter()
                    .position(|(d, row, _)| (*d, *row) == (t.digit, t.row))
                    .unwrap_or(0);
                (t.col, r)
            };
            chart.draw_series(mine.iter().map(|t| {
                let (c, r) = cell(t);
                let mut rect = Rectangle::new(
                    [
                        (SegmentValue::Exact(c), SegmentValue::Exact(r)),
                        (SegmentValue::Exact(c + 1), SegmentValue::Exact(r + 1)),
                    ],
                    fill(t.pressure, scale).filled(),
                );
                rect.set_margin(2, 2, 2, 2);
                rect
            }))?;
            chart.draw_series(mine.iter().filter(|t| t.pressure > 0.0).map(|t| {
                let (c, r) = cell(t);
                let ink = if t.pressure / scale > 0.55 {
                    &WHITE
                } else {
                    &BLACK
                };
                Text::new(
                    format!("{:.1}", t.pressure / 1000.0),
                    (SegmentValue::CenterOf(c), SegmentValue::CenterOf(r)),
                    TextStyle::from((FONT, 12).into_font())
                        .color(ink)
                        .pos(Pos::new(HPos::Center, VPos::Center)),
                )
            }))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::{fill, row_label, UNLIT};

    #[test]
    fn rows_are_named_without_finger_and_column() {
        assert_eq!(row_label("f0_d2_r0_c1"), "d2_r0");
        assert_eq!(row_label("f2_tip_c0"), "tip");
    }

    #[test]
    fn fills_run_from_grey_through_light_to_dark_red() {
        assert_eq!(fill(0.0, 10.0), UNLIT);
        let (a, b) = (fill(1.0, 10.0), fill(10.0, 10.0));
        assert!(
            a.1 > b.1 && a.0 > b.0,
            "darker for more pressure: {a:?} {b:?}"
        );
        assert_eq!(fill(20.0, 10.0), b, "clamped at the scale");
    }
}
