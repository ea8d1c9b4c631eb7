//! Reading the SVG figures of `--plots` in the tests: the file must parse
//! as XML with an `<svg>` root; its rectangles, circles and texts.

#![allow(dead_code)]

use std::path::Path;

/// The fill of every bar of the funnel and the histograms (docs/plots.md).
pub const BAR: &str = "#4C72B0";
/// The fill of a taxel that read nothing (docs/plots.md).
pub const UNLIT: &str = "#E0E0E0";

/// A rectangle: its corner, size and fill.
#[derive(Debug, Clone, PartialEq)]
pub struct Rect {
    pub x: f64,
    pub y: f64,
    pub width: f64,
    pub height: f64,
    pub fill: String,
}

impl Rect {
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x && x <= self.x + self.width && y >= self.y && y <= self.y + self.height
    }
}

/// A circle: its centre, fill and stroke.
#[derive(Debug, Clone, PartialEq)]
pub struct Circle {
    pub cx: f64,
    pub cy: f64,
    pub fill: String,
    pub stroke: String,
}

/// A text: its anchor point and its words.
#[derive(Debug, Clone, PartialEq)]
pub struct Text {
    pub x: f64,
    pub y: f64,
    pub text: String,
}

/// What the tests read of a figure.
#[derive(Debug, Default)]
pub struct Svg {
    pub rects: Vec<Rect>,
    pub circles: Vec<Circle>,
    pub texts: Vec<Text>,
}

impl Svg {
    /// The rectangles filled with `fill`, in document order.
    pub fn filled(&self, fill: &str) -> Vec<&Rect> {
        self.rects.iter().filter(|r| r.fill == fill).collect()
    }

    /// Whether some text is exactly `s`.
    pub fn has_text(&self, s: &str) -> bool {
        self.texts.iter().any(|t| t.text == s)
    }
}

/// Parses the SVG file `path`, panicking with the reason when it is not
/// well-formed XML with an `<svg>` root.
pub fn read(path: &Path) -> Svg {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{}: not well-formed XML: {e}", path.display()));
    assert_eq!(
        doc.root_element().tag_name().name(),
        "svg",
        "{}",
        path.display()
    );
    let num = |n: &roxmltree::Node, a: &str| -> f64 {
        n.attribute(a)
            .unwrap_or_else(|| panic!("{}: <{}> without {a}", path.display(), n.tag_name().name()))
            .parse()
            .unwrap()
    };
    let attr = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap_or("").to_string();
    let mut svg = Svg::default();
    for n in doc.descendants().filter(|n| n.is_element()) {
        match n.tag_name().name() {
            "rect" => svg.rects.push(Rect {
                x: num(&n, "x"),
                y: num(&n, "y"),
                width: num(&n, "width"),
                height: num(&n, "height"),
                fill: attr(&n, "fill"),
            }),
            "circle" => svg.circles.push(Circle {
                cx: num(&n, "cx"),
                cy: num(&n, "cy"),
                fill: attr(&n, "fill"),
                stroke: attr(&n, "stroke"),
            }),
            "text" => svg.texts.push(Text {
                x: num(&n, "x"),
                y: num(&n, "y"),
                text: n.text().unwrap_or("").trim().to_string(),
            }),
            _ => {}
        }
    }
    svg
}

/// Asserts `sizes[i] = k * weights[i]` for one `k > 0` to within
/// `tolerance` px (the figure rounds to whole pixels), `k` from the
/// largest weight.
pub fn assert_proportional(sizes: &[f64], weights: &[f64], tolerance: f64, what: &str) {
    assert_eq!(sizes.len(), weights.len(), "{what}: one bar per value");
    let (i, _) =
        weights.iter().enumerate().fold(
            (0, f64::MIN),
            |(bi, bw), (j, &w)| if w > bw { (j, w) } else { (bi, bw) },
        );
    assert!(weights[i] > 0.0, "{what}: nothing to compare");
    let k = sizes[i] / weights[i];
    assert!(k > 0.0, "{what}: the largest bar has no size");
    for (s, w) in sizes.iter().zip(weights) {
        assert!(
            (s - k * w).abs() <= tolerance,
            "{what}: size {s} px for {w}, expected {} px ({sizes:?} for {weights:?})",
            k * w
        );
    }
}
