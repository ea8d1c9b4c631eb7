//! The built-in objects fit the paper's setting: a PAMH-like hand (a pinch
//! of about 0.09 m at most) on an arm with a 3 lb (1.36 kg) payload.

use std::f64::consts::PI;

use feelgrasp::object::mass::{self, DEFAULT_DENSITY};
use feelgrasp::object::{analyze, builtins, AnalyzeOptions};

/// The arm's payload, 3 lb (kg).
const PAYLOAD: f64 = 3.0 * 0.453_592_37;

fn volume(name: &str) -> f64 {
    mass::signed_volume(&builtins::builtin(name).unwrap())
}

#[test]
fn every_builtin_weighs_well_under_the_payload_at_its_density() {
    for name in builtins::NAMES {
        let rho = builtins::density(name).unwrap();
        let m = rho * volume(name);
        assert!(m > 0.05 && m < 0.5 * PAYLOAD, "{name}: {m} kg");
    }
}

#[test]
fn every_builtin_has_a_side_a_pinch_can_take() {
    for name in builtins::NAMES {
        let (lo, hi) = builtins::builtin(name).unwrap().bounds();
        let thinnest = (hi - lo).min();
        assert!(thinnest <= 0.08, "{name}: {thinnest} m");
    }
}

#[test]
fn builtin_volumes_match_their_formulas() {
    // Box 0.10 x 0.06 x 0.04 m, exactly.
    assert!((volume("box") - 0.10 * 0.06 * 0.04).abs() < 1e-15);
    // Torus 2π²Rr² with R = 0.04, r = 0.012; the 64 x 32 facets cut a
    // little off (each polygon's area factor n sin(2π/n)/2π).
    let facets = |n: f64| n * (2.0 * PI / n).sin() / (2.0 * PI);
    let torus = 2.0 * PI * PI * 0.04 * 0.012f64.powi(2);
    let v = volume("torus");
    assert!(v < torus && v > torus * facets(64.0) * facets(32.0) * 0.999);
    // Sphere of radius 0.035 m, faceted (an icosphere of 5120 faces).
    let sphere = 4.0 / 3.0 * PI * 0.035f64.powi(3);
    let v = volume("sphere");
    assert!(v < sphere && v > 0.99 * sphere, "{v} vs {sphere}");
}

#[test]
fn the_vase_density_is_its_thin_stoneware_wall_spread_over_its_volume() {
    let vase = builtins::builtin("vase").unwrap();
    let wall = builtins::STONEWARE_DENSITY * builtins::VASE_WALL * vase.area();
    let rho = wall / mass::signed_volume(&vase);
    assert!(
        (rho - builtins::VASE_DENSITY).abs() < 0.02 * rho,
        "{rho} vs {}",
        builtins::VASE_DENSITY
    );
}

#[test]
fn the_vase_at_its_density_has_a_neck_the_fingers_span_and_no_hole() {
    let vase = builtins::builtin("vase").unwrap();
    let opts = AnalyzeOptions {
        density: builtins::density("vase").unwrap(),
        ..Default::default()
    };
    let a = analyze(&vase, &opts).unwrap();
    assert!(a.mass < 0.5 * PAYLOAD, "{}", a.mass);
    assert!(a.holes.is_empty() && a.genus == Some(0));
    assert_eq!(a.necks.len(), 1, "{:?}", a.necks);
    let (lo, hi) = a.bounding_box.map(|c| c.x).into();
    let body = hi - lo;
    let neck = a.necks[0].aperture;
    assert!(neck < 0.5 * body && neck < 0.09, "neck {neck}, body {body}");
}

#[test]
fn default_densities_follow_the_mesh_spec() {
    assert_eq!(
        builtins::default_density("builtin:vase").unwrap(),
        builtins::VASE_DENSITY
    );
    assert_eq!(
        builtins::default_density("builtin:mug").unwrap(),
        builtins::STONEWARE_DENSITY
    );
    assert_eq!(
        builtins::default_density("builtin:box").unwrap(),
        DEFAULT_DENSITY
    );
    assert_eq!(
        builtins::default_density("parts/vase.obj").unwrap(),
        DEFAULT_DENSITY
    );
    let e = builtins::default_density("builtin:teapot").unwrap_err();
    assert!(e.to_string().contains("teapot"), "{e}");
    assert!(builtins::density("teapot").is_err());
}
