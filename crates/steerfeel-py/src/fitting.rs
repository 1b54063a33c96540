//! Fitting parameters from Python: `steerfeel.calibrate` (a calibration spec's free parameters
//! fitted to the paper's results or to measurements, as `steerfeel calibrate`) and
//! `steerfeel.identify` (an EPS, HWA or RWA's free parameters fitted to bench logs with their
//! standard errors, as `steerfeel identify`): the keys of each command's `--json` (the
//! library's `calibration_json` and `identify::report_json`, which the command line prints),
//! with the fitted set beside them as a `Parameters`.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::identify::{report_json, ScalingCheck};
use steerfeel::{
    calibrate as fit, calibration_json, identify as identified, BenchLog, CalibrationSpec, IdentifyConfig, NoProgress,
    SystemKind,
};

use crate::arrays::json_dict;
use crate::errors::{bad_input, IntoPyResult};
use crate::interrupt::run_interruptible;
use crate::options;
use crate::params::{params_arg, PyParameters};

/// Fits the free parameters of the calibration spec at ``spec`` (a TOML file with
/// ``[settings]``, ``[[parameter]]`` and ``[[target]]`` tables, see the README; its relative
/// paths are the file's folder's) from the start set ``params`` (a ``Parameters``, a TOML path
/// or ``None``), as ``steerfeel calibrate --spec SPEC --json``. Any of ``solver``, ``dt``,
/// ``rtol``, ``atol`` replaces the spec's ``[settings]`` solver and its step and tolerances
/// together, as the command's options do.
///
/// Returns a dict with every key of ``steerfeel calibrate --json``: ``start_cost``, ``cost``,
/// ``evaluations``, ``failed_evaluations``, ``targets`` (per target ``name``, ``target`` (None
/// for a trajectory), ``fitted``, ``residual``, ``weight``), ``parameters`` (per free
/// parameter ``path``, ``start``, ``fitted``, ``lower``, ``upper`` in its SI unit, and
/// ``at_bound``), and ``params``: the fitted set as a ``Parameters`` (what the command writes
/// to ``--out``). A bad spec raises ``SteerfeelError``, a missing file ``FileNotFoundError``,
/// a fit whose every simulation failed ``SimulationError``. Ctrl-C raises
/// ``KeyboardInterrupt`` within 50 ms (the fit, one piece, finishes on its thread).
#[pyfunction]
#[pyo3(signature = (spec, params=None, *, solver=None, dt=None, rtol=None, atol=None))]
pub fn calibrate<'py>(
    py: Python<'py>,
    spec: PathBuf,
    params: Option<&Bound<'py, PyAny>>,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let base = params_arg(params)?;
    let mut spec = CalibrationSpec::from_file(&spec).py()?;
    if solver.is_some() || dt.is_some() || rtol.is_some() || atol.is_some() {
        spec.settings.solver = options::solver(solver, dt, rtol, atol)?;
    }
    let result = run_interruptible(py, move || fit(&base, &spec, &NoProgress))?.py()?;
    let d = json_dict(py, &calibration_json(&result))?;
    d.set_item("params", PyParameters { inner: result.params })?;
    Ok(d)
}

/// A list of strings from one string (comma-separated, as the command line's option) or a
/// sequence of them.
fn names_arg(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(one) = obj.extract::<String>() {
        return Ok(one
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect());
    }
    obj.extract::<Vec<String>>()
        .map(|v| v.into_iter().map(|s| s.trim().to_string()).collect())
        .map_err(|_| {
            bad_input(format!(
                "{what}: expected a string (comma-separated) or a list of strings"
            ))
        })
}

/// The noise levels of a dict ``{column: value}`` (its order kept) or a sequence of
/// ``(column, value)`` pairs; `None` gives none.
fn noise_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, f64)>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let pairs = match obj.cast::<PyDict>() {
        Ok(d) => d.items().extract::<Vec<(String, f64)>>(),
        Err(_) => obj.extract::<Vec<(String, f64)>>(),
    };
    pairs.map_err(|_| {
        bad_input("noise: expected a dict of column names to noise levels in their units, e.g. {\"theta_sw\": 1e-3}")
    })
}

/// Fits the free parameters ``free`` (dotted paths, a list or one comma-separated string, e.g.
/// ``"hwa.motor.damping,hwa.steering_wheel.inertia"``) of ``system`` (``"eps"``, ``"hwa"``,
/// ``"rwa"``) to the bench logs ``data`` (one CSV path or a list of them, fitted together: ``t``,
/// the inputs, measured outputs such as ``theta_sw``), from the start set ``params`` (whose
/// other parameters stay fixed and whose EPS is the reference of s*), as ``steerfeel identify
/// --system SYSTEM --data ... --free ... --json``. ``noise``: the noise levels of measured
/// columns in their units (``{"theta_sw": 1e-3}``, as ``--noise theta_sw=1e-3``; the others are
/// estimated from their residuals); ``scaling_samples``: sets drawn from the covariance to check
/// s*'s interval (HWA; 200, as ``--scaling-samples``).
///
/// Returns a dict with every key of ``steerfeel identify --json``: ``parameters`` (per free
/// parameter ``path``, ``start``, ``estimate``, ``std``, ``ci95``), ``correlation``,
/// ``residual_rms`` and ``noise`` (per column), ``warnings``, ``iterations``, ``converged``,
/// for an HWA ``scaling_coefficient`` (``{"estimate", "ci95"}``), and ``params``: the fitted
/// set as a ``Parameters`` (what the command writes to ``--out``). Bad input raises
/// ``SteerfeelError``, a missing log ``FileNotFoundError``, a fit that failed
/// ``SimulationError``. Ctrl-C raises ``KeyboardInterrupt`` within 50 ms (the fit, one piece,
/// finishes on its thread).
#[pyfunction]
#[pyo3(signature = (system, data, free, *, params=None, noise=None, scaling_samples=200))]
pub fn identify<'py>(
    py: Python<'py>,
    system: &str,
    data: &Bound<'py, PyAny>,
    free: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyAny>>,
    noise: Option<&Bound<'py, PyAny>>,
    scaling_samples: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let kind: SystemKind = system
        .parse()
        .map_err(|_| bad_input(format!("system = {system:?}: expected \"eps\", \"hwa\" or \"rwa\"")))?;
    let start = params_arg(params)?;
    let paths: Vec<PathBuf> = match data.extract::<PathBuf>() {
        Ok(one) => vec![one],
        Err(_) => data
            .extract::<Vec<PathBuf>>()
            .map_err(|_| bad_input("data: expected the path of a bench log (CSV) or a list of them"))?,
    };
    if paths.is_empty() {
        return Err(bad_input("data: expected at least one bench log (CSV)"));
    }
    let logs = paths
        .iter()
        .map(|path| BenchLog::from_path(kind, path))
        .collect::<steerfeel::Result<Vec<_>>>()
        .py()?;
    let config = IdentifyConfig {
        free: names_arg("free", free)?,
        noise: noise_arg(noise)?,
        scaling_check: Some(ScalingCheck {
            samples: scaling_samples,
            ..ScalingCheck::default()
        }),
        ..IdentifyConfig::default()
    };
    let result = run_interruptible(py, move || identified(kind, &start, &logs, &config))?.py()?;
    let d = json_dict(py, &report_json(&result))?;
    d.set_item("params", PyParameters { inner: result.params })?;
    Ok(d)
}
