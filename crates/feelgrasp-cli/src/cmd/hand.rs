//! `feelgrasp hand`: the hand model: joints, taxels, forward and inverse
//! kinematics, workspace and collision space, URDF export.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand};
use feelgrasp::hand::urdf_out::{link_meshes, to_side_file, write_urdf, UrdfOptions};
use feelgrasp::hand::voxel::write_ply;
use feelgrasp::hand::{report, HandModel, Workspace};
use serde_json::json;

use crate::exit::bad_input;
use crate::output::write_atomically;

// The shared readers live in `hand_input`; their old paths here stay.
#[allow(unused_imports)]
pub(super) use super::hand_input::{
    joint_vector, lib, load, parse_length, parse_list, parse_vec3, print, HandChoice, Loaded,
};

/// Arguments of `feelgrasp hand`.
#[derive(Args)]
pub struct HandArgs {
    #[command(subcommand)]
    command: HandCommand,
}

#[derive(Subcommand)]
enum HandCommand {
    /// Joints (model order) with limits, taxels and workspace volumes.
    Info {
        #[command(flatten)]
        hand: HandChoice,
        /// Resolution of the workspace volumes, e.g. 4mm.
        #[arg(long, default_value = "4mm")]
        resolution: String,
    },
    /// Link frames and taxels in the palm frame for a joint vector.
    Fk {
        #[command(flatten)]
        hand: HandChoice,
        /// Joint angles (rad), comma separated, in model order (see `hand info`); default all zero.
        #[arg(long, allow_hyphen_values = true)]
        joints: Option<String>,
    },
    /// Joint angles that put a fingertip (or a taxel) at a target.
    Ik {
        #[command(flatten)]
        hand: HandChoice,
        /// Finger index (PAMH: 0 thumb, 1, 2).
        #[arg(long)]
        finger: usize,
        /// Target x,y,z in the palm frame (m).
        #[arg(long, allow_hyphen_values = true, required_unless_present = "contact")]
        target: Option<String>,
        /// Wanted outward normal of the point nx,ny,nz (palm frame); with
        /// --contact, the inward contact normal (the same direction).
        #[arg(long, allow_hyphen_values = true)]
        normal: Option<String>,
        /// Touch the object at this point x,y,z (palm frame, m) with the
        /// finger's surface (the fingertip cap, or a pad with --pad); needs --normal.
        #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["target", "taxel"], requires = "normal")]
        contact: Option<String>,
        /// Touch with this point u,v of a pad's face (each in [-1, 1]), with --contact.
        #[arg(long, allow_hyphen_values = true, requires = "contact")]
        pad: Option<String>,
        /// The pad for --pad (names as in `hand info`); default the pad of the finger's last digit.
        #[arg(long, requires = "pad")]
        pad_name: Option<String>,
        /// Position tolerance: a solution this close to the target reaches it
        /// (m, or with a unit: 0.001mm). The default accepts a target written
        /// with 6 decimals.
        #[arg(long, default_value = "1e-6", allow_hyphen_values = true)]
        tolerance: String,
        /// Tolerance on the normal's angle (rad), with --normal.
        #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
        normal_tolerance: f64,
        /// Place this taxel (a point of a digit pad, see `hand info`) instead of the fingertip.
        #[arg(long)]
        taxel: Option<String>,
    },
    /// Joint torques for contact forces (tau = J^T f) and whether the drives can give them.
    Forces {
        #[command(flatten)]
        hand: HandChoice,
        /// Joint angles (rad), comma separated, in model order; default all zero.
        #[arg(long, allow_hyphen_values = true)]
        joints: Option<String>,
        /// A force the finger applies: FINGER:fx,fy,fz (N, palm frame) at the
        /// fingertip, or FINGER:fx,fy,fz@px,py,pz at a point (m, palm frame)
        /// of the finger's last link. Repeat for several contacts.
        #[arg(long = "force", required = true, allow_hyphen_values = true)]
        forces: Vec<String>,
    },
    /// Workspace WP, WD, W and collision space CS (eqs. 5-9) as voxels.
    Workspace {
        #[command(flatten)]
        hand: HandChoice,
        /// Voxel edge, e.g. 2mm or 0.002.
        #[arg(long, default_value = "2mm")]
        resolution: String,
        /// Write W as a PLY point cloud (label bit i: finger i, bit 7: palm).
        #[arg(long)]
        ply: Option<PathBuf>,
    },
    /// Write the hand as URDF and side file into a folder.
    ExportUrdf {
        #[command(flatten)]
        hand: HandChoice,
        /// Output folder (created if missing).
        dir: PathBuf,
        /// Density of the links' solids for the inertials, kg/m^3
        /// (default aluminium).
        #[arg(long, default_value_t = feelgrasp::hand::inertia::ALUMINIUM_DENSITY)]
        density: f64,
    },
}

/// Runs `feelgrasp hand`.
pub fn run(args: HandArgs) -> anyhow::Result<()> {
    match args.command {
        HandCommand::Info { hand, resolution } => info(&hand, &resolution),
        HandCommand::Fk { hand, joints } => fk(&hand, joints.as_deref()),
        HandCommand::Ik {
            hand,
            finger,
            target,
            normal,
            contact,
            pad,
            pad_name,
            tolerance,
            normal_tolerance,
            taxel,
        } => super::hand_ik::ik(
            &hand,
            &super::hand_ik::IkArgs {
                finger,
                target: target.as_deref().unwrap_or_default(),
                normal: normal.as_deref(),
                contact: contact.as_deref(),
                pad: pad.as_deref(),
                pad_name: pad_name.as_deref(),
                tolerance: &tolerance,
                normal_tolerance,
                taxel: taxel.as_deref(),
            },
        ),
        HandCommand::Workspace {
            hand,
            resolution,
            ply,
        } => workspace(&hand, &resolution, ply.as_deref()),
        HandCommand::Forces {
            hand,
            joints,
            forces,
        } => super::hand_forces::forces_cmd(&hand, joints.as_deref(), &forces),
        HandCommand::ExportUrdf { hand, dir, density } => export(&hand, &dir, density),
    }
}

fn info(c: &HandChoice, resolution: &str) -> anyhow::Result<()> {
    let res = parse_length(resolution)?;
    let h = load(c)?;
    let m = &h.model;
    let ws = Workspace::compute(m, res).map_err(lib)?;
    let value = report::info_json(m, &ws, res, &h.unresolved);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "hand {} ({} joints, {} fingers, {} taxels)",
        m.name,
        m.dof(),
        m.fingers.len(),
        m.taxels.len()
    );
    if !h.unresolved.is_empty() {
        let _ = writeln!(
            t,
            "meshes not loaded (not found or not STL): {}",
            h.unresolved.join(", ")
        );
    }
    let _ = writeln!(t, "joints (model order):");
    for j in m.free_joints() {
        let _ = writeln!(t, "  {:<14} [{:>9.5}, {:>9.5}]", j.name, j.lower, j.upper);
    }
    let _ = writeln!(t, "workspace at {:.4} m (volumes in cm^3):", res);
    for (i, f) in m.fingers.iter().enumerate() {
        let _ = writeln!(
            t,
            "  WD_{i} {:<10} {:>10.2}",
            f.name,
            ws.fingers[i].volume() * 1e6
        );
    }
    let _ = writeln!(t, "  W               {:>10.2}", ws.whole.volume() * 1e6);
    let _ = writeln!(t, "  CS              {:>10.2}", ws.collision.volume() * 1e6);
    print(c.json, &value, t)
}

fn fk(c: &HandChoice, joints: Option<&str>) -> anyhow::Result<()> {
    let h = load(c)?;
    let m = &h.model;
    let q = joint_vector(m, joints)?;
    let poses = m.link_poses(&q).map_err(lib)?;
    let taxels = m.taxels_from_links(&poses).map_err(lib)?;
    let value = report::fk_json(m, &poses, &taxels);
    let mut t = String::new();
    let _ = writeln!(t, "link frames (palm frame, m):");
    for (l, p) in m.links.iter().zip(&poses) {
        let v = p.translation.vector;
        let _ = writeln!(
            t,
            "  {:<14} {:>10.6} {:>10.6} {:>10.6}",
            l.name, v.x, v.y, v.z
        );
    }
    for (i, f) in m.fingers.iter().enumerate() {
        let tip = m.fingertip(&q, i).map_err(lib)?;
        let _ = writeln!(
            t,
            "fingertip {i} {:<10} {:>10.6} {:>10.6} {:>10.6}",
            f.name, tip.x, tip.y, tip.z
        );
    }
    print(c.json, &value, t)
}

fn workspace(c: &HandChoice, resolution: &str, ply: Option<&Path>) -> anyhow::Result<()> {
    let res = parse_length(resolution)?;
    let h = load(c)?;
    let ws = Workspace::compute(&h.model, res).map_err(lib)?;
    if let Some(path) = ply {
        let mut bytes = Vec::new();
        write_ply(&mut bytes, &ws.labelled_points()).context("PLY")?;
        write_atomically(path, &bytes)?;
    }
    let value = json!({
        "resolution": res,
        "voxels": ws.whole.count(),
        "fingers": ws.fingers.iter().enumerate().map(|(i, s)| json!({"finger": i, "volume": s.volume(),
            "digits": ws.digits[i].iter().map(|d| d.volume()).collect::<Vec<_>>()})).collect::<Vec<_>>(),
        "pairs": ws.pairs.iter().map(|((i, j), s)| json!({"fingers": [i, j], "volume": s.volume()})).collect::<Vec<_>>(),
        "palm_volume": ws.palm.volume(),
        "whole_volume": ws.whole.volume(),
        "collision_space_volume": ws.collision.volume(),
    });
    let mut t = String::new();
    let _ = writeln!(t, "workspace at {res} m (volumes in cm^3)");
    for (i, s) in ws.fingers.iter().enumerate() {
        let _ = writeln!(t, "  WD_{i}          {:>10.2}", s.volume() * 1e6);
    }
    for ((i, j), s) in &ws.pairs {
        let _ = writeln!(t, "  WD_{i} n WD_{j}  {:>10.2}", s.volume() * 1e6);
    }
    let _ = writeln!(t, "  W             {:>10.2}", ws.whole.volume() * 1e6);
    let _ = writeln!(t, "  CS            {:>10.2}", ws.collision.volume() * 1e6);
    print(c.json, &value, t)
}

fn export(c: &HandChoice, dir: &Path, density: f64) -> anyhow::Result<()> {
    let h = load(c)?;
    let files = write_hand_files(&h.model, dir, density)?;
    let written: Vec<String> = files
        .meshes
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let (urdf, side) = (&files.urdf, &files.side);
    let value = json!({"urdf": urdf.display().to_string(), "side": side.display().to_string(), "meshes": written});
    print(
        c.json,
        &value,
        format!(
            "wrote {}\nwrote {}\nwrote {} meshes in {}\n",
            urdf.display(),
            side.display(),
            written.len(),
            dir.join("meshes").display()
        ),
    )
}

/// The files of an exported hand.
pub(super) struct HandFiles {
    /// `NAME.urdf`.
    pub(super) urdf: PathBuf,
    /// `NAME.hand.json`, the side file.
    pub(super) side: PathBuf,
    /// The links' STL meshes, in `meshes/`.
    pub(super) meshes: Vec<PathBuf>,
}

/// Writes the hand into `dir` (created if missing) as `NAME.urdf`, its side
/// file `NAME.hand.json` and its links' meshes in `meshes/`, every file
/// whole or not at all; the URDF after its meshes, so that it never names
/// a mesh that is not there.
pub(super) fn write_hand_files(
    model: &HandModel,
    dir: &Path,
    density: f64,
) -> anyhow::Result<HandFiles> {
    let opts = UrdfOptions {
        mesh_prefix: Some("meshes/"),
        density,
    };
    let text = write_urdf(model, &opts).map_err(|e| bad_input(format!("--density: {e}")))?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let name: String = model
        .name
        .chars()
        .map(|ch| {
            if ch.is_ascii_alphanumeric() || ch == '_' || ch == '-' {
                ch
            } else {
                '_'
            }
        })
        .collect();
    let urdf = dir.join(format!("{name}.urdf"));
    let side = dir.join(format!("{name}.hand.json"));
    let meshes = dir.join("meshes");
    std::fs::create_dir_all(&meshes)
        .with_context(|| format!("cannot create {}", meshes.display()))?;
    let mut written = Vec::new();
    for (file, stl) in link_meshes(model) {
        let path = meshes.join(file);
        write_atomically(&path, &stl)?;
        written.push(path);
    }
    write_atomically(&urdf, text.as_bytes())?;
    let side_json = serde_json::to_string_pretty(&to_side_file(model)).context("side file")?;
    write_atomically(&side, side_json.as_bytes())?;
    Ok(HandFiles {
        urdf,
        side,
        meshes: written,
    })
}
