//! The Python client of docs/service.md runs as written against this
//! binary (standard library only: any Python 3). `FEELGRASP_PYTHON` names
//! the interpreter (default `python3`); without one the test is skipped,
//! unless `FEELGRASP_REQUIRE_PYTHON` is set (as `.ci/run` does).

use std::path::Path;
use std::process::Command;

#[test]
fn the_documented_python_client_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/service.md")).unwrap();
    let start = doc
        .find("```python\n")
        .expect("docs/service.md shows a Python client")
        + 10;
    let code = &doc[start..start + doc[start..].find("```").unwrap()];
    let python = std::env::var("FEELGRASP_PYTHON").unwrap_or_else(|_| "python3".into());
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_feelgrasp")).parent().unwrap();
    let path = std::env::join_paths(std::iter::once(bin_dir.to_path_buf()).chain(
        std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()),
    ))
    .unwrap();
    let out = match Command::new(&python)
        .args(["-c", code])
        .env("PATH", path)
        .output()
    {
        Ok(out) => out,
        Err(e) if std::env::var_os("FEELGRASP_REQUIRE_PYTHON").is_none() => {
            eprintln!("skipped: cannot run {python}: {e}");
            return;
        }
        Err(e) => panic!("FEELGRASP_REQUIRE_PYTHON is set but {python} cannot run: {e}"),
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the client failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The README's grasp is force-closed with epsilon 0.2759.
    assert!(stdout.starts_with("True 0.2759"), "{stdout}");
    assert!(
        stdout.contains("'finger': 1"),
        "the reading implied a contact: {stdout}"
    );
}
