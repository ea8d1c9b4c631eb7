//! The service's protocol: one JSON object per line each way
//! (docs/service.md). A request is `{"id": ..., "op": ..., "time_limit": s,
//! ...the op's fields}`; its answer is `{"id": ..., "ok": true, "result":
//! ...}` or `{"id": ..., "ok": false, "error": {"kind", "field", "message",
//! "line"}}`. Errors name the field (`grasp.contacts[0].point`), as the
//! command line names the flag.

use std::time::Duration;

use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

/// What a request asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// `feelgrasp quality --json`.
    Quality,
    /// `feelgrasp analyze --json`.
    Analyze,
    /// `feelgrasp plan --json`.
    Plan,
    /// Taxel readings -> the contacts they imply (palm and object frames).
    FeelUpdate,
    /// `feelgrasp hand fk --json`.
    HandFk,
    /// Stop reading, answer what was read, exit.
    Shutdown,
}

impl Op {
    /// Every op with its name on the wire.
    pub const ALL: [(&'static str, Op); 6] = [
        ("quality", Op::Quality),
        ("analyze", Op::Analyze),
        ("plan", Op::Plan),
        ("feel_update", Op::FeelUpdate),
        ("hand_fk", Op::HandFk),
        ("shutdown", Op::Shutdown),
    ];

    fn from_name(name: &str) -> Option<Op> {
        Op::ALL.iter().find(|(n, _)| *n == name).map(|(_, op)| *op)
    }
}

/// Why a request failed, as the answer's `error.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The request is malformed or a value is out of range (the command
    /// line's exit code 2).
    BadRequest,
    /// The line is longer than the service's maximum; it was skipped.
    LineTooLong,
    /// The request's time limit passed before its answer was ready.
    Timeout,
    /// The service is at its limit of clients.
    Busy,
    /// Anything else (the command line's exit code 1).
    Failed,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::BadRequest => "bad_request",
            Kind::LineTooLong => "line_too_long",
            Kind::Timeout => "timeout",
            Kind::Busy => "busy",
            Kind::Failed => "failed",
        }
    }
}

/// An error answer's contents.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// What kind of failure.
    pub kind: Kind,
    /// The request field at fault, when there is one.
    pub field: Option<String>,
    /// One readable sentence.
    pub message: String,
}

impl Failure {
    /// A bad request naming `field`.
    pub fn bad(field: impl Into<String>, message: impl Into<String>) -> Failure {
        Failure {
            kind: Kind::BadRequest,
            field: Some(field.into()),
            message: message.into(),
        }
    }

    /// A failure of `kind` about no field in particular.
    pub fn of(kind: Kind, message: impl Into<String>) -> Failure {
        Failure {
            kind,
            field: None,
            message: message.into(),
        }
    }

    /// An error of the command line's code paths: bad input (exit code 2)
    /// is a bad request, the rest a failure. Their messages name a flag
    /// (`--min-force 3: ...`) or the mesh; the flag they start with becomes
    /// the field, else `field` is named, and every flag in the message is
    /// written as its field (`min_force 3: ...`).
    pub fn from_cli(err: &anyhow::Error, field: &str) -> Failure {
        let original = format!("{err:#}");
        let message = flags_to_fields(&original);
        if crate::exit::code_for(err) != crate::exit::BAD_INPUT {
            return Failure::of(Kind::Failed, message);
        }
        // A flag that opens the message, or one of its parts (`context: --task ...`).
        let opening = std::iter::once(0)
            .chain(original.match_indices(": ").map(|(i, _)| i + 2))
            .find_map(|i| field_name_at(&original, i));
        match opening {
            Some(flag) => Failure::bad(flag.replace('-', "_"), message),
            None => Failure::bad(field, message),
        }
    }
}

/// The field name of a flag starting at byte `at` of `text`, if one does.
fn field_name_at(text: &str, at: usize) -> Option<&str> {
    let rest = text.get(at..)?.strip_prefix("--")?;
    let end = rest
        .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'))
        .unwrap_or(rest.len());
    (end > 0 && rest.as_bytes()[0].is_ascii_lowercase()).then(|| &rest[..end])
}

/// `text` with every flag `--min-force` written as the field `min_force`.
fn flags_to_fields(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < text.len() {
        match field_name_at(text, i) {
            Some(flag) if i == 0 || !text[..i].ends_with(|c: char| c.is_alphanumeric()) => {
                out.push_str(&flag.replace('-', "_"));
                i += 2 + flag.len();
            }
            _ => {
                let c = text[i..].chars().next().expect("inside the text");
                out.push(c);
                i += c.len_utf8();
            }
        }
    }
    out
}

/// A request whose header (`id`, `op`, `time_limit`) was read.
#[derive(Debug)]
pub struct Request {
    /// Echoed in the answer.
    pub id: Value,
    /// What to do.
    pub op: Op,
    /// The request's own time limit, if any.
    pub time_limit: Option<Duration>,
    /// The op's fields (everything but the header).
    pub body: Map<String, Value>,
}

/// Reads one line's request. The error comes with the id when the line
/// had a usable one (`Value::Null` otherwise).
pub fn parse_request(line: &[u8]) -> Result<Request, (Value, Failure)> {
    let nil = |f: Failure| (Value::Null, f);
    let text = std::str::from_utf8(line)
        .map_err(|e| nil(Failure::bad("", format!("the line is not UTF-8 text: {e}"))))?;
    let text = crate::input::strip_bom(text);
    let value: Value = serde_json::from_str(text)
        .map_err(|e| nil(Failure::bad("", format!("the line is not JSON: {e}"))))?;
    let Value::Object(mut body) = value else {
        return Err(nil(Failure::bad(
            "",
            "a request is a JSON object {\"id\": ..., \"op\": ..., ...}",
        )));
    };
    let id =
        match body.remove("id") {
            Some(id @ (Value::Number(_) | Value::String(_))) => id,
            Some(_) => return Err(nil(Failure::bad("id", "must be a number or a string"))),
            None => return Err(nil(Failure::bad(
                "id",
                "missing: every request carries an id (a number or a string), echoed in its answer",
            ))),
        };
    let fail = |f: Failure| (id.clone(), f);
    let op = match body.remove("op") {
        Some(Value::String(name)) => Op::from_name(&name).ok_or_else(|| {
            fail(Failure::bad(
                "op",
                format!("unknown op {name:?}; expected one of {}", op_names()),
            ))
        })?,
        Some(_) => return Err(fail(Failure::bad("op", "must be a string"))),
        None => {
            return Err(fail(Failure::bad(
                "op",
                format!("missing; expected one of {}", op_names()),
            )))
        }
    };
    let time_limit = match body.remove("time_limit") {
        None | Some(Value::Null) => None,
        Some(v) => Some(seconds(&v).map_err(|m| fail(Failure::bad("time_limit", m)))?),
    };
    Ok(Request {
        id,
        op,
        time_limit,
        body,
    })
}

fn op_names() -> String {
    Op::ALL.map(|(n, _)| n).join(", ")
}

/// A positive number of seconds.
pub fn seconds(v: &Value) -> Result<Duration, String> {
    v.as_f64()
        .filter(|s| *s > 0.0)
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
        .ok_or_else(|| format!("expected a positive number of seconds, got {v}"))
}

/// The op's fields read as `T`; an error names the field by its path
/// (`readings[2].pressure`), or the field of `T` that is missing or unknown.
pub fn fields<T: DeserializeOwned>(body: Map<String, Value>) -> Result<T, Failure> {
    serde_path_to_error::deserialize(Value::Object(body)).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        // A missing or unknown field is reported at the object holding it.
        let named = inner
            .split('`')
            .nth(1)
            .filter(|_| inner.starts_with("missing field") || inner.starts_with("unknown field"));
        let field = match (path.as_str(), named) {
            (".", Some(name)) => name.to_string(),
            (".", None) => String::new(),
            (p, Some(name)) if inner.starts_with("missing") => format!("{p}.{name}"),
            (p, _) => p.to_string(),
        };
        Failure::bad(field, inner)
    })
}

/// The answer line (without its newline) for request `id`.
pub fn answer(id: &Value, line: usize, outcome: &Result<String, Failure>) -> String {
    let id = serde_json::to_string(id).unwrap_or_else(|_| "null".into());
    match outcome {
        Ok(result) => format!("{{\"id\":{id},\"ok\":true,\"result\":{result}}}"),
        Err(f) => {
            let mut error = Map::new();
            error.insert("kind".into(), f.kind.name().into());
            if let Some(field) = f.field.as_ref().filter(|s| !s.is_empty()) {
                error.insert("field".into(), field.as_str().into());
            }
            error.insert("message".into(), f.message.as_str().into());
            error.insert("line".into(), line.into());
            format!(
                "{{\"id\":{id},\"ok\":false,\"error\":{}}}",
                Value::Object(error)
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_read_and_the_rest_is_the_body() {
        let r = parse_request(br#"{"id": 7, "op": "hand_fk", "time_limit": 0.5, "joints": []}"#)
            .unwrap();
        assert_eq!(r.id, Value::from(7));
        assert_eq!(r.op, Op::HandFk);
        assert_eq!(r.time_limit, Some(Duration::from_millis(500)));
        assert_eq!(r.body.keys().collect::<Vec<_>>(), ["joints"]);
    }

    #[test]
    fn a_bad_header_names_its_field_and_keeps_the_id_it_could_read() {
        let field = |line: &[u8]| {
            let (id, f) = parse_request(line).unwrap_err();
            (id, f.field.unwrap())
        };
        assert_eq!(field(b"{\"op\":\"plan\"}"), (Value::Null, "id".into()));
        assert_eq!(field(b"{\"id\":[1]}"), (Value::Null, "id".into()));
        assert_eq!(
            field(b"{\"id\":\"a\",\"op\":\"fly\"}"),
            ("a".into(), "op".into())
        );
        let limit = br#"{"id":3,"op":"plan","time_limit":-1}"#;
        assert_eq!(field(limit), (3.into(), "time_limit".into()));
        assert_eq!(field(b"\xff\xfe"), (Value::Null, String::new()));
        assert_eq!(field(b"[1, 2"), (Value::Null, String::new()));
    }

    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Sample {
        readings: Vec<Reading>,
    }

    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Reading {
        name: String,
        pressure: f64,
    }

    fn body(text: &str) -> Map<String, Value> {
        serde_json::from_str(text).unwrap()
    }

    #[test]
    fn a_bad_field_is_named_by_its_path() {
        let f = fields::<Sample>(body(r#"{"readings": [{"name": "a", "pressure": "x"}]}"#));
        assert_eq!(f.unwrap_err().field.unwrap(), "readings[0].pressure");
        let f = fields::<Sample>(body(r#"{"readings": [{"name": "a"}]}"#));
        assert_eq!(f.unwrap_err().field.unwrap(), "readings[0].pressure");
        let f = fields::<Sample>(body(r#"{"readings": [], "extra": 1}"#));
        assert_eq!(f.unwrap_err().field.unwrap(), "extra");
        let f = fields::<Sample>(body(r#"{}"#));
        assert_eq!(f.unwrap_err().field.unwrap(), "readings");
        let f = fields::<Sample>(body(
            r#"{"readings": [{"name": "a", "pressure": 1, "unit": "Pa"}]}"#,
        ));
        assert_eq!(f.unwrap_err().field.unwrap(), "readings[0].unit");
    }

    #[test]
    fn a_cli_message_naming_a_flag_names_the_field() {
        let e = crate::exit::bad_input("--min-force 3: must be below --max-force");
        let f = Failure::from_cli(&e, "mesh");
        assert_eq!(f.field.as_deref(), Some("min_force"));
        assert_eq!(f.message, "min_force 3: must be below max_force");
        let e = crate::exit::bad_input("--task").context("expected wrenches");
        assert_eq!(Failure::from_cli(&e, "goal").field.as_deref(), Some("task"));
        let e = crate::exit::bad_input("builtin:nothing: no such built-in");
        assert_eq!(Failure::from_cli(&e, "mesh").field.as_deref(), Some("mesh"));
        let e = anyhow::anyhow!("disk on fire");
        assert_eq!(Failure::from_cli(&e, "mesh").kind, Kind::Failed);
    }

    #[test]
    fn answers_are_one_line_of_json() {
        let ok = answer(&"a".into(), 1, &Ok("{\"x\":1}".into()));
        let v: Value = serde_json::from_str(&ok).unwrap();
        assert_eq!(
            v,
            serde_json::json!({"id": "a", "ok": true, "result": {"x": 1}})
        );
        let bad = answer(&Value::Null, 4, &Err(Failure::bad("op", "no\nnewline")));
        assert!(!bad.contains('\n'));
        let v: Value = serde_json::from_str(&bad).unwrap();
        assert_eq!(v["error"]["field"], "op");
        assert_eq!(v["error"]["line"], 4);
        assert_eq!(v["error"]["kind"], "bad_request");
    }
}
