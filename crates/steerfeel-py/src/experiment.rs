//! `steerfeel.run_experiment`: the paper's experiment (stages a and b, the refinement, tau_HWA),
//! returning the figures of `steerfeel paper --json` as a dict (the same keys and values, built
//! as `crates/steerfeel-cli/src/paper/json.rs` builds them), with the trajectories beside them.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use steerfeel::{paper_figures, run_experiment as run, ExperimentResult, NoProgress};

use crate::arrays::trajectory_dict;
use crate::errors::IntoPyResult;
use crate::interrupt::run_interruptible;
use crate::options::{self, SearchOptions};
use crate::params::params_arg;

/// The result as the dict of `steerfeel paper --json`, plus the trajectories.
fn result_dict<'py>(py: Python<'py>, r: &ExperimentResult) -> PyResult<Bound<'py, PyDict>> {
    let family = PyList::empty(py);
    for (j, m) in r.family.iter().enumerate() {
        let entry = PyDict::new(py);
        entry.set_item("index", j)?;
        entry.set_item("amplitude", m.amplitude)?;
        entry.set_item("mean_relative_error_pct", m.mean_relative_error_pct)?;
        entry.set_item("paper_error_pct", paper_figures::table1_error(m.amplitude))?;
        family.append(entry)?;
    }
    let best = PyDict::new(py);
    best.set_item("amplitude", r.best.amplitude)?;
    best.set_item("mean_relative_error_pct", r.best.mean_relative_error_pct)?;
    let paper = PyDict::new(py);
    paper.set_item("best_amplitude", paper_figures::BEST_AMPLITUDE)?;
    paper.set_item("best_error_pct", paper_figures::BEST_ERROR_PCT)?;
    paper.set_item("tau_hwa", paper_figures::TAU_HWA)?;
    paper.set_item("scaling_coefficient", paper_figures::SCALING_COEFFICIENT)?;
    paper.set_item(
        "excitation_window_error_pct",
        paper_figures::EXCITATION_WINDOW_ERROR_PCT,
    )?;

    let d = PyDict::new(py);
    d.set_item("family", family)?;
    d.set_item("best", best)?;
    d.set_item("tau_hwa", r.tau_hwa)?;
    d.set_item("window_end", r.window_end)?;
    d.set_item("scaling_coefficient", r.scaling_coefficient)?;
    d.set_item("excitation_window_error_pct", r.excitation_window_error_pct)?;
    d.set_item("criterion_met", r.criterion_met)?;
    d.set_item("best_outside_family", r.best_outside_family)?;
    d.set_item("criterion_pct", r.config.criterion_pct)?;
    d.set_item("reference_amplitude", r.reference_amplitude)?;
    d.set_item("pulse_duration", r.pulse_duration)?;
    d.set_item("solver", r.config.solver.name())?;
    // As `paper --json`: how the solver was chosen (Python takes a fixed solver: no switch).
    d.set_item("solver_choice", r.config.solver.name())?;
    d.set_item("solver_switch", py.None())?;
    d.set_item("dt", r.config.solver.dt())?;
    d.set_item("rtol", r.config.solver.tolerances().map(|t| t.rtol))?;
    d.set_item("atol", r.config.solver.tolerances().map(|t| t.atol))?;
    d.set_item("sample_interval", r.config.sample_interval)?;
    d.set_item("tau_fraction", r.config.tau_fraction)?;
    d.set_item("hwa_simulations", r.hwa_simulations)?;
    d.set_item("paper", paper)?;
    // Beyond the JSON: the trajectories of stage a and of the refined best.
    d.set_item("reference_trajectory", trajectory_dict(py, &r.reference)?)?;
    d.set_item("best_trajectory", trajectory_dict(py, &r.best.trajectory)?)?;
    Ok(d)
}

/// Runs the paper's experiment (section 4) on ``params`` (a ``Parameters``, a TOML path, or
/// ``None`` for the embedded set) and returns what ``steerfeel paper --json`` prints, as a dict:
/// ``family`` (a list of ``{index, amplitude, mean_relative_error_pct, paper_error_pct}``),
/// ``best`` (``{amplitude, mean_relative_error_pct}``), ``tau_hwa`` [s], ``window_end`` [s],
/// ``scaling_coefficient`` (s_EPS2HWA, Eq. 5.1), ``excitation_window_error_pct``,
/// ``criterion_met`` (Eq. 4.1), the settings and the paper's own figures (``paper``); and
/// besides, ``reference_trajectory`` (the EPS, stage a) and ``best_trajectory`` (the refined best
/// HWA run), each a dict of arrays as ``simulate`` returns.
///
/// ``amplitudes`` replaces the family (default: the paper's 13 of Table 1, N m). The search
/// keywords are those of ``steerfeel paper``: ``sample`` (1e-3 s), ``tau_fraction`` (1 - 1/e),
/// ``refine_tol`` (1e-4 N m), ``horizon`` (5.5 s), and the solver keywords (see ``simulate``).
/// Runs on every core with the GIL released; a failed run raises ``SimulationError``; Ctrl-C
/// raises ``KeyboardInterrupt`` within 50 ms (the run finishes on its thread, its result dropped).
#[pyfunction]
#[pyo3(signature = (params=None, *, amplitudes=None, solver=None, dt=None, rtol=None, atol=None,
                    sample=None, tau_fraction=None, refine_tol=None, horizon=None))]
#[allow(clippy::too_many_arguments)]
pub fn run_experiment<'py>(
    py: Python<'py>,
    params: Option<&Bound<'py, PyAny>>,
    amplitudes: Option<Vec<f64>>,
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
    let search = SearchOptions::new(
        options::solver(solver, dt, rtol, atol)?,
        sample,
        tau_fraction,
        refine_tol,
        horizon,
    )?;
    let config = search.experiment(amplitudes);
    let result = run_interruptible(py, move || run(&params, &config, &NoProgress))?.py()?;
    result_dict(py, &result)
}
