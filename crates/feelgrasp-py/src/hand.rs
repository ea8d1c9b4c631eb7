//! `Hand`: a hand model — the PAMH, a built-in, or one read from URDF —
//! with its description (`info`, as `feelgrasp hand info --json`), forward
//! kinematics (`fk`, as `hand fk --json`) and inverse kinematics (`ik`, as
//! `hand ik --json`, in `hand_ik.rs`). How a hand is loaded follows the
//! CLI's `--hand`, `--side` and `--params` (glue: the CLI's loader is not
//! public in the library).

use std::path::Path;

use feelgrasp::hand::urdf_in::{from_urdf_file, side_from_file};
use feelgrasp::hand::{builtin, report, HandError, HandModel, Pamh, PamhParams, Workspace};
use pyo3::prelude::*;

use crate::args::floats;
use crate::convert::value_to_py;
use crate::errors::{bad, failed, missing};

/// What `--hand` takes, for messages.
const HAND_CHOICES: &str = "pamh, barrett_like or a URDF file";

/// The library's hand errors: geometry failures are not the input's.
pub fn hand_error(arg: &str, e: HandError) -> PyErr {
    match e {
        HandError::Geometry(_) => failed(e.to_string()),
        other => bad(format!("{arg}: {other}")),
    }
}

/// A hand: its model, and the PAMH's closed forms when it is the PAMH.
#[pyclass(module = "feelgrasp", frozen)]
pub struct Hand {
    pub model: HandModel,
    pub pamh: Option<Pamh>,
    /// Mesh files of a URDF hand that were not found or are not STL.
    pub unresolved: Vec<String>,
}

impl Hand {
    fn pamh_with(params: Option<&str>) -> PyResult<Hand> {
        let params = match params {
            Some(p) if !Path::new(p).exists() => return Err(missing("params", p)),
            Some(p) if Path::new(p).is_dir() => {
                return Err(bad(format!(
                    "params: {p} is a directory; expected a PAMH parameter file (JSON, see docs/pamh.md)"
                )))
            }
            Some(p) => PamhParams::from_file(Path::new(p)).map_err(|e| hand_error("params", e))?,
            None => PamhParams::builtin(),
        };
        let pamh = Pamh::new(params).map_err(|e| hand_error("params", e))?;
        Ok(Hand {
            model: pamh.model.clone(),
            pamh: Some(pamh),
            unresolved: Vec::new(),
        })
    }

    fn urdf(path: &str, side: Option<&str>) -> PyResult<Hand> {
        let p = Path::new(path);
        if p.is_dir() {
            return Err(bad(format!(
                "path: {path} is a directory; expected a URDF file"
            )));
        }
        if !p.is_file() {
            return Err(missing("path", path));
        }
        let side_path = match side {
            Some(s) if !Path::new(s).exists() => return Err(missing("side", s)),
            Some(s) => Some(Path::new(s).to_path_buf()),
            None => Some(p.with_extension("hand.json")).filter(|s| s.is_file()),
        };
        let side = match &side_path {
            Some(s) if s.is_dir() => {
                return Err(bad(format!("side: {} is a directory", s.display())))
            }
            Some(s) => Some(side_from_file(s).map_err(|e| hand_error("side", e))?),
            None => None,
        };
        let (model, unresolved) =
            from_urdf_file(p, side.as_ref()).map_err(|e| match (&e, &side_path) {
                (HandError::Side(_), Some(s)) => hand_error("side", e.in_file(s)),
                _ => hand_error("path", e.in_file(p)),
            })?;
        Ok(Hand {
            model,
            pamh: None,
            unresolved,
        })
    }

    /// The hand `--hand NAME` names: `pamh`, a built-in, or a URDF file.
    pub fn by_name(name: &str) -> PyResult<Hand> {
        if name == "pamh" {
            return Hand::pamh_with(None);
        }
        let path = Path::new(name);
        if name.ends_with(".urdf") || path.exists() {
            return Hand::urdf(name, None);
        }
        let model = builtin::by_name(name)
            .map_err(|e| bad(format!("hand: {name}: {e}; expected {HAND_CHOICES}")))?;
        Ok(Hand {
            model,
            pamh: None,
            unresolved: Vec::new(),
        })
    }

    /// The joint vector `q` (model order), checked for its length.
    fn joint_vector(&self, q: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
        let dof = self.model.dof();
        match q {
            Some(q) if !q.is_none() => Ok(floats(q, "q", &[Some(dof)])?.data),
            _ => Ok(vec![0.0; dof]),
        }
    }
}

#[pymethods]
impl Hand {
    /// The paper's Pennsylvania Articulated Mechanical Hand, with the
    /// built-in parameters or those of a parameter file (docs/pamh.md).
    #[staticmethod]
    #[pyo3(signature = (params=None))]
    fn pamh(params: Option<std::path::PathBuf>) -> PyResult<Hand> {
        let p = params.map(|p| p.to_string_lossy().into_owned());
        Hand::pamh_with(p.as_deref())
    }

    /// A built-in hand by name: `pamh` or `barrett_like`.
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Hand> {
        if name.ends_with(".urdf") || Path::new(name).exists() {
            return Err(bad(format!("name: {name} is a file; use Hand.from_urdf")));
        }
        Hand::by_name(name)
    }

    /// A hand from a URDF file and its side file (fingers, taxels, drives;
    /// default `FILE.hand.json` beside it when present).
    #[staticmethod]
    #[pyo3(signature = (path, side=None))]
    fn from_urdf(path: std::path::PathBuf, side: Option<std::path::PathBuf>) -> PyResult<Hand> {
        let side = side.map(|s| s.to_string_lossy().into_owned());
        Hand::urdf(&path.to_string_lossy(), side.as_deref())
    }

    /// The hand's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    /// Number of independent joints (the length of `q`).
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The independent joints in model order: `{"name", "lower", "upper"}`.
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value_to_py(py, &report::joints_json(&self.model))
    }

    /// Mesh files of a URDF hand that were not found or are not STL.
    #[getter]
    fn unresolved_meshes(&self) -> Vec<String> {
        self.unresolved.clone()
    }

    fn __repr__(&self) -> String {
        format!("Hand({:?}, dof={})", self.model.name, self.model.dof())
    }

    /// Joints, fingers, taxels, pads and workspace volumes at `resolution`
    /// (m): the dict `feelgrasp hand info --json` prints.
    #[pyo3(signature = (resolution=0.004))]
    fn info<'py>(&self, py: Python<'py>, resolution: f64) -> PyResult<Bound<'py, PyAny>> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(bad(format!(
                "resolution is {resolution}: must be a positive length (m)"
            )));
        }
        let m = &self.model;
        let ws = py
            .detach(|| Workspace::compute(m, resolution))
            .map_err(|e| hand_error("resolution", e))?;
        let value = report::info_json(m, &ws, resolution, &self.unresolved);
        value_to_py(py, &value)
    }

    /// Every link frame and every taxel in the palm frame for the joint
    /// vector `q` (rad, model order; default all zero): the dict
    /// `feelgrasp hand fk --json` prints (quaternions `[x, y, z, w]`).
    #[pyo3(signature = (q=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let m = &self.model;
        let q = self.joint_vector(q)?;
        let poses = m.link_poses(&q).map_err(|e| hand_error("q", e))?;
        let taxels = m
            .taxels_from_links(&poses)
            .map_err(|e| hand_error("q", e))?;
        value_to_py(py, &report::fk_json(m, &poses, &taxels))
    }

    /// Joint angles that put a fingertip (or a taxel) at `target`, or with
    /// `contact` and `normal` touch the object with the finger's surface:
    /// the dict `feelgrasp hand ik --json` prints for the same request.
    #[pyo3(signature = (finger, target=None, *, normal=None, contact=None, pad=None,
                        pad_name=None, tolerance=1e-6, normal_tolerance=0.1, taxel=None))]
    #[allow(clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        finger: usize,
        target: Option<&Bound<'py, PyAny>>,
        normal: Option<&Bound<'py, PyAny>>,
        contact: Option<&Bound<'py, PyAny>>,
        pad: Option<&Bound<'py, PyAny>>,
        pad_name: Option<String>,
        tolerance: f64,
        normal_tolerance: f64,
        taxel: Option<String>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let req = crate::hand_ik::Request::read(
            finger,
            target,
            normal,
            contact,
            pad,
            pad_name,
            tolerance,
            normal_tolerance,
            taxel,
        )?;
        let value = crate::hand_ik::ik(self, &req)?;
        value_to_py(py, &value)
    }
}
