//! `feelgrasp view PLAN`: a plan as one self-contained 3-D HTML page (the
//! object on its table, the hand at each grasp, contacts, normals, cones,
//! forces, taxels, the workspace clouds, the elimination funnel;
//! docs/view.md), and `feelgrasp export gltf PLAN` for other viewers. Also
//! what `--html FILE` on `plan`, `feel` and `batch` calls.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use feelgrasp::export::gltf::{gltf as gltf_bytes, GltfFormat};
use feelgrasp::export::ExportError;
use feelgrasp::hand::urdf_in::{from_urdf_file, side_from_file};
use feelgrasp::hand::HandModel;
use feelgrasp::object::{self, LoadOptions, Mesh};
use feelgrasp::plan::Plan;
use feelgrasp::view::build::{page, scene};
use feelgrasp::view::{html, FeelInput, Page, PlanInput, SceneInput, ViewOptions};

use super::hand_input::{lib, parse_length};
use crate::exit::bad_input;
use crate::output::write_atomically;

/// Most objects of a batch folder on one page.
const MAX_OBJECTS: usize = 100;

/// Arguments of `feelgrasp view`.
#[derive(Args)]
pub struct ViewArgs {
    /// A plan folder (written by `plan --out` or `feel --out`), its
    /// plan.json, or a batch folder (`batch --out`).
    pub plan: PathBuf,
    /// The page to write [default: view.html in the plan's folder].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Taxel readings to colour the taxels by [default: feel.json beside
    /// the plan, when there].
    #[arg(long)]
    pub feel: Option<PathBuf>,
    /// Voxel side of the workspace and collision-space clouds (e.g. 4mm),
    /// or `none` to leave them out.
    #[arg(long, default_value = "4mm")]
    pub workspace: String,
    /// Most planned grasps shown per object, best first.
    #[arg(long, default_value_t = 20)]
    pub grasps: usize,
}

/// Arguments of `feelgrasp export gltf`.
#[derive(Args)]
pub struct GltfArgs {
    /// A plan folder written by `feelgrasp plan --out`, or its plan.json.
    pub plan: PathBuf,
    /// The file to write: `.gltf` (JSON, buffer embedded) or `.glb` (binary).
    #[arg(long)]
    pub out: PathBuf,
    /// The grasp to export, by rank (1 is the best) [default: every grasp,
    /// each a scene of its own].
    #[arg(long)]
    pub grasp: Option<usize>,
}

fn export_error(e: ExportError) -> anyhow::Error {
    if e.is_bad_input() {
        bad_input(e.to_string())
    } else {
        anyhow::Error::new(e)
    }
}

/// Refuses an output path that is a folder or lies in a missing folder,
/// before any work; `flag` names it in the message.
pub(super) fn check_out_file(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: is a folder, not a file",
            path.display()
        )));
    }
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && !dir.is_dir() => Err(bad_input(format!(
            "{flag} {}: the folder {} does not exist",
            path.display(),
            dir.display()
        ))),
        _ => Ok(()),
    }
}

fn options(workspace: &str, grasps: usize) -> anyhow::Result<ViewOptions> {
    let workspace_resolution = if workspace == "none" {
        None
    } else {
        let r = parse_length(workspace).map_err(|e| bad_input(format!("--workspace: {e:#}")))?;
        if !(0.001..=0.05).contains(&r) {
            return Err(bad_input(format!(
                "--workspace {workspace}: must be 1mm to 50mm (or none)"
            )));
        }
        Some(r)
    };
    if grasps == 0 {
        return Err(bad_input("--grasps: must be at least 1"));
    }
    Ok(ViewOptions {
        workspace_resolution,
        max_grasps: grasps,
        ..ViewOptions::default()
    })
}

/// A plan read from disk with the files it names.
struct Loaded {
    input: PlanInput,
    mesh: Mesh,
    urdf: PathBuf,
}

/// Reads a plan and the object's mesh beside it, and finds its hand's URDF.
fn read_plan(path: &Path) -> anyhow::Result<Loaded> {
    if !path.exists() {
        return Err(bad_input(format!(
            "{}: no such file or folder",
            path.display()
        )));
    }
    let input = PlanInput::read(path).map_err(export_error)?;
    let plan_file = feelgrasp::export::plan_file::plan_path(path);
    let plan = &input.plan;
    let named = |field: &str, v: &Option<String>| -> anyhow::Result<PathBuf> {
        let name = v.as_ref().ok_or_else(|| {
            bad_input(format!(
                "{}: {field} is missing; write the plan with `feelgrasp plan --out DIR`",
                plan_file.display()
            ))
        })?;
        let file = plan.file(name);
        if !file.is_file() {
            return Err(bad_input(format!(
                "{}: {field} {name:?}: no such file {}",
                plan_file.display(),
                file.display()
            )));
        }
        Ok(file)
    };
    let mesh_path = named("object.mesh_file", &plan.object.mesh_file)?;
    let urdf = named("hand.urdf_file", &plan.hand.urdf_file)?;
    let mesh = object::load(&mesh_path.to_string_lossy(), &LoadOptions::default())
        .map_err(|e| bad_input(format!("{}: {e}", mesh_path.display())))?;
    Ok(Loaded { input, mesh, urdf })
}

/// The hand of a URDF with the side file beside it, as `plan --out` wrote them.
fn read_hand(urdf: &Path) -> anyhow::Result<HandModel> {
    let side_path = urdf.with_extension("hand.json");
    let side = if side_path.is_file() {
        Some(side_from_file(&side_path).map_err(|e| lib(e.in_file(&side_path)))?)
    } else {
        None
    };
    let (hand, _) = from_urdf_file(urdf, side.as_ref()).map_err(|e| lib(e.in_file(urdf)))?;
    Ok(hand)
}

/// Whether `path` is a batch folder (`objects/` without a plan of its own).
fn is_batch(path: &Path) -> bool {
    path.is_dir() && path.join("objects").is_dir() && !path.join("plan.json").exists()
}

/// The complete object folders of a batch holding a plan, in name order.
fn batch_plans(dir: &Path) -> anyhow::Result<Vec<(String, PathBuf)>> {
    let objects = dir.join("objects");
    let entries = std::fs::read_dir(&objects)
        .map_err(|e| bad_input(format!("{}: cannot list it: {e}", objects.display())))?;
    let mut out: Vec<(String, PathBuf)> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.join("plan.json").is_file())
        .filter_map(|p| {
            let id = p.file_name()?.to_string_lossy().into_owned();
            (!id.starts_with('.')).then_some((id, p))
        })
        .collect();
    out.sort();
    Ok(out)
}

/// The page of a plan folder, plan.json or batch folder.
fn page_from_disk(path: &Path, feel: Option<&Path>, opts: &ViewOptions) -> anyhow::Result<Page> {
    let plans: Vec<(Option<String>, PathBuf)> = if is_batch(path) {
        let all = batch_plans(path)?;
        if all.is_empty() {
            return Err(bad_input(format!(
                "{}: the batch folder holds no planned object",
                path.display()
            )));
        }
        if all.len() > MAX_OBJECTS {
            eprintln!(
                "feelgrasp: warning: {}: the page shows the first {MAX_OBJECTS} of {} objects",
                path.display(),
                all.len()
            );
        }
        all.into_iter()
            .take(MAX_OBJECTS)
            .map(|(id, p)| (Some(id), p))
            .collect()
    } else {
        vec![(None, path.to_path_buf())]
    };
    let mut hands: BTreeMap<PathBuf, HandModel> = BTreeMap::new();
    let mut scenes = Vec::new();
    let mut first_hand = None;
    for (id, p) in &plans {
        let loaded = read_plan(p)?;
        let key = loaded.urdf.canonicalize().unwrap_or(loaded.urdf.clone());
        if !hands.contains_key(&key) {
            hands.insert(key.clone(), read_hand(&loaded.urdf)?);
        }
        let hand = &hands[&key];
        if first_hand.is_none() {
            first_hand = Some(key.clone());
        } else if first_hand.as_ref() != Some(&key) {
            return Err(bad_input(format!(
                "{}: its hand {} is not the first object's; a page shows one hand",
                p.display(),
                loaded.urdf.display()
            )));
        }
        // Readings: --feel, else feel.json beside a plan folder's plan.
        let beside = loaded.input.plan.folder.join("feel.json");
        let feel_path = match feel {
            Some(f) => Some(f.to_path_buf()),
            None => beside.is_file().then_some(beside),
        };
        let readings = match &feel_path {
            Some(f) => Some(FeelInput::read(f).map_err(export_error)?),
            None => None,
        };
        let input = SceneInput {
            plan: &loaded.input,
            mesh: &loaded.mesh,
            feel: readings.as_ref(),
            name: id.as_deref(),
        };
        scenes.push(scene(&input, hand, opts).map_err(export_error)?);
    }
    let hand = &hands[first_hand.as_ref().context("no plan")?];
    let title = format!("feelgrasp view: {}", path.display());
    page(&title, hand, scenes, opts).map_err(export_error)
}

fn write_page(out: &Path, page: &Page) -> anyhow::Result<String> {
    let text = html(page).map_err(export_error)?;
    write_atomically(out, text.as_bytes())?;
    let grasps: usize = page.scenes.iter().map(|s| s.grasps.len()).sum();
    Ok(format!(
        "wrote {}: {} object(s), {grasps} grasp(s), {:.1} MB",
        out.display(),
        page.scenes.len(),
        text.len() as f64 / 1e6
    ))
}

/// Runs `feelgrasp view`.
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    let opts = options(&args.workspace, args.grasps)?;
    let out = match &args.out {
        Some(o) => o.clone(),
        None if args.plan.is_dir() => args.plan.join("view.html"),
        None => args
            .plan
            .parent()
            .map(|p| p.join("view.html"))
            .unwrap_or_else(|| PathBuf::from("view.html")),
    };
    check_out_file("--out", &out)?;
    if let Some(f) = &args.feel {
        if !f.is_file() {
            return Err(bad_input(format!("--feel {}: no such file", f.display())));
        }
    }
    if !args.plan.exists() {
        return Err(bad_input(format!(
            "{}: no such file or folder",
            args.plan.display()
        )));
    }
    let page = page_from_disk(&args.plan, args.feel.as_deref(), &opts)?;
    println!("{}", write_page(&out, &page)?);
    Ok(())
}

/// `--html FILE` of `plan` and `feel`: the page of a plan made in this
/// run, with `feel`'s report (its JSON) when there is one.
pub(super) fn html_from_plan(
    out: &Path,
    planned: &Plan,
    mesh: &Mesh,
    hand: &HandModel,
    feel_json: Option<&str>,
) -> anyhow::Result<()> {
    let text = serde_json::to_string(planned).context("the plan as JSON")?;
    let input = PlanInput::parse(&text).map_err(export_error)?;
    let readings = match feel_json {
        Some(t) => Some(FeelInput::parse(t).map_err(export_error)?),
        None => None,
    };
    let opts = ViewOptions::default();
    let s = SceneInput {
        plan: &input,
        mesh,
        feel: readings.as_ref(),
        name: None,
    };
    let one = scene(&s, hand, &opts).map_err(export_error)?;
    let title = format!("feelgrasp: {}", planned.object.source);
    let p = page(&title, hand, vec![one], &opts).map_err(export_error)?;
    eprintln!("feelgrasp: {}", write_page(out, &p)?);
    Ok(())
}

/// `--html FILE` of `batch`: the page of the batch folder `dir`.
pub(super) fn html_from_batch(dir: &Path, out: &Path) -> anyhow::Result<()> {
    let p = page_from_disk(dir, None, &ViewOptions::default())?;
    eprintln!("feelgrasp: {}", write_page(out, &p)?);
    Ok(())
}

/// Runs `feelgrasp export gltf`.
pub fn gltf(args: GltfArgs) -> anyhow::Result<()> {
    let format = match args.out.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("glb") => GltfFormat::Binary,
        Some(e) if e.eq_ignore_ascii_case("gltf") => GltfFormat::Embedded,
        _ => {
            return Err(bad_input(format!(
                "--out {}: must end in .gltf or .glb",
                args.out.display()
            )))
        }
    };
    check_out_file("--out", &args.out)?;
    let loaded = read_plan(&args.plan)?;
    let hand = read_hand(&loaded.urdf)?;
    let opts = ViewOptions {
        workspace_resolution: None,
        max_grasps: usize::MAX,
        ..ViewOptions::default()
    };
    let input = SceneInput {
        plan: &loaded.input,
        mesh: &loaded.mesh,
        feel: None,
        name: None,
    };
    let s = scene(&input, &hand, &opts).map_err(export_error)?;
    let which: Vec<usize> = match args.grasp {
        Some(rank) => {
            loaded.input.plan.grasp(rank).map_err(export_error)?;
            s.grasps
                .iter()
                .position(|g| g.number == rank)
                .into_iter()
                .collect()
        }
        None => (0..s.grasps.len()).collect(),
    };
    let hand_view = feelgrasp::view::build::hand_view(&hand);
    let bytes = gltf_bytes(&s, &hand_view, &which, format).map_err(export_error)?;
    write_atomically(&args.out, &bytes)?;
    println!(
        "wrote {}: the table, the object and {} grasp(s), {:.1} MB",
        args.out.display(),
        which.len(),
        bytes.len() as f64 / 1e6
    );
    Ok(())
}
