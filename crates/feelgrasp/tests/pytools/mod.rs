//! The Python interpreter of the checks against independent libraries
//! (yourdfpy, trimesh, PyBullet, MuJoCo; versions pinned in
//! `tests/requirements.txt`). `FEELGRASP_PYTHON` names it (default
//! `python3`); a check whose modules are missing is skipped with a message,
//! unless `FEELGRASP_REQUIRE_PYTHON` is set (as `.ci/run` does), when it fails.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The interpreter: `FEELGRASP_PYTHON`, else `python3`.
pub fn python() -> String {
    std::env::var("FEELGRASP_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Whether the interpreter imports every module; when not, panics if
/// `FEELGRASP_REQUIRE_PYTHON` is set, else prints why the caller skips.
pub fn have(modules: &[&str]) -> bool {
    let py = python();
    let ok = Command::new(&py)
        .args(["-c", &format!("import {}", modules.join(", "))])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        let what = format!(
            "{py} with {} (pip install -r crates/feelgrasp/tests/requirements.txt)",
            modules.join(", ")
        );
        if std::env::var_os("FEELGRASP_REQUIRE_PYTHON").is_some() {
            panic!("FEELGRASP_REQUIRE_PYTHON is set but {what} is missing");
        }
        eprintln!("skipped: {what} not found");
    }
    ok
}

/// Runs `tests/SCRIPT` with `args` and returns its standard output; panics
/// with both outputs when it fails.
pub fn run(script: &str, args: &[&Path]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join(script);
    let out = Command::new(python())
        .arg(&path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{script} failed: {stdout} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Runs a `-c` program with `args` and returns its standard output; panics
/// with both outputs when it fails.
pub fn run_code(code: &str, args: &[&Path]) -> String {
    let out = Command::new(python())
        .args(["-c", code])
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "python -c failed: {stdout} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}
