//! The scaling coefficient s* of Eq. 5.1/5.3 from Python: for one parameter set
//! (`scaling_coefficient`), for a batch of ratio sets given as a 2-D array
//! (`scaling_coefficients`, rayon inside, the GIL released), and the study's designs
//! (`Design`: sweeps, Saltelli, given points) run whole or by shard into `StudyResults`, whose
//! bytes are the `points.csv` that `steerfeel scaling` writes, and whose shards merge back into
//! the whole study's file byte for byte (the library's `points_csv`, `read_points`,
//! `check_points`, `merge_shards`). Designs and results pickle, so a distributed engine (Dask)
//! can ship them to its workers.

use std::path::PathBuf;

use numpy::PyArray1;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use steerfeel::scaling::{
    check_points, indices_json, merge_shards, points_csv, prediction_json, read_points, run_design, study_indices,
    Bootstrap, Design, DesignKind, Factor, Outcome, PointResult, Range, Ratio, Shard,
};
use steerfeel::{
    predict_scaling, scaling_coefficient as searched, solver_choice_from_options, NoProgress, Parameters,
    ScalingConfig, SystemKind,
};

use crate::arrays::{json_dict, rows_of};
use crate::errors::{bad_input, not_found, IntoPyResult, SimulationError};
use crate::interrupt::{run_interruptible, run_stoppable};
use crate::options::{self, in_pool, thread_pool, SearchOptions};
use crate::params::{params_arg, PyParameters};
use pyo3::exceptions::PyOSError;

/// The factors a list of names gives (symbols, names or paths; `default` when `None`).
fn factors_arg(names: Option<Vec<String>>, default: &[Factor]) -> PyResult<Vec<Factor>> {
    match names {
        None => Ok(default.to_vec()),
        Some(names) => names.iter().map(|n| n.parse::<Factor>()).collect::<Result<_, _>>().py(),
    }
}

/// The nine HWA/EPS ratios of Eq. 5.3, the columns of a batch by default.
fn nine_ratios() -> Vec<Factor> {
    Ratio::ALL.into_iter().map(Factor::Ratio).collect()
}

fn symbols(factors: &[Factor]) -> Vec<String> {
    factors.iter().map(|f| f.symbol().to_string()).collect()
}

/// The search options the keywords give.
#[allow(clippy::too_many_arguments)]
fn search(
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    sample: Option<f64>,
    tau_fraction: Option<f64>,
    refine_tol: Option<f64>,
    horizon: Option<f64>,
) -> PyResult<SearchOptions> {
    SearchOptions::new(
        options::solver(solver, dt, rtol, atol)?,
        sample,
        tau_fraction,
        refine_tol,
        horizon,
    )
}

/// One evaluated point: its index, block label, factor values and outcome.
struct Row<'a> {
    index: usize,
    block: String,
    values: &'a [f64],
    outcome: &'a Outcome,
    /// The predicted s* (`s_predicted` of points.csv), `None` where the prediction has no answer.
    predicted: Option<f64>,
}

/// Points as a dict of columns: ``index``, ``block``, one column per factor (by symbol), then
/// ``s``, ``s_predicted`` (the predicted s* of points.csv, NaN where the prediction has no
/// answer), ``amplitude``, ``mean_relative_error_pct``, ``excitation_window_error_pct``,
/// ``tau_hwa`` (NaN where the point failed), ``criterion_met``, ``hwa_runs`` (False, 0 there),
/// ``ok`` and ``reason`` (the failure's message, "" when ok).
fn rows_dict<'py>(py: Python<'py>, factors: &[String], rows: &[Row<'_>]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("index", PyArray1::from_iter(py, rows.iter().map(|r| r.index as i64)))?;
    d.set_item("block", rows.iter().map(|r| r.block.clone()).collect::<Vec<_>>())?;
    for (i, f) in factors.iter().enumerate() {
        d.set_item(f, PyArray1::from_iter(py, rows.iter().map(|r| r.values[i])))?;
    }
    let number = |f: fn(&steerfeel::ScalingResult) -> f64| {
        PyArray1::from_iter(py, rows.iter().map(|r| r.outcome.result().map_or(f64::NAN, f)))
    };
    d.set_item("s", number(|s| s.scaling_coefficient))?;
    let predicted = rows.iter().map(|r| r.predicted.unwrap_or(f64::NAN));
    d.set_item("s_predicted", PyArray1::from_iter(py, predicted))?;
    d.set_item("amplitude", number(|s| s.amplitude))?;
    d.set_item("mean_relative_error_pct", number(|s| s.mean_relative_error_pct))?;
    d.set_item("excitation_window_error_pct", number(|s| s.excitation_window_error_pct))?;
    d.set_item("tau_hwa", number(|s| s.tau_hwa))?;
    let met: Vec<bool> = rows
        .iter()
        .map(|r| r.outcome.result().is_some_and(|s| s.criterion_met))
        .collect();
    d.set_item("criterion_met", PyArray1::from_vec(py, met))?;
    let runs = rows.iter().map(|r| r.outcome.result().map_or(0, |s| s.hwa_runs as i64));
    d.set_item("hwa_runs", PyArray1::from_iter(py, runs))?;
    let ok: Vec<bool> = rows.iter().map(|r| r.outcome.result().is_some()).collect();
    d.set_item("ok", PyArray1::from_vec(py, ok))?;
    let reasons: Vec<String> = rows
        .iter()
        .map(|r| match r.outcome {
            Outcome::Done(_) => String::new(),
            Outcome::Failed(reason) => reason.clone(),
        })
        .collect();
    d.set_item("reason", reasons)?;
    Ok(d)
}

/// The rows of results of `design`.
fn design_rows<'a>(design: &'a Design, results: &'a [PointResult]) -> Vec<Row<'a>> {
    results
        .iter()
        .map(|r| {
            let point = &design.points[r.index];
            Row {
                index: r.index,
                block: point.block.label(&design.factors),
                values: &point.values,
                outcome: &r.outcome,
                predicted: r.predicted,
            }
        })
        .collect()
}

/// Evaluates the points of `shard` of `design` as one `run_design` call does (the same results,
/// in design order), in pieces that a Ctrl-C stops between: shard K of N is the union of the
/// shards K + N j (j < M) of N M, each a piece of about two points per thread, run one after
/// another on `threads` threads (each point is evaluated on its own, so the pieces give the
/// points of one call). A signal raises `KeyboardInterrupt` at once; the run stops after its
/// current piece.
fn run_points(
    py: Python<'_>,
    base: &Parameters,
    design: &Design,
    config: &ScalingConfig,
    shard: Shard,
    threads: Option<usize>,
) -> PyResult<Vec<PointResult>> {
    let pool = thread_pool(threads)?;
    let width = pool
        .as_ref()
        .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
        .max(1);
    let points = shard.indices(design.len()).count();
    let pieces = points.div_ceil(2 * width).max(1);
    let (base, design, config) = (base.clone(), design.clone(), *config);
    run_stoppable(py, move |stop| {
        let mut results = Vec::with_capacity(points);
        for j in 0..pieces {
            if stop.requested() {
                return None;
            }
            let piece = Shard::new(shard.index + shard.count * j, shard.count * pieces).and_then(|piece| {
                in_pool(pool.as_ref(), || {
                    run_design(&base, &design, &config, piece, &NoProgress)
                })
            });
            match piece {
                Ok(r) => results.extend(r),
                Err(e) => return Some(Err(e)),
            }
        }
        results.sort_by_key(|r| r.index);
        Some(Ok(results))
    })?
    .py()
}

/// The scaling coefficient s*_EPS2HWA (Eq. 5.1) of one parameter set: the HWA pulse amplitude
/// T_em'Amp whose steering wheel angle best follows the EPS reference, over T_max — the fast
/// search (one EPS run, usually three HWA runs), equal to the full experiment's best to the
/// tolerance. Returns a dict: ``scaling_coefficient``, ``amplitude`` [N m],
/// ``mean_relative_error_pct`` (Eq. 4.4 over [0, 5 tau_HWA]), ``excitation_window_error_pct``,
/// ``tau_hwa`` [s], ``criterion_met`` (Eq. 4.1), ``hwa_runs``. Keywords as ``run_experiment``.
/// A failed search raises ``SimulationError``.
#[pyfunction]
#[pyo3(signature = (params=None, *, solver=None, dt=None, rtol=None, atol=None, sample=None,
                    tau_fraction=None, refine_tol=None, horizon=None))]
#[allow(clippy::too_many_arguments)]
pub fn scaling_coefficient<'py>(
    py: Python<'py>,
    params: Option<&Bound<'py, PyAny>>,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    sample: Option<f64>,
    tau_fraction: Option<f64>,
    refine_tol: Option<f64>,
    horizon: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = params_arg(params)?;
    let config = search(solver, dt, rtol, atol, sample, tau_fraction, refine_tol, horizon)?.scaling();
    let r = run_interruptible(py, move || searched(&params, &config))?.py()?;
    let d = PyDict::new(py);
    d.set_item("scaling_coefficient", r.scaling_coefficient)?;
    d.set_item("amplitude", r.amplitude)?;
    d.set_item("mean_relative_error_pct", r.mean_relative_error_pct)?;
    d.set_item("excitation_window_error_pct", r.excitation_window_error_pct)?;
    d.set_item("tau_hwa", r.tau_hwa)?;
    d.set_item("criterion_met", r.criterion_met)?;
    d.set_item("hwa_runs", r.hwa_runs)?;
    Ok(d)
}

/// The predicted scaling coefficient s* of one parameter set, as ``steerfeel scaling predict
/// --json``: the reduced models of both systems and the fitted correction, no simulation of the
/// full models (microseconds). Returns a dict with the command's keys: ``predicted`` (s*),
/// ``predicted_amplitude`` [N m], ``uncorrected`` (the reduced models' s*), ``correction`` and
/// ``correction_version``, ``in_fit_range`` (every ratio inside the correction's fit range
/// [0.5, 2]), ``rigid_body``, ``settled_angle_ratio``, ``tau_hwa`` [s], ``eps_damping``,
/// ``hwa_damping`` (damping ratios), ``hwa_torsion_frequency`` [rad/s] and ``ratios`` (the
/// nine HWA/EPS ratios of Eq. 5.3 by symbol).
///
/// ``verify=True`` (``--verify``) also searches s* on the full models (one EPS run and a few
/// HWA runs, about a second) with the solver keywords (``solver`` may be ``"auto"``: Dopri5,
/// and Rodas4 where it runs out of steps; default Dopri5) and adds ``searched``,
/// ``searched_amplitude`` [N m], ``searched_error_pct`` [%], ``relative_difference``
/// (predicted / searched - 1), ``solver_choice`` and ``solver_switch`` (null, or why ``auto``
/// switched); solver keywords without ``verify`` raise ``SteerfeelError``, as on the command
/// line. A set that does not settle raises ``SimulationError``; Ctrl-C during the search raises
/// ``KeyboardInterrupt`` within 50 ms (the search, one piece, finishes on its thread).
#[pyfunction]
#[pyo3(signature = (params=None, *, verify=false, solver=None, dt=None, rtol=None, atol=None))]
pub fn scaling_predict<'py>(
    py: Python<'py>,
    params: Option<&Bound<'py, PyAny>>,
    verify: bool,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if !verify && (solver.is_some() || dt.is_some() || rtol.is_some() || atol.is_some()) {
        return Err(bad_input(
            "solver, dt, rtol and atol apply to verify=True only (the prediction itself runs no simulation)",
        ));
    }
    let p = params_arg(params)?;
    // The closed form (Eq. 5.3 answered for the tanh models) knows no other friction law.
    p.require_tanh(
        "the scaling prediction (its reduced models are derived for the tanh law)",
        &SystemKind::ALL,
    )
    .py()?;
    let choice = solver_choice_from_options(solver, dt, rtol, atol, "").py()?;
    let prediction =
        predict_scaling(p.eps(), p.hwa(), p.excitation()).map_err(|e| SimulationError::new_err(e.to_string()))?;
    if !verify {
        return json_dict(py, &prediction_json(&prediction, None));
    }
    let run = run_interruptible(py, move || {
        choice.run(|solver| {
            let config = ScalingConfig {
                solver,
                ..ScalingConfig::default()
            };
            searched(&p, &config)
        })
    })?;
    let found = run.result.py()?;
    let mut value = prediction_json(&prediction, Some(&found));
    // As the command line: how the solver was chosen, and what `auto` did.
    value["solver_choice"] = choice.name().into();
    value["solver_switch"] = run.switch.map(|s| s.to_string()).into();
    json_dict(py, &value)
}

/// s* for a batch of parameter sets: ``ratios`` is a 2-D array, one row per set, one column per
/// factor of ``factors`` (default: the nine HWA/EPS ratios of Eq. 5.3 in its order, ``RATIOS``:
/// J_em, J_wg, J_ww, J_sw, k_ms, k_tb, c_em, c_ms, c_sw; any factor of ``factors()`` may be
/// named, e.g. ``"T_max"`` or ``"m_r"``). Each row is applied to ``params`` (a ratio sets the
/// HWA value to the ratio times the EPS value; T_max and the rack are multiples of their base
/// value). Runs on ``threads`` threads (default: every core) with the GIL released; Ctrl-C
/// raises ``KeyboardInterrupt`` within 50 ms and stops the batch after its current few points.
///
/// Returns a dict of 1-D arrays, row order: ``index``, ``block``, the factor columns, ``s``,
/// ``amplitude``, ``mean_relative_error_pct``, ``excitation_window_error_pct``, ``tau_hwa``
/// (NaN where a set failed), ``criterion_met``, ``hwa_runs``, ``ok`` (False where the
/// simulation of a set failed) and ``reason`` (its message). A failing set does not stop the
/// batch; a bad array (wrong shape, a value <= 0 or NaN) raises ``SteerfeelError``.
#[pyfunction]
#[pyo3(signature = (ratios, factors=None, params=None, *, threads=None, solver=None, dt=None,
                    rtol=None, atol=None, sample=None, tau_fraction=None, refine_tol=None, horizon=None))]
#[allow(clippy::too_many_arguments)]
pub fn scaling_coefficients<'py>(
    py: Python<'py>,
    ratios: &Bound<'py, PyAny>,
    factors: Option<Vec<String>>,
    params: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    sample: Option<f64>,
    tau_fraction: Option<f64>,
    refine_tol: Option<f64>,
    horizon: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let factors = factors_arg(factors, &nine_ratios())?;
    let names = symbols(&factors);
    let what = format!("ratios (columns {})", names.join(", "));
    let values = rows_of(&what, ratios, Some(factors.len()))?;
    let base = params_arg(params)?;
    let config = search(solver, dt, rtol, atol, sample, tau_fraction, refine_tol, horizon)?.scaling();
    let design = Design::given(&base, &factors, values).py()?;
    let results = run_points(py, &base, &design, &config, Shard::WHOLE, threads)?;
    rows_dict(py, &names, &design_rows(&design, &results))
}

/// Every factor of the scaling study: a list of dicts ``{symbol, name, label, path, is_ratio}``
/// — the nine HWA/EPS ratios of Eq. 5.3 (``J_em'/J_em`` ...), then T_max (the EPS reference
/// amplitude, the study's reading of Eq. 5.3's T_em'/T_em) and the EPS rack's m_r, k_r, c_r
/// (multiples of their base values). Any of the names selects a factor.
#[pyfunction]
pub fn factors(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    Factor::ALL
        .into_iter()
        .map(|f| {
            let d = PyDict::new(py);
            d.set_item("symbol", f.symbol())?;
            d.set_item("name", f.name())?;
            d.set_item("label", f.label())?;
            d.set_item("path", f.path())?;
            d.set_item("is_ratio", f.is_ratio())?;
            Ok(d)
        })
        .collect()
}

/// A scaling study's design: its factors with their ranges, and its points in order — the
/// designs of ``steerfeel scaling sweep``, ``design`` and ``eval``. Build one with
/// ``Design.sweep``, ``Design.saltelli`` or ``Design.given``; ``run`` evaluates s* at its points
/// (whole, or one shard); ``merge`` joins the shards' results. Designs pickle (they are rebuilt
/// from their recipe, bit for bit), so a worker process can receive one.
#[pyclass(name = "Design", module = "steerfeel.scaling", frozen)]
pub struct PyDesign {
    design: Design,
    base: Parameters,
}

/// Most values per factor of a sweep: a mistyped `points` raises instead of exhausting memory.
const MAX_SWEEP_POINTS: usize = 100_000;

/// The range a `(lower, upper)` pair gives, the same for every factor.
fn range_arg(range: (f64, f64)) -> PyResult<Range> {
    Range::new(range.0, range.1).py()
}

impl PyDesign {
    fn results(&self, shard: Shard, csv: Vec<u8>) -> PyStudyResults {
        PyStudyResults {
            factors: symbols(&self.design.factors),
            design_len: self.design.len(),
            shard,
            csv,
        }
    }
}

#[pymethods]
impl PyDesign {
    /// One-at-a-time sweeps (``steerfeel scaling sweep``): each factor in turn over ``points``
    /// values log-spaced across ``range`` (and 1 when the range holds it and they miss it), the
    /// others at their base values. ``factors``: names (default ``EQ_5_3``: the nine ratios and
    /// T_max); ``params``: the base set.
    #[staticmethod]
    #[pyo3(signature = (factors=None, range=(0.25, 4.0), points=9, params=None))]
    fn sweep(
        factors: Option<Vec<String>>,
        range: (f64, f64),
        points: usize,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        if points > MAX_SWEEP_POINTS {
            return Err(bad_input(format!(
                "points = {points}: expected at most {MAX_SWEEP_POINTS} values per factor"
            )));
        }
        let base = params_arg(params)?;
        let range = range_arg(range)?;
        let factors: Vec<(Factor, Range)> = factors_arg(factors, &Factor::EQ_5_3)?
            .into_iter()
            .map(|f| (f, range))
            .collect();
        let design = Design::sweep(&base, &factors, points).py()?;
        Ok(Self { design, base })
    }

    /// Saltelli's design for Sobol' indices (``steerfeel scaling design``): ``samples`` base
    /// samples N of an Owen-scrambled Sobol' sequence (seed ``seed``), N (k + 2) points in
    /// SALib's order, each coordinate mapped log-uniformly onto ``range``.
    #[staticmethod]
    #[pyo3(signature = (factors=None, range=(0.25, 4.0), samples=64, seed=0, params=None))]
    fn saltelli(
        factors: Option<Vec<String>>,
        range: (f64, f64),
        samples: usize,
        seed: u32,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let base = params_arg(params)?;
        let range = range_arg(range)?;
        let factors: Vec<(Factor, Range)> = factors_arg(factors, &Factor::EQ_5_3)?
            .into_iter()
            .map(|f| (f, range))
            .collect();
        let design = Design::saltelli(&base, &factors, samples, seed).py()?;
        Ok(Self { design, base })
    }

    /// The caller's points (``steerfeel scaling eval``): ``values`` of shape (n, k), one column
    /// per factor of ``factors`` (default ``RATIOS``, the nine ratios of Eq. 5.3), each > 0.
    #[staticmethod]
    #[pyo3(signature = (values, factors=None, params=None))]
    fn given(
        values: &Bound<'_, PyAny>,
        factors: Option<Vec<String>>,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let base = params_arg(params)?;
        let factors = factors_arg(factors, &nine_ratios())?;
        let what = format!("values (columns {})", symbols(&factors).join(", "));
        let rows = rows_of(&what, values, Some(factors.len()))?;
        let design = Design::given(&base, &factors, rows).py()?;
        Ok(Self { design, base })
    }

    /// ``"sweep"``, ``"design"`` (Saltelli's) or ``"given"``, as ``study.json`` names them.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.design.kind {
            DesignKind::Sweep { .. } => "sweep",
            DesignKind::Saltelli { .. } => "design",
            DesignKind::Given => "given",
        }
    }

    /// The factors' symbols, in column order.
    #[getter]
    fn factors(&self) -> Vec<String> {
        symbols(&self.design.factors)
    }

    /// Each factor's range ``(lower, upper)``.
    #[getter]
    fn ranges(&self) -> Vec<(f64, f64)> {
        self.design.ranges.iter().map(|r| (r.lower, r.upper)).collect()
    }

    /// Each factor's value in the base set.
    #[getter]
    fn base_values(&self) -> Vec<f64> {
        self.design.base_values.clone()
    }

    /// The base parameter set (a copy).
    #[getter]
    fn params(&self) -> PyParameters {
        PyParameters {
            inner: self.base.clone(),
        }
    }

    /// The points' factor values, shape (n, k).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.design.points.iter().map(|p| p.values.clone()).collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| bad_input(e.to_string()))
    }

    /// Each point's block label (``A``, ``AB_<symbol>``, ``B``, a swept factor's symbol, ``given``).
    #[getter]
    fn blocks(&self) -> Vec<String> {
        self.design
            .points
            .iter()
            .map(|p| p.block.label(&self.design.factors))
            .collect()
    }

    fn __len__(&self) -> usize {
        self.design.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<steerfeel.scaling.Design {}: {} points over {}>",
            self.kind(),
            self.design.len(),
            self.factors().join(", ")
        )
    }

    /// Evaluates s* at the design's points — all of them, or with ``shard=(K, N)`` those of
    /// shard K of N (the points i with i % N == K - 1, as ``steerfeel scaling --shard K/N``) —
    /// on ``threads`` threads (default: every core), the GIL released. A point whose simulation
    /// fails is recorded with its reason, not raised. Keywords as ``run_experiment``. Returns
    /// ``StudyResults``. Ctrl-C raises ``KeyboardInterrupt`` within 50 ms and stops the run
    /// after its current few points.
    #[pyo3(signature = (shard=None, *, threads=None, solver=None, dt=None, rtol=None, atol=None,
                        sample=None, tau_fraction=None, refine_tol=None, horizon=None))]
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        py: Python<'_>,
        shard: Option<(usize, usize)>,
        threads: Option<usize>,
        solver: Option<&str>,
        dt: Option<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
        sample: Option<f64>,
        tau_fraction: Option<f64>,
        refine_tol: Option<f64>,
        horizon: Option<f64>,
    ) -> PyResult<PyStudyResults> {
        let shard = match shard {
            None => Shard::WHOLE,
            Some((k, n)) => Shard::new(k, n).py()?,
        };
        let config = search(solver, dt, rtol, atol, sample, tau_fraction, refine_tol, horizon)?.scaling();
        let results = run_points(py, &self.base, &self.design, &config, shard, threads)?;
        let csv = points_csv(&self.design, &results).py()?;
        Ok(self.results(shard, csv))
    }

    /// The whole study from the results of its shards (every shard 1/N to N/N once, any
    /// order): each shard's points are checked to be this design's, bit for bit. The merged
    /// ``points_csv()`` equals that of a single run (and of ``steerfeel scaling``) byte for byte.
    fn merge(&self, parts: Vec<PyRef<'_, PyStudyResults>>) -> PyResult<PyStudyResults> {
        let factors = symbols(&self.design.factors);
        let mut shards = Vec::with_capacity(parts.len());
        for part in &parts {
            if part.factors != factors || part.design_len != self.design.len() {
                return Err(bad_input(format!(
                    "shard {} holds a study of {} points over {}, not this design's {} points over {}",
                    part.shard,
                    part.design_len,
                    part.factors.join(", "),
                    self.design.len(),
                    factors.join(", ")
                )));
            }
            let name = format!("shard {}", part.shard);
            let rows = read_points(&part.csv, &name, &factors).py()?;
            check_points(&rows, &self.design, &name).py()?;
            shards.push((part.shard, rows.into_iter().map(|r| r.result).collect::<Vec<_>>()));
        }
        let whole = merge_shards(self.design.len(), shards).py()?;
        let csv = points_csv(&self.design, &whole).py()?;
        Ok(self.results(Shard::WHOLE, csv))
    }

    /// The first-order and total Sobol' indices of s* over a Saltelli design's points, with
    /// their bootstrap confidence intervals, as ``steerfeel scaling indices DIR --json`` (and
    /// ``indices.json``) gives them. ``points``: the design's whole ``StudyResults`` (of
    /// ``run()`` or ``merge``) or the path of its ``points.csv`` (str or os.PathLike), whose
    /// points are checked to be this design's, bit for bit. ``resamples`` (1000), ``confidence``
    /// (0.95, strictly between 0 and 1) and ``bootstrap_seed`` (0): the bootstrap, as
    /// ``--resamples``, ``--confidence``, ``--bootstrap-seed``.
    ///
    /// Returns a dict: ``samples`` (base samples N), ``dropped`` (groups dropped for a failed
    /// point), ``mean`` and ``variance`` of s*, ``resamples``, ``confidence``,
    /// ``bootstrap_seed``, and ``factors``: per factor ``factor`` (symbol), ``label``, ``path``,
    /// ``first_order`` and ``total``, each ``{"value", "conf" (the interval's half-width),
    /// "low", "high" (the percentile interval)}``. A design without Saltelli's layout, a shard,
    /// or points of another design raise ``SteerfeelError``; a missing file
    /// ``FileNotFoundError``.
    #[pyo3(signature = (points, *, resamples=None, confidence=None, bootstrap_seed=None))]
    fn indices<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        resamples: Option<usize>,
        confidence: Option<f64>,
        bootstrap_seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let Some(samples) = self.design.saltelli_samples() else {
            return Err(bad_input(format!(
                "a {} design of {} points: the Sobol' indices need Saltelli's design (Design.saltelli)",
                self.kind(),
                self.design.len()
            )));
        };
        let d = Bootstrap::default();
        let bootstrap = Bootstrap {
            resamples: resamples.unwrap_or(d.resamples),
            confidence: confidence.unwrap_or(d.confidence),
            seed: bootstrap_seed.unwrap_or(d.seed),
        };
        bootstrap.check(samples).py()?;
        let factors = symbols(&self.design.factors);
        let (csv, name) = if let Ok(results) = points.cast::<PyStudyResults>() {
            let results = results.get();
            if results.shard != Shard::WHOLE {
                return Err(bad_input(format!(
                    "points: the results of shard {} only: merge the shards first (Design.merge)",
                    results.shard
                )));
            }
            (results.csv.clone(), "points".to_string())
        } else {
            let path: PathBuf = points.extract().map_err(|_| {
                bad_input(format!(
                    "points: expected StudyResults or the path of a points.csv, got {}",
                    points.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())
                ))
            })?;
            let bytes = std::fs::read(&path).map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => not_found(&path, &e),
                _ => bad_input(format!("{}: cannot read ({e})", path.display())),
            })?;
            (bytes, path.display().to_string())
        };
        let rows = read_points(&csv, &name, &factors).py()?;
        check_points(&rows, &self.design, &name).py()?;
        let results: Vec<PointResult> = rows.into_iter().map(|r| r.result).collect();
        let design = self.design.clone();
        let indices = run_interruptible(py, move || {
            study_indices(&design, &results, &bootstrap).map(|i| indices_json(&design, &i))
        })?
        .py()?;
        json_dict(py, &indices)
    }

    /// Pickles as its recipe (kind, factors, ranges, sizes, seed or points, base set).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let d = &this.design;
        // A sweep's points per factor, a Saltelli design's samples and seed; `None` where the
        // kind has none (a given design is its points).
        let (count, seed) = match d.kind {
            DesignKind::Sweep { points } => (Some(points), None),
            DesignKind::Saltelli { samples, seed } => (Some(samples), Some(seed)),
            DesignKind::Given => (None, None),
        };
        let values: Option<Vec<Vec<f64>>> =
            matches!(d.kind, DesignKind::Given).then(|| d.points.iter().map(|p| p.values.clone()).collect());
        let restore = py.import("steerfeel._native")?.getattr("_restore_design")?;
        let args = (
            this.kind(),
            this.factors(),
            this.ranges(),
            count,
            seed,
            values,
            this.params(),
        )
            .into_pyobject(py)?;
        Ok((restore, args))
    }
}

/// Rebuilds a pickled `Design` from its recipe.
#[pyfunction]
#[pyo3(name = "_restore_design")]
#[allow(clippy::too_many_arguments)]
pub fn restore_design(
    kind: &str,
    factors: Vec<String>,
    ranges: Vec<(f64, f64)>,
    count: Option<usize>,
    seed: Option<u32>,
    values: Option<Vec<Vec<f64>>>,
    params: PyRef<'_, PyParameters>,
) -> PyResult<PyDesign> {
    let base = params.inner.clone();
    let factors = factors_arg(Some(factors), &[])?;
    let with_ranges = || -> PyResult<Vec<(Factor, Range)>> {
        factors
            .iter()
            .zip(&ranges)
            .map(|(f, r)| Ok((*f, range_arg(*r)?)))
            .collect()
    };
    let design = match (kind, count, seed, values) {
        ("sweep", Some(points), _, _) => Design::sweep(&base, &with_ranges()?, points).py()?,
        ("design", Some(samples), Some(seed), _) => Design::saltelli(&base, &with_ranges()?, samples, seed).py()?,
        ("given", _, _, Some(values)) => Design::given(&base, &factors, values).py()?,
        _ => {
            return Err(bad_input(format!(
                "a pickled design of kind `{kind}` without what that kind needs (points per factor, samples \
                 and seed, or the points)"
            )))
        }
    };
    Ok(PyDesign { design, base })
}

/// The results of a scaling study or of one of its shards: its points in design order, held
/// as the bytes of the ``points.csv`` that ``steerfeel scaling`` writes (numbers in shortest
/// round-trip form, so nothing is lost). ``to_dict()`` gives NumPy columns; ``write_points``
/// writes the file; ``Design.merge`` joins shards. Pickles as its bytes.
#[pyclass(name = "StudyResults", module = "steerfeel.scaling", frozen)]
pub struct PyStudyResults {
    factors: Vec<String>,
    design_len: usize,
    shard: Shard,
    csv: Vec<u8>,
}

#[pymethods]
impl PyStudyResults {
    /// The shard these results hold, ``(K, N)`` (``(1, 1)``: the whole study).
    #[getter]
    fn shard(&self) -> (usize, usize) {
        (self.shard.index, self.shard.count)
    }

    /// The study's factors' symbols.
    #[getter]
    fn factors(&self) -> Vec<String> {
        self.factors.clone()
    }

    /// The number of points of the whole design.
    #[getter]
    fn design_len(&self) -> usize {
        self.design_len
    }

    /// The number of points held.
    fn __len__(&self) -> usize {
        self.shard.indices(self.design_len).count()
    }

    /// The ``points.csv`` bytes.
    fn points_csv<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.csv)
    }

    /// Writes ``points.csv`` to ``path`` whole or not at all (a temporary file beside it, then
    /// renamed).
    fn write_points(&self, path: PathBuf) -> PyResult<()> {
        let file = path.file_name().map(|f| f.to_string_lossy().into_owned());
        let Some(file) = file else {
            return Err(bad_input(format!("{}: not a file path", path.display())));
        };
        let tmp = path.with_file_name(format!(".{file}.tmp{}", std::process::id()));
        // An output not written is an OSError (the command line's exit code 3); a folder that
        // does not exist a FileNotFoundError.
        let io = |e: std::io::Error| match e.kind() {
            std::io::ErrorKind::NotFound => not_found(&path, &e),
            _ => PyOSError::new_err(format!("{}: cannot write: {e}", path.display())),
        };
        std::fs::write(&tmp, &self.csv).map_err(io)?;
        std::fs::rename(&tmp, &path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e)
        })
    }

    /// The points as a dict of columns (see ``scaling_coefficients``), read back from the bytes.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rows = read_points(&self.csv, "points.csv", &self.factors).py()?;
        let view: Vec<Row<'_>> = rows
            .iter()
            .map(|r| Row {
                index: r.index,
                block: r.block.clone(),
                values: &r.values,
                outcome: &r.result.outcome,
                predicted: r.result.predicted,
            })
            .collect();
        rows_dict(py, &self.factors, &view)
    }

    fn __repr__(&self) -> String {
        format!(
            "<steerfeel.scaling.StudyResults shard {}: {} of {} points over {}>",
            self.shard,
            self.__len__(),
            self.design_len,
            self.factors.join(", ")
        )
    }

    /// Pickles as its bytes.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let restore = py.import("steerfeel._native")?.getattr("_restore_results")?;
        let args = (
            this.factors.clone(),
            this.design_len,
            this.shard.index,
            this.shard.count,
            PyBytes::new(py, &this.csv),
        )
            .into_pyobject(py)?;
        Ok((restore, args))
    }
}

/// Rebuilds pickled `StudyResults` (its bytes are checked when merged or read).
#[pyfunction]
#[pyo3(name = "_restore_results")]
pub fn restore_results(
    factors: Vec<String>,
    design_len: usize,
    index: usize,
    count: usize,
    csv: Vec<u8>,
) -> PyResult<PyStudyResults> {
    Ok(PyStudyResults {
        factors,
        design_len,
        shard: Shard::new(index, count).py()?,
        csv,
    })
}
