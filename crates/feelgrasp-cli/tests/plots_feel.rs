//! `feel --plots DIR`: a taxel map per grasp with a cell per taxel, grey
//! where `feel --json` says nothing was read and darker where it read
//! more, labelled with the pressures it printed; the feel error against
//! the number of grasps, whose last point is the error `feel` reports and
//! whose dots are the points that have a value; a second object felt into
//! the same folder adds its curve and keeps the first's.

mod plan_support;
mod plots_svg;

use std::path::Path;

use plan_support::{run, scratch};
use plots_svg::{read, UNLIT};
use serde_json::Value;

fn feel(object: &str, grasps: &str, plots: &Path) -> Value {
    let args = [
        "feel",
        object,
        "--grasps",
        grasps,
        "--json",
        "--plots",
        plots.to_str().unwrap(),
    ];
    let (code, out, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

/// The red-green-blue of a fill `#RRGGBB`.
fn rgb(fill: &str) -> [u8; 3] {
    let h = |i: usize| u8::from_str_radix(&fill[i..i + 2], 16).unwrap();
    [h(1), h(3), h(5)]
}

fn check_taxel_map(file: &Path, taxels: &[Value]) {
    let svg = read(file);
    // The background, then one cell per taxel.
    let cells: Vec<_> = svg.rects.iter().skip(1).collect();
    assert_eq!(
        cells.len(),
        taxels.len(),
        "{}: a cell per taxel",
        file.display()
    );
    let lit: Vec<f64> = taxels
        .iter()
        .map(|t| t["pressure"].as_f64().unwrap())
        .filter(|p| *p > 0.0)
        .collect();
    let grey = cells.iter().filter(|c| c.fill == UNLIT).count();
    assert_eq!(
        grey,
        taxels.len() - lit.len(),
        "{}: grey cells",
        file.display()
    );
    // Each lit cell carries its pressure in kPa, as feel --json gives it.
    let mut labels: Vec<(f64, [u8; 3])> = Vec::new();
    for t in &svg.texts {
        let Ok(kpa) = t.text.parse::<f64>() else {
            continue;
        };
        let cell = cells
            .iter()
            .find(|c| c.contains(t.x, t.y))
            .expect("a label inside a cell");
        assert_ne!(cell.fill, UNLIT, "a labelled cell is lit");
        labels.push((kpa, rgb(&cell.fill)));
    }
    let mut printed: Vec<String> = labels.iter().map(|l| format!("{:.1}", l.0)).collect();
    let mut read_out: Vec<String> = lit.iter().map(|p| format!("{:.1}", p / 1000.0)).collect();
    printed.sort();
    read_out.sort();
    assert_eq!(
        printed,
        read_out,
        "{}: the pressures printed",
        file.display()
    );
    // More pressure, a darker cell (no channel brighter).
    labels.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in labels.windows(2) {
        if w[1].0 > w[0].0 + 0.05 {
            assert!(
                (0..3).all(|i| w[1].1[i] <= w[0].1[i]),
                "{}: {w:?}",
                file.display()
            );
        }
    }
}

#[test]
fn taxel_maps_and_the_feel_error_follow_what_feel_reports() {
    let dir = scratch("plots-feel");
    let plots = dir.join("figs");
    let report = feel("builtin:sphere", "5", &plots);
    let grasps = report["grasps"].as_array().unwrap();
    for g in grasps {
        let file = plots.join(format!("taxels_grasp_{}.svg", g["step"]));
        let taxels = g["execution"]["taxels"].as_array().unwrap();
        assert_eq!(taxels.len(), 63);
        check_taxel_map(&file, taxels);
    }
    // The curve: a point per grasp, contacts accumulating as feel found them.
    let data: Value =
        serde_json::from_str(&std::fs::read_to_string(plots.join("feel_error.json")).unwrap())
            .unwrap();
    let points = data["objects"]["builtin:sphere"].as_array().unwrap();
    assert_eq!(points.len(), grasps.len());
    let mut contacts = 0;
    for (p, g) in points.iter().zip(grasps) {
        contacts += g["contacts"].as_array().unwrap().len();
        assert_eq!(p["contacts"].as_u64().unwrap() as usize, contacts);
    }
    // The last point is what feel reports for all its grasps (to 1e-9:
    // the comparison sums its distances in parallel, in no fixed order).
    let (last, truth) = (points.last().unwrap(), &report["truth"]);
    assert_eq!(report["estimate"]["solid"], "superquadric");
    let close = |a: &Value, b: &Value, what: &str| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{what}: {a} against feel's {b}"
        );
    };
    close(
        &last["solid_chamfer_mm"],
        &truth["superquadric"]["chamfer_mm"],
        "solid Chamfer",
    );
    close(
        &last["solid_iou"],
        &truth["superquadric"]["iou"],
        "solid IoU",
    );
    close(
        &last["implicit_chamfer_mm"],
        &truth["implicit"]["chamfer_mm"],
        "implicit Chamfer",
    );
    close(
        &last["implicit_iou"],
        &truth["implicit"]["iou"],
        "implicit IoU",
    );
    // Two panels, a dot per known value: filled for the solid, hollow for
    // the implicit surface.
    let svg = read(&plots.join("feel_error.svg"));
    let known = |key: &str| points.iter().filter(|p| p[key].is_number()).count();
    let filled = svg.circles.iter().filter(|c| c.fill != "none").count();
    let hollow = svg.circles.iter().filter(|c| c.fill == "none").count();
    assert_eq!(filled, known("solid_chamfer_mm") + known("solid_iou"));
    assert_eq!(hollow, known("implicit_chamfer_mm") + known("implicit_iou"));
    assert!(
        known("solid_chamfer_mm") >= 1,
        "the sphere is learnt within 5 grasps"
    );
    for label in [
        "grasps made",
        "Chamfer distance to the truth (mm, logarithmic)",
        "IoU with the truth",
        "builtin:sphere",
    ] {
        assert!(svg.has_text(label), "label {label}");
    }

    // A second object into the same folder: both curves, the first unchanged.
    feel("builtin:box", "2", &plots);
    let both: Value =
        serde_json::from_str(&std::fs::read_to_string(plots.join("feel_error.json")).unwrap())
            .unwrap();
    assert_eq!(
        both["objects"]["builtin:sphere"],
        data["objects"]["builtin:sphere"]
    );
    assert_eq!(both["objects"]["builtin:box"].as_array().unwrap().len(), 2);
    let svg = read(&plots.join("feel_error.svg"));
    assert!(svg.has_text("builtin:sphere") && svg.has_text("builtin:box"));
}

#[test]
fn a_feel_error_file_that_is_not_one_is_bad_input() {
    let dir = scratch("plots-feel-bad");
    let plots = dir.join("figs");
    std::fs::create_dir_all(&plots).unwrap();
    std::fs::write(plots.join("feel_error.json"), "{\"objects\": 3}").unwrap();
    let p = plots.to_str().unwrap();
    let (code, _, err) = run(&["feel", "builtin:sphere", "--grasps", "1", "--plots", p]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("feel_error.json") && err.contains("delete it"),
        "{err}"
    );
}
