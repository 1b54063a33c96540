//! `steerfeel.feel`: steering feel, EPS against SBW — one manoeuvre on both cars, returning what
//! `steerfeel feel --json` prints (the library's report serialised once, by serde, so the two
//! cannot drift), with both cars' time histories beside it as NumPy arrays.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::feel::{
    comparison_rows, latency_periods, latency_sweep, report_json, run_feel, stability_analysis, stability_map,
    CarHistory, FeelConfig, Manoeuvre, ManoeuvrePlan, MapGrid,
};
use steerfeel::{embedded_car_params, read_car_params, CarParams, HwaStrategy, RunLimits, Sampling, EMBEDDED_CAR_NAME};

use crate::arrays::json_dict;
use crate::errors::{bad_input, IntoPyResult};
use crate::interrupt::run_stoppable;
use crate::options;
use crate::params::{params_arg, params_source};

/// A history as ``{"t": times, column: values, ...}`` of 1-D float arrays, a
/// `steerfeel.Columns` whose `units` give each column's SI unit.
fn history_dict<'py>(py: Python<'py>, h: &CarHistory) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    let units = PyDict::new(py);
    for (name, column) in h.columns() {
        d.set_item(name, PyArray1::from_slice(py, column))?;
        units.set_item(name, CarHistory::unit(name))?;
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
/// attribute). ``speed`` [km/h] (``--speed``): the manoeuvre's vehicle speed instead of its own
/// (100 km/h for the weave).
///
/// ``stability=True`` (``--stability``, the weave only) adds ``stability_analysis``: per HWA
/// strategy the delay margin of the SBW loop linearised along the weave's period (its Floquet
/// multipliers), the margin of the loop at the weave's centre alone beside it, and the sweep's
/// first unstable latency, over the latency list (or 0 to 100 ms in 1 ms steps). ``map=True`` (``--map``, the weave only) adds
/// ``stability_map``: one SBW run per cell of bus latency ``map_latency`` [ms] (default: the
/// ``latency`` list, else 0, 2, 5, 10, 20, 50, 100) x frame loss ``map_loss`` (probabilities in
/// [0, 1); default 0, 0.1, 0.2) x vehicle speed ``map_speed`` [km/h] (default 30, 60, 100,
/// 150), each compared with the EPS car at its speed; each list increasing, checked before any
/// run.
///
/// Ctrl-C raises ``KeyboardInterrupt`` within 50 ms and stops the sweep between its pieces and
/// before the analysis and the map (each of those, one piece, finishes on its thread). A loop
/// that loses stability is reported in ``stability``; a run that fails raises
/// ``SimulationError``, bad input ``SteerfeelError``.
#[pyfunction]
#[pyo3(signature = (manoeuvre="weave", *, strategy="predictor", latency=None, params=None, car=None,
                    speed=None, stability=false, map=false, map_latency=None, map_loss=None,
                    map_speed=None, solver=None, dt=None, rtol=None, atol=None))]
#[allow(clippy::too_many_arguments)]
pub fn feel<'py>(
    py: Python<'py>,
    manoeuvre: &str,
    strategy: &str,
    latency: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyAny>>,
    car: Option<std::path::PathBuf>,
    speed: Option<f64>,
    stability: bool,
    map: bool,
    map_latency: Option<Vec<f64>>,
    map_loss: Option<Vec<f64>>,
    map_speed: Option<Vec<f64>>,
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
        speed: speed.map(|kmh| kmh / 3.6),
    };
    for (wanted, option, what) in [
        (stability, "stability", "has no weave centre to linearise about"),
        (map, "map", "has other figures than the weave the map compares"),
    ] {
        if wanted && config.manoeuvre != Manoeuvre::Weave {
            return Err(bad_input(format!(
                "{option}=True: the {} {what}: expected manoeuvre=\"weave\"",
                config.manoeuvre
            )));
        }
    }
    let latencies_ms: Option<Vec<f64>> = match latency.filter(|l| !l.is_none()) {
        None => None,
        Some(l) => Some(match l.extract::<f64>() {
            Ok(one) => vec![one],
            Err(_) => l
                .extract::<Vec<f64>>()
                .map_err(|_| bad_input("latency: expected a number of ms or a list of them"))?,
        }),
    };
    if let Some(k) = latencies_ms
        .as_deref()
        .and_then(|l| l.windows(2).position(|w| w[1] <= w[0]))
    {
        let l = latencies_ms.as_deref().unwrap_or_default();
        return Err(bad_input(format!(
            "latency: {} ms after {} ms: expected increasing latencies, each once",
            l[k + 1],
            l[k]
        )));
    }
    let sweep: Option<Vec<f64>> = match latencies_ms.as_deref() {
        Some([one]) => {
            car.bus.latency = latency_periods(&car, one * 1e-3).py()?;
            None
        }
        Some(many) => {
            for ms in many {
                latency_periods(&car, ms * 1e-3).py()?;
            }
            Some(many.iter().map(|ms| ms * 1e-3).collect())
        }
        None => None,
    };
    // The analysis over the sweep's latencies, or 0 to 100 ms by 1 ms (as `--stability`).
    let stability_latencies: Option<Vec<f64>> = stability.then(|| {
        sweep
            .clone()
            .unwrap_or_else(|| (0..=100).map(|ms| ms as f64 * 1e-3).collect())
    });
    // Each a whole number of the car's controller periods (a car file with another period may
    // not hold the default's 1 ms steps), checked before any run.
    for &l in stability_latencies.iter().flatten() {
        latency_periods(&car, l).py()?;
    }
    // The map's grid, checked before any run (as `--map`).
    let map_grid = if map {
        let standard = MapGrid::standard();
        let grid = MapGrid {
            latencies: match (&map_latency, &sweep) {
                (Some(ms), _) => ms.iter().map(|ms| ms * 1e-3).collect(),
                (None, Some(sweep)) => sweep.clone(),
                (None, None) => standard.latencies,
            },
            frame_losses: map_loss.unwrap_or(standard.frame_losses),
            speeds: match map_speed {
                Some(kmh) => kmh.iter().map(|v| v / 3.6).collect(),
                None => standard.speeds,
            },
        };
        grid.validate(&car).map_err(|e| bad_input(format!("map: {e}")))?;
        Some(grid)
    } else {
        None
    };
    // The run plan, as the command line's: the manoeuvre's samples and RK4 steps against the
    // library's limits, before any run.
    let plan = ManoeuvrePlan::at_speed(config.manoeuvre, params.eps(), &car, config.speed).py()?;
    RunLimits::default()
        .check(
            &config.solver,
            Sampling {
                t_end: plan.duration,
                interval: plan.interval,
            },
        )
        .py()?;
    // The comparison, then the sweep a few latencies at a time (its points are independent), on
    // a thread of their own: a Ctrl-C raises KeyboardInterrupt at once and stops the sweep after
    // its current piece.
    let pieces = rayon::current_num_threads().max(1);
    let (report, points, analysis, cells) = run_stoppable(py, move |stop| {
        let report = match run_feel(&params, &car, &config) {
            Ok(r) => r,
            Err(e) => return Some(Err(e)),
        };
        let mut points = None;
        if let Some(latencies) = &sweep {
            let mut found = Vec::with_capacity(latencies.len());
            for piece in latencies.chunks(pieces) {
                if stop.requested() {
                    return None;
                }
                match latency_sweep(&params, &car, &config, &report, piece) {
                    Ok(p) => found.extend(p),
                    Err(e) => return Some(Err(e)),
                }
            }
            points = Some(found);
        }
        let mut analysis = None;
        if let Some(latencies) = &stability_latencies {
            if stop.requested() {
                return None;
            }
            match stability_analysis(&params, &car, &config, &report, latencies) {
                Ok(a) => analysis = Some(a),
                Err(e) => return Some(Err(e)),
            }
        }
        let mut cells = None;
        if let Some(grid) = &map_grid {
            if stop.requested() {
                return None;
            }
            match stability_map(&params, &car, &config, grid) {
                Ok(m) => cells = Some(m),
                Err(e) => return Some(Err(e)),
            }
        }
        Some(Ok((report, points, analysis, cells)))
    })?
    .py()?;
    // As the command line: the report, the sweep's array (null without one), the field's units,
    // the published values, the analysis and the map when run.
    let value = report_json(&report, points.as_deref(), analysis.as_deref(), cells.as_ref())
        .map_err(|e| bad_input(format!("the report: {e}")))?;
    let d = json_dict(py, &value)?;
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
