//! `quality` and `quality_many`: the restraint analysis of grasps given as
//! contact points and inward normals — the figures of `feelgrasp quality
//! --json` for one grasp, columns of them for many grasps (in parallel,
//! the GIL released).

use std::time::{Duration, Instant};

use feelgrasp::grasp::ContactSpec;
use feelgrasp::restraint::metric_names;
use feelgrasp::screw::Screw;
use feelgrasp::{analyze, AnalysisOptions, Grasp, GraspSpec};
use nalgebra::Vector3;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::args::{finite, floats};
use crate::columns::{columns, Row};
use crate::errors::{bad, failed, grasp_fields_as_arguments};
use crate::report::analysis_to_py;

/// The friction argument.
enum Mu {
    /// The library's default (0.5).
    Default,
    /// One coefficient for all contacts.
    All(f64),
    /// One per contact, flat in the order of the contacts (of every grasp).
    Each(Vec<f64>),
}

/// Everything about the grasps but their contacts, and what to compute.
struct Settings {
    mu: Mu,
    edges: Option<f64>,
    model: Option<String>,
    torsion: Option<f64>,
    center: Option<[f64; 3]>,
    torque_scale: Option<f64>,
    options: AnalysisOptions,
    /// Messages name grasp `g` as `points[g, j]` (`quality_many`).
    many: bool,
}

/// Contacts of one or many grasps: `grasps` of `k` contacts each, points
/// and normals flat (x, y, z per contact).
struct Contacts {
    grasps: usize,
    k: usize,
    points: Vec<f64>,
    normals: Vec<f64>,
}

impl Settings {
    /// Grasp `g`, built and checked by the library as `quality` reads it.
    fn grasp(&self, c: &Contacts, g: usize) -> PyResult<Grasp> {
        self.spec(c, g).build().map_err(|e| {
            bad(grasp_fields_as_arguments(
                &e.to_string(),
                self.many.then_some(g),
            ))
        })
    }

    fn spec(&self, c: &Contacts, g: usize) -> GraspSpec {
        let contacts = (0..c.k)
            .map(|j| {
                let i = 3 * (g * c.k + j);
                ContactSpec {
                    point: [c.points[i], c.points[i + 1], c.points[i + 2]],
                    normal: [c.normals[i], c.normals[i + 1], c.normals[i + 2]],
                    mu: match &self.mu {
                        Mu::Each(m) => Some(m[g * c.k + j]),
                        _ => None,
                    },
                }
            })
            .collect();
        GraspSpec {
            contacts,
            mu: match self.mu {
                Mu::All(m) => Some(m),
                _ => None,
            },
            edges: self.edges,
            model: self.model.clone(),
            torsion: self.torsion,
            center: self.center,
            torque_scale: self.torque_scale,
        }
    }
}

/// The keyword arguments `quality` and `quality_many` share.
struct Keywords<'a, 'py> {
    mu: Option<&'a Bound<'py, PyAny>>,
    edges: Option<f64>,
    model: Option<String>,
    torsion: Option<f64>,
    center: Option<&'a Bound<'py, PyAny>>,
    torque_scale: Option<f64>,
    metrics: Option<Vec<String>>,
    twist: Option<&'a Bound<'py, PyAny>>,
    time_limit: Option<f64>,
}

/// Reads the contacts (`(k, 3)`, or `(n, k, 3)` for many grasps) and the
/// settings, every error naming its argument.
fn read(
    points: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    kw: Keywords,
    many: bool,
) -> PyResult<(Contacts, Settings)> {
    let want: &[Option<usize>] = if many {
        &[None, None, Some(3)]
    } else {
        &[None, Some(3)]
    };
    let p = floats(points, "points", want)?;
    let n = floats(normals, "normals", want)?;
    if p.shape != n.shape {
        return Err(bad(format!(
            "normals: shape {:?} differs from that of points, {:?}",
            n.shape, p.shape
        )));
    }
    let (grasps, k) = if many {
        (p.shape[0], p.shape[1])
    } else {
        (1, p.shape[0])
    };
    if k == 0 {
        return Err(bad("points: a grasp needs at least one contact"));
    }
    let mu = match kw.mu {
        None => Mu::Default,
        Some(m) if m.is_none() => Mu::Default,
        Some(m) => match m.extract::<f64>() {
            Ok(x) => Mu::All(finite(x, "mu")?),
            Err(_) => {
                let shape: &[Option<usize>] = if many {
                    &[Some(grasps), Some(k)]
                } else {
                    &[Some(k)]
                };
                Mu::Each(floats(m, "mu", shape)?.data)
            }
        },
    };
    let center = match kw.center {
        Some(c) if !c.is_none() => Some(crate::args::vec3(c, "center")?),
        _ => None,
    };
    let mut options = options(kw.metrics.as_deref())?;
    if let Some(t) = kw.twist.filter(|t| !t.is_none()) {
        let t = floats(t, "twist", &[Some(6)])?.data;
        options.twist = Some(Screw::twist(
            Vector3::new(t[0], t[1], t[2]),
            Vector3::new(t[3], t[4], t[5]),
        ));
    }
    if let Some(s) = kw.time_limit {
        options.limits.time_limit = Some(
            Duration::try_from_secs_f64(s)
                .map_err(|_| bad(format!("time_limit: expected seconds >= 0, got {s}")))?,
        );
    }
    let settings = Settings {
        mu,
        edges: kw.edges.map(|e| finite(e, "edges")).transpose()?,
        model: kw.model,
        torsion: kw.torsion.map(|t| finite(t, "torsion")).transpose()?,
        center,
        torque_scale: kw
            .torque_scale
            .map(|t| finite(t, "torque_scale"))
            .transpose()?,
        options,
        many,
    };
    let contacts = Contacts {
        grasps,
        k,
        points: p.data,
        normals: n.data,
    };
    Ok((contacts, settings))
}

/// The figures `metrics` names (as `feelgrasp quality --metrics`); all by default.
fn options(metrics: Option<&[String]>) -> PyResult<AnalysisOptions> {
    let Some(list) = metrics else {
        return Ok(AnalysisOptions::default());
    };
    metric_names::options(list.iter().map(|m| m.trim())).map_err(|e| {
        bad(format!(
            "metrics: unknown figure {:?} ({})",
            e.name,
            metric_names::ALL
        ))
    })
}

/// The restraint analysis of one grasp: the dict `feelgrasp quality --json`
/// prints for the same contacts, lists of floats as numpy arrays.
///
/// points: (k, 3) contact points on the object (m).
/// normals: (k, 3) inward normals, the direction each finger pushes.
/// mu: friction, one coefficient or one per contact (k,); default 0.5.
/// edges, model, torsion, center, torque_scale: the grasp file's fields
/// (8 edges, "hard"; "soft" needs torsion; centre and torque scale from
/// the contacts by default).
/// metrics: the figures to compute (screw, rank, form_closure,
/// force_closure, force_closure_exact, contact_plane, epsilon_l1,
/// epsilon_linf, volume_l1, sigma); default all.
/// twist: (6,) a twist (w; v) to classify against every contact.
/// time_limit: seconds for the hull figures.
///
/// Raises ValueError naming the argument for bad input.
#[pyfunction]
#[pyo3(signature = (points, normals, mu=None, *, edges=None, model=None, torsion=None,
                    center=None, torque_scale=None, metrics=None, twist=None, time_limit=None))]
#[allow(clippy::too_many_arguments)]
pub fn quality<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    mu: Option<&Bound<'py, PyAny>>,
    edges: Option<f64>,
    model: Option<String>,
    torsion: Option<f64>,
    center: Option<&Bound<'py, PyAny>>,
    torque_scale: Option<f64>,
    metrics: Option<Vec<String>>,
    twist: Option<&Bound<'py, PyAny>>,
    time_limit: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = Keywords {
        mu,
        edges,
        model,
        torsion,
        center,
        torque_scale,
        metrics,
        twist,
        time_limit,
    };
    let (contacts, settings) = read(points, normals, kw, false)?;
    let grasp = settings.grasp(&contacts, 0)?;
    let report = py.detach(|| analyze(&grasp, &settings.options));
    analysis_to_py(py, &report)
}

/// Runs `f` on `threads` threads (`None`: rayon's pool, one per core).
fn on_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(bad("threads: must be at least 1")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| failed(format!("threads: {e}")))?;
            Ok(pool.install(f))
        }
    }
}

/// Builds and analyses every grasp in parallel: the reports, or the first
/// bad grasp's error.
fn analyse_all(c: &Contacts, s: &Settings) -> PyResult<Vec<Row>> {
    (0..c.grasps)
        .into_par_iter()
        .map(|g| Ok(Row::new(analyze(&s.grasp(c, g)?, &s.options))))
        .collect()
}

/// The analysis of many grasps of `k` contacts each (`points`, `normals`
/// of shape `(n, k, 3)`), in parallel with the GIL released: a dict of
/// columns, one entry per grasp in each.
///
/// mu: one coefficient or (n, k). The other keywords are quality's (no
/// twist); threads: how many threads (default one per core).
/// Columns: mu, torque_scale, center (n, 3), rank, mutually_contrary,
/// equilibrium, form_closure, force_closure, force_closure_exact (bool,
/// an unknown verdict False), contact_plane (str), contact_plane_margin,
/// epsilon_l1, epsilon_linf, volume_l1, sigma_min (NaN where missing),
/// singular_values (n, 6), decided (bool), errors ({grasp: [reasons]}),
/// each only when its figure was asked for (see docs/python.md).
#[pyfunction]
#[pyo3(signature = (points, normals, mu=None, *, edges=None, model=None, torsion=None,
                    center=None, torque_scale=None, metrics=None, time_limit=None, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn quality_many<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    mu: Option<&Bound<'py, PyAny>>,
    edges: Option<f64>,
    model: Option<String>,
    torsion: Option<f64>,
    center: Option<&Bound<'py, PyAny>>,
    torque_scale: Option<f64>,
    metrics: Option<Vec<String>>,
    time_limit: Option<f64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = Keywords {
        mu,
        edges,
        model,
        torsion,
        center,
        torque_scale,
        metrics,
        twist: None,
        time_limit,
    };
    let (contacts, settings) = read(points, normals, kw, true)?;
    let reports = py.detach(|| on_threads(threads, || analyse_all(&contacts, &settings)))??;
    columns(py, &reports, &settings.options)
}

/// Benchmark aid (bench/python_quality.py): the library's own time for
/// what `quality` does, in Rust with no Python in the loop — build each
/// grasp of `points`, `normals` (`(n, k, 3)`) and analyse it, `repeats`
/// calls in all, cycling over the grasps as the Python loop does; seconds
/// per call.
#[pyfunction]
#[pyo3(signature = (points, normals, mu=None, *, repeats=1000, metrics=None))]
pub fn _rust_quality_seconds(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    mu: Option<&Bound<'_, PyAny>>,
    repeats: usize,
    metrics: Option<Vec<String>>,
) -> PyResult<f64> {
    let kw = Keywords {
        mu,
        edges: None,
        model: None,
        torsion: None,
        center: None,
        torque_scale: None,
        metrics,
        twist: None,
        time_limit: None,
    };
    let (c, s) = read(points, normals, kw, true)?;
    let specs: Vec<GraspSpec> = (0..c.grasps).map(|g| s.spec(&c, g)).collect();
    let repeats = repeats.max(1);
    py.detach(|| {
        let start = Instant::now();
        for i in 0..repeats {
            let spec = std::hint::black_box(&specs[i % specs.len()]);
            let grasp = spec.build().map_err(|e| bad(e.to_string()))?;
            std::hint::black_box(analyze(&grasp, &s.options));
        }
        Ok(start.elapsed().as_secs_f64() / repeats as f64)
    })
}

/// Benchmark aid: the library's own throughput for what `quality_many`
/// does — the grasps built and analysed with rayon, nothing converted;
/// seconds for the whole set.
#[pyfunction]
#[pyo3(signature = (points, normals, mu=None, *, metrics=None, threads=None))]
pub fn _rust_quality_many_seconds(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    mu: Option<&Bound<'_, PyAny>>,
    metrics: Option<Vec<String>>,
    threads: Option<usize>,
) -> PyResult<f64> {
    let kw = Keywords {
        mu,
        edges: None,
        model: None,
        torsion: None,
        center: None,
        torque_scale: None,
        metrics,
        twist: None,
        time_limit: None,
    };
    let (c, s) = read(points, normals, kw, true)?;
    py.detach(|| {
        on_threads(threads, || {
            let start = Instant::now();
            let n = (0..c.grasps)
                .into_par_iter()
                .map(|g| {
                    let grasp = s.spec(&c, g).build().ok()?;
                    Some(std::hint::black_box(analyze(&grasp, &s.options)).mu)
                })
                .filter(Option::is_some)
                .count();
            std::hint::black_box(n);
            start.elapsed().as_secs_f64()
        })
    })
}
