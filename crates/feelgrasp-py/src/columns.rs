//! The answer of `quality_many`: one numpy column per figure, entry `g`
//! for grasp `g`. Floats that could not be computed are NaN; a verdict
//! that is not known is `False` (never read as yes) and its grasp is
//! `False` in `decided`; `errors` maps such grasps to the library's
//! reasons, as `quality`'s `errors` does.

use feelgrasp::closure::{ThreeContact, Verdict};
use feelgrasp::{AnalysisOptions, GraspAnalysis};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What the columns keep of one grasp's analysis (made on the worker
/// threads, so that the full reports are dropped there too).
pub struct Row {
    mu: f64,
    torque_scale: f64,
    center: [f64; 3],
    rank: Option<usize>,
    mutually_contrary: Option<bool>,
    equilibrium: Option<Verdict>,
    form_closure: Option<Verdict>,
    force_closure: Option<Verdict>,
    force_closure_exact: Option<Verdict>,
    contact_plane: Option<ThreeContact>,
    epsilon_l1: Option<f64>,
    epsilon_linf: Option<f64>,
    volume_l1: Option<f64>,
    sigma_min: Option<f64>,
    singular_values: Option<Vec<f64>>,
    errors: Vec<String>,
}

impl Row {
    /// The row of one analysis.
    pub fn new(a: GraspAnalysis) -> Row {
        Row {
            mu: a.mu,
            torque_scale: a.torque_scale,
            center: a.center,
            rank: a.rank,
            mutually_contrary: a.mutually_contrary,
            equilibrium: a.equilibrium,
            form_closure: a.form_closure,
            force_closure: a.force_closure,
            force_closure_exact: a.force_closure_exact,
            contact_plane: a.contact_plane,
            epsilon_l1: a.epsilon_l1.flatten(),
            epsilon_linf: a.epsilon_linf.flatten(),
            volume_l1: a.volume_l1.flatten(),
            sigma_min: a.sigma_min,
            singular_values: a.singular_values,
            errors: a.errors,
        }
    }

    /// Whether every verdict computed is known and no figure is missing.
    fn decided(&self) -> bool {
        let verdicts = [
            self.equilibrium,
            self.form_closure,
            self.force_closure,
            self.force_closure_exact,
        ];
        self.errors.is_empty() && !verdicts.contains(&Some(Verdict::Unknown))
    }
}

/// A float column, NaN where there is no value.
fn float_col<'py>(
    py: Python<'py>,
    r: &[Row],
    f: impl Fn(&Row) -> Option<f64>,
) -> Bound<'py, PyAny> {
    PyArray1::from_iter(py, r.iter().map(|a| f(a).unwrap_or(f64::NAN))).into_any()
}

/// A verdict column: only a known yes is `True`.
fn verdict_col<'py>(
    py: Python<'py>,
    r: &[Row],
    f: impl Fn(&Row) -> Option<Verdict>,
) -> Bound<'py, PyAny> {
    PyArray1::from_iter(py, r.iter().map(|a| f(a).is_some_and(Verdict::is_yes))).into_any()
}

/// A `(n, w)` float column from rows of `w` numbers.
fn rows_col<'py>(py: Python<'py>, flat: Vec<f64>, w: usize) -> PyResult<Bound<'py, PyAny>> {
    let n = flat.len() / w;
    Ok(PyArray1::from_vec(py, flat).reshape([n, w])?.into_any())
}

/// What the plane test says, as the CLI's `verdict` string (`""` where it
/// does not apply).
fn plane_verdict(t: Option<ThreeContact>) -> &'static str {
    match t {
        Some(ThreeContact::Closed { .. }) => "closed",
        Some(ThreeContact::PlaneMissesCone { .. }) => "plane_misses_cone",
        Some(ThreeContact::NoInternalForce) => "no_internal_force",
        Some(ThreeContact::Undecided) => "undecided",
        None => "",
    }
}

/// The columns of the figures `o` asked for.
pub fn columns<'py>(
    py: Python<'py>,
    r: &[Row],
    o: &AnalysisOptions,
) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    d.set_item("mu", float_col(py, r, |a| Some(a.mu)))?;
    d.set_item("torque_scale", float_col(py, r, |a| Some(a.torque_scale)))?;
    let centers = r.iter().flat_map(|a| a.center).collect();
    d.set_item("center", rows_col(py, centers, 3)?)?;
    if o.rank {
        let rank = r.iter().map(|a| a.rank.map_or(-1, |k| k as i64));
        d.set_item("rank", PyArray1::from_iter(py, rank))?;
    }
    if o.screw {
        let mc = r.iter().map(|a| a.mutually_contrary == Some(true));
        d.set_item("mutually_contrary", PyArray1::from_iter(py, mc))?;
        d.set_item("equilibrium", verdict_col(py, r, |a| a.equilibrium))?;
    }
    if o.form_closure {
        d.set_item("form_closure", verdict_col(py, r, |a| a.form_closure))?;
    }
    if o.force_closure {
        d.set_item("force_closure", verdict_col(py, r, |a| a.force_closure))?;
    }
    if o.exact_cone {
        let exact = verdict_col(py, r, |a| a.force_closure_exact);
        d.set_item("force_closure_exact", exact)?;
    }
    if o.contact_plane {
        let names: Vec<&str> = r.iter().map(|a| plane_verdict(a.contact_plane)).collect();
        let np = py.import("numpy")?;
        d.set_item("contact_plane", np.call_method1("array", (names,))?)?;
        let margin = |a: &Row| match a.contact_plane {
            Some(ThreeContact::Closed { margin }) => Some(margin),
            _ => None,
        };
        d.set_item("contact_plane_margin", float_col(py, r, margin))?;
    }
    if o.epsilon_l1 {
        d.set_item("epsilon_l1", float_col(py, r, |a| a.epsilon_l1))?;
    }
    if o.epsilon_linf {
        d.set_item("epsilon_linf", float_col(py, r, |a| a.epsilon_linf))?;
    }
    if o.volume_l1 {
        d.set_item("volume_l1", float_col(py, r, |a| a.volume_l1))?;
    }
    if o.sigma {
        d.set_item("sigma_min", float_col(py, r, |a| a.sigma_min))?;
        let flat = r
            .iter()
            .flat_map(|a| match &a.singular_values {
                Some(s) if s.len() == 6 => s.clone(),
                _ => vec![f64::NAN; 6],
            })
            .collect();
        d.set_item("singular_values", rows_col(py, flat, 6)?)?;
    }
    d.set_item(
        "decided",
        PyArray1::from_iter(py, r.iter().map(Row::decided)),
    )?;
    let errors = PyDict::new(py);
    for (g, a) in r.iter().enumerate().filter(|(_, a)| !a.errors.is_empty()) {
        errors.set_item(g, a.errors.clone())?;
    }
    d.set_item("errors", errors)?;
    Ok(d.into_any())
}
