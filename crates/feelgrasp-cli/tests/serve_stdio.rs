//! `feelgrasp serve` on standard input and output: every answer's result
//! is what the command itself prints with `--json` for the same input (the
//! binary run both ways); bad requests get an error answer naming the
//! field, as the command exits with code 2 naming the flag; time limits;
//! `shutdown`.

use std::collections::HashMap;
use std::io::Write;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

const BIN: &str = env!("CARGO_BIN_EXE_feelgrasp");

/// Runs a command of the binary; its output.
fn cli(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

/// What a command prints with `--json`, parsed.
fn cli_json(args: &[&str]) -> Value {
    let o = cli(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("the command prints JSON")
}

/// Feeds `input` to `feelgrasp serve ARGS` and closes it; the answers by
/// id (each id once) and the exit status.
fn serve(args: &[&str], input: &[u8]) -> (HashMap<String, Value>, Vec<Value>, Output) {
    let mut child = Command::new(BIN)
        .arg("serve")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_vec();
    let feeder = std::thread::spawn(move || stdin.write_all(&input));
    let out = child.wait_with_output().unwrap();
    feeder
        .join()
        .unwrap()
        .expect("the service reads all its input");
    let all: Vec<Value> = String::from_utf8(out.stdout.clone())
        .expect("answers are UTF-8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("every answer is one line of JSON"))
        .collect();
    let mut by_id = HashMap::new();
    for a in &all {
        if !a["id"].is_null() {
            let id = a["id"].to_string();
            assert!(
                by_id.insert(id.clone(), a.clone()).is_none(),
                "{id} answered twice"
            );
        }
    }
    (by_id, all, out)
}

fn lines(requests: &[Value]) -> Vec<u8> {
    requests
        .iter()
        .flat_map(|r| format!("{r}\n").into_bytes())
        .collect()
}

/// The result of request `id`, which must have succeeded.
fn result<'a>(answers: &'a HashMap<String, Value>, id: &str) -> &'a Value {
    let a = &answers[&json!(id).to_string()];
    assert_eq!(a["ok"], true, "{id}: {a}");
    &a["result"]
}

#[test]
fn answers_equal_what_the_commands_print() {
    let dir = std::env::temp_dir().join(format!("serve-stdio-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let grasp = json!({"contacts": [
        {"point": [1, 0, 0], "normal": [-1, 0, 0]},
        {"point": [-0.5, 0.8660254, 0], "normal": [0.5, -0.8660254, 0], "mu": 0.3},
        {"point": [-0.5, -0.8660254, 0.1], "normal": [0.5, 0.8660254, 0]}], "mu": 0.6});
    let grasp_file = dir.join("grasp.json");
    std::fs::write(&grasp_file, grasp.to_string()).unwrap();
    let joints = [0.1, 0.3, 0.2, 0.5, 0.4, 0.5, 0.4];
    let requests = [
        json!({"id": "q1", "op": "quality", "example": "sphere-120"}),
        json!({"id": "q2", "op": "quality", "grasp": grasp, "metrics": ["force_closure", "epsilon_l1", "screw"],
               "twist": [0, 0, 1, 0, 0, 0]}),
        json!({"id": "a1", "op": "analyze", "mesh": "builtin:box", "max_sites": 20, "seed": 3}),
        json!({"id": "p1", "op": "plan", "mesh": "builtin:sphere", "top": 2, "no_timings": true}),
        json!({"id": "p2", "op": "plan", "mesh": "builtin:box", "hand": "barrett_like", "goal": "hold",
               "mu": 0.8, "top": 1, "no_timings": true}),
        json!({"id": "f1", "op": "hand_fk", "joints": joints}),
        json!({"id": "f2", "op": "hand_fk", "hand": "barrett_like"}),
        // Joints by name, as plans write `joint_angles`.
        json!({"id": "f3", "op": "hand_fk", "joints": {"f0_j0": 0.1, "f0_j2": 0.3, "f0_j3": 0.2, "f1_j2": 0.5,
                                                          "f1_j3": 0.4, "f2_j2": 0.5, "f2_j3": 0.4}}),
    ];
    let (answers, all, out) = serve(&[], &lines(&requests));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(all.len(), requests.len());
    let g = grasp_file.to_str().unwrap();
    let q = joints.map(|x| x.to_string()).join(",");
    let expected = [
        (
            "q1",
            cli_json(&["quality", "--example", "sphere-120", "--json"]),
        ),
        (
            "q2",
            cli_json(&[
                "quality",
                g,
                "--json",
                "--metrics",
                "force_closure,epsilon_l1,screw",
                "--twist",
                "0,0,1,0,0,0",
            ]),
        ),
        (
            "a1",
            cli_json(&[
                "analyze",
                "builtin:box",
                "--json",
                "--max-sites",
                "20",
                "--seed",
                "3",
            ]),
        ),
        (
            "p1",
            cli_json(&[
                "plan",
                "builtin:sphere",
                "--top",
                "2",
                "--no-timings",
                "--json",
            ]),
        ),
        (
            "p2",
            cli_json(&[
                "plan",
                "builtin:box",
                "--hand",
                "barrett_like",
                "--goal",
                "hold",
                "--mu",
                "0.8",
                "--top",
                "1",
                "--no-timings",
                "--json",
            ]),
        ),
        ("f1", cli_json(&["hand", "fk", "--joints", &q, "--json"])),
        (
            "f2",
            cli_json(&["hand", "fk", "--hand", "barrett_like", "--json"]),
        ),
        ("f3", cli_json(&["hand", "fk", "--joints", &q, "--json"])),
    ];
    for (id, want) in &expected {
        assert_eq!(
            result(&answers, id),
            want,
            "{id} differs from the command's output"
        );
    }
    assert!(!result(&answers, "p1")["grasps"]
        .as_array()
        .unwrap()
        .is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_requests_name_the_field_and_the_service_carries_on() {
    let mut input = Vec::new();
    input.extend_from_slice(b"this is not JSON\n");
    input.extend_from_slice(b"\xff\xfe\xfd not UTF-8\n");
    input.extend_from_slice(b"[1, 2, 3]\n");
    input.extend_from_slice(b"\n   \n"); // blank lines are skipped
    input.extend_from_slice(&[b'x'; 5000]); // over --max-line 4096
    input.push(b'\n');
    let bad = [
        (json!({"op": "quality", "example": "sphere-120"}), "id"),
        (json!({"id": 1, "op": "teleport"}), "op"),
        (
            json!({"id": 2, "op": "quality", "grasp": {"contacts": [{"point": [1, 0], "normal": [1, 0, 0]}]}}),
            "grasp.contacts[0].point",
        ),
        (
            json!({"id": 3, "op": "quality", "grasp": {"contacts": [{"point": [1, 0, 0], "normal": [0, 0, 0]}]}}),
            "grasp.contacts[0].normal",
        ),
        (
            json!({"id": 4, "op": "quality", "example": "sphere-120", "metrics": ["epsilon_l1", "beauty"]}),
            "metrics[1]",
        ),
        (
            json!({"id": 5, "op": "plan", "mesh": "builtin:sphere", "mux": 0.5}),
            "mux",
        ),
        (
            json!({"id": 6, "op": "plan", "mesh": "builtin:sphere", "min_force": 30}),
            "max_force",
        ),
        (
            json!({"id": 7, "op": "plan", "mesh": "builtin:sphere", "goal": "juggle"}),
            "goal",
        ),
        (
            json!({"id": 8, "op": "plan", "mesh": "builtin:teapot"}),
            "mesh",
        ),
        (json!({"id": 9, "op": "plan"}), "mesh"),
        (
            json!({"id": 10, "op": "analyze", "mesh": "builtin:box", "units": "inch"}),
            "units",
        ),
        (
            json!({"id": 11, "op": "hand_fk", "joints": [0, 0]}),
            "joints",
        ),
        (
            json!({"id": 12, "op": "hand_fk", "joints": [9, 0, 0, 0, 0, 0, 0]}),
            "joints",
        ),
        (
            json!({"id": 13, "op": "hand_fk", "hand": "octopus"}),
            "hand",
        ),
        (
            json!({"id": 14, "op": "hand_fk", "joints": "0,0"}),
            "joints",
        ),
        (
            json!({"id": 15, "op": "plan", "mesh": "builtin:sphere", "time_limit": "soon"}),
            "time_limit",
        ),
        (
            json!({"id": 16, "op": "hand_fk", "joints": [0, "x", 0, 0, 0, 0, 0]}),
            "joints[1]",
        ),
        (
            json!({"id": 17, "op": "hand_fk", "joints": {"f9_j9": 0}}),
            "joints.f9_j9",
        ),
        (
            json!({"id": 18, "op": "feel_update", "joints": [0, 0, 0, 0, 0, 0, 0], "readings": [],
                   "palm_pose": {"position": [0, 0, 0], "quaternion": [0, 0, 0, 0]}}),
            "palm_pose.quaternion",
        ),
        (
            json!({"id": 19, "op": "feel_update", "joints": [0, 0, 0, 0, 0, 0, 0],
                   "palm_pose": {"position": [0, 0, 0], "quaternion": [1, 0, 0, 0]},
                   "readings": [{"name": "f0_d2_r0_c0", "pressure": -5}]}),
            "readings[0].pressure",
        ),
        (
            json!({"id": 20, "op": "feel_update", "joints": [0, 0, 0, 0, 0, 0, 0],
                   "palm_pose": {"position": [0, 0, 0], "quaternion": [1, 0, 0, 0]},
                   "readings": [{"name": "f0_d2_r0_c0", "pressure": 5}, {"name": "f0_d2_r0_c0", "pressure": 6}]}),
            "readings[1].name",
        ),
        (
            json!({"id": 21, "op": "feel_update", "joints": [0, 0, 0, 0, 0, 0, 0], "readings": []}),
            "palm_pose",
        ),
        (
            json!({"id": 22, "op": "plan", "mesh": "builtin:box", "goal": "manipulate",
                   "task": "/no/such/task.json"}),
            "task",
        ),
        (
            json!({"id": 23, "op": "analyze", "mesh": "builtin:box", "scale": -1}),
            "scale",
        ),
        (
            json!({"id": 24, "op": "quality", "grasp": {"mu": -1,
                   "contacts": [{"point": [1, 0, 0], "normal": [1, 0, 0]}]}}),
            "grasp.mu",
        ),
    ];
    for (request, _) in &bad {
        input.extend_from_slice(format!("{request}\n").as_bytes());
    }
    // A last request without its newline is still a request.
    input.extend_from_slice(br#"{"id": "last", "op": "quality", "example": "cube-seven"}"#);
    let (answers, all, out) = serve(&["--max-line", "4096"], &input);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // One answer per line that is not blank.
    assert_eq!(all.len(), 4 + bad.len() + 1);
    let kinds: Vec<&str> = all
        .iter()
        .filter(|a| a["id"].is_null())
        .map(|a| a["error"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds.iter().filter(|k| **k == "bad_request").count(),
        4,
        "{kinds:?}"
    );
    assert_eq!(kinds.iter().filter(|k| **k == "line_too_long").count(), 1);
    let null_id_fields: Vec<&Value> = all
        .iter()
        .filter(|a| a["id"].is_null())
        .map(|a| &a["error"]["field"])
        .collect();
    assert!(
        null_id_fields.contains(&&json!("id")),
        "the request without an id is named"
    );
    for (request, field) in &bad[1..] {
        let a = &answers[&request["id"].to_string()];
        assert_eq!(a["ok"], false, "{request}: {a}");
        assert_eq!(a["error"]["kind"], "bad_request", "{request}: {a}");
        assert_eq!(a["error"]["field"], *field, "{request}: {a}");
        assert!(!a["error"]["message"].as_str().unwrap().is_empty());
    }
    let cube = cli_json(&["quality", "--example", "cube-seven", "--json"]);
    assert_eq!(result(&answers, "last"), &cube);
}

#[test]
fn what_the_service_refuses_the_command_refuses_with_exit_code_2() {
    let cases: [(&[&str], Value); 4] = [
        (
            &["plan", "builtin:sphere", "--min-force", "30"],
            json!({"op": "plan", "mesh": "builtin:sphere", "min_force": 30}),
        ),
        (
            &["plan", "builtin:teapot"],
            json!({"op": "plan", "mesh": "builtin:teapot"}),
        ),
        (
            &["hand", "fk", "--joints", "0,0"],
            json!({"op": "hand_fk", "joints": [0, 0]}),
        ),
        (
            &["analyze", "builtin:box", "--site-spacing", "-1"],
            json!({"op": "analyze", "mesh": "builtin:box", "site_spacing": -1}),
        ),
    ];
    let requests: Vec<Value> = cases
        .iter()
        .enumerate()
        .map(|(k, (_, r))| {
            let mut r = r.clone();
            r["id"] = json!(k);
            r
        })
        .collect();
    let (answers, _, _) = serve(&[], &lines(&requests));
    for (k, (args, _)) in cases.iter().enumerate() {
        assert_eq!(cli(args).status.code(), Some(2), "{args:?}");
        assert_eq!(
            answers[&k.to_string()]["error"]["kind"],
            "bad_request",
            "{args:?}"
        );
    }
}

/// Waits for the child to exit, failing the test if it runs on beyond a
/// generous bound (a hang, not a slow machine).
fn wait_for_exit(child: &mut Child) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the service did not stop"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_time_limit_answers_timeout_once_and_the_service_goes_on() {
    // One worker: the timed-out plan keeps it busy; the request queued
    // behind it with a short limit times out without running; the one
    // after it (a limit it keeps) is answered once the plan has finished
    // in the background, and the plan's late result is dropped.
    let requests = [
        json!({"id": "slow", "op": "plan", "mesh": "builtin:vase", "time_limit": 0.005}),
        json!({"id": "queued", "op": "quality", "example": "sphere-120", "time_limit": 0.001}),
        json!({"id": "after", "op": "quality", "example": "antipodal-soft", "time_limit": 600}),
    ];
    let (answers, all, out) = serve(&["--workers", "1"], &lines(&requests));
    assert!(out.status.success());
    assert_eq!(
        all.len(),
        3,
        "one answer each, none for the plan's late result: {all:?}"
    );
    for id in ["slow", "queued"] {
        let a = &answers[&json!(id).to_string()];
        assert_eq!(a["error"]["kind"], "timeout", "{a}");
        assert_eq!(a["error"]["field"], "time_limit");
    }
    let soft = cli_json(&["quality", "--example", "antipodal-soft", "--json"]);
    assert_eq!(result(&answers, "after"), &soft);
    // --time-limit gives every request without one its limit.
    let slow = json!({"id": 1, "op": "plan", "mesh": "builtin:vase"});
    let (answers, _, _) = serve(&["--time-limit", "0.005"], &lines(&[slow]));
    assert_eq!(answers["1"]["error"]["kind"], "timeout");
    let o = cli(&["serve", "--time-limit", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--time-limit"));
}

#[test]
fn shutdown_answers_what_was_read_and_ends_the_service() {
    let mut child = Command::new(BIN)
        .arg("serve")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let requests = [
        json!({"id": 1, "op": "plan", "mesh": "builtin:sphere", "top": 1}),
        json!({"id": 2, "op": "hand_fk"}),
        json!({"id": 3, "op": "shutdown"}),
    ];
    stdin.write_all(&lines(&requests)).unwrap();
    stdin.flush().unwrap();
    // Standard input stays open: the service ends on the request alone.
    let status = wait_for_exit(&mut child);
    assert!(status.success());
    let mut text = String::new();
    std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut text).unwrap();
    let ids: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap()["id"].clone())
        .collect();
    let mut sorted = ids.clone();
    sorted.sort_by_key(|v| v.as_i64());
    assert_eq!(sorted, [json!(1), json!(2), json!(3)], "{text}");
    drop(stdin);
}

#[test]
fn bad_options_exit_with_code_2_naming_the_flag() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    for (args, flag) in [
        (vec!["--workers", "0"], "--workers"),
        (vec!["--max-line", "0"], "--max-line"),
        (vec!["--listen", "no port here"], "--listen"),
        (vec!["--listen", port.as_str()], "--listen"),
    ] {
        let o = Command::new(BIN)
            .arg("serve")
            .args(&args)
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(flag),
            "{args:?}"
        );
    }
}
