//! `plan` and `feel`: the planner's process of elimination on an object
//! (the dict `feelgrasp plan --json` prints: the grasps and the report of
//! what each stage eliminated), and grasps carried out against the mesh
//! with what the taxels felt (`feelgrasp feel --json`). The object is
//! read and refused as the CLI reads it (glue ported from the CLI's
//! `plan.rs` and `feel.rs`).

use feelgrasp::feel::report::FeelReport;
use feelgrasp::feel::{explore, ExecuteOptions, ExploreOptions};
use feelgrasp::object::size_check::{self, SizeHints};
use feelgrasp::object::{self, Analysis, AnalyzeOptions, Mesh};
use feelgrasp::plan::{plan as run_plan, FreeRegion, Gripper, Plan, PlanConfig, PlanError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_py;
use crate::errors::{bad, failed};
use crate::hand::{hand_error, Hand};
use crate::kwargs::Kwargs;
use crate::object::{mesh_arg, object_error, warn};
use crate::plan_config::{config, keyword_of};

/// Refuses a mesh too small or too large for the hand: the units are most
/// likely wrong (the CLI's check, with the keywords for the flags).
fn check_size(mesh: &Mesh, units: &str) -> PyResult<()> {
    let hints = SizeHints {
        enlarge: "if it is this small, scale=S enlarges it",
        in_metres: "a mesh in metres needs units=\"m\"",
        shrink: "scale=S shrinks it",
        in_millimetres: "a mesh in millimetres needs units=\"mm\"",
    };
    size_check::check_size(mesh)
        .map_err(|p| bad(format!("mesh: {}", p.message(&mesh.name, units, &hints))))
}

/// Reads the object keywords and the mesh, and analyses it at the density
/// asked for (with `mass`, twice: the second time at `mass / volume`).
fn analyse(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    kw: &mut Kwargs<'_>,
    seed: u64,
) -> PyResult<Analysis> {
    let units: String = kw
        .take("units", "\"m\", \"cm\" or \"mm\"")?
        .unwrap_or_else(|| "m".into());
    let scale: f64 = kw.take("scale", "a number")?.unwrap_or(1.0);
    let density: Option<f64> = kw.take("density", "a number (kg/m^3)")?;
    let mass: Option<f64> = kw.take("mass", "a number (kg)")?;
    if density.is_some() && mass.is_some() {
        return Err(bad("mass: excludes density"));
    }
    let m = mesh_arg(mesh, faces, &units, scale)?;
    check_size(&m.mesh, &units)?;
    let density = match (density, mass) {
        (Some(d), _) if !(d.is_finite() && d > 0.0) => {
            return Err(bad(format!(
                "density is {d}: must be a positive number of kg/m^3"
            )))
        }
        (_, Some(x)) if !(x.is_finite() && x > 0.0) => {
            return Err(bad(format!("mass is {x}: must be a positive number of kg")))
        }
        (Some(d), _) => d,
        (None, _) => {
            object::builtins::default_density(&m.spec).map_err(|e| object_error("mesh", e))?
        }
    };
    let mut opts = AnalyzeOptions {
        density,
        seed,
        ..Default::default()
    };
    let err = |e| object_error("mesh", e);
    let mut analysis = py.detach(|| object::analyze(&m.mesh, &opts)).map_err(err)?;
    if let Some(mass) = mass {
        opts.density = mass / analysis.volume;
        if !(opts.density.is_finite() && opts.density > 0.0) {
            return Err(bad(format!(
                "mass: the object's volume {:e} m^3 gives no density",
                analysis.volume
            )));
        }
        analysis = py.detach(|| object::analyze(&m.mesh, &opts)).map_err(err)?;
    }
    warn(py, &analysis)?;
    Ok(analysis)
}

/// The planner's refusals as `ValueError`s naming the keyword.
fn plan_error(e: PlanError, rest: Option<usize>) -> PyErr {
    match e {
        PlanError::BadSetting { field, reason } => bad(format!(
            "{}: {}",
            keyword_of(field),
            reason.replace("min_normal_force", "min_force")
        )),
        e @ PlanError::NoSuchPose { .. } => bad(format!("rest {}: {e}", rest.unwrap_or_default())),
        e @ PlanError::NoRestingPose => bad(format!("mesh: {e}")),
        e @ PlanError::NoHandle => bad(format!("keep_free: {e}")),
        PlanError::Object(e) => object_error("mesh", e),
        PlanError::Hand(e) => hand_error("hand", e),
        other => failed(other.to_string()),
    }
}

/// The `hand` keyword: a `Hand`, or a name as `--hand` takes it.
fn hand_arg(kw: &mut Kwargs<'_>) -> PyResult<Py<Hand>> {
    let py = kw.py();
    match kw.take_any("hand")? {
        None => Py::new(py, Hand::by_name("pamh")?),
        Some(h) => match h.cast::<Hand>() {
            Ok(h) => Ok(h.clone().unbind()),
            Err(_) => match h.extract::<String>() {
                Ok(name) => Py::new(py, Hand::by_name(&name)?),
                Err(_) => Err(bad(
                    "hand: expected a Hand or a name (pamh, barrett_like, a URDF file)",
                )),
            },
        },
    }
}

/// What `plan` and `feel` share: the hand, the settings, the analysed
/// object and the first plan.
struct Planned {
    hand: Py<Hand>,
    cfg: PlanConfig,
    analysis: Analysis,
    plan: Plan,
}

fn plan_object(
    py: Python<'_>,
    mesh: &Bound<'_, PyAny>,
    faces: Option<&Bound<'_, PyAny>>,
    kw: &mut Kwargs<'_>,
    top_one: bool,
) -> PyResult<Planned> {
    let hand = hand_arg(kw)?;
    let mut cfg = config(kw)?;
    if top_one {
        cfg.top = 1;
    }
    let analysis = analyse(py, mesh, faces, kw, cfg.seed)?;
    if let Some(FreeRegion::Patch { index }) = cfg.keep_free {
        if index >= analysis.patches.len() {
            return Err(bad(format!(
                "keep_free: patch:{index}: the object has {} patches (0..{})",
                analysis.patches.len(),
                analysis.patches.len()
            )));
        }
    }
    let h = hand.get();
    let gripper = match &h.pamh {
        Some(p) => Gripper::Pamh(p),
        None => Gripper::Model(&h.model),
    };
    let planned = py
        .detach(|| run_plan(&analysis, gripper, &cfg))
        .map_err(|e| plan_error(e, cfg.rest))?;
    Ok(Planned {
        hand,
        cfg,
        analysis,
        plan: planned,
    })
}

/// Plans grasps of `mesh`: the dict `feelgrasp plan --json` prints for
/// the same object, hand and settings: "grasps" (best first, numpy arrays
/// for points, poses and joints) and "report" (what each stage eliminated).
///
/// mesh: a path, "builtin:NAME", a vertex array (with faces), or a
/// trimesh mesh. The keywords are the CLI's flags with `_` for `-`: hand
/// (a Hand or a name; default the PAMH), goal ("feel", "hold",
/// "manipulate"), mu, model, torsion, rest, top, seed, payload,
/// max_width, min_force, max_force, keep_free ("handle", "box:...",
/// "patch:K"), task ((m, 6) wrenches), disturbance, felt, weights (dict),
/// oversample, exhaustive, timings, units, scale, density, mass.
#[pyfunction]
#[pyo3(signature = (mesh, faces=None, **kwargs))]
pub fn plan<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    faces: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut kw = Kwargs::new(py, "plan", kwargs)?;
    let p = plan_object(py, mesh, faces, &mut kw, false)?;
    kw.finish()?;
    to_py(py, &p.plan)
}

/// Explores `mesh` by touch: `grasps` feel grasps in turn, each away from
/// what was felt before, carried out against the mesh; what the taxels
/// felt and what the contacts say about the object — the dict `feelgrasp
/// feel --json` prints.
#[pyfunction]
#[pyo3(signature = (mesh, faces=None, *, grasps=3, felt_radius=0.01, **kwargs))]
pub fn feel<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, PyAny>,
    faces: Option<&Bound<'py, PyAny>>,
    grasps: usize,
    felt_radius: f64,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut kw = Kwargs::new(py, "feel", kwargs)?;
    if let Some(g) = kw.peek_str("goal")? {
        if g != "feel" {
            return Err(bad(format!(
                "goal: {g:?}: feel carries out grasps planned to feel (leave goal out)"
            )));
        }
    }
    if grasps == 0 {
        return Err(bad("grasps: must be at least 1"));
    }
    if !(felt_radius.is_finite() && felt_radius > 0.0) {
        return Err(bad("felt_radius: must be a positive length in metres"));
    }
    let p = plan_object(py, mesh, faces, &mut kw, true)?;
    kw.finish()?;
    let object = match mesh.extract::<String>() {
        Ok(s) => s,
        Err(_) => p.analysis.mesh.name.clone(),
    };
    let h = p.hand.get();
    let gripper = match &h.pamh {
        Some(x) => Gripper::Pamh(x),
        None => Gripper::Model(&h.model),
    };
    let cfg = &p.cfg;
    let analysis = &p.analysis;
    let opts = ExploreOptions {
        grasps,
        felt_radius,
        execute: ExecuteOptions {
            target_force: cfg.min_normal_force,
            seed: cfg.seed,
            ..ExecuteOptions::default()
        },
        ..ExploreOptions::default()
    };
    let report = py.detach(|| -> PyResult<FeelReport> {
        let steps = explore(analysis, gripper, cfg, &opts)
            .map_err(|e| failed(format!("exploring: {e}")))?;
        FeelReport::learn(object, opts, steps, analysis, cfg)
            .map_err(|e| failed(format!("comparing with the mesh: {e}")))
    })?;
    to_py(py, &report)
}
