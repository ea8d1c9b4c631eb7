//! `feelgrasp analyze MESH`: the object's description (mesh health, mass,
//! class, topology, symmetry, necks, holes, patches, contact sites, resting
//! poses) as a readable report or as JSON (documented in docs/cli.md).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;
use feelgrasp::object::{self, Analysis, AnalyzeOptions, LoadOptions};

/// Arguments of `feelgrasp analyze`.
#[derive(Args)]
pub struct AnalyzeArgs {
    /// The mesh: an OBJ, STL or PLY file, or builtin:vase|torus|mug|bottle|box|sphere.
    pub mesh: String,
    /// Print the whole analysis as JSON.
    #[arg(long)]
    pub json: bool,
    /// Unit of the numbers in the file.
    #[arg(long, default_value = "m", value_parser = ["m", "cm", "mm"])]
    pub units: String,
    /// Extra scale factor applied after the unit conversion.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Uniform density in kg/m^3 [default: the built-in's own, else 1000].
    #[arg(long)]
    pub density: Option<f64>,
    /// Least distance between contact sites on one patch, in metres.
    #[arg(long, default_value_t = 0.02)]
    pub site_spacing: f64,
    /// Most contact sites listed.
    #[arg(long, default_value_t = 200)]
    pub max_sites: usize,
    /// Most resting poses listed (after merging alike poses and dropping
    /// those below 1 % probability).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_poses: Option<u64>,
    /// Seed of the random surface samples (symmetry test).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the JSON to this file (whole or not at all) instead of stdout.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

/// Runs `feelgrasp analyze`.
pub fn run(args: AnalyzeArgs) -> anyhow::Result<()> {
    let bad = |e: object::ObjectError| crate::exit::bad_input(e.to_string());
    let units: object::Units = args.units.parse().map_err(bad)?;
    if !(args.site_spacing.is_finite() && args.site_spacing > 0.0) {
        return Err(crate::exit::bad_input(
            "--site-spacing must be a positive number of metres",
        ));
    }
    let load = LoadOptions {
        units,
        scale: args.scale,
    };
    let mesh = object::load(&args.mesh, &load).map_err(bad)?;
    let density = match args.density {
        Some(d) => d,
        None => object::builtins::default_density(&args.mesh).map_err(bad)?,
    };
    let mut opts = AnalyzeOptions {
        density,
        seed: args.seed,
        ..Default::default()
    };
    opts.sites.spacing = args.site_spacing;
    opts.sites.max_sites = args.max_sites;
    opts.resting.max_poses = args.max_poses.map(|n| n as usize);
    let analysis = object::analyze(&mesh, &opts).map_err(bad)?;
    for w in &analysis.warnings {
        eprintln!("feelgrasp: warning: {w}");
    }
    let text = if args.json || args.output.is_some() {
        let mut s = serde_json::to_string_pretty(&analysis)?;
        s.push('\n');
        s
    } else {
        report(&analysis)
    };
    match &args.output {
        Some(path) => crate::output::write_atomically(path, text.as_bytes()),
        None => match std::io::stdout().lock().write_all(text.as_bytes()) {
            // A reader that stops early (`| head`) is not a failure.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            other => Ok(other?),
        },
    }
}

fn v3(v: &nalgebra::Vector3<f64>) -> String {
    format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z)
}

/// The readable report.
pub fn report(a: &Analysis) -> String {
    let mut s = String::new();
    let r = &a.mesh_report;
    let _ = writeln!(s, "object {}", a.name);
    let _ = writeln!(
        s,
        "mesh: {} vertices, {} faces ({} in the file), {}",
        r.vertices,
        r.faces,
        r.input_faces,
        if r.closed { "closed" } else { "OPEN" }
    );
    for note in &r.notes {
        let _ = writeln!(s, "  - {note}");
    }
    let est = if a.volume_is_estimate {
        " (estimate from the convex hull)"
    } else {
        ""
    };
    let _ = writeln!(
        s,
        "volume {:.6e} m^3, mass {:.6} kg at {} kg/m^3{est}",
        a.volume, a.mass, a.density
    );
    let _ = writeln!(s, "centre of mass {} m", v3(&a.center_of_mass));
    let _ = writeln!(
        s,
        "principal moments {:.4e} {:.4e} {:.4e} kg m^2",
        a.principal_moments[0], a.principal_moments[1], a.principal_moments[2]
    );
    for (i, ax) in a.principal_axes.iter().enumerate() {
        let _ = writeln!(s, "  e{} = {}", i + 1, v3(ax));
    }
    let c = &a.shape_class;
    let _ = writeln!(
        s,
        "shape {:?} (Zingg class {:?}: p = {:.3}, q = {:.3}; semi-axes {:.4} {:.4} {:.4} m)",
        c.category, c.class, c.p, c.q, c.semi_axes[0], c.semi_axes[1], c.semi_axes[2]
    );
    let genus = a.genus.map_or("undefined".to_string(), |g| g.to_string());
    let _ = writeln!(
        s,
        "topology: {} components, {} boundary loops, Euler characteristic {}, genus {genus}",
        a.components, a.boundary_loops, a.euler_characteristic
    );
    for (i, ax) in a.symmetry.axes.iter().enumerate() {
        let rot = if ax.revolution {
            "of revolution".to_string()
        } else if ax.rotational_order > 1 {
            format!("{}-fold", ax.rotational_order)
        } else {
            "none".to_string()
        };
        let _ = writeln!(
            s,
            "symmetry about e{}: rotation {rot}, mirror plane {}",
            i + 1,
            if ax.mirror_plane { "yes" } else { "no" }
        );
    }
    if a.necks.is_empty() {
        let _ = writeln!(s, "necks: none");
    }
    for n in &a.necks {
        let _ = writeln!(
            s,
            "neck at {} m: area {:.4e} m^2, aperture {:.4} m ({:.0} % of the smaller bulge)",
            v3(&n.centre),
            n.area,
            n.aperture,
            100.0 * n.ratio
        );
    }
    if a.holes.is_empty() {
        let _ = writeln!(s, "holes: none");
    }
    for h in &a.holes {
        let _ = writeln!(
            s,
            "hole at {} m, axis {}, free diameter {:.4} m",
            v3(&h.centre),
            v3(&h.axis),
            h.free_diameter
        );
    }
    let usable = a.patches.iter().filter(|p| p.usable).count();
    let _ = writeln!(
        s,
        "patches: {} ({usable} large enough for a finger pad)",
        a.patches.len()
    );
    for p in a.patches.iter().take(5) {
        let _ = writeln!(
            s,
            "  #{} {:?}: area {:.4e} m^2, centre {}, normal {}, curvature {:.3} 1/m",
            p.id,
            p.kind,
            p.area,
            v3(&p.centre),
            v3(&p.normal),
            p.curvature
        );
    }
    let _ = writeln!(
        s,
        "contact sites: {} (best first; normals point inward)",
        a.contact_sites.len()
    );
    for c in a.contact_sites.iter().take(8) {
        let _ = writeln!(
            s,
            "  {} n = {} patch {} score {:.3}",
            v3(&c.point),
            v3(&c.normal),
            c.patch,
            c.score
        );
    }
    let d = &a.resting_poses_dropped;
    let _ = writeln!(
        s,
        "resting poses: {} ({} less likely dropped, total probability {:.3})",
        a.resting_poses.len(),
        d.count,
        d.probability
    );
    for p in a.resting_poses.iter().take(3) {
        let _ = writeln!(
            s,
            "  on facet with normal {}: probability {:.3}, centre of mass {:.4} m high, {} alike facets",
            v3(&p.facet_normal),
            p.probability,
            p.com_height,
            p.equivalent_facets
        );
    }
    s
}
