//! `feelgrasp feel MESH`: explores the object by touch — `--grasps` grasps
//! in turn, each the planner's best `feel` grasp away from what was felt
//! before, carried out against the object's mesh (guarded closing from the
//! preshape, then the force servo on the taxels; docs/feel.md) — and says
//! what every finger touched and what the taxels felt, then what the
//! contacts say about the object (`feel::learn`) next to the truth from its
//! mesh. With `--out DIR` it writes the plan (as `plan --out` does),
//! `feel.json` (every execution with its 63 readings, the estimate and the
//! comparison), `contacts.ply` (the contacts the lit taxels imply, with
//! their normals, object frame), `executed.json` (the grasps as executed,
//! in the plan's schema, for `feelgrasp export mjcf` and the validation's
//! MuJoCo check; `feel::executed`) and the reconstruction, `implicit.obj`,
//! `superquadric.obj` and, when one was fitted, `ring.obj`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use clap::Args;
use feelgrasp::feel::learn::{Comparison, ImplicitOptions, ShapeEstimate};
use feelgrasp::feel::report::{support_plane, FeelReport};
use feelgrasp::feel::{
    executed_plan, explore, ExecuteOptions, ExploreOptions, FingerOutcome, Strategy,
};
use feelgrasp::object::Mesh;
use feelgrasp::plan::Gripper;

use super::plan::{plan_object, print, write_out, PlanArgs};
use super::plan_config::config;
use crate::exit::bad_input;
use crate::output::write_atomically;

/// Arguments of `feelgrasp feel`.
#[derive(Args)]
pub struct FeelArgs {
    #[command(flatten)]
    plan: PlanArgs,
    /// How many grasps to make, each away from what was felt before.
    #[arg(long, default_value_t = 3)]
    grasps: usize,
    /// Radius of the region each felt contact marks as felt (m).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    felt_radius: f64,
    /// How the next grasp is chosen: `area` (the planner's best, away from
    /// the felt regions) or `variance` (of the best `--candidates`, where
    /// the implicit surface felt so far is least certain).
    #[arg(long, default_value = "area")]
    strategy: String,
    /// Planned grasps the variance strategy chooses from.
    #[arg(long, default_value_t = 8)]
    candidates: usize,
}

/// Runs `feelgrasp feel`.
pub fn run(args: FeelArgs) -> anyhow::Result<()> {
    if args.plan.settings.goal != "feel" {
        return Err(bad_input(format!(
            "--goal {}: feel carries out grasps planned to feel (leave --goal out)",
            args.plan.settings.goal
        )));
    }
    if args.grasps == 0 {
        return Err(bad_input("--grasps: must be at least 1"));
    }
    if let Some(dir) = &args.plan.out {
        if dir.exists() && !dir.is_dir() {
            return Err(bad_input(format!(
                "--out {}: exists and is not a folder",
                dir.display()
            )));
        }
    }
    if !(args.felt_radius.is_finite() && args.felt_radius > 0.0) {
        return Err(bad_input(
            "--felt-radius: must be a positive length in metres",
        ));
    }
    if let Some(page) = &args.plan.html {
        super::view::check_out_file("--html", page)?;
    }
    if let Some(dir) = &args.plan.plots {
        crate::plots::prepare(dir)?;
    }
    let mut cfg = config(&args.plan.settings)?;
    cfg.top = 1;
    // The first plan checks the inputs and is what --out writes.
    let (mut planned, analysis, loaded) = plan_object(&args.plan, &cfg)?;
    let gripper = match &loaded.pamh {
        Some(p) => Gripper::Pamh(p),
        None => Gripper::Model(&loaded.model),
    };
    let strategy = match args.strategy.as_str() {
        "area" => Strategy::UnexploredArea,
        "variance" if args.candidates >= 1 => Strategy::Variance {
            candidates: args.candidates,
        },
        "variance" => return Err(bad_input("--candidates: must be at least 1")),
        other => {
            return Err(bad_input(format!(
                "--strategy: expected area or variance, got {other:?}"
            )))
        }
    };
    let opts = ExploreOptions {
        grasps: args.grasps,
        felt_radius: args.felt_radius,
        strategy,
        implicit: ImplicitOptions::default(),
        execute: ExecuteOptions {
            target_force: cfg.min_normal_force,
            seed: cfg.seed,
            ..ExecuteOptions::default()
        },
    };
    let steps = explore(&analysis, gripper, &cfg, &opts).context("exploring")?;
    // Learning: what the contacts say about the object, against the mesh.
    let report = FeelReport::learn(args.plan.mesh.clone(), opts, steps, &analysis, &cfg)
        .context("comparing with the mesh")?;
    if let Some(dir) = &args.plan.out {
        std::fs::create_dir_all(dir).map_err(|e| {
            bad_input(format!(
                "--out {}: cannot create the folder: {e}",
                dir.display()
            ))
        })?;
        write_out(dir, &mut planned, &analysis.mesh, &loaded.model)?;
        write_feel(dir, &report)?;
        // After plan.json, whose file names (object.obj, the URDF) it shares.
        let executed = executed_plan(&planned, gripper.model(), &report.grasps, &opts.execute)
            .context("the executed grasps")?;
        let mut json = serde_json::to_string_pretty(&executed).context("executed.json")?;
        json.push('\n');
        write_atomically(&dir.join("executed.json"), json.as_bytes())?;
    }
    if let Some(page) = &args.plan.html {
        let readings = serde_json::to_string(&report).context("feel readings")?;
        super::view::html_from_plan(
            page,
            &planned,
            &analysis.mesh,
            &loaded.model,
            Some(&readings),
        )?;
    }
    if let Some(dir) = &args.plan.plots {
        let (steps, seed) = (&report.grasps, cfg.seed);
        let support = support_plane(&analysis, &cfg);
        crate::plots::write_feel(dir, &planned, &analysis, steps, support.as_ref(), seed)?;
    }
    if planned.grasps.is_empty() {
        let why = planned.report.empty_because.clone().unwrap_or_default();
        return print(&format!("no grasp to feel with: {why}\n"));
    }
    if args.plan.hand_json() {
        let mut s = serde_json::to_string_pretty(&report).context("JSON output")?;
        s.push('\n');
        return print(&s);
    }
    print(&summary(&report))
}

fn outcome(o: FingerOutcome) -> &'static str {
    match o {
        FingerOutcome::Squeezing => "squeezing",
        FingerOutcome::NoContact => "no contact",
        FingerOutcome::OffTaxels => "touching off its taxels",
        FingerOutcome::UnfeltTouch => "squeezing, touching unfelt",
    }
}

fn summary(r: &FeelReport) -> String {
    let mut s = String::new();
    for g in &r.grasps {
        let Some(e) = &g.execution else {
            let _ = writeln!(
                s,
                "grasp {}: none ({})",
                g.step,
                g.reason.as_deref().unwrap_or("no grasp")
            );
            continue;
        };
        let lit = e.taxels.iter().filter(|t| t.pressure > 0.0).count();
        let _ = writeln!(
            s,
            "grasp {}: {lit} of 63 taxels lit, {} of its contacts new ({} felt regions avoided)",
            g.step, g.new_contacts, g.felt_regions
        );
        if let Some(b) = &g.equilibrium {
            let _ = writeln!(
                s,
                "  equilibrium on the {} contacts made: {}",
                b.contacts,
                if b.passed {
                    "the squeeze balances, the object stays where it rests".to_string()
                } else {
                    format!("fails ({})", b.reason.as_deref().unwrap_or("unknown"))
                }
            );
        }
        for f in &e.fingers {
            let touched = f
                .touched_at
                .map(|t| format!("touched at {:.0} % of the way", 100.0 * t))
                .unwrap_or_else(|| "never touched".into());
            let _ = writeln!(
                s,
                "  {:8} {:24} {touched}, stopped at {:.0} %, {:.2} N; links touching: {}",
                f.finger,
                outcome(f.outcome),
                100.0 * f.path,
                f.force,
                if f.touching.is_empty() {
                    "none".to_string()
                } else {
                    f.touching.join(", ")
                }
            );
        }
        for t in e.taxels.iter().filter(|t| t.pressure > 0.0) {
            let p = t.point_object.unwrap_or_default();
            let _ = writeln!(
                s,
                "    {:12} {:8.1} kPa  at ({:7.1}, {:7.1}, {:7.1}) mm",
                t.name,
                t.pressure / 1000.0,
                1000.0 * p[0],
                1000.0 * p[1],
                1000.0 * p[2]
            );
        }
    }
    let total: usize = r.grasps.iter().map(|g| g.contacts.len()).sum();
    let _ = writeln!(s, "\n{total} contacts felt in {} grasps", r.grasps.len());
    match (&r.estimate, &r.truth) {
        (Some(e), Some(t)) => learned(&mut s, e, t),
        _ => {
            let why = r.estimate_error.as_deref().unwrap_or("no estimate");
            let _ = writeln!(s, "the shape is not learnt: {why}");
        }
    }
    s
}

fn mm3(v: [f64; 3]) -> String {
    format!("{:.1} x {:.1} x {:.1}", 1e3 * v[0], 1e3 * v[1], 1e3 * v[2])
}

fn point_mm(v: [f64; 3]) -> String {
    format!("({:.1}, {:.1}, {:.1})", 1e3 * v[0], 1e3 * v[1], 1e3 * v[2])
}

/// The estimate next to the truth.
fn learned(s: &mut String, e: &ShapeEstimate, t: &Comparison) {
    let yes = |b: bool| if b { "yes" } else { "no" };
    let _ = writeln!(
        s,
        "learnt from {} distinct contacts (solid: {})   estimate             truth",
        e.contacts, e.solid
    );
    let _ = writeln!(
        s,
        "  extents (mm)      {:>26} +- {:.1}   {}",
        mm3(e.extents),
        1e3 * e.extents_sd.iter().cloned().fold(0.0, f64::max),
        mm3(t.true_extents)
    );
    let _ = writeln!(
        s,
        "  centre (mm)       {:>26} +- {:.1}   {} ({:.1} mm off)",
        point_mm(e.centre),
        1e3 * e.centre_sd.iter().cloned().fold(0.0, f64::max),
        point_mm(t.true_centre),
        t.centre_error_mm
    );
    let _ = writeln!(
        s,
        "  class             {:>26} (p {:.2})   {:?} (agrees: {})",
        format!("{:?}", e.class),
        e.class_probability,
        t.true_class,
        yes(t.class_agrees)
    );
    let _ = writeln!(
        s,
        "  hole              {:>26}   {} (agrees: {})",
        format!(
            "{} (genus {}, {} facing away)",
            yes(e.hole.found),
            e.hole.genus.map_or("?".into(), |g| g.to_string()),
            e.hole.facing_away
        ),
        yes(t.true_hole),
        yes(t.hole_agrees)
    );
    let mut surface = |name: &str, err: &feelgrasp::feel::learn::compare::SurfaceError| {
        let _ = writeln!(
            s,
            "  {name:12} Chamfer {:.2} mm, IoU {:.2}, volume {:+.0} %",
            err.chamfer_mm,
            err.iou,
            100.0 * err.volume_error
        );
    };
    surface("superquadric", &t.superquadric);
    if let Some(r) = &t.ring {
        surface("ring", r);
    }
    if let Some(i) = &t.implicit {
        surface("implicit", i);
    }
    if let Some(i) = &e.implicit {
        let _ = writeln!(
            s,
            "  implicit surface: posterior sd {:.1} mm mean, {:.1} mm largest",
            1e3 * i.mean_sd,
            1e3 * i.max_sd
        );
    }
}

/// The mesh as Wavefront OBJ (m, object frame).
fn obj(mesh: &Mesh, what: &str) -> String {
    let mut s = format!("# feelgrasp feel: {what}, object frame, metres\n");
    for v in &mesh.vertices {
        let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
    }
    for f in &mesh.faces {
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s
}

/// `feel.json` and `contacts.ply`, each whole or not at all.
fn write_feel(dir: &Path, r: &FeelReport) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(r).context("feel.json")?;
    write_atomically(&dir.join("feel.json"), json.as_bytes())?;
    let points: Vec<([f64; 3], [f64; 3])> = r
        .grasps
        .iter()
        .flat_map(|g| g.contacts.iter().copied())
        .collect();
    let mut ply = format!(
        "ply\nformat ascii 1.0\ncomment feelgrasp feel: contacts implied by lit taxels, object frame, inward normals\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\nproperty double nz\nend_header\n",
        points.len()
    );
    for (p, n) in points {
        let _ = writeln!(ply, "{} {} {} {} {} {}", p[0], p[1], p[2], n[0], n[1], n[2]);
    }
    write_atomically(&dir.join("contacts.ply"), ply.as_bytes())?;
    if let Some(e) = &r.estimate {
        let sq = obj(
            &e.superquadric_mesh,
            "the superquadric fitted to the contacts",
        );
        write_atomically(&dir.join("superquadric.obj"), sq.as_bytes())?;
        if let Some(m) = &e.ring_mesh {
            let text = obj(m, "the ring fitted to the contacts");
            write_atomically(&dir.join("ring.obj"), text.as_bytes())?;
        }
        if let Some(i) = &e.implicit {
            let text = obj(&i.mesh, "the implicit surface learnt from the contacts");
            write_atomically(&dir.join("implicit.obj"), text.as_bytes())?;
        }
    }
    Ok(())
}
