//! `grasps.parquet` (cargo feature `parquet`) read back by an independent
//! reader, pyarrow, against `grasps.jsonl` of the same batch: the same
//! rows in the same order, every scalar column equal, the palm pose's
//! seven numbers, the nested fields' JSON, and a plan without a margin as
//! a null. Run with `cargo test -p feelgrasp-cli --release --features
//! parquet --test batch_parquet`; needs pyarrow in `FEELGRASP_PYTHON`
//! (crates/feelgrasp/tests/requirements.txt) and fails without it when
//! `FEELGRASP_REQUIRE_PYTHON=1`, as `.ci/run` sets.
#![cfg(feature = "parquet")]

mod plan_support;

use std::process::Command;

use plan_support::{run, scratch, write_cube};
use serde_json::Value;

const READ: &str = r#"
import json, sys
import pyarrow.parquet as pq
t = pq.read_table(sys.argv[1])
print(json.dumps({"names": t.column_names, "rows": t.to_pylist(),
                  "types": [str(f.type) for f in t.schema]}))
"#;

#[test]
fn the_parquet_summary_holds_the_rows_of_the_json_lines() {
    let python = std::env::var("FEELGRASP_PYTHON").unwrap_or_else(|_| "python3".into());
    let has_pyarrow = Command::new(&python)
        .args(["-c", "import pyarrow"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_pyarrow {
        assert!(
            std::env::var("FEELGRASP_REQUIRE_PYTHON").is_err(),
            "pyarrow is missing from {python}"
        );
        eprintln!("skipped: no pyarrow in {python}");
        return;
    }
    let dir = scratch("parquet");
    for (k, side) in [0.045, 0.05, 0.06].iter().enumerate() {
        write_cube(&dir.join(format!("c{k}.obj")), *side);
    }
    let manifest = dir.join("m.txt");
    std::fs::write(&manifest, "c0.obj\nc1.obj\nc2.obj\nbuiltin:sphere\n").unwrap();
    let out = dir.join("out");
    let (code, _, err) = run(&[
        "batch",
        manifest.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--top",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<Value> = std::fs::read_to_string(out.join("grasps.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(lines.len() >= 4, "{} grasps", lines.len());
    let read = Command::new(&python)
        .args(["-c", READ, out.join("grasps.parquet").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        read.status.success(),
        "{}",
        String::from_utf8_lossy(&read.stderr)
    );
    let table: Value = serde_json::from_slice(&read.stdout).unwrap();
    let rows = table["rows"].as_array().unwrap();
    assert_eq!(rows.len(), lines.len());
    let types: Vec<&str> = table["types"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    assert_eq!(
        types[..5],
        ["string", "string", "int64", "double", "double"]
    );
    for (row, line) in rows.iter().zip(&lines) {
        for key in ["id", "goal", "rank", "score"] {
            assert_eq!(row[key], line[key], "{key}");
        }
        // A plan without a margin gives a null.
        assert_eq!(row["margin"].as_f64(), line["margin"].as_f64());
        let pose = &line["palm_pose"];
        for (k, axis) in ["palm_x", "palm_y", "palm_z"].iter().enumerate() {
            assert_eq!(row[axis], pose["position"][k], "{axis}");
        }
        for (k, c) in ["palm_qw", "palm_qx", "palm_qy", "palm_qz"]
            .iter()
            .enumerate()
        {
            assert_eq!(row[c], pose["quaternion"][k], "{c}");
        }
        for key in ["joint_angles", "contacts"] {
            let nested: Value = serde_json::from_str(row[key].as_str().unwrap()).unwrap();
            assert_eq!(nested, line[key], "{key}");
        }
    }
}
