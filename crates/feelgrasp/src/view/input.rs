//! What a view reads: a plan (as [`PlanFile`] reads it, plus the fields
//! only a view needs: scores, contact spots and forces, the report's funnel)
//! and, optionally, the readings of `feelgrasp feel` (`feel.json`).

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::export::error::{ExportError, Result};
use crate::export::plan_file::{plan_path, PlanFile};

/// The fields of a plan's grasp that [`PlanFile`] leaves out.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct GraspExtras {
    /// The ranking's score.
    #[serde(default)]
    pub score: Option<f64>,
    /// Per contact, in the plan's order.
    #[serde(default)]
    pub contacts: Vec<ContactExtras>,
}

/// The fields of a planned contact that [`PlanFile`] leaves out.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ContactExtras {
    /// The spot that touches (`tip` or a pad's name).
    #[serde(default)]
    pub spot: Option<String>,
    /// The contact force (N, object frame).
    #[serde(default)]
    pub force: Option<[f64; 3]>,
}

/// One stage of the plan's report.
#[derive(Debug, Clone, Deserialize)]
pub struct StageEntry {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Items in.
    pub input: usize,
    /// Items out.
    pub output: usize,
    /// Items not tried.
    #[serde(default)]
    pub not_tried: usize,
    /// Reasons, commonest first.
    #[serde(default)]
    pub reasons: Vec<ReasonEntry>,
}

/// A reason of elimination and its count.
#[derive(Debug, Clone, Deserialize)]
pub struct ReasonEntry {
    /// What was wrong.
    pub reason: String,
    /// How many items it eliminated.
    pub count: usize,
}

/// The plan's report, as far as a view needs it.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct ReportEntry {
    /// The stages.
    #[serde(default)]
    pub stages: Vec<StageEntry>,
    /// Why the plan is empty.
    #[serde(default)]
    pub empty_because: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
struct Extras {
    #[serde(default)]
    grasps: Vec<GraspExtras>,
    #[serde(default)]
    report: ReportEntry,
}

/// A plan as a view reads it.
#[derive(Debug, Clone)]
pub struct PlanInput {
    /// What every export reads.
    pub plan: PlanFile,
    /// The extra fields of each grasp, in the order of `plan.grasps`.
    pub grasps: Vec<GraspExtras>,
    /// The report.
    pub report: ReportEntry,
}

impl PlanInput {
    /// Parses a plan's text (schema `feelgrasp-plan`).
    pub fn parse(text: &str) -> Result<PlanInput> {
        let plan = PlanFile::parse(text)?;
        let extras: Extras =
            serde_json::from_str(text).map_err(|e| ExportError::bad("plan", e.to_string()))?;
        let mut grasps = extras.grasps;
        grasps.resize(plan.grasps.len(), GraspExtras::default());
        Ok(PlanInput {
            plan,
            grasps,
            report: extras.report,
        })
    }

    /// Reads `path`, a `plan.json` or the folder that holds one.
    pub fn read(path: &Path) -> Result<PlanInput> {
        let file = plan_path(path);
        let text = std::fs::read_to_string(&file).map_err(|e| ExportError::Io {
            path: file.clone(),
            reason: e.to_string(),
        })?;
        let mut input = PlanInput::parse(&text).map_err(|e| e.in_file(&file))?;
        input.plan.folder = file.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(input)
    }
}

/// One taxel's reading in `feel.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct TaxelEntry {
    /// The taxel's name.
    pub name: String,
    /// Pressure (Pa).
    pub pressure: f64,
    /// Normal force (N).
    #[serde(default)]
    pub force: f64,
    /// The implied contact, palm frame.
    #[serde(default)]
    pub point: Option<[f64; 3]>,
    /// The same in the object frame.
    #[serde(default)]
    pub point_object: Option<[f64; 3]>,
    /// The object's inward normal there, object frame.
    #[serde(default)]
    pub normal_object: Option<[f64; 3]>,
    /// The taxel's outward normal, palm frame.
    #[serde(default)]
    pub normal: Option<[f64; 3]>,
}

/// One executed grasp in `feel.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct ExecutionEntry {
    /// The joint angles reached, joint-vector order.
    pub joints: Vec<f64>,
    /// Every taxel's reading.
    pub taxels: Vec<TaxelEntry>,
}

/// One step of an exploration in `feel.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct StepEntry {
    /// 1 for the first grasp.
    pub step: usize,
    /// The executed grasp, if the planner found one.
    #[serde(default)]
    pub execution: Option<ExecutionEntry>,
}

/// The readings of `feelgrasp feel` (`feel.json`, or its `--json` output).
#[derive(Debug, Clone, Deserialize)]
pub struct FeelInput {
    /// The steps, in order.
    pub grasps: Vec<StepEntry>,
}

impl FeelInput {
    /// Parses `feel.json`'s text.
    pub fn parse(text: &str) -> Result<FeelInput> {
        let feel: FeelInput =
            serde_json::from_str(text).map_err(|e| ExportError::bad("feel.json", e.to_string()))?;
        for (k, s) in feel.grasps.iter().enumerate() {
            let Some(e) = &s.execution else { continue };
            let finite = e.joints.iter().all(|v| v.is_finite())
                && e.taxels.iter().all(|t| t.pressure.is_finite());
            if !finite {
                return Err(ExportError::bad(
                    format!("grasps[{k}].execution"),
                    "joint angles and pressures must be finite",
                ));
            }
        }
        Ok(feel)
    }

    /// Reads `feel.json`.
    pub fn read(path: &Path) -> Result<FeelInput> {
        let text = std::fs::read_to_string(path).map_err(|e| ExportError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        FeelInput::parse(&text).map_err(|e| e.in_file(path))
    }
}

/// The palm pose (in the object frame) of an executed grasp, recovered from
/// its lit taxels: each gives the implied contact in the palm frame and in
/// the object frame, and the normal in both, related by the one rigid
/// motion `feel` used. A least-squares rigid fit (Kabsch) of the points and
/// the points moved along their normals; `None` with fewer than two lit
/// taxels of different normals, or when the fit leaves more than 1e-6 m.
pub fn palm_from_taxels(taxels: &[TaxelEntry]) -> Option<Isometry3<f64>> {
    let mut palm_pts = Vec::new();
    let mut object_pts = Vec::new();
    for t in taxels {
        if let (Some(p), Some(po), Some(n), Some(no)) =
            (t.point, t.point_object, t.normal, t.normal_object)
        {
            let (p, po) = (Vector3::from(p), Vector3::from(po));
            let (n, no) = (Vector3::from(n), Vector3::from(no));
            // Away from the point by 1 cm, so that normals weigh like points.
            palm_pts.extend([p, p + 0.01 * n]);
            object_pts.extend([po, po + 0.01 * no]);
        }
    }
    if palm_pts.len() < 4 {
        return None;
    }
    let count = palm_pts.len() as f64;
    let ca = palm_pts.iter().sum::<Vector3<f64>>() / count;
    let cb = object_pts.iter().sum::<Vector3<f64>>() / count;
    let mut h = Matrix3::zeros();
    for (a, b) in palm_pts.iter().zip(&object_pts) {
        h += (a - ca) * (b - cb).transpose();
    }
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    // The rank must be at least 2 for a unique rotation.
    if svd.singular_values[1] < 1e-12 {
        return None;
    }
    let mut d = Matrix3::identity();
    if (v_t.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = v_t.transpose() * d * u.transpose();
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let t = cb - rotation * ca;
    let pose = Isometry3::from_parts(Translation3::from(t), rotation);
    let worst = palm_pts
        .iter()
        .zip(&object_pts)
        .map(|(a, b)| (pose * Point3::from(*a) - Point3::from(*b)).norm())
        .fold(0.0, f64::max);
    (worst <= 1e-6).then_some(pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn taxel(p: [f64; 3], n: [f64; 3], pose: &Isometry3<f64>) -> TaxelEntry {
        let po = pose * Point3::from(p);
        let no = pose.rotation * Vector3::from(n);
        TaxelEntry {
            name: "t".into(),
            pressure: 1.0,
            force: 0.0,
            point: Some(p),
            point_object: Some([po.x, po.y, po.z]),
            normal: Some(n),
            normal_object: Some([no.x, no.y, no.z]),
        }
    }

    #[test]
    fn the_palm_comes_back_from_two_lit_taxels_and_not_from_one() {
        let pose = Isometry3::new(Vector3::new(0.1, -0.2, 0.05), Vector3::new(0.3, -1.1, 2.0));
        let a = taxel([0.01, 0.0, 0.08], [0.0, -1.0, 0.0], &pose);
        let b = taxel([-0.02, 0.01, 0.09], [0.6, 0.8, 0.0], &pose);
        let back = palm_from_taxels(&[a.clone(), b.clone()]).unwrap();
        assert!((back.to_homogeneous() - pose.to_homogeneous()).abs().max() < 1e-12);
        assert!(palm_from_taxels(std::slice::from_ref(&a)).is_none());
        // Two readings no single motion explains are refused.
        let mut c = b.clone();
        c.point_object = Some([1.0, 1.0, 1.0]);
        assert!(palm_from_taxels(&[a, c]).is_none());
    }

    #[test]
    fn a_plan_of_another_schema_is_refused_naming_the_field() {
        let e = PlanInput::parse(r#"{"schema": "other", "version": 1}"#).unwrap_err();
        assert!(e.to_string().starts_with("schema:"), "{e}");
        let e = FeelInput::parse(r#"{"grasps": 3}"#).unwrap_err();
        assert!(e.to_string().starts_with("feel.json:"), "{e}");
    }
}
