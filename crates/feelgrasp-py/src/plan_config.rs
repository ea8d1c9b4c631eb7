//! The keyword arguments of `plan` and `feel` that say what the planner
//! must do, read into a `PlanConfig` as `feelgrasp plan` reads its flags
//! (glue ported from the CLI's `plan_config.rs`): the keyword is the flag
//! without its dashes, `-` as `_` (`min_force` for `--min-force`), and
//! every default is `PlanConfig::new(goal)`'s.

use feelgrasp::plan::{FeltRegion, FreeRegion, PlanConfig, Weights};
use feelgrasp::restraint::contact::ContactModel;
use feelgrasp::Goal;
use nalgebra::{Vector3, Vector6};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::floats;
use crate::errors::bad;
use crate::kwargs::Kwargs;

/// The keyword of a `PlanConfig` field (as `PlanError::BadSetting` names it).
pub fn keyword_of(field: &str) -> &str {
    match field {
        "min_normal_force" => "min_force",
        "max_normal_force" => "max_force",
        "task_wrenches" => "task",
        f if f.starts_with("weights") => "weights",
        f => f,
    }
}

/// The goal named by `goal`.
pub fn goal(s: &str) -> PyResult<Goal> {
    s.parse().map_err(|_| {
        bad(format!(
            "goal: unknown goal {s:?}; expected feel, hold or manipulate"
        ))
    })
}

/// Takes the planner's keywords from `kw` into a `PlanConfig`.
pub fn config(kw: &mut Kwargs<'_>) -> PyResult<PlanConfig> {
    let goal_name: String = kw.take("goal", "a str")?.unwrap_or_else(|| "feel".into());
    let goal = goal(&goal_name)?;
    let mut c = PlanConfig::new(goal);
    if let Some(v) = kw.take("mu", "a number")? {
        c.mu = v;
    }
    let model: Option<String> = kw.take("model", "a str")?;
    let torsion: Option<f64> = kw.take("torsion", "a number")?;
    c.model = contact_model(model.as_deref(), torsion)?;
    c.rest = kw.take("rest", "a pose index (int)")?;
    if let Some(v) = kw.take("top", "an int")? {
        c.top = v;
    }
    if let Some(v) = kw.take("seed", "an int >= 0")? {
        c.seed = v;
    }
    if let Some(v) = kw.take("payload", "a number (kg)")? {
        c.payload = v;
    }
    c.max_width = kw.take("max_width", "a number (m)")?;
    if let Some(v) = kw.take("min_force", "a number (N)")? {
        c.min_normal_force = v;
    }
    if let Some(v) = kw.take("max_force", "a number (N)")? {
        c.max_normal_force = v;
    }
    if let Some(k) = kw.take::<String>("keep_free", "a str")? {
        c.keep_free = Some(free_region(&k)?);
    }
    let task = kw.take_any("task")?;
    if let Some(t) = &task {
        if goal != Goal::Manipulate {
            return Err(bad("task: task wrenches apply to goal=\"manipulate\" only"));
        }
        let w = floats(t, "task", &[None, Some(6)])?;
        if w.shape[0] == 0 {
            return Err(bad("task: the list of wrenches is empty"));
        }
        c.task_wrenches = w
            .data
            .chunks_exact(6)
            .map(Vector6::from_row_slice)
            .collect();
    }
    if let Some(v) = kw.take("disturbance", "a number")? {
        if goal != Goal::Manipulate || task.is_some() {
            return Err(bad(
                "disturbance: applies to goal=\"manipulate\" without task only",
            ));
        }
        c.disturbance = v;
    }
    if let Some(f) = kw.take_any("felt")? {
        c.felt = felt(&f)?;
    }
    if let Some(w) = kw.take_any("weights")? {
        let d = w
            .cast::<PyDict>()
            .map_err(|_| bad("weights: expected a dict such as {\"epsilon\": 0.3}"))?;
        c.weights = Some(weights(d, Weights::for_goal(goal))?);
    }
    let oversample: Option<usize> = kw.take("oversample", "an int >= 0")?;
    let exhaustive: bool = kw.take("exhaustive", "a bool")?.unwrap_or(false);
    if exhaustive && oversample.is_some() {
        return Err(bad("exhaustive: excludes oversample"));
    }
    if let Some(v) = oversample {
        c.oversample = v;
    }
    if exhaustive {
        c.oversample = 0;
    }
    c.timings = kw.take("timings", "a bool")?.unwrap_or(true);
    Ok(c)
}

fn contact_model(model: Option<&str>, torsion: Option<f64>) -> PyResult<ContactModel> {
    match (model.unwrap_or("hard"), torsion) {
        ("hard", None) => Ok(ContactModel::Hard),
        ("frictionless", None) => Ok(ContactModel::Frictionless),
        ("soft", Some(torsion)) => Ok(ContactModel::Soft { torsion }),
        ("soft", None) => Err(bad(
            "model: \"soft\" needs torsion (the torsional friction length, m)",
        )),
        ("hard" | "frictionless", Some(_)) => Err(bad("torsion: applies to model=\"soft\" only")),
        (other, _) => Err(bad(format!(
            "model: unknown contact model {other:?}; expected hard, soft or frictionless"
        ))),
    }
}

/// `handle`, `box:x0,y0,z0,x1,y1,z1` or `patch:K`, as `--keep-free`.
fn free_region(s: &str) -> PyResult<FreeRegion> {
    if s == "handle" {
        return Ok(FreeRegion::Handle);
    }
    if let Some(k) = s.strip_prefix("patch:") {
        let index = k.trim().parse().map_err(|_| {
            bad(format!(
                "keep_free: {s:?}: patch:K needs a patch index K (see analyze)"
            ))
        })?;
        return Ok(FreeRegion::Patch { index });
    }
    if let Some(b) = s.strip_prefix("box:") {
        let v: Result<Vec<f64>, _> = b.split(',').map(|x| x.trim().parse::<f64>()).collect();
        return match v {
            Ok(v) if v.len() == 6 && v.iter().all(|x| x.is_finite()) => Ok(FreeRegion::Box {
                min: Vector3::new(v[0], v[1], v[2]),
                max: Vector3::new(v[3], v[4], v[5]),
            }),
            _ => Err(bad(format!(
                "keep_free: {s:?}: box: needs 6 comma-separated numbers x0,y0,z0,x1,y1,z1"
            ))),
        };
    }
    Err(bad(format!(
        "keep_free: {s:?}: expected \"handle\", \"box:x0,y0,z0,x1,y1,z1\" or \"patch:K\""
    )))
}

/// The felt regions: a list of `{"centre": [x, y, z], "radius": r}`, or
/// an array `(m, 4)` of rows `x, y, z, r`.
fn felt(f: &Bound<'_, PyAny>) -> PyResult<Vec<FeltRegion>> {
    let rows: Vec<[f64; 4]> = if let Ok(list) = f.extract::<Vec<Bound<'_, PyDict>>>() {
        list.iter()
            .enumerate()
            .map(|(i, d)| {
                let arg = format!("felt[{i}]");
                if d.len() != 2 {
                    return Err(bad(format!(
                        "{arg}: expected {{\"centre\": [x, y, z], \"radius\": r}}"
                    )));
                }
                let centre = d
                    .get_item("centre")?
                    .ok_or_else(|| bad(format!("{arg}: needs \"centre\"")))?;
                let c = crate::args::vec3(&centre, &format!("{arg}.centre"))?;
                let r: f64 = d
                    .get_item("radius")?
                    .ok_or_else(|| bad(format!("{arg}: needs \"radius\"")))?
                    .extract()
                    .map_err(|_| bad(format!("{arg}.radius: expected a number")))?;
                Ok([c[0], c[1], c[2], r])
            })
            .collect::<PyResult<_>>()?
    } else {
        let a = floats(f, "felt", &[None, Some(4)])?;
        a.data
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect()
    };
    Ok(rows
        .iter()
        .map(|r| FeltRegion {
            centre: Vector3::new(r[0], r[1], r[2]),
            radius: r[3],
        })
        .collect())
}

/// `weights={"epsilon": 0.3, ...}` over the goal's defaults.
fn weights(d: &Bound<'_, PyDict>, mut w: Weights) -> PyResult<Weights> {
    const KEYS: &str = "epsilon, force_margin, centre, surface, joints, novelty";
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| bad(format!("weights: keys are names ({KEYS})")))?;
        let value: f64 = v
            .extract()
            .map_err(|_| bad(format!("weights[{key:?}]: expected a number")))?;
        let slot = match key.as_str() {
            "epsilon" => &mut w.epsilon,
            "force_margin" => &mut w.force_margin,
            "centre" => &mut w.centre,
            "surface" => &mut w.surface,
            "joints" => &mut w.joints,
            "novelty" => &mut w.novelty,
            other => {
                return Err(bad(format!(
                    "weights: unknown key {other:?}; expected one of {KEYS}"
                )))
            }
        };
        *slot = value;
    }
    Ok(w)
}
