//! `steerfeel.feel`: steering feel, EPS against SBW — one manoeuvre on both cars, returning what
//! `steerfeel feel --json` prints (the library's report serialised once, by serde, so the two
//! cannot drift), with both cars' time histories beside it as NumPy arrays.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::feel::{
    comparison_rows, latency_periods, latency_sweep, report_json, run_feel, CarHistory, FeelConfig, Manoeuvre,
};
use steerfeel::{embedded_car_params, read_car_params, CarParams, HwaStrategy, EMBEDDED_CAR_NAME};

use crate::errors::{bad_input, IntoPyResult};
use crate::interrupt::run_stoppable;
use crate::options;
use crate::params::{params_arg, params_source};

/// The SI unit of a history column (those `steerfeel feel --out` writes into its CSV headers).
fn history_unit(column: &str) -> &'static str {
    match column {
        "t" => "s",
        "target_angle" | "steering_wheel_angle" => "rad",
        "steering_wheel_torque" | "torsion_bar_torque" | "motor_torque" | "rwa_motor_torque" => "N m",
        "lateral_acceleration" => "m/s^2",
        "yaw_rate" => "rad/s",
        "rack_position" | "rack_target" | "pinion_position" => "m",
        "rack_force" | "rack_force_estimate" => "N",
        _ => "",
    }
}

/// A history as ``{"t": times, column: values, ...}`` of 1-D float arrays, a
/// `steerfeel.Columns` whose `units` give each column's SI unit.
fn history_dict<'py>(py: Python<'py>, h: &CarHistory) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    let units = PyDict::new(py);
    for (name, column) in h.columns() {
        d.set_item(name, PyArray1::from_slice(py, column))?;
        units.set_item(name, history_unit(name))?;
    }
    py.import("steerfeel._columns")?.getattr("Columns")?.call1((d, units))
}

/// The car file's parameters and where they came from (`car_file` of `feel --json`: the path as
/// given, or the embedded file's name).
fn car_arg(car: Option<std::path::PathBuf>) -> PyResult<(CarParams, String)> {
    match car {
        None => Ok((embedded_car_params(), EMBEDDED_CAR_NAME.to_string())),
        Some(path) => Ok((read_car_params(&path).py()?, path.display().to_string())),
    }
}

fn strategy_arg(name: &str) -> PyResult<HwaStrategy> {
    HwaStrategy::from_name(name).ok_or_else(|| {
        bad_input(format!(
            "strategy = {name:?}: expected one of predictor, emulation, scale, rack-force"
        ))
    })
}

/// Runs ``manoeuvre`` (``"weave"``, ``"transition"``, ``"parking"`` or ``"release"``) on the EPS car and on the
/// SBW car of ``params`` (a ``Parameters``, a TOML path or ``None``) and ``car`` (the path of a
/// car file, or ``None`` for the embedded ``params/car.toml``), with the HWA's ``strategy``
/// (``"predictor"``, the default, ``"emulation"``, ``"scale"``, ``"rack-force"``).
///
/// ``latency`` [ms]: one number sets the bus latency (a whole number of controller periods); a
/// list runs the comparison at the car file's latency and a sweep over the list
/// (``latency_sweep``). The dict has every key of ``steerfeel feel --json`` (``eps``, ``sbw``,
/// ``difference_pct``, ``tracking``, ``stability``, ``field_units``, ``parameter_file``,
/// ``car_file``, ...), ``units`` (the SI unit of every figure of ``eps`` and ``sbw``) and
/// ``eps_history`` and ``sbw_history`` (dicts of arrays, SI units, each with a ``units``
/// attribute). Ctrl-C raises ``KeyboardInterrupt`` within 50 ms and stops the sweep. A loop that loses stability is reported in ``stability``; a run
/// that fails raises ``SimulationError``, bad input ``SteerfeelError``.
#[pyfunction]
#[pyo3(signature = (manoeuvre="weave", *, strategy="predictor", latency=None, params=None, car=None,
                    solver=None, dt=None, rtol=None, atol=None))]
#[allow(clippy::too_many_arguments)]
pub fn feel<'py>(
    py: Python<'py>,
    manoeuvre: &str,
    strategy: &str,
    latency: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyAny>>,
    car: Option<std::path::PathBuf>,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let parameter_file = params_source(params)?;
    let params = params_arg(params)?;
    let (mut car, car_file) = car_arg(car)?;
    let config = FeelConfig {
        manoeuvre: manoeuvre.parse::<Manoeuvre>().py()?,
        strategy: strategy_arg(strategy)?,
        solver: options::solver(solver, dt, rtol, atol)?,
        speed: None,
    };
    let latencies_ms: Option<Vec<f64>> = match latency.filter(|l| !l.is_none()) {
        None => None,
        Some(l) => Some(match l.extract::<f64>() {
            Ok(one) => vec![one],
            Err(_) => l
                .extract::<Vec<f64>>()
                .map_err(|_| bad_input("latency: expected a number of ms or a list of them"))?,
        }),
    };
    let sweep: Option<Vec<f64>> = match latencies_ms.as_deref() {
        Some([one]) => {
            car.bus.latency = latency_periods(&car, one * 1e-3).py()?;
            None
        }
        Some(many) => Some(many.iter().map(|ms| ms * 1e-3).collect()),
        None => None,
    };
    // The comparison, then the sweep a few latencies at a time (its points are independent), on
    // a thread of their own: a Ctrl-C raises KeyboardInterrupt at once and stops the sweep after
    // its current piece.
    let pieces = rayon::current_num_threads().max(1);
    let (report, points) = run_stoppable(py, move |stop| {
        let report = match run_feel(&params, &car, &config) {
            Ok(r) => r,
            Err(e) => return Some(Err(e)),
        };
        let Some(latencies) = sweep else {
            return Some(Ok((report, None)));
        };
        let mut points = Vec::with_capacity(latencies.len());
        for piece in latencies.chunks(pieces) {
            if stop.requested() {
                return None;
            }
            match latency_sweep(&params, &car, &config, &report, piece) {
                Ok(p) => points.extend(p),
                Err(e) => return Some(Err(e)),
            }
        }
        Some(Ok((report, Some(points))))
    })?
    .py()?;
    // As the command line: the report, the sweep's array (null without one), the field's units
    // and the published values.
    let value = report_json(&report, points.as_deref()).map_err(|e| bad_input(format!("the report: {e}")))?;
    let json = py.import("json")?;
    let d = json
        .getattr("loads")?
        .call1((value.to_string(),))?
        .cast_into::<PyDict>()?;
    // Where the inputs came from, as the command line adds them.
    d.set_item("parameter_file", parameter_file)?;
    d.set_item("car_file", car_file)?;
    // The SI unit of every figure of `eps` and `sbw` (`field_units` has the field's units).
    let units = PyDict::new(py);
    for row in comparison_rows(&report.eps, &report.sbw) {
        units.set_item(row.name, row.unit)?;
    }
    d.set_item("units", units)?;
    d.set_item("eps_history", history_dict(py, &report.eps_history)?)?;
    d.set_item("sbw_history", history_dict(py, &report.sbw.history)?)?;
    Ok(d)
}
