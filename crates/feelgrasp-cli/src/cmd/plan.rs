//! `feelgrasp plan MESH`: the main job. Loads and analyses the object,
//! loads the hand, runs the planner's process of elimination and prints
//! what survived and why the rest did not: a readable summary, the whole
//! plan as JSON (`--json`), and with `--out DIR` the plan, the object's
//! mesh and the hand's URDF written side by side (documented in docs/cli.md).

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use feelgrasp::hand::HandModel;
use feelgrasp::object::size_check::{self, SizeHints};
use feelgrasp::object::{self, Analysis, AnalyzeOptions, LoadOptions, Mesh};
use feelgrasp::plan::{plan, FreeRegion, Gripper, Plan, PlanConfig, PlanError};

use super::hand::write_hand_files;
use super::hand_input::{lib, load, HandChoice, Loaded};
use super::plan_config::{config, flag_of, PlanSettings};
use crate::exit::bad_input;
use crate::output::write_atomically;

/// Arguments of `feelgrasp plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// The object: an OBJ, STL or PLY file, or builtin:vase|torus|mug|bottle|box|sphere.
    pub mesh: String,
    #[command(flatten)]
    hand: HandChoice,
    #[command(flatten)]
    pub(super) settings: PlanSettings,
    /// The object's mass (kg): its density is set to MASS / volume.
    #[arg(long, conflicts_with = "density", allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Uniform density (kg/m^3) [default: the built-in's own, else 1000].
    #[arg(long, allow_hyphen_values = true)]
    pub density: Option<f64>,
    /// Unit of the numbers in the mesh file.
    #[arg(long, default_value = "m", value_parser = ["m", "cm", "mm"])]
    pub units: String,
    /// Extra scale factor applied after the unit conversion.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub scale: f64,
    /// Write plan.json, object.obj and the hand's URDF with its meshes into
    /// this folder (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the plan as a 3-D HTML page (docs/view.md).
    #[arg(long)]
    pub html: Option<PathBuf>,
    /// Write SVG figures into this folder (created if missing): the
    /// elimination funnel; with feel also taxel maps and the feel error
    /// (docs/plots.md).
    #[arg(long)]
    pub plots: Option<PathBuf>,
}

/// Runs `feelgrasp plan`.
pub fn run(args: PlanArgs) -> anyhow::Result<()> {
    let cfg = config(&args.settings)?;
    if let Some(page) = &args.html {
        super::view::check_out_file("--html", page)?;
    }
    if let Some(dir) = &args.plots {
        crate::plots::prepare(dir)?;
    }
    // The output folder is made before the work, so that a path that
    // cannot be written fails at once; a plan that then fails takes the
    // folder away again if it made it and left it empty.
    let made = match &args.out {
        Some(dir) if !dir.exists() => {
            std::fs::create_dir_all(dir).map_err(|e| out_error(dir, &e))?;
            Some(dir)
        }
        Some(dir) if !dir.is_dir() => {
            return Err(bad_input(format!(
                "--out {}: exists and is not a folder",
                dir.display()
            )))
        }
        _ => None,
    };
    let result = plan_and_print(&args, &cfg);
    if let (Err(_), Some(dir)) = (&result, made) {
        let _ = std::fs::remove_dir(dir);
    }
    result
}

/// Loads the hand and the object and plans: what `plan` and `feel` share.
pub(super) fn plan_object(
    args: &PlanArgs,
    cfg: &PlanConfig,
) -> anyhow::Result<(Plan, Analysis, Loaded)> {
    let hand = load(&args.hand)?;
    for file in &hand.unresolved {
        eprintln!(
            "feelgrasp: warning: --hand {}: mesh {file} not used (missing or not STL)",
            args.hand_name()
        );
    }
    let analysis = analyse(&args.object_spec(), cfg.seed)?;
    if let Some(FreeRegion::Patch { index }) = cfg.keep_free {
        if index >= analysis.patches.len() {
            return Err(bad_input(format!(
                "--keep-free patch:{index}: the object has {} patches (0..{})",
                analysis.patches.len(),
                analysis.patches.len()
            )));
        }
    }
    if !cfg.felt.is_empty() && cfg.weights().novelty == 0.0 {
        eprintln!(
            "feelgrasp: warning: --felt has no effect: the novelty weight of --goal {} is 0 (see --weights)",
            cfg.goal.name()
        );
    }
    let gripper = match &hand.pamh {
        Some(p) => Gripper::Pamh(p),
        None => Gripper::Model(&hand.model),
    };
    let planned =
        plan(&analysis, gripper, cfg).map_err(|e| plan_error(e, &args.mesh, args.settings.rest))?;
    Ok((planned, analysis, hand))
}

fn plan_and_print(args: &PlanArgs, cfg: &PlanConfig) -> anyhow::Result<()> {
    let (mut planned, analysis, hand) = plan_object(args, cfg)?;
    if let Some(dir) = &args.plots {
        crate::plots::write_plan(dir, &planned)?;
    }
    if let Some(dir) = &args.out {
        write_out(dir, &mut planned, &analysis.mesh, &hand.model).map_err(|e| {
            if crate::exit::code_for(&e) == crate::exit::BAD_INPUT {
                e
            } else {
                bad_input(format!("--out {}: {e:#}", dir.display()))
            }
        })?;
    }
    if let Some(page) = &args.html {
        super::view::html_from_plan(page, &planned, &analysis.mesh, &hand.model, None)?;
    }
    let text = if args.hand.json {
        let mut s = serde_json::to_string_pretty(&planned).context("JSON output")?;
        s.push('\n');
        s
    } else {
        let mut s = super::plan_print::summary(&planned, cfg);
        if let Some(dir) = &args.out {
            s.push_str(&format!(
                "\nwrote plan.json, object.obj and the hand in {}\n",
                dir.display()
            ));
        }
        s
    };
    print(&text)
}

impl PlanArgs {
    /// Whether `--json` was given.
    pub(super) fn hand_json(&self) -> bool {
        self.hand.json
    }

    fn hand_name(&self) -> String {
        self.hand.name().to_string()
    }

    fn object_spec(&self) -> ObjectSpec<'_> {
        ObjectSpec {
            mesh: &self.mesh,
            units: &self.units,
            scale: self.scale,
            density: self.density,
            mass: self.mass,
        }
    }
}

/// Which object to plan for and how to read it: what `plan`, `feel` and
/// `batch` share.
pub(super) struct ObjectSpec<'a> {
    /// The mesh file or `builtin:NAME`.
    pub mesh: &'a str,
    /// Unit of the file's numbers: m, cm or mm.
    pub units: &'a str,
    /// Extra scale factor.
    pub scale: f64,
    /// Density (kg/m^3), or the built-in's own.
    pub density: Option<f64>,
    /// Mass (kg), instead of a density.
    pub mass: Option<f64>,
}

/// Loads the mesh, refuses sizes that betray wrong units, and analyses it
/// at the density asked for; with `--mass` it analyses twice, the second
/// time at `mass / volume`, so that every figure (mass, inertia) agrees.
pub(super) fn analyse(args: &ObjectSpec, seed: u64) -> anyhow::Result<Analysis> {
    let bad = |e: object::ObjectError| bad_input(e.to_string());
    let units: object::Units = args.units.parse().map_err(bad)?;
    if !(args.scale.is_finite() && args.scale > 0.0) {
        return Err(bad_input(format!(
            "--scale {}: must be a positive number",
            args.scale
        )));
    }
    let mesh = object::load(
        args.mesh,
        &LoadOptions {
            units,
            scale: args.scale,
        },
    )
    .map_err(bad)?;
    check_size(&mesh, args.mesh, args.units)?;
    let density = match (args.density, args.mass) {
        (Some(d), _) if !(d.is_finite() && d > 0.0) => {
            return Err(bad_input(format!(
                "--density {d}: must be a positive number of kg/m^3"
            )))
        }
        (_, Some(m)) if !(m.is_finite() && m > 0.0) => {
            return Err(bad_input(format!(
                "--mass {m}: must be a positive number of kg"
            )))
        }
        (Some(d), _) => d,
        (None, _) => object::builtins::default_density(args.mesh).map_err(bad)?,
    };
    let mut opts = AnalyzeOptions {
        density,
        seed,
        ..Default::default()
    };
    let mut analysis = object::analyze(&mesh, &opts).map_err(bad)?;
    if let Some(mass) = args.mass {
        opts.density = mass / analysis.volume;
        if !(opts.density.is_finite() && opts.density > 0.0) {
            return Err(bad_input(format!(
                "--mass {mass}: the object's volume {:e} m^3 gives no density",
                analysis.volume
            )));
        }
        analysis = object::analyze(&mesh, &opts).map_err(bad)?;
    }
    for w in &analysis.warnings {
        eprintln!("feelgrasp: warning: {w}");
    }
    Ok(analysis)
}

/// Refuses a mesh whose size betrays wrong units
/// ([`size_check`](feelgrasp::object::size_check)), with the flags as
/// remedies. `units` is what `--units` says the numbers are.
fn check_size(mesh: &Mesh, source: &str, units: &str) -> anyhow::Result<()> {
    let hints = SizeHints {
        enlarge: "if it is this small, --scale S enlarges it",
        in_metres: "a file in metres needs --units m",
        shrink: "--scale S shrinks it",
        in_millimetres: "a file in millimetres needs --units mm",
    };
    size_check::check_size(mesh).map_err(|p| bad_input(p.message(source, units, &hints)))
}

/// The planner's refusals as bad input naming the flag (`mesh` the object,
/// `rest` the resting pose asked for).
pub(super) fn plan_error(e: PlanError, mesh: &str, rest: Option<usize>) -> anyhow::Error {
    match e {
        PlanError::BadSetting { field, reason } => bad_input(format!(
            "{}: {}",
            flag_of(field),
            reason.replace("min_normal_force", "--min-force")
        )),
        e @ PlanError::NoSuchPose { .. } => {
            bad_input(format!("--rest {}: {e}", rest.unwrap_or_default()))
        }
        e @ PlanError::NoRestingPose => bad_input(format!("{mesh}: {e}")),
        e @ PlanError::NoHandle => bad_input(format!("--keep-free handle: {e}")),
        PlanError::Object(e) => bad_input(format!("{mesh}: {e}")),
        PlanError::Hand(e) => lib(e),
        other => anyhow::Error::new(other),
    }
}

fn out_error(dir: &Path, e: &std::io::Error) -> anyhow::Error {
    bad_input(format!(
        "--out {}: cannot create the folder: {e}",
        dir.display()
    ))
}

/// Writes the hand (URDF, side file, meshes), `object.obj` and last
/// `plan.json`, each whole or not at all, and records the file names in the plan.
pub(super) fn write_out(
    dir: &Path,
    planned: &mut Plan,
    mesh: &Mesh,
    hand: &HandModel,
) -> anyhow::Result<()> {
    let files = write_hand_files(hand, dir, feelgrasp::hand::inertia::ALUMINIUM_DENSITY)?;
    let urdf = files
        .urdf
        .file_name()
        .map(|n| n.to_string_lossy().into_owned());
    write_plan_files(dir, planned, mesh, urdf)
}

/// Writes `object.obj` and last `plan.json`, recording in the plan the
/// mesh's file name and the hand's URDF file `urdf` (relative to `dir`).
pub(super) fn write_plan_files(
    dir: &Path,
    planned: &mut Plan,
    mesh: &Mesh,
    urdf: Option<String>,
) -> anyhow::Result<()> {
    write_atomically(&dir.join("object.obj"), obj_text(mesh).as_bytes())?;
    planned.object.mesh_file = Some("object.obj".into());
    planned.hand.urdf_file = urdf;
    let mut json = serde_json::to_string_pretty(planned).context("plan.json")?;
    json.push('\n');
    write_atomically(&dir.join("plan.json"), json.as_bytes())
}

/// The mesh as Wavefront OBJ: `v` lines (m, object frame, shortest exact
/// decimals) and 1-based `f` lines.
fn obj_text(mesh: &Mesh) -> String {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(40 * (mesh.vertices.len() + mesh.faces.len()));
    let _ = writeln!(
        s,
        "# {}: the analysed mesh, object frame, metres",
        mesh.name
    );
    for v in &mesh.vertices {
        let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
    }
    for f in &mesh.faces {
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s
}

pub(super) fn print(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        // A reader that stopped early (`| head`) is not an error.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to standard output"),
    }
}
