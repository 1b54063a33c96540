//! `steerfeel.simulate`: one system under open-loop inputs, its whole trajectory as NumPy
//! columns — `steerfeel simulate` without the files.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::{simulate_kind, Inputs, RunLimits, Sampling, SystemKind};

use crate::arrays::trajectory_dict;
use crate::errors::{bad_input, IntoPyResult};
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

/// Simulates ``system`` (``"eps"``, ``"hwa"`` or ``"rwa"``) from rest under open-loop inputs and
/// returns its trajectory as a dict of 1-D float64 arrays: ``"t"`` [s], then every state
/// variable by name (positions ``theta_*`` [rad], ``x_r`` [m], then velocities ``omega_*``
/// [rad/s], ``v_r`` [m/s]), ready for ``pandas.DataFrame`` or plotting.
///
/// Each input (``motor_torque`` T_em [N m], ``driver_torque`` T_dr [N m], ``rack_force`` F_r [N])
/// is ``None`` (zero), a ``Signal``, a number (constant from t = 0), or a NumPy array of shape
/// (n, 2) (a table: t [s], value). An input for a port the system lacks (a rack force on the
/// HWA) raises ``SteerfeelError``. ``params`` is a ``Parameters``, a TOML path or ``None`` (the
/// embedded set). Samples every ``sample`` s from 0 to ``t_end``. The solver keywords are the
/// command line's: ``solver`` (``"rk4"``, ``"dopri5"``, ``"rodas4"``), ``dt`` (RK4's step;
/// alone it selects RK4), ``rtol``/``atol`` (the adaptive solvers'). A diverging run raises
/// ``SimulationError``. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (system, motor_torque=None, *, driver_torque=None, rack_force=None, params=None,
                    t_end=5.0, sample=1e-3, solver=None, dt=None, rtol=None, atol=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    system: &str,
    motor_torque: Option<&Bound<'py, PyAny>>,
    driver_torque: Option<&Bound<'py, PyAny>>,
    rack_force: Option<&Bound<'py, PyAny>>,
    params: Option<&Bound<'py, PyAny>>,
    t_end: f64,
    sample: f64,
    solver: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = system_kind(system)?;
    let params = params_arg(params)?;
    let duration = params.excitation().duration;
    let inputs = Inputs {
        motor_torque: port_signal("motor_torque", motor_torque)?.resolve(duration)?,
        driver_torque: port_signal("driver_torque", driver_torque)?.resolve(duration)?,
        rack_force: port_signal("rack_force", rack_force)?.resolve(duration)?,
    };
    let config = options::solver(solver, dt, rtol, atol)?;
    let sampling = Sampling {
        t_end,
        interval: sample,
    };
    sampling.validate().py()?;
    // The library's run limits (1e7 samples, 1e9 RK4 steps), so that a mistyped `t_end`,
    // `sample` or `dt` raises instead of exhausting the memory or running for days.
    RunLimits::default().check(&config, sampling).py()?;
    let trajectory = py
        .detach(|| simulate_kind(kind, &params, &inputs, config, sampling))
        .py()?;
    trajectory_dict(py, &trajectory)
}
