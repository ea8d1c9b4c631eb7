//! `feelgrasp quality`: the restraint analysis of grasps given as contacts.
//!
//! One grasp per file (JSON), or with `--jsonl` one grasp per line and one
//! result per line: output line N always answers input line N, a bad line
//! answering `{"line": N, "error": "..."}`.

use std::io::{BufRead, BufWriter, Read, Write};

use anyhow::Context;
use clap::Args;
use feelgrasp::restraint::metric_names;
use feelgrasp::{analyze, AnalysisOptions, GraspAnalysis, GraspSpec};

use super::quality_table::print_table;
use crate::exit::bad_input;

/// Arguments of `feelgrasp quality`.
#[derive(Args)]
pub struct QualityArgs {
    /// The grasp file (JSON), or `-` for standard input.
    pub file: Option<String>,
    /// Analyse a built-in example instead (`--example list` names them).
    #[arg(long, value_name = "NAME", conflicts_with = "file")]
    pub example: Option<String>,
    /// Print the full result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Read one grasp per line and write one JSON result per line.
    #[arg(long, conflicts_with = "example")]
    pub jsonl: bool,
    /// Compute only these parts (comma-separated): screw, rank,
    /// form_closure, force_closure, force_closure_exact, contact_plane,
    /// epsilon_l1, epsilon_linf, volume_l1, sigma. Default: all.
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub metrics: Option<Vec<String>>,
    /// Classify this twist `wx,wy,wz,vx,vy,vz` (about the object-frame
    /// origin) against every contact: repelling, reciprocal or contrary.
    #[arg(long, value_name = "wx,wy,wz,vx,vy,vz", allow_hyphen_values = true)]
    pub twist: Option<String>,
    /// Stop the hull figures (epsilon_l1, epsilon_linf, volume_l1) after
    /// this many seconds of the analysis (of each grasp with --jsonl); a
    /// stopped figure is null, with its bounds and an entry in `errors`.
    /// Default: no time limit (the facet and work limits still hold).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub time_limit: Option<String>,
}

fn parse_time_limit(text: &str) -> anyhow::Result<std::time::Duration> {
    text.trim()
        .parse::<f64>()
        .ok()
        .and_then(|s| std::time::Duration::try_from_secs_f64(s).ok())
        .ok_or_else(|| {
            bad_input(format!(
                "--time-limit: expected a number of seconds >= 0, got {text:?}"
            ))
        })
}

/// `--example list`: the names and what each is, as a table or JSON.
fn list_examples(json: bool) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if json {
        let list: Vec<serde_json::Value> = feelgrasp::examples::EXAMPLES
            .iter()
            .map(|(name, what)| serde_json::json!({"name": name, "description": what}))
            .collect();
        serde_json::to_writer_pretty(&mut out, &list)?;
        writeln!(out)?;
    } else {
        for (n, what) in feelgrasp::examples::EXAMPLES {
            writeln!(out, "{n:26} {what}")?;
        }
    }
    out.flush().context("cannot write to standard output")
}

fn parse_twist(text: &str) -> anyhow::Result<feelgrasp::screw::Screw> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let values: Result<Vec<f64>, _> = parts.iter().map(|p| p.parse::<f64>()).collect();
    match values {
        Ok(v) if v.len() == 6 && v.iter().all(|x| x.is_finite()) => {
            Ok(feelgrasp::screw::Screw::twist(
                nalgebra::Vector3::new(v[0], v[1], v[2]),
                nalgebra::Vector3::new(v[3], v[4], v[5]),
            ))
        }
        _ => Err(bad_input(format!(
            "--twist: expected six finite numbers wx,wy,wz,vx,vy,vz, got {text:?}"
        ))),
    }
}

fn options(metrics: &Option<Vec<String>>) -> anyhow::Result<AnalysisOptions> {
    let Some(list) = metrics else {
        return Ok(AnalysisOptions::default());
    };
    metric_names::options(list.iter().map(|m| m.trim())).map_err(|e| {
        bad_input(format!(
            "--metrics: unknown part {:?} ({})",
            e.name,
            metric_names::ALL
        ))
    })
}

/// Parses and validates one grasp (a leading byte-order mark is dropped);
/// the error names the field.
fn parse(text: &str) -> Result<feelgrasp::Grasp, String> {
    let text = crate::input::strip_bom(text);
    let spec: GraspSpec = serde_json::from_str(text).map_err(|e| e.to_string())?;
    spec.build().map_err(|e| e.to_string())
}

/// Runs `feelgrasp quality`.
pub fn run(args: QualityArgs) -> anyhow::Result<()> {
    let mut opts = options(&args.metrics)?;
    if let Some(t) = &args.twist {
        opts.twist = Some(parse_twist(t)?);
    }
    if let Some(t) = &args.time_limit {
        opts.limits.time_limit = Some(parse_time_limit(t)?);
    }
    if let Some(name) = &args.example {
        if name == "list" {
            return list_examples(args.json);
        }
        let spec = feelgrasp::examples::example(name).ok_or_else(|| {
            let names: Vec<&str> = feelgrasp::examples::EXAMPLES.iter().map(|e| e.0).collect();
            bad_input(format!(
                "--example: no example {name:?}; try one of {}",
                names.join(", ")
            ))
        })?;
        let grasp = spec
            .build()
            .map_err(|e| bad_input(format!("example {name}: {e}")))?;
        return report(
            &analyze(&grasp, &opts),
            args.json,
            &format!("example {name}"),
        );
    }
    let Some(file) = args.file.as_deref() else {
        return Err(bad_input(
            "quality: give a grasp file (or - for standard input) or --example NAME",
        ));
    };
    let source = if file == "-" {
        "standard input".to_string()
    } else {
        file.to_string()
    };
    let reader: Box<dyn Read> = if file == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        Box::new(
            std::fs::File::open(file)
                .map_err(|e| bad_input(format!("{file}: cannot open: {e}")))?,
        )
    };
    if args.jsonl {
        return run_lines(reader, &source, &opts);
    }
    let mut text = String::new();
    std::io::BufReader::new(reader)
        .read_to_string(&mut text)
        .map_err(|e| bad_input(format!("{source}: cannot read: {e}")))?;
    let grasp = parse(&text).map_err(|e| bad_input(format!("{source}: {e}")))?;
    report(&analyze(&grasp, &opts), args.json, &source)
}

fn report(result: &GraspAnalysis, json: bool, title: &str) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    if json {
        serde_json::to_writer_pretty(&mut out, result)?;
        writeln!(out)?;
    } else {
        print_table(&mut out, result, title)?;
    }
    out.flush().context("cannot write to standard output")
}

/// One grasp per line in, one result per line out.
fn run_lines(reader: Box<dyn Read>, source: &str, opts: &AnalysisOptions) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    let mut out = BufWriter::with_capacity(1 << 16, stdout.lock());
    let mut bad = 0usize;
    let mut first_bad = String::new();
    let mut line = String::new();
    let mut input = std::io::BufReader::with_capacity(1 << 16, reader);
    let mut number = 0usize;
    loop {
        line.clear();
        let n = input
            .read_line(&mut line)
            .map_err(|e| bad_input(format!("{source}: line {}: cannot read: {e}", number + 1)))?;
        if n == 0 {
            break;
        }
        number += 1;
        match parse(&line) {
            Ok(grasp) => serde_json::to_writer(&mut out, &analyze(&grasp, opts))?,
            Err(e) => {
                if bad == 0 {
                    first_bad = format!("{source}: line {number}: {e}");
                }
                bad += 1;
                serde_json::to_writer(&mut out, &serde_json::json!({"line": number, "error": e}))?;
            }
        }
        out.write_all(b"\n")?;
    }
    out.flush().context("cannot write to standard output")?;
    if bad > 0 {
        return Err(bad_input(format!(
            "{bad} of {number} lines were not valid grasps; the first: {first_bad}"
        )));
    }
    Ok(())
}
