//! `steerfeel.match`: the transient phase — every matching strategy (scale, filter, emulation,
//! tracking, optimal) on one parameter set, with the ECU's models from the same or another set
//! (`model=`), judged against the EPS reference: the keys of `steerfeel match --json` (the
//! library's `comparison_json`, which the command line prints), with each strategy's torque and
//! HWA steering wheel angle beside them as NumPy arrays.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::matching::closed_loop::Sensors;
use steerfeel::matching::{comparison_json, match_eps_with_model, Hold, MatchConfig, Strategy};

use crate::errors::{bad_input, IntoPyResult};
use crate::interrupt::run_interruptible;
use crate::options;
use crate::params::params_arg;
use crate::signal::{port_signal, PySignal};

/// The hold a name gives: `first` (the default) or `zero`.
fn hold_arg(name: &str) -> PyResult<Hold> {
    [Hold::FirstOrder, Hold::Zero]
        .into_iter()
        .find(|h| h.name() == name)
        .ok_or_else(|| bad_input(format!("hold = {name:?}: expected \"first\" or \"zero\"")))
}

/// Runs every matching strategy of the transient phase on ``params`` (the true plant: the EPS
/// whose steering wheel angle is the reference, the HWA each torque is judged on; a
/// ``Parameters``, a TOML path or ``None``) with the ECU's models from ``model`` (the EPS it
/// emulates, the HWA it inverts; default: ``params``), for the EPS reference torque
/// ``reference`` (a ``Signal``, a number, a (t, T_em) table; default the paper's pulse of
/// ``excitation.reference_amplitude`` N m for ``excitation.duration`` s), as ``steerfeel match``.
///
/// Returns a dict with every key of ``steerfeel match --json`` (``strategies``: each one's
/// window and whole-window errors [%], peak torque [N m] and rate [N m/s], ECU cost, status;
/// ``scaling_coefficient``, ``tau_hwa_s``, ``window_end_s``, ``targets``, ``failed``,
/// ``default_above_optimal``, ``model_is_plant``, ``written_strategy`` (``strategy``: the one
/// the command writes to torque.csv), ``solver_choice``, ``solver_switch``, ...) and, as NumPy
/// arrays: ``times`` (the error samples [s]), ``eps_angle`` (the EPS steering wheel angle
/// there [rad]), ``torques`` (per strategy ``{"t", "T_em"}``: the corners of its
/// piecewise-linear torque [s, N m], as torque.csv holds them) and ``angles`` (per strategy the
/// HWA steering wheel angle at ``times`` [rad]). ``hold`` (``"first"``, ``"zero"``), ``rate``
/// (the ECU's [Hz], 1000), ``sample`` (the errors' interval [s], 1e-3), the sensors'
/// resolutions (``angle_resolution`` [rad], 1e-3; ``encoder_resolution`` [rad], 4e-4;
/// ``torque_resolution`` [N m], 0.02) and the solver keywords are the command line's. A
/// strategy that fails is listed in ``failed``; bad input raises ``SteerfeelError``; Ctrl-C
/// raises ``KeyboardInterrupt`` within 50 ms (the run, about a second, finishes on its thread).
#[pyfunction]
#[pyo3(name = "match", signature = (strategy="tracking", *, params=None, model=None, reference=None,
                                     hold="first", rate=1000.0, sample=1e-3, angle_resolution=None,
                                     encoder_resolution=None, torque_resolution=None, solver=None,
                                     dt=None, rtol=None, atol=None))]
#[allow(clippy::too_many_arguments)]
pub fn match_strategies<'py>(
    py: Python<'py>,
    strategy: &str,
    params: Option<&Bound<'py, PyAny>>,
    model: Option<&Bound<'py, PyAny>>,
    reference: Option<&Bound<'py, PyAny>>,
    hold: &str,
    rate: f64,
    sample: f64,
    angle_resolution: Option<f64>,
    encoder_resolution: Option<f64>,
    torque_resolution: Option<f64>,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let written = strategy.parse::<Strategy>().py()?;
    let plant = params_arg(params)?;
    let model = match model.filter(|m| !m.is_none()) {
        Some(m) => params_arg(Some(m))?,
        None => plant.clone(),
    };
    let excitation = plant.excitation();
    let reference = match reference.filter(|r| !r.is_none()) {
        Some(r) => port_signal("reference", Some(r))?,
        None => PySignal::pulse_of(excitation.reference_amplitude)?,
    }
    .resolve(excitation.duration)?;
    let defaults = Sensors::default();
    let solver = options::solver(solver, dt, rtol, atol)?;
    options::check_step(&solver, sample)?;
    let config = MatchConfig {
        rate_hz: rate,
        solver,
        sample_interval: sample,
        hold: hold_arg(hold)?,
        sensors: Sensors {
            steering_wheel_angle: angle_resolution.unwrap_or(defaults.steering_wheel_angle),
            motor_angle: encoder_resolution.unwrap_or(defaults.motor_angle),
            torsion_bar_torque: torque_resolution.unwrap_or(defaults.torsion_bar_torque),
        },
        ..MatchConfig::default()
    };
    let result = run_interruptible(py, move || {
        match_eps_with_model(&plant, &model, &reference, &Strategy::ALL, &config)
    })?
    .py()?;
    let mut value = comparison_json(&result, written);
    // As the command line with a solver it was given: no automatic switch.
    value["solver_choice"] = solver.name().into();
    value["solver_switch"] = serde_json::Value::Null;
    let d = py
        .import("json")?
        .getattr("loads")?
        .call1((value.to_string(),))?
        .cast_into::<PyDict>()?;
    d.set_item("times", PyArray1::from_slice(py, &result.times))?;
    d.set_item("eps_angle", PyArray1::from_slice(py, &result.eps_angle))?;
    let torques = PyDict::new(py);
    let angles = PyDict::new(py);
    for r in &result.results {
        let (t, v) = r.torque.corners();
        let torque = PyDict::new(py);
        torque.set_item("t", PyArray1::from_vec(py, t))?;
        torque.set_item("T_em", PyArray1::from_vec(py, v))?;
        torques.set_item(r.strategy.name(), torque)?;
        angles.set_item(r.strategy.name(), PyArray1::from_slice(py, &r.angle))?;
    }
    d.set_item("torques", torques)?;
    d.set_item("angles", angles)?;
    Ok(d)
}
