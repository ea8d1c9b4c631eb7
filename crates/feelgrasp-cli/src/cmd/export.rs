//! `feelgrasp export mjcf PLAN`: a plan's grasps as MuJoCo scenes. Reads a
//! plan written by `feelgrasp plan --out DIR` (the folder or its
//! `plan.json`), the object's mesh and the hand's URDF beside it, and
//! writes `grasp_K.xml` (the scene), `grasp_K.json` (what a validator
//! needs of it) and the shared `meshes/` into `--out`. docs/validation.md
//! documents the scenes.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand};
use feelgrasp::export::{mjcf_scenes, ExportError, PlanFile, SceneOptions};
use feelgrasp::hand::urdf_in::{from_urdf_file, side_from_file};
use feelgrasp::object::{self, LoadOptions};
use serde_json::json;

use super::hand_input::lib;
use crate::exit::bad_input;
use crate::output::write_atomically;

/// Arguments of `feelgrasp export`.
#[derive(Args)]
pub struct ExportArgs {
    #[command(subcommand)]
    what: ExportKind,
}

#[derive(Subcommand)]
enum ExportKind {
    /// MuJoCo scenes (MJCF) of a plan's grasps, for `validate/`.
    Mjcf(MjcfArgs),
    /// The table, the object and the hand at each grasp as glTF (.gltf or .glb).
    Gltf(super::view::GltfArgs),
}

/// Arguments of `feelgrasp export mjcf`.
#[derive(Args)]
pub struct MjcfArgs {
    /// A plan folder written by `feelgrasp plan --out`, or its plan.json.
    pub plan: PathBuf,
    /// The grasp to export, by rank (1 is the best) [default: every grasp].
    #[arg(long)]
    pub grasp: Option<usize>,
    /// Folder to write the scenes into (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Simulation time step (s).
    #[arg(long, default_value_t = 0.001, allow_hyphen_values = true)]
    pub timestep: f64,
    /// Voxels along the longest side for the object's convex decomposition.
    #[arg(long, default_value_t = 64)]
    pub resolution: u32,
    /// V-HACD's concavity: the largest a piece may keep, as a share of the
    /// object's size.
    #[arg(long, default_value_t = 0.0005, allow_hyphen_values = true)]
    pub concavity: f64,
    /// Most convex pieces of the object.
    #[arg(long, default_value_t = 64)]
    pub max_pieces: u32,
    /// Print what was written as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `feelgrasp export`.
pub fn run(args: ExportArgs) -> anyhow::Result<()> {
    match args.what {
        ExportKind::Mjcf(a) => mjcf(a),
        ExportKind::Gltf(a) => super::view::gltf(a),
    }
}

fn export_error(e: ExportError) -> anyhow::Error {
    if e.is_bad_input() {
        bad_input(e.to_string())
    } else {
        anyhow::Error::new(e)
    }
}

fn mjcf(args: MjcfArgs) -> anyhow::Result<()> {
    if args.out.exists() && !args.out.is_dir() {
        return Err(bad_input(format!(
            "--out {}: exists and is not a folder",
            args.out.display()
        )));
    }
    if !args.plan.exists() {
        return Err(bad_input(format!(
            "{}: no such file or folder",
            args.plan.display()
        )));
    }
    let plan = PlanFile::read(&args.plan).map_err(export_error)?;
    let plan_file = feelgrasp::export::plan_file::plan_path(&args.plan);
    let ranks: Vec<usize> = match args.grasp {
        Some(k) => vec![k],
        None => plan.grasps.iter().map(|g| g.rank).collect(),
    };
    if ranks.is_empty() {
        return Err(bad_input(format!(
            "{}: the plan has no grasps to export (see its report)",
            plan_file.display()
        )));
    }
    let named = |field: &str, v: &Option<String>| -> anyhow::Result<PathBuf> {
        let name = v.as_ref().ok_or_else(|| {
            bad_input(format!(
                "{}: {field} is missing; write the plan with `feelgrasp plan --out DIR`",
                plan_file.display()
            ))
        })?;
        let path = plan.file(name);
        if !path.is_file() {
            return Err(bad_input(format!(
                "{}: {field} {name:?}: no such file {}",
                plan_file.display(),
                path.display()
            )));
        }
        Ok(path)
    };
    let mesh_path = named("object.mesh_file", &plan.object.mesh_file)?;
    let urdf_path = named("hand.urdf_file", &plan.hand.urdf_file)?;
    let mesh_spec = mesh_path.to_string_lossy().to_string();
    let mesh = object::load(&mesh_spec, &LoadOptions::default())
        .map_err(|e| bad_input(format!("{}: {e}", mesh_path.display())))?;
    let side_path = urdf_path.with_extension("hand.json");
    let side = if side_path.is_file() {
        Some(side_from_file(&side_path).map_err(|e| lib(e.in_file(&side_path)))?)
    } else {
        None
    };
    let (hand, _) =
        from_urdf_file(&urdf_path, side.as_ref()).map_err(|e| lib(e.in_file(&urdf_path)))?;
    if !(args.timestep.is_finite() && args.timestep > 0.0) {
        return Err(bad_input(
            "--timestep: must be a positive number of seconds",
        ));
    }
    if !(8..=512).contains(&args.resolution) {
        return Err(bad_input("--resolution: must be 8 to 512 voxels"));
    }
    if !(args.concavity.is_finite() && args.concavity > 0.0 && args.concavity < 1.0) {
        return Err(bad_input("--concavity: must be between 0 and 1"));
    }
    if !(1..=1024).contains(&args.max_pieces) {
        return Err(bad_input("--max-pieces: must be 1 to 1024"));
    }
    let opts = SceneOptions {
        timestep: args.timestep,
        contact_timeconst: SceneOptions::default()
            .contact_timeconst
            .max(2.0 * args.timestep),
        decomposition: feelgrasp::export::DecompositionOptions {
            resolution: args.resolution,
            max_pieces: args.max_pieces,
            concavity: args.concavity,
        },
        ..SceneOptions::default()
    };
    let set = mjcf_scenes(&plan, &ranks, &hand, &mesh, &opts).map_err(export_error)?;
    write_scenes(&args.out, &set)?;
    let files: Vec<String> = set
        .scenes
        .iter()
        .map(|(stem, _, _)| format!("{stem}.xml"))
        .collect();
    if args.json {
        let v = json!({
            "out": args.out,
            "scenes": files,
            "object_pieces": set.decomposition.pieces.len(),
            "object_hull_share": set.decomposition.hull_share,
            "object_bulge": set.decomposition.bulge,
        });
        println!("{}", serde_json::to_string_pretty(&v).context("JSON")?);
    } else {
        println!(
            "wrote {} scene(s) to {}: {} (object as {} convex piece(s) reaching at most {:.2} mm \
             outside it; its volume is {:.0}% of its hull's)",
            files.len(),
            args.out.display(),
            files.join(", "),
            set.decomposition.pieces.len(),
            1000.0 * set.decomposition.bulge,
            100.0 * set.decomposition.hull_share
        );
    }
    Ok(())
}

/// Writes the meshes first and each scene's MJCF and description last, each
/// file whole or not at all.
fn write_scenes(dir: &Path, set: &feelgrasp::export::SceneSet) -> anyhow::Result<()> {
    let meshes = dir.join("meshes");
    std::fs::create_dir_all(&meshes).map_err(|e| {
        bad_input(format!(
            "--out {}: cannot create the folder: {e}",
            dir.display()
        ))
    })?;
    for (name, bytes) in &set.mesh_files {
        write_atomically(&meshes.join(name), bytes)?;
    }
    for (stem, xml, info) in &set.scenes {
        let json = serde_json::to_string_pretty(info).context("scene description")?;
        write_atomically(&dir.join(format!("{stem}.json")), json.as_bytes())?;
        write_atomically(&dir.join(format!("{stem}.xml")), xml.as_bytes())?;
    }
    Ok(())
}
