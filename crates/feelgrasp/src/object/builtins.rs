//! Named built-in objects, usable anywhere a mesh path is (`builtin:NAME`).
//! The vase and the torus are the paper's own examples: the vase is grasped
//! at its neck, and the torus has its centre of gravity in its hole.
//!
//! Sizes and masses are those of the paper's setting: a hand like the PAMH
//! (a palm of radius 50 mm, two opposed fingers based 70 mm apart that
//! pinch about 0.09 m at most) on an arm with a 3 lb (1.36 kg) payload.
//! Each built-in therefore weighs well under 1.36 kg at its
//! [`density`] and has a part at most 8 cm across that a pinch can take:
//!
//! | name | size (m) | density (kg/m^3) | mass (kg) | part to pinch |
//! | --- | --- | --- | --- | --- |
//! | `vase` | 0.16 tall, body 0.078 across | 540 (hollow) | 0.23 | neck, 0.028 across |
//! | `torus` | R = 0.04, r = 0.012 (0.104 across) | 1000 | 0.11 | tube, 0.024 thick |
//! | `mug` | cup 0.07 across, 0.09 tall, handle to 0.101 | 2300 (stoneware) | 0.27 | rim wall, handle |
//! | `bottle` | 0.2 tall, body 0.06 across | 1000 (full of water) | 0.39 | body; neck 0.019 |
//! | `box` | 0.10 x 0.06 x 0.04 | 1000 | 0.24 | the 0.04 and 0.06 sides |
//! | `sphere` | radius 0.035 | 1000 | 0.18 | 0.07 across |
//!
//! The vase is a vessel: hollow, and light for its size. It is meshed as
//! the solid of its outer surface with an effective density (the mass of a
//! 3 mm stoneware wall spread over the enclosed volume, see [`VASE_DENSITY`])
//! rather than as a thin-walled shell, because the neck test of the shape
//! analysis ([`super::skeleton::ReebGraph::necks`]) takes a neck to be a
//! section of solid material (one outer loop, no inner loop) whose area
//! gives the aperture: a shell's neck is a thin ring, which it rightly
//! does not report as a graspable neck of that diameter. The solid gives
//! the right mass, neck and resting poses; its centre of mass and inertia
//! are those of a uniformly filled vase (a shell's centre of mass sits a
//! little higher).

use nalgebra::Vector3;

use super::error::{ObjectError, Result};
use super::implicit::{marching_tetrahedra, sdf};
use super::mass::DEFAULT_DENSITY;
use super::primitives;
use super::Mesh;

/// The names `builtin:` accepts.
pub const NAMES: [&str; 6] = ["vase", "torus", "mug", "bottle", "box", "sphere"];

/// Stoneware (fired clay), kg/m^3: the mug's material and the vase's wall.
pub const STONEWARE_DENSITY: f64 = 2300.0;

/// Thickness of the vase's wall (m).
pub const VASE_WALL: f64 = 0.003;

/// The vase's effective density (kg/m^3): a wall of [`VASE_WALL`] of
/// stoneware over the vase's outer surface `A`, spread over the volume `V`
/// it encloses, `ρ_wall t A / V` (the thin-wall mass; [`vase`] has
/// `A = 0.0333 m^2` and `V = 4.25e-4 m^3`, which gives 540 to two figures).
pub const VASE_DENSITY: f64 = 540.0;

/// The density (kg/m^3) that built-in `name` is analysed with: the vase's
/// effective density ([`VASE_DENSITY`]), stoneware for the mug (meshed
/// with its real wall), water ([`DEFAULT_DENSITY`]) for the others.
pub fn density(name: &str) -> Result<f64> {
    match name {
        "vase" => Ok(VASE_DENSITY),
        "mug" => Ok(STONEWARE_DENSITY),
        "torus" | "bottle" | "box" | "sphere" => Ok(DEFAULT_DENSITY),
        _ => Err(unknown(name)),
    }
}

/// The density to analyse the mesh named by `spec` with when none is
/// given: [`density`] for `builtin:NAME`, else [`DEFAULT_DENSITY`].
pub fn default_density(spec: &str) -> Result<f64> {
    match spec.strip_prefix("builtin:") {
        Some(name) => density(name),
        None => Ok(DEFAULT_DENSITY),
    }
}

fn unknown(name: &str) -> ObjectError {
    ObjectError::UnknownBuiltin {
        name: name.to_string(),
        known: NAMES.join(", "),
    }
}

/// The built-in object `name`.
pub fn builtin(name: &str) -> Result<Mesh> {
    let mut mesh = match name {
        "vase" => vase()?,
        "torus" => primitives::torus(0.04, 0.012, 64, 32)?,
        "mug" => mug()?,
        "bottle" => bottle()?,
        "box" => primitives::box_mesh(Vector3::new(0.10, 0.06, 0.04), 6)?,
        "sphere" => primitives::icosphere(0.035, 4)?,
        _ => return Err(unknown(name)),
    };
    mesh.name = format!("builtin:{name}");
    Ok(mesh)
}

/// Smooth radius profile through `(z, r)` knots (cubic Hermite with
/// Catmull-Rom slopes), sampled at `n` heights, closed at both poles.
fn smooth_profile(knots: &[[f64; 2]], n: usize) -> Vec<[f64; 2]> {
    let m = knots.len();
    let slope = |i: usize| -> f64 {
        let (a, b) = (knots[i.saturating_sub(1)], knots[(i + 1).min(m - 1)]);
        (b[1] - a[1]) / (b[0] - a[0])
    };
    let (z0, z1) = (knots[0][0], knots[m - 1][0]);
    let mut out = vec![[0.0, z0]];
    for s in 0..=n {
        let z = z0 + (z1 - z0) * s as f64 / n as f64;
        let i = (0..m - 1).find(|&i| z <= knots[i + 1][0]).unwrap_or(m - 2);
        let (a, b) = (knots[i], knots[i + 1]);
        let h = b[0] - a[0];
        let t = ((z - a[0]) / h).clamp(0.0, 1.0);
        let (h00, h10, h01, h11) = (
            2.0 * t.powi(3) - 3.0 * t * t + 1.0,
            t.powi(3) - 2.0 * t * t + t,
            -2.0 * t.powi(3) + 3.0 * t * t,
            t.powi(3) - t * t,
        );
        let r = h00 * a[1] + h10 * h * slope(i) + h01 * b[1] + h11 * h * slope(i + 1);
        out.push([r.max(1e-4), z]);
    }
    out.push([0.0, z1]);
    out
}

/// A vase 0.16 m tall: a round body (radius 0.038 m), a neck of radius
/// 0.014 m at z = 0.122 m and a flared lip of radius 0.023 m.
pub fn vase() -> Result<Mesh> {
    let knots = [
        [0.0, 0.029],
        [0.026, 0.037],
        [0.058, 0.038],
        [0.09, 0.026],
        [0.122, 0.014],
        [0.147, 0.02],
        [0.16, 0.023],
    ];
    primitives::revolution(&smooth_profile(&knots, 60), 48)
}

/// A bottle 0.2 m tall: a cylindrical body of radius 0.028 m, a shoulder,
/// a neck of radius 0.0095 m and a cap of radius 0.0145 m.
pub fn bottle() -> Result<Mesh> {
    let knots = [
        [0.0, 0.027],
        [0.008, 0.028],
        [0.12, 0.028],
        [0.152, 0.013],
        [0.17, 0.0095],
        [0.179, 0.0145],
        [0.2, 0.0145],
    ];
    primitives::revolution(&smooth_profile(&knots, 70), 48)
}

/// A mug: a cup of outer radius 0.035 m and height 0.09 m with a 5 mm wall
/// and a 6 mm base, and a handle (a half torus of radius 0.025 m, tube
/// 6 mm) in the x-z plane on the +x side. Genus 1: the handle's hole has
/// axis y, centre near (0.0445, 0, 0.045) and a free width of about
/// 0.019 m.
pub fn mug() -> Result<Mesh> {
    let (ro, ri, h, base) = (0.035, 0.030, 0.09, 0.006);
    let (rh, th) = (0.025, 0.006);
    let f = move |p: Vector3<f64>| {
        let outer = sdf::cylinder_z(p, ro, 0.0, h);
        let cavity = sdf::cylinder_z(p, ri, base, h + 1.0);
        let cup = outer.max(-cavity);
        let ring = sdf::torus(p, Vector3::new(ro, 0.0, h / 2.0), Vector3::y(), rh, th);
        // Keep the part of the handle outside the cup wall.
        let handle = ring.max(ri + 0.002 - p.x);
        cup.min(handle)
    };
    let raw = marching_tetrahedra(
        f,
        Vector3::new(-0.04, -0.04, -0.005),
        Vector3::new(0.07, 0.04, 0.095),
        0.0022,
    )?;
    // Weld the near-coincident corners the grid leaves where the surface
    // passes close to a grid point, and drop the slivers that collapse.
    Ok(super::check::repair(&raw, 1e-9)?.0)
}
