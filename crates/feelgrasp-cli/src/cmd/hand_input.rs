//! What every `feelgrasp hand` command reads: which hand (`--hand`,
//! `--side`, `--params`), the joint vector, lengths, lists and vectors
//! given on the command line, and how the answer is printed.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use feelgrasp::hand::urdf_in::{from_urdf_file, side_from_file};
use feelgrasp::hand::{builtin, HandError, HandModel, Pamh, PamhParams};
use nalgebra::Vector3;
use serde_json::Value;

use crate::exit::bad_input;

/// Which hand to use.
#[derive(Args, Clone)]
pub(super) struct HandChoice {
    /// `pamh` (default), `barrett_like`, or a URDF file.
    #[arg(long, default_value = "pamh", global = true)]
    hand: String,
    /// Side file (fingers, taxels, drives) for a URDF hand; default FILE.hand.json beside it if present.
    #[arg(long, global = true)]
    side: Option<PathBuf>,
    /// PAMH parameter file overriding the built-in one (see docs/pamh.md).
    #[arg(long, global = true)]
    params: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long, global = true)]
    pub(super) json: bool,
}

impl HandChoice {
    /// What `--hand` names.
    pub(super) fn name(&self) -> &str {
        &self.hand
    }
}

/// Library errors caused by the input exit with code 2.
pub(super) fn lib(e: HandError) -> anyhow::Error {
    match e {
        HandError::Geometry(_) => anyhow::Error::new(e),
        other => bad_input(other.to_string()),
    }
}

pub(super) struct Loaded {
    pub(super) model: HandModel,
    pub(super) pamh: Option<Pamh>,
    /// Mesh files of a URDF hand that could not be found or are not STL.
    pub(super) unresolved: Vec<String>,
}

/// What `--hand` takes, for messages.
const HAND_CHOICES: &str = "pamh, barrett_like or a URDF file";

pub(super) fn load(c: &HandChoice) -> anyhow::Result<Loaded> {
    if c.hand == "pamh" {
        if c.side.is_some() {
            return Err(bad_input(
                "--side applies to a URDF hand only, not --hand pamh (see --params)",
            ));
        }
        let params = match &c.params {
            Some(p) => {
                if p.is_dir() {
                    return Err(bad_input(format!(
                        "--params {}: is a directory; expected a PAMH parameter file (JSON, see docs/pamh.md)",
                        p.display()
                    )));
                }
                PamhParams::from_file(p).map_err(lib)?
            }
            None => PamhParams::builtin(),
        };
        let pamh = Pamh::new(params).map_err(|e| match &c.params {
            Some(p) => lib(e.in_file(p)),
            None => lib(e),
        })?;
        return Ok(Loaded {
            model: pamh.model.clone(),
            pamh: Some(pamh),
            unresolved: Vec::new(),
        });
    }
    if c.params.is_some() {
        return Err(bad_input("--params applies to --hand pamh only"));
    }
    if c.side.is_some() && !Path::new(&c.hand).is_file() && !c.hand.ends_with(".urdf") {
        return Err(bad_input(format!(
            "--side applies to a URDF hand only, not --hand {}",
            c.hand
        )));
    }
    let path = Path::new(&c.hand);
    if path.is_dir() {
        return Err(bad_input(format!(
            "--hand {}: is a directory; expected {HAND_CHOICES}",
            path.display()
        )));
    }
    if !c.hand.ends_with(".urdf") && !path.exists() {
        return Ok(Loaded {
            model: builtin::by_name(&c.hand).map_err(|e| {
                bad_input(format!("--hand {}: {e}; expected {HAND_CHOICES}", c.hand))
            })?,
            pamh: None,
            unresolved: Vec::new(),
        });
    }
    if !path.is_file() {
        return Err(bad_input(format!(
            "--hand {}: no such file; expected {HAND_CHOICES}",
            path.display()
        )));
    }
    let side_path = c.side.clone().or_else(|| {
        let p = path.with_extension("hand.json");
        p.is_file().then_some(p)
    });
    let side = match &side_path {
        Some(p) if p.is_dir() => {
            return Err(bad_input(format!(
                "--side {}: is a directory; expected a side file (JSON)",
                p.display()
            )))
        }
        Some(p) => Some(side_from_file(p).map_err(lib)?),
        None => None,
    };
    // Errors in what the side file says name the side file, others the URDF.
    let (model, unresolved) =
        from_urdf_file(path, side.as_ref()).map_err(|e| match (&e, &side_path) {
            (HandError::Side(_), Some(p)) => lib(e.in_file(p)),
            _ => lib(e.in_file(path)),
        })?;
    Ok(Loaded {
        model,
        pamh: None,
        unresolved,
    })
}

/// Parses a length such as `2mm`, `0.5cm`, `0.002m` or `0.002` (metres).
pub fn parse_length(s: &str) -> anyhow::Result<f64> {
    let t = s.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("mm") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix("cm") {
        (n, 1e-2)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| bad_input(format!("not a length: {s:?}")))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(bad_input(format!("length must be positive: {s:?}")));
    }
    Ok(v * scale)
}

pub(super) fn parse_list(s: &str, what: &str) -> anyhow::Result<Vec<f64>> {
    if s.trim().is_empty() {
        return Ok(Vec::new());
    }
    s.split(',')
        .map(|x| {
            let v: f64 = x
                .trim()
                .parse()
                .map_err(|_| bad_input(format!("{what}: not a number: {x:?}")))?;
            if !v.is_finite() {
                return Err(bad_input(format!("{what}: not finite: {x:?}")));
            }
            Ok(v)
        })
        .collect()
}

pub(super) fn parse_vec3(s: &str, what: &str) -> anyhow::Result<Vector3<f64>> {
    let v = parse_list(s, what)?;
    if v.len() != 3 {
        return Err(bad_input(format!(
            "{what} needs 3 comma-separated numbers, got {}",
            v.len()
        )));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

pub(super) fn print(json_out: bool, value: &Value, text: String) -> anyhow::Result<()> {
    use std::io::Write;
    let body = if json_out {
        let mut t = serde_json::to_string_pretty(value).context("JSON output")?;
        t.push('\n');
        t
    } else {
        text
    };
    let mut out = std::io::stdout().lock();
    match out.write_all(body.as_bytes()).and_then(|_| out.flush()) {
        // A reader that stopped early (`| head`) is not an error.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to standard output"),
    }
}

/// The joint vector given with `--joints` (radians, model order), or all
/// zeros when none is given.
pub(super) fn joint_vector(m: &HandModel, joints: Option<&str>) -> anyhow::Result<Vec<f64>> {
    match joints {
        Some(s) => parse_list(s, "--joints"),
        None => Ok(vec![0.0; m.dof()]),
    }
}
