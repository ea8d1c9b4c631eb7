//! `feelgrasp hand export-urdf` end to end: binary STL meshes, inertials at
//! the chosen density, a bad density as exit code 2 with nothing written.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_feelgrasp"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The mass written for link `name`.
fn mass(urdf: &str, name: &str) -> f64 {
    let link = urdf
        .split(&format!("<link name=\"{name}\">"))
        .nth(1)
        .unwrap();
    link.split("<mass value=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .and_then(|s| s.parse().ok())
        .unwrap()
}

#[test]
fn export_writes_binary_meshes_and_inertials_at_the_density() {
    let base = std::env::temp_dir().join(format!("feelgrasp-cli-export-{}", std::process::id()));
    let (a, b) = (base.join("al"), base.join("pla"));
    let (code, _, err) = run(&["hand", "export-urdf", a.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&[
        "hand",
        "export-urdf",
        b.to_str().unwrap(),
        "--density",
        "1250",
    ]);
    assert_eq!(code, 0, "{err}");
    let al = std::fs::read_to_string(a.join("pamh.urdf")).unwrap();
    let pla = std::fs::read_to_string(b.join("pamh.urdf")).unwrap();
    // Default aluminium: the half-disc palm, rho pi R^2 t / 2 (a 64-gon: 4e-4 short).
    let disc = 2700.0 * std::f64::consts::PI * 0.05f64.powi(2) / 2.0 * 0.01;
    let palm = mass(&al, "palm");
    assert!(
        palm < disc && palm > disc * (1.0 - 5e-4),
        "{palm} vs {disc}"
    );
    for link in ["palm", "f0_d2", "f2_d3"] {
        let ratio = mass(&pla, link) / mass(&al, link);
        assert!((ratio - 1250.0 / 2700.0).abs() < 1e-12, "{link}: {ratio}");
    }
    // Every mesh binary STL: 84 + 50 n bytes, not starting with "solid".
    for entry in std::fs::read_dir(a.join("meshes")).unwrap() {
        let bytes = std::fs::read(entry.unwrap().path()).unwrap();
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        assert_eq!(bytes.len(), 84 + 50 * n);
        assert!(!bytes.starts_with(b"solid"));
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_bad_density_exits_with_code_2_and_writes_nothing() {
    let base = std::env::temp_dir().join(format!("feelgrasp-cli-density-{}", std::process::id()));
    for bad in [
        "--density=-1",
        "--density=0",
        "--density=nan",
        "--density=heavy",
    ] {
        let (code, _, err) = run(&["hand", "export-urdf", base.to_str().unwrap(), bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("density"), "{bad}: {err}");
        assert!(!base.exists(), "{bad}: wrote {}", base.display());
    }
}
