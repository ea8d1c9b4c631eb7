//! The cluster recipes of docs/batch.md, run as written: the Slurm job
//! array's script once per array task (`SLURM_ARRAY_TASK_ID` 0 to 2 of 3)
//! and the Kubernetes Indexed Job's command once per index
//! (`JOB_COMPLETION_INDEX` 0 to 15, its `/data` volume a scratch folder),
//! each followed by the documented `feelgrasp merge`. The merged result
//! must equal one unsharded batch of the same manifest, byte for byte.
//! The scripts are read from the document, so the test fails when the
//! recipes stop working, not when they change.

mod plan_support;

use std::path::Path;
use std::process::Command;

use plan_support::{run, scratch, write_cube};

/// The bash code blocks of docs/batch.md.
fn bash_blocks() -> Vec<String> {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/batch.md");
    let text = std::fs::read_to_string(doc).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```bash") => current = Some(String::new()),
            (Some(_), "```") => blocks.push(current.take().unwrap()),
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            _ => {}
        }
    }
    blocks
}

/// The block holding `needle`, and the merge command documented after it.
fn recipe(needle: &str) -> String {
    bash_blocks()
        .into_iter()
        .find(|b| b.contains(needle))
        .unwrap_or_else(|| panic!("docs/batch.md has no recipe with {needle}"))
}

/// Runs `script` with bash in `dir`, the built binary first on the path.
fn bash(dir: &Path, script: &str, env: &[(&str, String)]) {
    let bin = Path::new(env!("CARGO_BIN_EXE_feelgrasp")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("bash")
        .arg("-c")
        .arg(script)
        .current_dir(dir)
        .env("PATH", path)
        .envs(env.iter().map(|(k, v)| (*k, v.as_str())))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{script}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A folder with `manifest.txt` of five cubes, and the unsharded batch's
/// grasps.jsonl.
fn setup(name: &str) -> (std::path::PathBuf, Vec<u8>) {
    let dir = scratch(name);
    let mut lines = String::new();
    for k in 0..5 {
        write_cube(&dir.join(format!("c{k}.obj")), 0.042 + 0.004 * k as f64);
        lines.push_str(&format!("c{k}.obj\n"));
    }
    std::fs::write(dir.join("manifest.txt"), lines).unwrap();
    let direct = dir.join("direct");
    let manifest = dir.join("manifest.txt");
    let (code, _, err) = run(&[
        "batch",
        manifest.to_str().unwrap(),
        "--goal",
        "hold",
        "--out",
        direct.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let grasps = std::fs::read(direct.join("grasps.jsonl")).unwrap();
    assert!(!grasps.is_empty());
    (dir, grasps)
}

#[test]
fn the_slurm_job_array_recipe_equals_one_batch() {
    let (dir, direct) = setup("slurm");
    let script = recipe("SLURM_ARRAY_TASK_ID");
    for task in 0..3 {
        bash(
            &dir,
            &script,
            &[
                ("SLURM_ARRAY_TASK_ID", task.to_string()),
                ("SLURM_ARRAY_TASK_COUNT", "3".into()),
                ("SLURM_CPUS_PER_TASK", "1".into()),
            ],
        );
    }
    bash(
        &dir,
        "feelgrasp merge results/shard-* --out results/all",
        &[],
    );
    let merged = std::fs::read(dir.join("results/all/grasps.jsonl")).unwrap();
    assert!(merged == direct, "the merged shards differ from one batch");
}

#[test]
fn the_kubernetes_indexed_job_recipe_equals_one_batch() {
    let (dir, direct) = setup("kubernetes");
    // The pod's shared volume /data is the scratch folder.
    let data = dir.display().to_string();
    let script = recipe("JOB_COMPLETION_INDEX").replace("/data", &data);
    for index in 0..16 {
        bash(
            &dir,
            &script,
            &[("JOB_COMPLETION_INDEX", index.to_string())],
        );
    }
    let merge =
        "feelgrasp merge /data/results/shard-* --out /data/results/all".replace("/data", &data);
    bash(&dir, &merge, &[]);
    let merged = std::fs::read(dir.join("results/all/grasps.jsonl")).unwrap();
    assert!(merged == direct, "the merged shards differ from one batch");
}
