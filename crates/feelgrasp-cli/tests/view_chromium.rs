//! The page in a real headless Chromium (Debian's package): it runs
//! without an error (the page records `window.onerror`, rejections and
//! `console.error` into `#feelgrasp-errors`, read with `--dump-dom`), its
//! scene graph holds the table, the object, every link of the hand, the
//! contacts and the 63 taxels (`#feelgrasp-status`), the grasp and the
//! clouds switch from the URL, and a screenshot shows the object's colour
//! and the hand's, the hand's gone when the hand is hidden.
//!
//! Without Chromium (`chromium` on the PATH, or `FEELGRASP_CHROMIUM`) the
//! tests are skipped, unless `FEELGRASP_REQUIRE_CHROMIUM=1` (set by
//! `.ci/run`), when they fail. The pixels are counted with Pillow and numpy
//! (tests/requirements.txt), skipped likewise without them.

#[path = "../../feelgrasp/tests/pytools/mod.rs"]
mod pytools;

mod plan_support;
mod view_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use plan_support::{run, scratch};
use serde_json::Value;
use view_support::page_file;

/// Width of the page's side panel (px), left of the 3-D view.
const PANEL: u32 = 320;

/// The browser: `FEELGRASP_CHROMIUM`, else `chromium` or `chromium-browser`
/// on the PATH; `None` (after saying so) when there is none and it is not
/// required.
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("FEELGRASP_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let found = std::env::var_os("PATH").and_then(|path| {
        std::env::split_paths(&path)
            .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        if std::env::var("FEELGRASP_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!("FEELGRASP_REQUIRE_CHROMIUM=1 but no chromium on the PATH (apt-get install chromium)");
        }
        eprintln!("skipped: no chromium on the PATH (apt-get install chromium)");
    }
    found
}

/// Runs headless Chromium on `url` with `mode` (`--dump-dom` or
/// `--screenshot=FILE`) in a fresh profile; its standard output.
fn browse(browser: &Path, url: &str, mode: &str, profile: &Path) -> String {
    let _ = std::fs::remove_dir_all(profile);
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--window-size=1280,800",
            "--virtual-time-budget=20000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(mode)
        .arg(url)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("cannot start chromium");
    let stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || std::io::read_to_string(stdout).unwrap_or_default());
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "chromium {mode} {url}: {status}");
            break;
        }
        if start.elapsed() > Duration::from_secs(180) {
            let _ = child.kill();
            panic!("chromium {mode} {url}: no answer in 180 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = std::fs::remove_dir_all(profile);
    reader.join().unwrap()
}

/// The text of `<pre id="ID" ...>` in a dumped DOM, unescaped.
fn pre(dom: &str, id: &str) -> String {
    let key = format!("id=\"{id}\"");
    let at = dom
        .find(&key)
        .unwrap_or_else(|| panic!("no #{id} in {dom:.300}"));
    let start = at + dom[at..].find('>').unwrap() + 1;
    let end = start + dom[start..].find("</pre>").unwrap();
    dom[start..end]
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&")
}

/// What the page says after loading `url`: its status and its errors.
fn status(browser: &Path, url: &str, profile: &Path) -> (Value, Value) {
    let dom = browse(browser, url, "--dump-dom", profile);
    let status: Value = serde_json::from_str(&pre(&dom, "feelgrasp-status")).unwrap();
    let errors: Value = serde_json::from_str(&pre(&dom, "feelgrasp-errors")).unwrap();
    (status, errors)
}

/// Shares of the 3-D view's pixels (right of the panel) in the object's
/// orange and the hand's blue.
const COUNT: &str = r#"
import json, sys
import numpy as np
from PIL import Image
im = np.asarray(Image.open(sys.argv[1]).convert("RGB"), dtype=float) / 255
im = im[:, int(sys.argv[2]):, :]
mx, mn = im.max(axis=2), im.min(axis=2)
d = np.where(mx > mn, mx - mn, 1)
r, g, b = im[..., 0], im[..., 1], im[..., 2]
h = np.where(mx == r, (g - b) / d % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4)) * 60
s = np.where(mx > 0, (mx - mn) / np.where(mx > 0, mx, 1), 0)
vivid = (s > 0.45) & (mx > 0.25)
share = lambda lo, hi: float(np.mean(vivid & (h >= lo) & (h <= hi)))
print(json.dumps({"object": share(25, 50), "hand": share(210, 235), "size": list(im.shape)}))
"#;

/// A plan of the vase and its page, as a `file://` URL with the page's data.
fn vase_page(name: &str) -> (PathBuf, String, Value) {
    let dir = scratch(name);
    let plan = dir.join("plan");
    let (code, _, err) = run(&[
        "plan",
        "builtin:vase",
        "--top",
        "3",
        "--no-timings",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let page = dir.join("vase.html");
    let (code, _, err) = run(&[
        "view",
        plan.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let data = page_file(&page);
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    (dir, url, data)
}

#[test]
fn the_page_runs_without_errors_and_its_scene_holds_what_the_plan_has() {
    let Some(browser) = chromium() else { return };
    let (dir, url, data) = vase_page("chromium-dom");
    let (st, errors) = status(&browser, &url, &dir.join("profile"));
    assert_eq!(errors, serde_json::json!([]), "errors in the page");
    assert_eq!(st["ready"], true, "{st}");
    assert_eq!(st["webgl"], true);
    let named: Vec<&str> = st["named"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for name in [
        "table", "object", "hand", "contacts", "normals", "cones", "forces", "taxels",
    ] {
        assert!(named.contains(&name), "no {name} in {named:?}");
    }
    let links: Vec<&str> = data["hand"]["links"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| !l["mesh"].is_null())
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert!(links.len() >= 10);
    for l in &links {
        assert!(named.contains(l), "no link {l}");
    }
    let grasp = &data["scenes"][0]["grasps"][0];
    let contacts = grasp["contacts"].as_array().unwrap().len();
    assert_eq!(st["grasp"], grasp["label"]);
    assert_eq!(st["layers"]["hand"]["children"], links.len());
    assert_eq!(st["layers"]["contacts"]["children"], contacts);
    assert_eq!(st["layers"]["cones"]["children"], contacts);
    assert_eq!(st["layers"]["taxels"]["children"], 63);
    assert_eq!(st["layers"]["workspace"]["visible"], false);
    // Another grasp, and the clouds switched on, from the URL.
    let (st, errors) = status(
        &browser,
        &format!("{url}#grasp=2&show=workspace,collision_space"),
        &dir.join("profile"),
    );
    assert_eq!(errors, serde_json::json!([]));
    assert_eq!(st["grasp"], data["scenes"][0]["grasps"][1]["label"]);
    let ws = &st["layers"]["workspace"];
    assert_eq!(ws["visible"], true);
    assert_eq!(
        ws["points"].as_u64().unwrap() as usize,
        data["clouds"]["workspace"].as_array().unwrap().len() / 3
    );
    assert_eq!(st["layers"]["collision space"]["visible"], true);
}

#[test]
fn a_feel_page_shows_the_felt_grasp_with_its_lit_taxels() {
    let Some(browser) = chromium() else { return };
    let dir = scratch("chromium-feel");
    let page = dir.join("feel.html");
    let (code, _, err) = run(&[
        "feel",
        "builtin:sphere",
        "--grasps",
        "2",
        "--no-timings",
        "--out",
        dir.join("felt").to_str().unwrap(),
        "--html",
        page.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("felt/feel.json")).unwrap())
            .unwrap();
    let first = report["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| !s["execution"].is_null())
        .unwrap();
    let lit = first["execution"]["taxels"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["pressure"].as_f64().unwrap() > 0.0)
        .count();
    assert!(lit > 0);
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let (st, errors) = status(&browser, &url, &dir.join("profile"));
    assert_eq!(errors, serde_json::json!([]));
    assert!(
        st["grasp"]
            .as_str()
            .unwrap()
            .starts_with(&format!("felt {}", first["step"])),
        "{st}"
    );
    assert_eq!(st["layers"]["taxels"]["children"], 63);
    assert_eq!(st["layers"]["taxels"]["lit"], lit);
    assert_eq!(st["layers"]["contacts"]["children"], lit);
}

#[test]
fn the_screenshot_shows_the_object_and_the_hand() {
    let Some(browser) = chromium() else { return };
    if !pytools::have(&["PIL", "numpy"]) {
        return;
    }
    let (dir, url, _) = vase_page("chromium-shot");
    let shot = dir.join("vase.png");
    browse(
        &browser,
        &url,
        &format!("--screenshot={}", shot.display()),
        &dir.join("profile"),
    );
    let counts: Value = serde_json::from_str(
        pytools::run_code(COUNT, &[&shot, Path::new(&PANEL.to_string())]).trim(),
    )
    .unwrap();
    eprintln!("{}: {counts}", shot.display());
    assert_eq!(counts["size"][0], 800);
    let (object, hand) = (
        counts["object"].as_f64().unwrap(),
        counts["hand"].as_f64().unwrap(),
    );
    assert!(
        object > 0.02,
        "the object's orange covers {object} of the view"
    );
    assert!(hand > 0.01, "the hand's blue covers {hand} of the view");
    // With the hand hidden its blue is gone; the object stays.
    let bare = dir.join("bare.png");
    browse(
        &browser,
        &format!("{url}#hide=hand,taxels,contacts,normals,cones,forces"),
        &format!("--screenshot={}", bare.display()),
        &dir.join("profile"),
    );
    let counts: Value = serde_json::from_str(
        pytools::run_code(COUNT, &[&bare, Path::new(&PANEL.to_string())]).trim(),
    )
    .unwrap();
    eprintln!("{}: {counts}", bare.display());
    assert!(counts["hand"].as_f64().unwrap() < 0.001, "{counts}");
    assert!(counts["object"].as_f64().unwrap() > 0.02, "{counts}");
}
