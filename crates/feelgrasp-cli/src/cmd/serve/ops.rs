//! The requests `quality`, `analyze`, `plan` and `hand_fk`: each takes the
//! fields its command takes as flags (`--min-force` is `min_force`) and
//! answers what `feelgrasp <command> --json` prints for them, through the
//! command line's own readers (`HandChoice`, `PlanSettings`, `config`,
//! `analyse`, `plan_error`), with the hand, the mesh and the analysis
//! taken from the service's caches.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::Parser;
use feelgrasp::hand::{report, HandModel};
use feelgrasp::object::{self, Analysis, AnalyzeOptions, LoadOptions, Mesh, ObjectError};
use feelgrasp::plan::{FreeRegion, Gripper};
use feelgrasp::restraint::metric_names;
use feelgrasp::{analyze as analyze_grasp, AnalysisOptions, GraspSpec};
use serde::Deserialize;
use serde_json::{Map, Value};

use super::cache::stamp;
use super::protocol::{fields, Failure, Kind, Op};
use super::service::Service;
use crate::cmd::hand_input::{lib, load, HandChoice, Loaded};
use crate::cmd::plan::{analyse, plan_error, ObjectSpec};
use crate::cmd::plan_config::{config, PlanSettings};

/// Answers one request (not `shutdown`, which the session handles): the
/// result as JSON text.
pub fn handle(service: &Service, op: Op, body: Map<String, Value>) -> Result<String, Failure> {
    match op {
        Op::Quality => quality(fields(body)?),
        Op::Analyze => analyze(service, fields(body)?),
        Op::Plan => plan(service, fields(body)?),
        Op::HandFk => hand_fk(service, fields(body)?),
        Op::FeelUpdate => super::feel_update::feel_update(service, fields(body)?),
        Op::Shutdown => Err(Failure::of(Kind::Failed, "shutdown is not a worker's job")),
    }
}

/// Serialises a result.
pub fn to_json<T: serde::Serialize + ?Sized>(value: &T) -> Result<String, Failure> {
    serde_json::to_string(value).map_err(|e| Failure::of(Kind::Failed, format!("JSON output: {e}")))
}

/// `quality`: a grasp (`grasp`, as in a grasp file, or `example`), with
/// `metrics`, `twist` and `hull_time_limit` as `--metrics`, `--twist` and
/// `--time-limit`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityRequest {
    grasp: Option<GraspSpec>,
    example: Option<String>,
    metrics: Option<Vec<String>>,
    twist: Option<[f64; 6]>,
    hull_time_limit: Option<Value>,
}

fn quality(r: QualityRequest) -> Result<String, Failure> {
    let mut opts = match &r.metrics {
        None => AnalysisOptions::default(),
        Some(list) => metrics(list)?,
    };
    if let Some(t) = r.twist {
        if !t.iter().all(|x| x.is_finite()) {
            return Err(Failure::bad("twist", "expected six finite numbers"));
        }
        let (w, v) = (t[..3].iter().copied(), t[3..].iter().copied());
        opts.twist = Some(feelgrasp::screw::Screw::twist(
            nalgebra::Vector3::from_iterator(w),
            nalgebra::Vector3::from_iterator(v),
        ));
    }
    if let Some(t) = &r.hull_time_limit {
        let limit = super::protocol::seconds(t).map_err(|m| Failure::bad("hull_time_limit", m))?;
        opts.limits.time_limit = Some(limit);
    }
    let grasp = match (r.grasp, r.example) {
        (Some(spec), None) => spec.build().map_err(|e| grasp_failure(&e.to_string()))?,
        (None, Some(name)) => feelgrasp::examples::example(&name)
            .ok_or_else(|| Failure::bad("example", format!("no example {name:?}")))?
            .build()
            .map_err(|e| Failure::bad("example", format!("example {name}: {e}")))?,
        _ => return Err(Failure::bad("grasp", "give either grasp or example")),
    };
    to_json(&analyze_grasp(&grasp, &opts))
}

/// A grasp's error (``field `contacts[0].normal` is ...``) naming the
/// field under `grasp`.
fn grasp_failure(message: &str) -> Failure {
    let named = message
        .split_once("field `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map(|(path, _)| path);
    match named {
        Some(path) => Failure::bad(
            format!("grasp.{path}"),
            message.replacen("field `", "field `grasp.", 1),
        ),
        None => Failure::bad("grasp", message),
    }
}

/// The parts `metrics` names (each exactly as given).
fn metrics(list: &[String]) -> Result<AnalysisOptions, Failure> {
    metric_names::options(list.iter().map(String::as_str)).map_err(|e| {
        Failure::bad(
            format!("metrics[{}]", e.index),
            format!("unknown part {:?} ({})", e.name, metric_names::ALL),
        )
    })
}

/// `analyze`: the mesh and `analyze`'s options.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalyzeRequest {
    mesh: String,
    units: Option<String>,
    scale: Option<f64>,
    density: Option<f64>,
    site_spacing: Option<f64>,
    max_sites: Option<usize>,
    max_poses: Option<u64>,
    seed: Option<u64>,
}

/// An object error as a failure naming its field: the option its message
/// starts with, else `default` (the mesh).
fn object_failure(e: ObjectError, default: &str) -> Failure {
    let message = e.to_string();
    let field = [
        "scale",
        "density",
        "units",
        "site_spacing",
        "max_sites",
        "max_poses",
    ]
    .into_iter()
    .find(|f| message.starts_with(f) || message.starts_with(&format!("invalid {f}")))
    .unwrap_or(default);
    Failure::bad(field, message)
}

fn units(text: Option<&str>) -> Result<(object::Units, &str), Failure> {
    let text = text.unwrap_or("m");
    let parsed = text.parse().map_err(|e| object_failure(e, "units"))?;
    Ok((parsed, text))
}

/// The mesh, loaded once per name, units and scale (what `analyze` reads).
fn mesh(
    service: &Service,
    name: &str,
    units: object::Units,
    scale: f64,
) -> Result<Arc<Mesh>, Failure> {
    let key = format!(
        "{name}\0{}\0{units:?}\0{}",
        stamp(Path::new(name)),
        scale.to_bits()
    );
    service.caches.meshes.get_or_load(key, || {
        object::load(name, &LoadOptions { units, scale }).map_err(|e| object_failure(e, "mesh"))
    })
}

fn analyze(service: &Service, r: AnalyzeRequest) -> Result<String, Failure> {
    let (units, _) = units(r.units.as_deref())?;
    let spacing = r.site_spacing.unwrap_or(0.02);
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Failure::bad(
            "site_spacing",
            "must be a positive number of metres",
        ));
    }
    if r.max_poses == Some(0) {
        return Err(Failure::bad("max_poses", "must be at least 1"));
    }
    let scale = r.scale.unwrap_or(1.0);
    let mesh = mesh(service, &r.mesh, units, scale)?;
    let density = match r.density {
        Some(d) => d,
        None => {
            object::builtins::default_density(&r.mesh).map_err(|e| object_failure(e, "mesh"))?
        }
    };
    let mut opts = AnalyzeOptions {
        density,
        seed: r.seed.unwrap_or(0),
        ..Default::default()
    };
    opts.sites.spacing = spacing;
    opts.sites.max_sites = r.max_sites.unwrap_or(200);
    opts.resting.max_poses = r.max_poses.map(|n| n as usize);
    let key = format!(
        "analyze\0{}\0{}\0{units:?}\0{}\0{}\0{}\0{}\0{:?}\0{}",
        r.mesh,
        stamp(Path::new(&r.mesh)),
        scale.to_bits(),
        density.to_bits(),
        spacing.to_bits(),
        opts.sites.max_sites,
        opts.resting.max_poses,
        opts.seed
    );
    let analysis = service.caches.analyses.get_or_load(key, || {
        object::analyze(&mesh, &opts).map_err(|e| object_failure(e, "mesh"))
    })?;
    to_json(&*analysis)
}

/// Reads `--hand`, `--side` and `--params` as `feelgrasp hand` does.
#[derive(Parser)]
struct HandOnly {
    #[command(flatten)]
    hand: HandChoice,
}

/// The hand named by `hand` (default `pamh`), `side` and `params`,
/// loaded once per name and files.
pub fn hand(
    service: &Service,
    hand: Option<&str>,
    side: Option<&str>,
    params: Option<&str>,
) -> Result<Arc<Loaded>, Failure> {
    let name = hand.unwrap_or("pamh");
    let default_side = Path::new(name).with_extension("hand.json");
    let key = format!(
        "{name}\0{side:?}\0{params:?}\0{}\0{}\0{}",
        stamp(Path::new(name)),
        stamp(side.map_or(default_side.as_path(), Path::new)),
        params.map(|p| stamp(Path::new(p))).unwrap_or_default()
    );
    let field = if params.is_some() { "params" } else { "hand" };
    service.caches.hands.get_or_load(key, || {
        // Read as the command line reads `--hand`, `--side`, `--params`.
        let mut argv = vec!["serve".to_string(), format!("--hand={name}")];
        argv.extend(side.map(|s| format!("--side={s}")));
        argv.extend(params.map(|p| format!("--params={p}")));
        let choice = HandOnly::try_parse_from(argv)
            .map_err(|e| Failure::bad("hand", e.to_string()))?
            .hand;
        load(&choice).map_err(|e| Failure::from_cli(&e, field))
    })
}

/// `hand_fk`: the hand and its joint vector (default all zero).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandFkRequest {
    hand: Option<String>,
    side: Option<String>,
    params: Option<String>,
    joints: Option<Value>,
}

/// The joint vector `joints` gives: a list in model order (as `hand info`
/// lists the joints), or an object by joint name (as plans write
/// `joint_angles`); all zero when absent. Limits are checked by the hand.
pub fn joint_vector(m: &HandModel, joints: Option<&Value>) -> Result<Vec<f64>, Failure> {
    let number = |v: &Value, field: String| {
        v.as_f64()
            .ok_or_else(|| Failure::bad(field, format!("expected a number of radians, got {v}")))
    };
    match joints {
        None => Ok(vec![0.0; m.dof()]),
        Some(Value::Array(list)) => list
            .iter()
            .enumerate()
            .map(|(k, v)| number(v, format!("joints[{k}]")))
            .collect(),
        Some(Value::Object(named)) => {
            let names: Vec<&str> = m.free_joints().map(|j| j.name.as_str()).collect();
            if let Some(unknown) = named.keys().find(|k| !names.contains(&k.as_str())) {
                return Err(Failure::bad(
                    format!("joints.{unknown}"),
                    format!(
                        "hand {} has no joint {unknown:?}; its joints: {}",
                        m.name,
                        names.join(", ")
                    ),
                ));
            }
            names
                .iter()
                .map(|n| match named.get(*n) {
                    Some(v) => number(v, format!("joints.{n}")),
                    None => Err(Failure::bad("joints", format!("joint {n:?} is missing"))),
                })
                .collect()
        }
        Some(other) => Err(Failure::bad(
            "joints",
            format!(
                "expected a list of numbers (model order) or an object by joint name, got {other}"
            ),
        )),
    }
}

fn hand_fk(service: &Service, r: HandFkRequest) -> Result<String, Failure> {
    let h = hand(
        service,
        r.hand.as_deref(),
        r.side.as_deref(),
        r.params.as_deref(),
    )?;
    let m = &h.model;
    let q = joint_vector(m, r.joints.as_ref())?;
    let poses = m
        .link_poses(&q)
        .map_err(|e| Failure::from_cli(&lib(e), "joints"))?;
    let taxels = m
        .taxels_from_links(&poses)
        .map_err(|e| Failure::from_cli(&lib(e), "joints"))?;
    to_json(&report::fk_json(m, &poses, &taxels))
}

/// `plan`: the object, the hand and every planner setting of `feelgrasp
/// plan`, by the flags' names (`task` and `felt` are files, `weights` is
/// `KEY=V,...`, as on the command line).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    mesh: String,
    hand: Option<String>,
    side: Option<String>,
    params: Option<String>,
    mass: Option<f64>,
    density: Option<f64>,
    units: Option<String>,
    scale: Option<f64>,
    goal: Option<String>,
    mu: Option<f64>,
    model: Option<String>,
    torsion: Option<f64>,
    rest: Option<usize>,
    top: Option<usize>,
    seed: Option<u64>,
    payload: Option<f64>,
    max_width: Option<f64>,
    min_force: Option<f64>,
    max_force: Option<f64>,
    keep_free: Option<String>,
    task: Option<PathBuf>,
    disturbance: Option<f64>,
    felt: Option<PathBuf>,
    weights: Option<String>,
    oversample: Option<usize>,
    #[serde(default)]
    exhaustive: bool,
    #[serde(default)]
    no_timings: bool,
}

/// Reads the planner settings' defaults as `feelgrasp plan` does.
#[derive(Parser)]
struct SettingsOnly {
    #[command(flatten)]
    settings: PlanSettings,
}

fn plan(service: &Service, r: PlanRequest) -> Result<String, Failure> {
    if r.exhaustive && r.oversample.is_some() {
        return Err(Failure::bad("exhaustive", "conflicts with oversample"));
    }
    if r.mass.is_some() && r.density.is_some() {
        return Err(Failure::bad("mass", "conflicts with density"));
    }
    let mut s = SettingsOnly::try_parse_from(["serve"])
        .map_err(|e| Failure::of(Kind::Failed, e.to_string()))?
        .settings;
    s.goal = r.goal.unwrap_or_else(|| "feel".into());
    (s.mu, s.model, s.torsion, s.rest, s.top, s.seed) =
        (r.mu, r.model, r.torsion, r.rest, r.top, r.seed);
    (s.payload, s.max_width, s.min_force, s.max_force) =
        (r.payload, r.max_width, r.min_force, r.max_force);
    (s.keep_free, s.task, s.disturbance, s.felt) = (r.keep_free, r.task, r.disturbance, r.felt);
    (s.weights, s.oversample, s.exhaustive, s.no_timings) =
        (r.weights, r.oversample, r.exhaustive, r.no_timings);
    let cfg = config(&s).map_err(|e| Failure::from_cli(&e, "goal"))?;
    let h = hand(
        service,
        r.hand.as_deref(),
        r.side.as_deref(),
        r.params.as_deref(),
    )?;
    let (_, units) = units(r.units.as_deref())?;
    let spec = ObjectSpec {
        mesh: &r.mesh,
        units,
        scale: r.scale.unwrap_or(1.0),
        density: r.density,
        mass: r.mass,
    };
    let key = format!(
        "plan\0{}\0{}\0{units}\0{}\0{:?}\0{:?}\0{}",
        r.mesh,
        stamp(Path::new(&r.mesh)),
        spec.scale.to_bits(),
        spec.density.map(f64::to_bits),
        spec.mass.map(f64::to_bits),
        cfg.seed
    );
    let analysis: Arc<Analysis> = service.caches.analyses.get_or_load(key, || {
        analyse(&spec, cfg.seed).map_err(|e| Failure::from_cli(&e, "mesh"))
    })?;
    if let Some(FreeRegion::Patch { index }) = cfg.keep_free {
        if index >= analysis.patches.len() {
            return Err(Failure::bad(
                "keep_free",
                format!(
                    "keep_free patch:{index}: the object has {} patches",
                    analysis.patches.len()
                ),
            ));
        }
    }
    let gripper = match &h.pamh {
        Some(p) => Gripper::Pamh(p),
        None => Gripper::Model(&h.model),
    };
    let planned = feelgrasp::plan::plan(&analysis, gripper, &cfg)
        .map_err(|e| Failure::from_cli(&plan_error(e, &r.mesh, r.rest), "mesh"))?;
    to_json(&planned)
}
