//! `feelgrasp batch` and `feelgrasp merge` end to end: a batch killed with
//! SIGKILL at random moments and resumed ends as one run straight through,
//! byte for byte; shards cover the manifest exactly once and merged equal
//! the unsharded run; per-object failures are recorded and the batch goes
//! on; bad input exits with code 2 naming the file, line or flag.

mod plan_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use plan_support::{run, scratch, write_cube};

/// A manifest of `n` cubes of 40 to 69 mm in `dir`, some as JSON lines
/// with options of their own.
fn cubes(dir: &Path, n: usize) -> PathBuf {
    let mut lines = String::from("# cubes for the batch tests\n");
    for k in 0..n {
        let file = format!("cube{k:02}.obj");
        write_cube(&dir.join(&file), 0.040 + 0.001 * (k % 30) as f64);
        if k % 5 == 4 {
            lines.push_str(&format!(
                "{{\"mesh\": \"{file}\", \"id\": \"c{k}\", \"goal\": \"hold\"}}\n"
            ));
        } else {
            lines.push_str(&format!("{file}\n"));
        }
    }
    let m = dir.join("manifest.txt");
    std::fs::write(&m, lines).unwrap();
    m
}

fn batch_args<'a>(manifest: &'a str, out: &'a str) -> Vec<&'a str> {
    vec!["batch", manifest, "--out", out, "--top", "1", "--jobs", "2"]
}

/// Every file under `dir` (relative path, bytes), sorted.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().display().to_string();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// A small deterministic generator of kill times (ms).
fn kill_times(n: usize) -> Vec<u64> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            150 + x % 1500
        })
        .collect()
}

#[test]
fn a_batch_killed_and_resumed_equals_one_run_straight_through() {
    let dir = scratch("batch-kill");
    let m = cubes(&dir, 30);
    let (ms, whole, killed) = (
        m.display().to_string(),
        dir.join("whole").display().to_string(),
        dir.join("killed").display().to_string(),
    );
    let (code, _, err) = run(&batch_args(&ms, &whole));
    assert_eq!(code, 0, "{err}");
    let objects = std::fs::read_to_string(dir.join("whole/objects.jsonl")).unwrap();
    assert_eq!(objects.lines().count(), 30);
    let mut interrupted = 0;
    for t in kill_times(5) {
        let mut args = batch_args(&ms, &killed);
        args.push("--resume");
        let mut child = Command::new(env!("CARGO_BIN_EXE_feelgrasp"))
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(t));
        // SIGKILL: no chance to clean up.
        let _ = child.kill();
        let _ = child.wait();
        let done = std::fs::read_dir(dir.join("killed/objects"))
            .map(|d| {
                d.filter(|e| {
                    let e = e.as_ref().unwrap();
                    !e.file_name().to_string_lossy().starts_with('.')
                })
                .count()
            })
            .unwrap_or(0);
        if done < 30 {
            interrupted += 1;
        }
    }
    assert!(
        interrupted >= 2,
        "only {interrupted} of 5 kills came before the end"
    );
    let mut args = batch_args(&ms, &killed);
    args.push("--resume");
    let (code, _, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (tree(&dir.join("whole")), tree(&dir.join("killed")));
    let names = |t: &[(String, Vec<u8>)]| t.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "the same files");
    for (x, y) in a.iter().zip(&b) {
        assert!(x.1 == y.1, "{} differs", x.0);
    }
}

#[test]
fn shards_cover_the_manifest_once_and_merged_equal_the_whole() {
    let dir = scratch("batch-shards");
    let m = cubes(&dir, 10);
    let ms = m.display().to_string();
    let whole = dir.join("whole").display().to_string();
    assert_eq!(run(&batch_args(&ms, &whole)).0, 0);
    let mut shards = Vec::new();
    for i in 0..3 {
        let out = dir.join(format!("shard{i}")).display().to_string();
        let spec = format!("{i}/3");
        let mut args = batch_args(&ms, &out);
        args.extend(["--shard", spec.as_str()]);
        let (code, _, err) = run(&args);
        assert_eq!(code, 0, "{err}");
        shards.push(out);
    }
    // Each object in exactly one shard.
    let mut seen: Vec<String> = Vec::new();
    for s in &shards {
        for e in std::fs::read_dir(Path::new(s).join("objects")).unwrap() {
            seen.push(e.unwrap().file_name().to_string_lossy().into_owned());
        }
    }
    seen.sort();
    let mut all: Vec<String> = std::fs::read_dir(dir.join("whole/objects"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    all.sort();
    assert_eq!(seen, all);
    let merged = dir.join("merged").display().to_string();
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.as_str()]);
    let (code, _, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    assert!(
        tree(&dir.join("whole")) == tree(&dir.join("merged")),
        "merged differs from whole"
    );
}

#[test]
fn a_failing_object_is_recorded_and_the_batch_goes_on() {
    let dir = scratch("batch-fail");
    write_cube(&dir.join("good.obj"), 0.05);
    std::fs::write(dir.join("broken.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    std::fs::write(
        dir.join("m.txt"),
        "good.obj\nmissing.obj\nbroken.obj\n{\"mesh\": \"good.obj\", \"id\": \"tiny\", \"scale\": 0.01}\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, err) = run(&batch_args(
        &dir.join("m.txt").display().to_string(),
        &out.display().to_string(),
    ));
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Value> = std::fs::read_to_string(out.join("objects.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let status: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["id"].as_str().unwrap(), r["status"].as_str().unwrap()))
        .collect();
    assert_eq!(
        status,
        [
            ("good", "planned"),
            ("missing", "failed"),
            ("broken", "failed"),
            ("tiny", "failed")
        ]
    );
    assert!(rows[1]["reason"].as_str().unwrap().contains("missing.obj"));
    assert!(
        rows[3]["reason"].as_str().unwrap().contains("units"),
        "{}",
        rows[3]["reason"]
    );
}

#[test]
fn bad_input_exits_with_code_2_naming_the_problem() {
    let dir = scratch("batch-bad");
    write_cube(&dir.join("a.obj"), 0.05);
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let out = dir.join("out").display().to_string();
    let bad_json = write(
        "bad.txt",
        "a.obj\n# fine\n{\"mesh\": \"a.obj\", \"colour\": 3}\n",
    );
    let twice = write("twice.txt", "a.obj\na.obj\n");
    let empty = write("empty.txt", "# nothing\n\n");
    let ok = write("ok.txt", "a.obj\n");
    let file_out = write("a_file", "x");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["batch", &bad_json, "--out", &out], "bad.txt:3"),
        (vec!["batch", &twice, "--out", &out], "used twice"),
        (vec!["batch", &empty, "--out", &out], "lists no objects"),
        (
            vec!["batch", "/no/such/manifest", "--out", &out],
            "/no/such/manifest",
        ),
        (vec!["batch", &ok, "--out", &file_out], "not a folder"),
        (
            vec!["batch", &ok, "--out", &out, "--shard", "3/2"],
            "--shard",
        ),
        (vec!["batch", &ok, "--out", &out, "--shard", "x"], "--shard"),
        // Bad settings stop the batch before any object.
        (vec!["batch", &ok, "--out", &out, "--top", "0"], "--top"),
        (vec!["batch", &ok, "--out", &out, "--mu", "-1"], "--mu"),
        (vec!["merge", &out, "--out", &file_out], "not a folder"),
    ];
    for (args, says) in cases {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // A folder of results needs --resume.
    assert_eq!(run(&["batch", &ok, "--out", &out]).0, 0);
    let (code, _, err) = run(&["batch", &ok, "--out", &out]);
    assert_eq!(code, 2);
    assert!(err.contains("--resume"), "{err}");
    let (code, _, err) = run(&[
        "merge",
        "/no/such/batch",
        "--out",
        &dir.join("m2").display().to_string(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("not a batch folder"), "{err}");
}
