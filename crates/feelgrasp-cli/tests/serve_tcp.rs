//! `feelgrasp serve --listen` under load: 10 000 mixed requests from 8
//! concurrent clients on localhost, each answered exactly once, under its
//! own id, with what the command itself prints for the same input, while
//! other clients send garbage, half lines, oversized lines and disconnect
//! abruptly; then `shutdown` ends the service cleanly.

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Write};
use std::net::{Shutdown, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

const BIN: &str = env!("CARGO_BIN_EXE_feelgrasp");
const CLIENTS: usize = 8;
const PER_CLIENT: usize = 1250;
const EXAMPLES: [&str; 9] = [
    "sphere-120",
    "sphere-120-frictionless",
    "antipodal-hard",
    "antipodal-soft",
    "sphere-0-60-120",
    "sphere-0-90-180",
    "cube-faces",
    "cube-seven",
    "cube-twelve",
];
const JOINTS: [f64; 7] = [0.0, 0.3, 0.2, 0.5, 0.4, 0.5, 0.4];

/// A running service and its address.
struct Server {
    child: Child,
    addr: String,
}

impl Server {
    fn start(args: &[&str]) -> Server {
        let mut child = Command::new(BIN)
            .args(["serve", "--listen", "127.0.0.1:0"])
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the binary runs");
        let mut first = String::new();
        BufReader::new(child.stdout.as_mut().unwrap())
            .read_line(&mut first)
            .unwrap();
        let said: Value = serde_json::from_str(&first).expect("the address comes first, as JSON");
        let addr = said["listening"].as_str().unwrap().to_string();
        Server { child, addr }
    }

    fn connect(&self) -> TcpStream {
        let s = TcpStream::connect(&self.addr).expect("the service accepts");
        s.set_read_timeout(Some(Duration::from_secs(300))).unwrap();
        s
    }

    /// Sends `shutdown` on a new connection and waits for the process to
    /// end; its success.
    fn shut_down(self) -> bool {
        let s = self.connect();
        self.shut_down_on(s)
    }

    /// The same on connection `s`.
    fn shut_down_on(mut self, mut s: TcpStream) -> bool {
        writeln!(s, "{}", json!({"id": "bye", "op": "shutdown"})).unwrap();
        let mut ack = String::new();
        BufReader::new(&s).read_line(&mut ack).unwrap();
        let ack: Value = serde_json::from_str(&ack).unwrap();
        assert_eq!(
            ack,
            json!({"id": "bye", "ok": true, "result": {"shutdown": true}})
        );
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status.success();
            }
            assert!(
                start.elapsed() < Duration::from_secs(120),
                "the service did not stop"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// What the command prints with `--json` for these arguments.
fn cli_json(args: &[String]) -> Value {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// What request `i` of the mix is: its body, and the command whose
/// `--json` output its result must equal (`None`: an error is expected,
/// with this field).
enum Expect {
    Cli(Vec<String>),
    Error(&'static str),
    Same, // no command prints it: every answer to the body must agree
    Timeout,
}

fn mixed(i: usize) -> (Value, Expect) {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    match i % 20 {
        0..=7 => {
            let name = EXAMPLES[(i / 20) % EXAMPLES.len()];
            let (metrics, flag) = match (i / 20 / EXAMPLES.len()) % 3 {
                0 => (
                    json!(["force_closure", "epsilon_l1"]),
                    "force_closure,epsilon_l1",
                ),
                1 => (
                    json!(["rank", "sigma", "contact_plane"]),
                    "rank,sigma,contact_plane",
                ),
                _ => (Value::Null, ""),
            };
            let mut args = s(&["quality", "--example", name, "--json"]);
            if !flag.is_empty() {
                args.extend(s(&["--metrics", flag]));
            }
            (
                json!({"op": "quality", "example": name, "metrics": metrics}),
                Expect::Cli(args),
            )
        }
        8..=11 => {
            let t = (i % 5) as f64 / 4.0;
            let q = JOINTS.map(|x| x * t);
            let text = q.map(|x| x.to_string()).join(",");
            (
                json!({"op": "hand_fk", "joints": q}),
                Expect::Cli(s(&["hand", "fk", "--joints", &text, "--json"])),
            )
        }
        12 | 13 => (
            json!({"op": "feel_update", "joints": JOINTS,
                   "palm_pose": {"position": [0.01, 0.02, -0.1], "quaternion": [0.5, 0.5, 0.5, 0.5]},
                   "readings": [{"name": "f1_d3_r2_c2", "pressure": 31000}, {"name": "f1_d3_r2_c1", "pressure": 9000},
                                {"name": "f0_d3_r2_c1", "pressure": 1000}]}),
            Expect::Same,
        ),
        14 => (
            json!({"op": "analyze", "mesh": "builtin:sphere", "max_sites": 10}),
            Expect::Cli(s(&[
                "analyze",
                "builtin:sphere",
                "--max-sites",
                "10",
                "--json",
            ])),
        ),
        15 => (
            json!({"op": "hand_fk", "joints": [1, 2]}),
            Expect::Error("joints"),
        ),
        16 => (
            json!({"op": "quality", "example": "sphere-120", "metrics": ["speed"]}),
            Expect::Error("metrics[0]"),
        ),
        17 => (
            json!({"op": "feel_update", "joints": JOINTS, "palm_pose": {"position": [0, 0, 0], "quaternion": [1, 0, 0, 0]},
                      "readings": [{"name": "f9_d9", "pressure": 1}]}),
            Expect::Error("readings[0].name"),
        ),
        18 => (json!({"op": "levitate"}), Expect::Error("op")),
        // A plan with a time limit far too short for it.
        _ if i % 4000 == 2019 => (
            json!({"op": "plan", "mesh": "builtin:sphere", "time_limit": 0.001}),
            Expect::Timeout,
        ),
        _ if i % 2000 == 19 => (
            json!({"op": "plan", "mesh": "builtin:sphere", "top": 1, "no_timings": true}),
            Expect::Cli(s(&[
                "plan",
                "builtin:sphere",
                "--top",
                "1",
                "--no-timings",
                "--json",
            ])),
        ),
        _ => (
            json!({"op": "quality", "example": "cube-seven", "metrics": ["form_closure"]}),
            Expect::Cli(s(&[
                "quality",
                "--example",
                "cube-seven",
                "--metrics",
                "form_closure",
                "--json",
            ])),
        ),
    }
}

/// Sends client `c`'s requests pipelined, reads its answers as they come;
/// the answers by id.
fn run_client(server: &Server, c: usize) -> HashMap<String, Value> {
    let stream = server.connect();
    let mut out = stream.try_clone().unwrap();
    let sender = std::thread::spawn(move || {
        let mut text = String::new();
        for k in 0..PER_CLIENT {
            let (mut body, _) = mixed(c * PER_CLIENT + k);
            body["id"] = json!(format!("c{c}-{k}"));
            // Every third request with a (generous) time limit runs on the
            // workers and is answered out of order; the rest on the client's thread.
            if k % 3 == 0 && body.get("time_limit").is_none() {
                body["time_limit"] = json!(600);
            }
            text.push_str(&format!("{body}\n"));
        }
        out.write_all(text.as_bytes()).unwrap();
        out.shutdown(Shutdown::Write).unwrap(); // half-closed: the answers still come
    });
    let mut answers = HashMap::new();
    for line in BufReader::new(&stream).lines() {
        let a: Value = serde_json::from_str(&line.unwrap()).expect("an answer is JSON");
        let id = a["id"]
            .as_str()
            .expect("every answer has its request's id")
            .to_string();
        assert!(
            answers.insert(id.clone(), a).is_none(),
            "{id} answered twice"
        );
    }
    sender.join().unwrap();
    answers
}

/// Clients that misbehave while the others are served.
fn misbehave(server: &Server) {
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut byte = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        match (rng >> 24) as u8 {
            b'\n' => b'?',
            b => b,
        }
    };
    for round in 0..10 {
        // Garbage: each line answered with an error, no id.
        let mut s = server.connect();
        let mut garbage = Vec::new();
        for _ in 0..20 {
            garbage.push(b'#');
            garbage.extend((0..40).map(|_| byte()));
            garbage.push(b'\n');
        }
        s.write_all(&garbage).unwrap();
        let mut r = BufReader::new(s.try_clone().unwrap());
        for _ in 0..20 {
            let mut line = String::new();
            r.read_line(&mut line).unwrap();
            let a: Value = serde_json::from_str(&line).unwrap();
            assert_eq!(
                (a["id"].clone(), a["error"]["kind"].clone()),
                (Value::Null, json!("bad_request")),
                "{a}"
            );
        }
        // An oversized line, then a good request on the same connection.
        s.write_all(&vec![b'{'; 300_000]).unwrap();
        writeln!(
            s,
            "\n{}",
            json!({"id": round, "op": "quality", "example": "sphere-120", "metrics": ["rank"]})
        )
        .unwrap();
        let mut line = String::new();
        r.read_line(&mut line).unwrap();
        assert_eq!(
            serde_json::from_str::<Value>(&line).unwrap()["error"]["kind"],
            "line_too_long"
        );
        line.clear();
        r.read_line(&mut line).unwrap();
        assert_eq!(
            serde_json::from_str::<Value>(&line).unwrap()["ok"],
            true,
            "{line}"
        );
        // Half a line, then gone.
        let mut s = server.connect();
        s.write_all(br#"{"id": "half", "op": "qual"#).unwrap();
        drop(s);
        // Requests, then gone without reading an answer (a reset).
        let mut s = server.connect();
        let burst: String = (0..200)
            .map(|k| format!("{}\n", json!({"id": k, "op": "hand_fk"})))
            .collect();
        s.write_all(burst.as_bytes()).unwrap();
        drop(s);
        // A connection and nothing else.
        drop(server.connect());
    }
}

#[test]
fn ten_thousand_mixed_requests_from_eight_clients_each_answered_once() {
    let server = Server::start(&["--max-line", "65536"]);
    let answers: Vec<HashMap<String, Value>> = std::thread::scope(|scope| {
        let clients: Vec<_> = (0..CLIENTS)
            .map(|c| {
                scope.spawn({
                    let server = &server;
                    move || run_client(server, c)
                })
            })
            .collect();
        scope.spawn(|| misbehave(&server));
        clients.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // What each distinct request should answer, from the command itself.
    let mut expected: HashMap<String, Value> = HashMap::new();
    let mut same: HashMap<String, Value> = HashMap::new();
    let (mut total, mut timeouts) = (0, 0);
    for (c, answers) in answers.iter().enumerate() {
        assert_eq!(
            answers.len(),
            PER_CLIENT,
            "client {c}: answers lost or foreign"
        );
        for k in 0..PER_CLIENT {
            let id = format!("c{c}-{k}");
            let a = answers
                .get(&id)
                .unwrap_or_else(|| panic!("{id} not answered"));
            let (body, expect) = mixed(c * PER_CLIENT + k);
            match expect {
                Expect::Cli(args) => {
                    let want = expected
                        .entry(args.join(" "))
                        .or_insert_with(|| cli_json(&args));
                    assert_eq!(a["ok"], true, "{id}: {a}");
                    assert_eq!(&a["result"], want, "{id}: {body}");
                }
                Expect::Error(field) => {
                    assert_eq!(a["error"]["kind"], "bad_request", "{id}: {a}");
                    assert_eq!(a["error"]["field"], field, "{id}: {a}");
                }
                Expect::Timeout => {
                    assert_eq!(a["error"]["kind"], "timeout", "{id}: {a}");
                    timeouts += 1;
                }
                Expect::Same => {
                    assert_eq!(a["ok"], true, "{id}: {a}");
                    let first = same
                        .entry(body.to_string())
                        .or_insert_with(|| a["result"].clone());
                    assert_eq!(&a["result"], first, "{id}");
                }
            }
            total += 1;
        }
    }
    assert_eq!((total, timeouts), (10_000, 2));
    let felt = same.values().next().expect("feel_update was in the mix");
    assert_eq!(
        felt["lit"], 2,
        "the reading under the threshold is not lit: {felt}"
    );
    assert!(server.shut_down(), "the service exits with success");
}

#[test]
fn a_client_over_the_limit_is_told_busy_and_shutdown_closes_idle_clients() {
    let server = Server::start(&["--max-clients", "2"]);
    let ask = |s: &TcpStream, id: &str| {
        writeln!(&*s, "{}", json!({"id": id, "op": "hand_fk"})).unwrap();
        let mut line = String::new();
        BufReader::new(s).read_line(&mut line).unwrap();
        serde_json::from_str::<Value>(&line).unwrap()
    };
    let idle = server.connect();
    assert_eq!(ask(&idle, "a")["ok"], true);
    let second = server.connect();
    assert_eq!(ask(&second, "b")["ok"], true);
    let third = server.connect();
    let mut line = String::new();
    BufReader::new(&third).read_line(&mut line).unwrap();
    let busy: Value = serde_json::from_str(&line).unwrap();
    assert_eq!(busy["error"]["kind"], "busy", "{busy}");
    assert!(
        server.shut_down_on(second),
        "the service exits with success"
    );
    line.clear();
    assert_eq!(
        BufReader::new(&idle).read_line(&mut line).unwrap(),
        0,
        "the idle client sees the end"
    );
}
