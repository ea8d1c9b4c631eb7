//! A batch folder's summaries, made anew from its complete object folders:
//! `objects.jsonl`, one line per object (its `result.json`), and
//! `grasps.jsonl`, one line per grasp (the object's id with the grasp's
//! rank, score, margin, palm pose, joint angles and contacts), both in
//! manifest order, best grasp first (and, built with the cargo feature
//! `parquet`, `grasps.parquet`: [`super::summary_parquet`]). They depend
//! only on the folders, so
//! a resumed, sharded or merged batch has the same summaries as one run
//! straight through.

use std::path::Path;

use anyhow::Context;
use feelgrasp::batch::{ObjectResult, ObjectStatus, RESULT_FILE};
use serde_json::{json, Value};

use crate::output::write_atomically;

/// The results of the complete object folders in `out/objects`, in
/// manifest order.
pub(super) fn read_results(out: &Path) -> anyhow::Result<Vec<ObjectResult>> {
    let dir = out.join("objects");
    let mut results = Vec::new();
    let entries =
        std::fs::read_dir(&dir).with_context(|| format!("cannot read {}", dir.display()))?;
    for e in entries {
        let e = e.with_context(|| format!("cannot read {}", dir.display()))?;
        if e.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let file = e.path().join(RESULT_FILE);
        if !file.is_file() {
            continue;
        }
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("cannot read {}", file.display()))?;
        let r: ObjectResult = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a batch result", file.display()))?;
        results.push(r);
    }
    results.sort_by(|a, b| a.index.cmp(&b.index).then(a.id.cmp(&b.id)));
    Ok(results)
}

/// One summary line per grasp of object `id`'s plan.
fn grasp_rows(id: &str, plan: &Value) -> Vec<Value> {
    let empty = Vec::new();
    let grasps = plan["grasps"].as_array().unwrap_or(&empty);
    grasps
        .iter()
        .map(|g| {
            let contacts: Vec<Value> = g["contacts"]
                .as_array()
                .unwrap_or(&empty)
                .iter()
                .map(|c| {
                    json!({
                        "finger": c["finger"], "link": c["link"], "point": c["point"],
                        "normal": c["normal"], "force": c["force"],
                    })
                })
                .collect();
            json!({
                "id": id,
                "goal": plan["goal"],
                "rank": g["rank"],
                "score": g["score"],
                "margin": g["verdict"]["margin"],
                "palm_pose": g["palm_pose"],
                "joint_angles": g["joint_angles"],
                "contacts": contacts,
            })
        })
        .collect()
}

/// Writes `objects.jsonl` and `grasps.jsonl` of the batch folder `out`;
/// the counts of objects planned and failed and of grasps.
pub(super) fn write_summaries(out: &Path) -> anyhow::Result<(usize, usize, usize)> {
    let results = read_results(out)?;
    let (mut objects, mut grasps) = (String::new(), String::new());
    let (mut planned, mut failed, mut found) = (0, 0, 0);
    #[cfg(feature = "parquet")]
    let mut rows: Vec<Value> = Vec::new();
    for r in &results {
        objects.push_str(&serde_json::to_string(r).context("objects.jsonl")?);
        objects.push('\n');
        match r.status {
            ObjectStatus::Failed => failed += 1,
            ObjectStatus::Planned => {
                planned += 1;
                let file = out.join("objects").join(&r.id).join("plan.json");
                let text = std::fs::read_to_string(&file)
                    .with_context(|| format!("cannot read {}", file.display()))?;
                let plan: Value = serde_json::from_str(&text)
                    .with_context(|| format!("{}: not a plan", file.display()))?;
                for row in grasp_rows(&r.id, &plan) {
                    found += 1;
                    grasps.push_str(&row.to_string());
                    grasps.push('\n');
                    #[cfg(feature = "parquet")]
                    rows.push(row);
                }
            }
        }
    }
    write_atomically(&out.join("objects.jsonl"), objects.as_bytes())?;
    write_atomically(&out.join("grasps.jsonl"), grasps.as_bytes())?;
    #[cfg(feature = "parquet")]
    super::summary_parquet::write_grasps(&out.join("grasps.parquet"), &rows)?;
    Ok((planned, failed, found))
}
