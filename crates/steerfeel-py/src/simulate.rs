//! `steerfeel.simulate`: one system under open-loop inputs, its whole trajectory as NumPy
//! columns — `steerfeel simulate` without the files — from rest or a given state, on the
//! sampling interval or a uniform output grid, with the inputs, the derived torques and every
//! column's unit; a Ctrl-C during the run raises `KeyboardInterrupt` at once.

use numpy::{PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::{
    simulate_kind_from, DynSimulator, Eps, Hwa, Inputs, Parameters, Port, RunLimits, Sampling, SystemKind, Trajectory,
};

use crate::arrays::{float_array, trajectory_dict};
use crate::errors::{bad_input, IntoPyResult};
use crate::interrupt::{run_stoppable, StoppableInputs};
use crate::options;
use crate::params::params_arg;
use crate::signal::port_signal;

/// The system a name gives: `eps`, `hwa` or `rwa` (case does not matter).
pub fn system_kind(name: &str) -> PyResult<SystemKind> {
    name.trim().to_ascii_lowercase().parse::<SystemKind>().map_err(|e| {
        bad_input(format!(
            "unknown system `{name}`: {e} (eps: the column EPS, hwa: the SBW hand wheel actuator, \
             rwa: the SBW road wheel actuator)"
        ))
    })
}

/// The SI unit of a state variable by its name (angles rad, the rack m, their rates per s, the
/// LuGre bristle deflection z m).
pub fn state_unit(name: &str) -> &'static str {
    match name {
        "x_r" | "z" => "m",
        "v_r" => "m/s",
        n if n.starts_with("theta_") => "rad",
        n if n.starts_with("omega_") => "rad/s",
        _ => "",
    }
}

/// The SI unit of an input port's value.
fn port_unit(port: Port) -> &'static str {
    match port {
        Port::RackForce => "N",
        _ => "N m",
    }
}

/// The sampling an output grid `t_eval` gives, and the index of its first time: `t_eval` must
/// be uniform with a first time on its own grid from 0 (`numpy.linspace(a, b, n)` with `a` a
/// multiple of its step, `numpy.arange`), since the run reports samples at `k * interval`.
fn grid_sampling(t_eval: &Bound<'_, PyAny>) -> PyResult<(Sampling, usize)> {
    let array = float_array("t_eval", t_eval)?;
    let t: Vec<f64> = array.readonly().as_array().iter().copied().collect();
    if array.ndim() != 1 || t.len() < 2 {
        return Err(bad_input(format!(
            "t_eval: expected a 1-D array of at least 2 increasing times [s], got shape {:?}",
            array.shape()
        )));
    }
    let n = t.len();
    if let Some(k) = t.iter().position(|x| !x.is_finite() || *x < 0.0) {
        return Err(bad_input(format!(
            "t_eval[{k}] = {}: expected finite times >= 0 s",
            t[k]
        )));
    }
    let interval = (t[n - 1] - t[0]) / (n - 1) as f64;
    if interval <= 0.0 {
        return Err(bad_input("t_eval: expected increasing times"));
    }
    // Relative round-off allowance of the sample-count rule (1e-9 of a step).
    let first = (t[0] / interval).round();
    let allowance = 1e-9 * interval;
    for (k, &x) in t.iter().enumerate() {
        let on_grid = (first + k as f64) * interval;
        if (x - on_grid).abs() > allowance.max(1e-12 * x) {
            return Err(bad_input(format!(
                "t_eval[{k}] = {x} s is not on the uniform grid of step {interval} s from {} s (that \
                 point is {on_grid} s): expected equally spaced times whose first is a whole number of \
                 steps from 0, e.g. numpy.linspace(0, T, n) or numpy.arange(0, T, h); the run reports \
                 samples at k * step",
                t[0]
            )));
        }
    }
    Ok((
        Sampling {
            t_end: t[n - 1],
            interval,
        },
        first as usize,
    ))
}

/// The rows of `trajectory` from sample `first` on.
fn from_sample(trajectory: Trajectory, first: usize) -> PyResult<Trajectory> {
    if first == 0 {
        return Ok(trajectory);
    }
    let width = trajectory.width();
    let times = trajectory.times()[first..].to_vec();
    let rows: Vec<f64> = (first..trajectory.len())
        .flat_map(|k| trajectory.row(k).to_vec())
        .collect();
    debug_assert_eq!(rows.len(), times.len() * width);
    Trajectory::new(trajectory.names().to_vec(), times, rows).py()
}

/// The initial state an `x0` argument gives: an array in state order, or a dict by state name
/// (the names not given 0).
fn initial_state(kind: SystemKind, params: &Parameters, x0: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let names: Vec<&str> = params
        .simulator(kind, steerfeel::SolverConfig::default())
        .state_names()
        .to_vec();
    let x: Vec<f64> = match x0.cast::<PyDict>() {
        Ok(d) => {
            let mut x = vec![0.0; names.len()];
            for (k, v) in d.iter() {
                let name: String = k.extract()?;
                let i = names.iter().position(|n| *n == name).ok_or_else(|| {
                    bad_input(format!(
                        "x0: the {} has no state `{name}`: expected one of {}",
                        kind.name().to_uppercase(),
                        names.join(", ")
                    ))
                })?;
                x[i] = v.extract()?;
            }
            x
        }
        Err(_) => {
            let a = float_array("x0", x0)?;
            a.readonly().as_array().iter().copied().collect()
        }
    };
    if x.len() != names.len() {
        return Err(bad_input(format!(
            "x0: expected {} values (the states {}), got {}",
            names.len(),
            names.join(", "),
            x.len()
        )));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(bad_input(format!(
            "x0: {} = {}: expected a finite number",
            names[i], x[i]
        )));
    }
    Ok(x)
}

/// Simulates ``system`` (``"eps"``, ``"hwa"`` or ``"rwa"``) under open-loop inputs and returns
/// its trajectory as a dict of 1-D float64 arrays, ready for ``pandas.DataFrame`` or plotting:
/// ``"t"`` [s], every state variable by name (positions ``theta_*`` [rad], ``x_r`` [m], then
/// velocities ``omega_*`` [rad/s], ``v_r`` [m/s]; with LuGre friction the bristle deflection
/// ``z`` [m]), then the inputs at each sample (``motor_torque`` ..., the system's ports) and the
/// derived outputs: ``torsion_bar_torque`` k_tb (theta_sw - theta_ww) [N m] (EPS, HWA: what the
/// torque sensor reads, Eqs. 3.1-3.2 / 3.6-3.7) and ``motor_shaft_torque`` k_ms (theta_em -
/// theta_wg) + c_ms (omega_em - omega_wg) [N m] (Eqs. 3.3-3.4 / 3.8-3.9 / 3.11-3.12). The dict's
/// ``units`` attribute maps every column to its SI unit.
///
/// Each input (``motor_torque`` T_em [N m], ``driver_torque`` T_dr [N m], ``rack_force`` F_r [N])
/// is ``None`` (zero), a ``Signal``, a number (constant from t = 0), or a NumPy array of shape
/// (n, 2) (a table: t [s], value). An input for a port the system lacks (a rack force on the
/// HWA) raises ``SteerfeelError``. ``params`` is a ``Parameters``, a TOML path or ``None`` (the
/// embedded set). ``x0``: the state at t = 0 (an array in state order, or a dict by name, the
/// others 0; default: rest). Samples every ``sample`` s (default 1 ms) from 0 to ``t_end``
/// (default 5 s), or at the times of ``t_eval`` (a uniform grid whose first time is a whole
/// number of steps from 0, e.g. ``numpy.linspace(0, 2, 201)``; not with ``sample``/``t_end``).
/// The solver keywords are the command line's: ``solver`` (``"rk4"``, ``"dopri5"``,
/// ``"rodas4"``), ``dt`` (RK4's step, at most ``sample``; alone it selects RK4),
/// ``rtol``/``atol`` (the adaptive solvers'). A diverging run raises ``SimulationError``. The
/// GIL is released while it runs; Ctrl-C raises ``KeyboardInterrupt`` within 50 ms and stops
/// the run.
#[pyfunction]
#[pyo3(signature = (system, motor_torque=None, *, driver_torque=None, rack_force=None, params=None,
                    t_end=None, sample=None, t_eval=None, x0=None, solver=None, dt=None, rtol=None,
                    atol=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    system: &str,
    motor_torque: Option<&Bound<'py, PyAny>>,
    driver_torque: Option<&Bound<'py, PyAny>>,
    rack_force: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyAny>>,
    t_end: Option<f64>,
    sample: Option<f64>,
    t_eval: Option<&Bound<'py, PyAny>>,
    x0: Option<&Bound<'py, PyAny>>,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let kind = system_kind(system)?;
    let params = params_arg(params)?;
    let duration = params.excitation().duration;
    let inputs = Inputs {
        motor_torque: port_signal("motor_torque", motor_torque)?.resolve(duration)?,
        driver_torque: port_signal("driver_torque", driver_torque)?.resolve(duration)?,
        rack_force: port_signal("rack_force", rack_force)?.resolve(duration)?,
    };
    let config = options::solver(solver, dt, rtol, atol)?;
    let (sampling, first) = match t_eval.filter(|t| !t.is_none()) {
        None => (
            Sampling {
                t_end: t_end.unwrap_or(5.0),
                interval: sample.unwrap_or(1e-3),
            },
            0,
        ),
        Some(grid) => {
            if t_end.is_some() || sample.is_some() {
                return Err(bad_input(
                    "t_eval gives the output times: expected either t_eval, or t_end and sample, not both",
                ));
            }
            grid_sampling(grid)?
        }
    };
    sampling.validate().py()?;
    options::check_step(&config, sampling.interval)?;
    // The library's run limits (1e7 samples, 1e9 RK4 steps), so that a mistyped `t_end`,
    // `sample` or `dt` raises instead of exhausting the memory or running for days.
    RunLimits::default().check(&config, sampling).py()?;
    let x0 = match x0.filter(|x| !x.is_none()) {
        None => None,
        Some(x) => Some(initial_state(kind, &params, x)?),
    };
    let run_params = params.clone();
    let run_inputs = inputs.clone();
    let trajectory = run_stoppable(py, move |stop| {
        let source = StoppableInputs {
            inputs: &run_inputs,
            stop,
        };
        let run = simulate_kind_from(kind, &run_params, &source, config, x0.as_deref(), sampling);
        // Stopped on the request (CoreError::Stopped): nobody waits for the run.
        (!stop.requested()).then_some(run)
    })?
    .py()?;
    let trajectory = from_sample(trajectory, first)?;
    columns(py, kind, &params, &inputs, &trajectory)
}

/// The trajectory's columns with the inputs and derived outputs, as a `steerfeel.Columns` (a
/// dict with a `units` attribute).
fn columns<'py>(
    py: Python<'py>,
    kind: SystemKind,
    params: &Parameters,
    inputs: &Inputs,
    trajectory: &Trajectory,
) -> PyResult<Bound<'py, PyAny>> {
    let d = trajectory_dict(py, trajectory)?;
    let units = PyDict::new(py);
    units.set_item("t", "s")?;
    for name in trajectory.names() {
        units.set_item(*name, state_unit(name))?;
    }
    let times = trajectory.times();
    for &port in kind.ports() {
        let signal = inputs.signal(port);
        let values: Vec<f64> = times.iter().map(|&t| signal.value(t)).collect();
        d.set_item(port.name(), numpy::PyArray1::from_vec(py, values))?;
        units.set_item(port.name(), port_unit(port))?;
    }
    let rows = || (0..trajectory.len()).map(|k| trajectory.row(k));
    let torsion: Option<Vec<f64>> = match kind {
        SystemKind::Eps => {
            let model = Eps::new(*params.eps());
            Some(rows().map(|x| model.torsion_bar_torque(x)).collect())
        }
        SystemKind::Hwa => {
            let model = Hwa::new(*params.hwa());
            Some(rows().map(|x| model.torsion_bar_torque(x)).collect())
        }
        SystemKind::Rwa => None,
    };
    if let Some(torsion) = torsion {
        d.set_item("torsion_bar_torque", numpy::PyArray1::from_vec(py, torsion))?;
        units.set_item("torsion_bar_torque", "N m")?;
    }
    let k_ms = params.get(&format!("{}.motor.shaft_stiffness", kind.name())).py()?;
    let c_ms = params.get(&format!("{}.motor.shaft_damping", kind.name())).py()?;
    let at = |name: &str| trajectory.names().iter().position(|n| *n == name);
    let (em, wg, oem, owg) = (at("theta_em"), at("theta_wg"), at("omega_em"), at("omega_wg"));
    if let (Some(em), Some(wg), Some(oem), Some(owg)) = (em, wg, oem, owg) {
        let shaft: Vec<f64> = rows()
            .map(|x| k_ms * (x[em] - x[wg]) + c_ms * (x[oem] - x[owg]))
            .collect();
        d.set_item("motor_shaft_torque", numpy::PyArray1::from_vec(py, shaft))?;
        units.set_item("motor_shaft_torque", "N m")?;
    }
    py.import("steerfeel._columns")?.getattr("Columns")?.call1((d, units))
}
