//! The flags of `feelgrasp plan` that say what the planner must do, read
//! into a [`PlanConfig`]: the goal, friction and contact model, the
//! object's limits, the task, the regions to keep free or already felt, the
//! ranking's weights and the search's budget. The planner validates the
//! settings itself; [`flag_of`] names the flag of a setting for messages.

use std::path::Path;

use anyhow::Context;
use clap::Args;
use feelgrasp::plan::{FeltRegion, FreeRegion, PlanConfig, Weights};
use feelgrasp::restraint::contact::ContactModel;
use feelgrasp::Goal;
use nalgebra::{Vector3, Vector6};
use serde::Deserialize;

use super::hand_input::parse_list;
use crate::exit::bad_input;

/// What the planner is asked for (every default is `PlanConfig::new(goal)`'s).
#[derive(Args)]
pub struct PlanSettings {
    /// What the grasp is for: feel (squeeze only), hold (pick up) or manipulate.
    #[arg(long, default_value = "feel")]
    pub goal: String,
    /// Coulomb friction coefficient between digits and object [default: 0.5].
    #[arg(long, allow_hyphen_values = true)]
    pub mu: Option<f64>,
    /// Contact model: hard (default), soft (needs --torsion) or frictionless.
    #[arg(long)]
    pub model: Option<String>,
    /// Torsional friction length of soft contacts (m).
    #[arg(long, allow_hyphen_values = true)]
    pub torsion: Option<f64>,
    /// Index of the resting pose the object stands in (0 the most likely) [default: the most likely].
    #[arg(long)]
    pub rest: Option<usize>,
    /// How many grasps to return [default: 5].
    #[arg(long)]
    pub top: Option<usize>,
    /// Seed of every random choice [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Heaviest object the arm can carry (kg) [default: the paper's 3 lb, 1.361 kg].
    #[arg(long, allow_hyphen_values = true)]
    pub payload: Option<f64>,
    /// Widest part the hand may grasp (m) [default: the hand's own span].
    #[arg(long, allow_hyphen_values = true)]
    pub max_width: Option<f64>,
    /// Smallest normal force of every contact (N) [default: 0.5].
    #[arg(long, allow_hyphen_values = true)]
    pub min_force: Option<f64>,
    /// Largest normal force of every contact (N) [default: 20].
    #[arg(long, allow_hyphen_values = true)]
    pub max_force: Option<f64>,
    /// Region no contact may touch: handle, box:x0,y0,z0,x1,y1,z1 (m, object frame) or patch:K.
    #[arg(long, allow_hyphen_values = true)]
    pub keep_free: Option<String>,
    /// `--goal manipulate`: JSON list of task wrenches [fx,fy,fz,mx,my,mz]
    /// (N, N m; table frame, moments about the centre of mass).
    #[arg(long)]
    pub task: Option<std::path::PathBuf>,
    /// `--goal manipulate` without --task: disturbance added to gravity
    /// along each table direction, as a fraction of the weight [default: 0.5].
    #[arg(long, allow_hyphen_values = true)]
    pub disturbance: Option<f64>,
    /// JSON list of regions already felt, {"centre":[x,y,z],"radius":r} (m, object frame).
    #[arg(long)]
    pub felt: Option<std::path::PathBuf>,
    /// Ranking weights, e.g. epsilon=0.3,force_margin=0.2 (keys: epsilon,
    /// force_margin, centre, surface, joints, novelty; the rest keep the goal's defaults).
    #[arg(long)]
    pub weights: Option<String>,
    /// The expensive stages run until this many times --top grasps passed [default: 8].
    #[arg(long, conflicts_with = "exhaustive")]
    pub oversample: Option<usize>,
    /// Run every candidate through every stage (--oversample 0).
    #[arg(long)]
    pub exhaustive: bool,
    /// Leave the stages' times out, so that the same inputs and seed give the same output byte for byte.
    #[arg(long)]
    pub no_timings: bool,
}

/// The flag of a `PlanConfig` field (as `PlanError::BadSetting` names it).
pub fn flag_of(field: &str) -> String {
    let flag = match field {
        "min_normal_force" => "min-force",
        "max_normal_force" => "max-force",
        "task_wrenches" => "task",
        f if f.starts_with("weights") => "weights",
        f => return format!("--{}", f.replace('_', "-")),
    };
    format!("--{flag}")
}

/// The goal named by `--goal`.
pub fn goal(s: &str) -> anyhow::Result<Goal> {
    s.parse().map_err(|_| {
        bad_input(format!(
            "--goal {s}: unknown goal; expected feel, hold or manipulate"
        ))
    })
}

/// The settings the flags give, before the planner's own validation.
pub fn config(s: &PlanSettings) -> anyhow::Result<PlanConfig> {
    let goal = goal(&s.goal)?;
    let mut c = PlanConfig::new(goal);
    if let Some(v) = s.mu {
        c.mu = v;
    }
    c.model = contact_model(s.model.as_deref(), s.torsion)?;
    c.rest = s.rest;
    if let Some(v) = s.top {
        c.top = v;
    }
    if let Some(v) = s.seed {
        c.seed = v;
    }
    if let Some(v) = s.payload {
        c.payload = v;
    }
    c.max_width = s.max_width;
    if let Some(v) = s.min_force {
        c.min_normal_force = v;
    }
    if let Some(v) = s.max_force {
        c.max_normal_force = v;
    }
    if let Some(k) = &s.keep_free {
        c.keep_free = Some(free_region(k)?);
    }
    if let Some(path) = &s.task {
        if goal != Goal::Manipulate {
            return Err(bad_input(format!(
                "--task {}: task wrenches apply to --goal manipulate only",
                path.display()
            )));
        }
        c.task_wrenches = task_file(path)?;
    }
    if let Some(v) = s.disturbance {
        if goal != Goal::Manipulate || s.task.is_some() {
            return Err(bad_input(
                "--disturbance applies to --goal manipulate without --task only",
            ));
        }
        c.disturbance = v;
    }
    if let Some(path) = &s.felt {
        c.felt = felt_file(path)?;
    }
    if let Some(w) = &s.weights {
        c.weights = Some(weights(w, Weights::for_goal(goal))?);
    }
    if let Some(v) = s.oversample {
        c.oversample = v;
    }
    if s.exhaustive {
        c.oversample = 0;
    }
    c.timings = !s.no_timings;
    Ok(c)
}

fn contact_model(model: Option<&str>, torsion: Option<f64>) -> anyhow::Result<ContactModel> {
    match (model.unwrap_or("hard"), torsion) {
        ("hard", None) => Ok(ContactModel::Hard),
        ("frictionless", None) => Ok(ContactModel::Frictionless),
        ("soft", Some(torsion)) => Ok(ContactModel::Soft { torsion }),
        ("soft", None) => Err(bad_input(
            "--model soft needs --torsion M (the torsional friction length, m)",
        )),
        ("hard" | "frictionless", Some(_)) => {
            Err(bad_input("--torsion applies to --model soft only"))
        }
        (other, _) => Err(bad_input(format!(
            "--model {other}: unknown contact model; expected hard, soft or frictionless"
        ))),
    }
}

/// `handle`, `box:x0,y0,z0,x1,y1,z1` or `patch:K`.
fn free_region(s: &str) -> anyhow::Result<FreeRegion> {
    let what = "--keep-free";
    if s == "handle" {
        return Ok(FreeRegion::Handle);
    }
    if let Some(k) = s.strip_prefix("patch:") {
        let index = k.trim().parse().map_err(|_| {
            bad_input(format!(
                "{what} {s}: patch:K needs a patch index K (see `feelgrasp analyze`)"
            ))
        })?;
        return Ok(FreeRegion::Patch { index });
    }
    if let Some(b) = s.strip_prefix("box:") {
        let v = parse_list(b, what)?;
        if v.len() != 6 {
            return Err(bad_input(format!(
                "{what} {s}: box: needs 6 comma-separated numbers x0,y0,z0,x1,y1,z1, got {}",
                v.len()
            )));
        }
        return Ok(FreeRegion::Box {
            min: Vector3::new(v[0], v[1], v[2]),
            max: Vector3::new(v[3], v[4], v[5]),
        });
    }
    Err(bad_input(format!(
        "{what} {s}: expected handle, box:x0,y0,z0,x1,y1,z1 or patch:K"
    )))
}

/// Reads a JSON file given with `flag`, naming the file in every error.
fn read_json<T: for<'de> Deserialize<'de>>(flag: &str, path: &Path) -> anyhow::Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad_input(format!("{flag} {}: cannot read: {e}", path.display())))?;
    serde_json::from_str(crate::input::strip_bom(&text))
        .map_err(|e| bad_input(format!("{flag} {}: {e}", path.display())))
}

/// The task wrenches of `--task FILE`.
fn task_file(path: &Path) -> anyhow::Result<Vec<Vector6<f64>>> {
    let list: Vec<[f64; 6]> = read_json("--task", path)
        .context("expected a JSON list of wrenches [fx, fy, fz, mx, my, mz]")?;
    if list.is_empty() {
        return Err(bad_input(format!(
            "--task {}: the list of wrenches is empty",
            path.display()
        )));
    }
    Ok(list.iter().map(|w| Vector6::from_row_slice(w)).collect())
}

/// A region of `--felt FILE`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FeltEntry {
    centre: [f64; 3],
    radius: f64,
}

/// The regions of `--felt FILE`.
fn felt_file(path: &Path) -> anyhow::Result<Vec<FeltRegion>> {
    let list: Vec<FeltEntry> = read_json("--felt", path)
        .context("expected a JSON list of {\"centre\": [x, y, z], \"radius\": r}")?;
    Ok(list
        .iter()
        .map(|f| FeltRegion {
            centre: Vector3::from(f.centre),
            radius: f.radius,
        })
        .collect())
}

/// `--weights key=value,...` over the goal's defaults.
fn weights(s: &str, mut w: Weights) -> anyhow::Result<Weights> {
    const KEYS: &str = "epsilon, force_margin, centre, surface, joints, novelty";
    for item in s.split(',').filter(|i| !i.trim().is_empty()) {
        let (key, value) = item.split_once('=').ok_or_else(|| {
            bad_input(format!(
                "--weights: {item:?} is not key=value (keys: {KEYS})"
            ))
        })?;
        let v: f64 = value.trim().parse().map_err(|_| {
            bad_input(format!(
                "--weights: {}: not a number: {value:?}",
                key.trim()
            ))
        })?;
        let slot = match key.trim() {
            "epsilon" => &mut w.epsilon,
            "force_margin" => &mut w.force_margin,
            "centre" => &mut w.centre,
            "surface" => &mut w.surface,
            "joints" => &mut w.joints,
            "novelty" => &mut w.novelty,
            other => {
                return Err(bad_input(format!(
                    "--weights: unknown key {other:?}; expected one of {KEYS}"
                )))
            }
        };
        *slot = v;
    }
    Ok(w)
}
