//! `feelgrasp batch MANIFEST|DIR --out DIR`: plans every object of a
//! manifest (or every mesh of a folder) in parallel, one result folder per
//! object, each written under a temporary name and renamed when complete,
//! so that `--resume` after a crash or a kill loses nothing and repeats
//! nothing; `--shard i/n` takes a share of the manifest for a cluster job.
//! Per-object failures are recorded with their reason and never stop the
//! batch. The layout is `feelgrasp::batch::layout`'s (docs/batch.md).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;
use clap::Args;
use feelgrasp::batch::{
    object_dir, read_manifest, seed_for, BatchItem, ObjectResult, ObjectStatus, Shard, RESULT_FILE,
};
use feelgrasp::plan::{plan, Gripper, Plan, PlanConfig};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::hand::write_hand_files;
use super::hand_input::{load, HandChoice, Loaded};
use super::plan::{analyse, plan_error, write_plan_files, ObjectSpec};
use super::plan_config::{config, goal, PlanSettings};
use super::summary::write_summaries;
use crate::exit::bad_input;
use crate::output::write_atomically;

/// Arguments of `feelgrasp batch`.
#[derive(Args)]
pub struct BatchArgs {
    /// A manifest (a mesh path or a JSON object per line, see docs/batch.md)
    /// or a folder of OBJ, STL and PLY files.
    pub manifest: PathBuf,
    #[command(flatten)]
    hand: HandChoice,
    #[command(flatten)]
    settings: PlanSettings,
    /// Uniform density (kg/m^3) of objects without their own [default: a
    /// built-in's own, else 1000].
    #[arg(long, allow_hyphen_values = true)]
    density: Option<f64>,
    /// Unit of the numbers in mesh files without their own.
    #[arg(long, default_value = "m", value_parser = ["m", "cm", "mm"])]
    units: String,
    /// The batch's folder (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Skip objects whose complete result is in --out already.
    #[arg(long)]
    resume: bool,
    /// Take shard i of n of the manifest (objects k with k mod n = i).
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// Threads [default: every core].
    #[arg(long)]
    jobs: Option<usize>,
    /// Also write the batch's plans as one 3-D HTML page (docs/view.md).
    #[arg(long)]
    html: Option<PathBuf>,
    /// Write SVG figures of the batch into this folder (created if
    /// missing): the summed funnel and histograms (docs/plots.md).
    #[arg(long)]
    plots: Option<PathBuf>,
}

/// Runs `feelgrasp batch`.
pub fn run(args: BatchArgs) -> anyhow::Result<()> {
    let shard: Shard = args
        .shard
        .parse()
        .map_err(|e| bad_input(format!("--shard {e}")))?;
    if let Some(page) = &args.html {
        super::view::check_out_file("--html", page)?;
    }
    let mut cfg = config(&args.settings)?;
    // Plans are the same byte for byte from run to run.
    cfg.timings = false;
    // A bad flag is the whole batch's problem, not each object's.
    cfg.validate()
        .map_err(|e| super::plan::plan_error(e, &args.manifest.display().to_string(), None))?;
    if let Some(dir) = &args.plots {
        crate::plots::prepare(dir)?;
    }
    let items = read_manifest(&args.manifest).map_err(|e| bad_input(e.to_string()))?;
    prepare_out(&args.out, args.resume)?;
    let hand = load(&args.hand)?;
    let urdf = write_hand(&args.out, &hand)?;
    let mine: Vec<(usize, &BatchItem)> = items
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.takes(*k))
        .collect();
    let todo: Vec<(usize, &BatchItem)> = mine
        .iter()
        .copied()
        .filter(|(_, item)| !(args.resume && complete(&args.out, &item.id())))
        .collect();
    let skipped = mine.len() - todo.len();
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} objects, {msg}, {per_sec}, ETA {eta}")
            .context("progress bar")?,
    );
    let grasps = AtomicUsize::new(0);
    bar.set_message("0 grasps");
    let work = || -> anyhow::Result<Vec<ObjectResult>> {
        todo.par_iter()
            .map(|(k, item)| {
                let r = run_object(&args, &cfg, &hand, urdf.clone(), *k, item);
                if let Ok(res) = &r {
                    let n = grasps.fetch_add(res.grasps, Ordering::Relaxed) + res.grasps;
                    bar.set_message(format!("{n} grasps"));
                }
                bar.inc(1);
                r
            })
            .collect()
    };
    let results = match args.jobs {
        Some(0) => return Err(bad_input("--jobs 0: give at least one thread")),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .context("thread pool")?
            .install(work)?,
        None => work()?,
    };
    bar.finish_and_clear();
    let (planned, failed, found) = write_summaries(&args.out)?;
    if let Some(dir) = &args.plots {
        crate::plots::write_batch(dir, &args.out)?;
    }
    eprintln!(
        "feelgrasp: batch: {} objects of shard {}/{}: {} planned now, {skipped} already done; {planned} planned ({found} grasps), {failed} failed; wrote {}",
        mine.len(),
        shard.index,
        shard.count,
        results.len(),
        args.out.join("objects.jsonl").display()
    );
    if let Some(page) = &args.html {
        super::view::html_from_batch(&args.out, page)?;
    }
    Ok(())
}

/// Makes the batch folder; one that holds results needs `--resume`.
fn prepare_out(out: &Path, resume: bool) -> anyhow::Result<()> {
    if out.exists() && !out.is_dir() {
        return Err(bad_input(format!(
            "--out {}: exists and is not a folder",
            out.display()
        )));
    }
    let objects = out.join("objects");
    let has_results = std::fs::read_dir(&objects)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false);
    if has_results && !resume {
        return Err(bad_input(format!(
            "--out {}: holds the results of a batch; add --resume to carry it on, or choose another folder",
            out.display()
        )));
    }
    std::fs::create_dir_all(&objects)
        .map_err(|e| bad_input(format!("--out {}: cannot create it: {e}", out.display())))?;
    // Folders of objects a killed run left half written.
    if let Ok(dir) = std::fs::read_dir(&objects) {
        for e in dir.flatten() {
            if e.file_name().to_string_lossy().starts_with('.') {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    Ok(())
}

/// Writes the hand's URDF, side file and meshes once, in `OUT/hand`; the
/// URDF's path as the object folders' plans name it.
fn write_hand(out: &Path, hand: &Loaded) -> anyhow::Result<Option<String>> {
    let dir = out.join("hand");
    std::fs::create_dir_all(&dir)
        .map_err(|e| bad_input(format!("--out {}: cannot create hand/: {e}", out.display())))?;
    let files = write_hand_files(
        &hand.model,
        &dir,
        feelgrasp::hand::inertia::ALUMINIUM_DENSITY,
    )?;
    Ok(files
        .urdf
        .file_name()
        .map(|n| format!("../../hand/{}", n.to_string_lossy())))
}

/// Whether object `id`'s folder is complete.
fn complete(out: &Path, id: &str) -> bool {
    object_dir(out, id).join(RESULT_FILE).is_file()
}

/// Plans one object into its folder; a failure of the object's own is a
/// `failed` result, a failure to write is an error.
fn run_object(
    args: &BatchArgs,
    base: &PlanConfig,
    hand: &Loaded,
    urdf: Option<String>,
    index: usize,
    item: &BatchItem,
) -> anyhow::Result<ObjectResult> {
    let id = item.id();
    let mut cfg = base.clone();
    cfg.seed = seed_for(&id, base.seed);
    let tmp = args
        .out
        .join("objects")
        .join(format!(".{id}.tmp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let outcome = plan_item(args, &mut cfg, hand, item);
    let mut result = ObjectResult {
        id: id.clone(),
        index,
        mesh: item.mesh.clone(),
        status: ObjectStatus::Planned,
        seed: cfg.seed,
        goal: cfg.goal.name().to_string(),
        grasps: 0,
        empty_because: None,
        reason: None,
    };
    match outcome {
        Ok((mut planned, mesh)) => {
            result.grasps = planned.grasps.len();
            result.empty_because = planned.report.empty_because.clone();
            write_plan_files(&tmp, &mut planned, &mesh, urdf)?;
        }
        Err(e) => {
            result.status = ObjectStatus::Failed;
            result.reason = Some(format!("{e:#}"));
        }
    }
    let mut json = serde_json::to_string_pretty(&result).context("result.json")?;
    json.push('\n');
    write_atomically(&tmp.join(RESULT_FILE), json.as_bytes())?;
    let dir = object_dir(&args.out, &id);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::rename(&tmp, &dir)
        .with_context(|| format!("cannot move {} to {}", tmp.display(), dir.display()))?;
    Ok(result)
}

/// The object's plan with its own options over the batch's.
fn plan_item(
    args: &BatchArgs,
    cfg: &mut PlanConfig,
    hand: &Loaded,
    item: &BatchItem,
) -> anyhow::Result<(Plan, feelgrasp::object::Mesh)> {
    if let Some(g) = &item.goal {
        cfg.goal = goal(g)?;
    }
    if let Some(top) = item.top {
        cfg.top = top;
    }
    let units = item.units.as_deref().unwrap_or(&args.units);
    let spec = ObjectSpec {
        mesh: &item.mesh,
        units,
        scale: item.scale.unwrap_or(1.0),
        density: if item.mass.is_some() {
            None
        } else {
            item.density.or(args.density)
        },
        mass: item.mass,
    };
    let analysis = analyse(&spec, cfg.seed)?;
    let gripper = match &hand.pamh {
        Some(p) => Gripper::Pamh(p),
        None => Gripper::Model(&hand.model),
    };
    let planned = plan(&analysis, gripper, cfg).map_err(|e| plan_error(e, &item.mesh, cfg.rest))?;
    Ok((planned, analysis.mesh))
}
