//! The page: one self-contained HTML file holding the view's data (JSON),
//! three.js and its OrbitControls addon (vendored, `assets/three/README.md`)
//! and the page's own module (`page.js`), loaded from blob URLs made in the
//! page, so that nothing is fetched from the network.

use super::scene::Page;
use crate::export::error::{ExportError, Result};

/// three.js's module build (npm `three@0.170.0`).
pub const THREE_JS: &str = include_str!("../../assets/three/three.module.min.js");
/// three.js's OrbitControls addon, same version.
pub const ORBIT_CONTROLS_JS: &str = include_str!("../../assets/three/OrbitControls.js");
/// three.js's licence (MIT).
pub const THREE_LICENSE: &str = include_str!("../../assets/three/LICENSE");
/// The version vendored.
pub const THREE_VERSION: &str = "0.170.0";

const TEMPLATE: &str = include_str!("page.html");
const PAGE_JS: &str = include_str!("page.js");

/// Text safe inside a `<script>` element: no `</script` (nor `<!--`) can
/// end it early. `\/` in JavaScript source and `\u003c` in JSON read back
/// as the same characters.
fn in_script(text: &str, json: bool) -> String {
    if json {
        text.replace('<', "\\u003c")
    } else {
        text.replace("</script", "<\\/script")
            .replace("<!--", "<\\!--")
    }
}

/// Text safe in HTML element content.
fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The page as HTML.
///
/// ```
/// use feelgrasp::view::{html, HandView, Page};
/// let page = Page {
///     title: "empty".into(),
///     hand: HandView { name: "h".into(), links: vec![] },
///     clouds: None,
///     scenes: vec![],
/// };
/// let text = html(&page).unwrap();
/// assert!(text.starts_with("<!DOCTYPE html>") && text.contains("<title>empty</title>"));
/// assert!(!text.contains("src=\"http"));
/// ```
pub fn html(page: &Page) -> Result<String> {
    let data = serde_json::to_string(page)
        .map_err(|e| ExportError::Internal(format!("the view's data as JSON: {e}")))?;
    let licence = format!(
        "/* three.js {THREE_VERSION}, embedded by feelgrasp.\n{} */\n",
        THREE_LICENSE.replace("*/", "* /")
    );
    let parts = [
        ("{{TITLE}}", escape_html(&page.title)),
        ("{{DATA}}", in_script(&data, true)),
        ("{{THREE}}", in_script(&(licence + THREE_JS), false)),
        ("{{ORBIT}}", in_script(ORBIT_CONTROLS_JS, false)),
        ("{{MAIN}}", in_script(PAGE_JS, false)),
    ];
    // One pass over the template, so that no inserted text is searched again.
    let mut out = String::with_capacity(TEMPLATE.len() + data.len() + THREE_JS.len() + 100_000);
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        match parts.iter().find(|(key, _)| tail.starts_with(key)) {
            Some((key, value)) => {
                out.push_str(value);
                rest = &tail[key.len()..];
            }
            None => {
                out.push_str("{{");
                rest = &tail[2..];
            }
        }
    }
    out.push_str(rest);
    Ok(out)
}
