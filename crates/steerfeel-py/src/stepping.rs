//! `steerfeel.Simulator`: one model stepped from Python, as a co-simulation master or a
//! controller drives it — inputs set by port name and held over each step, advance to any later
//! time, the state read by name, reset — on the library's object-safe `AnySimulator`. Copies
//! (`copy.copy`, `copy.deepcopy`) and pickles carry the whole state (time, state vector, held
//! inputs, parameters, solver), so a copy continues bit for bit as the original; a call made
//! while another thread's call on the same simulator runs is refused with a `RuntimeError`.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use std::sync::{Mutex, MutexGuard, TryLockError};

use pyo3::exceptions::PyRuntimeError;
use pyo3::types::{PyDict, PyTuple};
use steerfeel::{AnySimulator, DynSimulator, Parameters, Port, SolverConfig};

use crate::arrays::float_array;
use crate::errors::{bad_input, IntoPyResult};
use crate::options;
use crate::params::{params_arg, PyParameters};
use crate::simulate::system_kind;

/// The port a name gives: ``motor_torque``/``T_em``, ``driver_torque``/``T_dr``,
/// ``rack_force``/``F_r``.
fn port_arg(name: &str) -> PyResult<Port> {
    let word = name.trim();
    Port::ALL
        .into_iter()
        .find(|p| p.name() == word || p.symbol() == word)
        .ok_or_else(|| {
            let known: Vec<String> = Port::ALL
                .iter()
                .map(|p| format!("{} ({})", p.name(), p.symbol()))
                .collect();
            bad_input(format!("unknown port `{name}`: expected one of {}", known.join(", ")))
        })
}

fn finite(what: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(bad_input(format!("{what} = {value}: expected a finite number")))
    }
}

/// A steering model advanced step by step: ``Simulator("hwa")`` starts at rest at t = 0 with
/// zero inputs. Set inputs by port name (``set_input("motor_torque", 3.26)``, also by symbol
/// ``"T_em"``; ``set_inputs({...})``), which are held until changed; ``advance(t)`` integrates to
/// the absolute time t [s] (``step(dt)`` to ``time + dt``), stopping exactly there; read
/// ``time``, ``state`` (an array), ``state_dict()`` (by name) and ``stats``; ``reset()`` goes back
/// to rest. The same steppers as ``simulate`` (solver keywords as there). An input for a port
/// the model lacks, a non-finite number or a step backwards raises ``SteerfeelError``; a
/// diverging step raises ``SimulationError`` (``reset()`` or ``set_state`` to go on).
///
/// ``copy.copy``, ``copy.deepcopy`` and ``pickle`` keep the time, the state, the held inputs,
/// the parameters and the solver: the copy continues bit for bit as the original would (a
/// pickled copy's ``stats`` count from zero; a copy's keep the original's). A simulator serves
/// one thread at a time: a call while another thread's call on it is running (an ``advance``
/// with the GIL released) raises ``RuntimeError`` — give each thread its own copy.
#[pyclass(name = "Simulator", module = "steerfeel", frozen)]
pub struct PySimulator {
    inner: Mutex<Stepped>,
}

/// What a simulator holds: the library's simulator and what rebuilds it (for pickling).
#[derive(Clone)]
struct Stepped {
    /// The model, its stepper (time, state, step counts) and the held inputs.
    sim: AnySimulator,
    /// The parameter set the model was built from.
    params: Parameters,
    /// The solver.
    solver: SolverConfig,
}

impl PySimulator {
    /// The simulator for this call, or a `RuntimeError` if another thread's call holds it.
    fn lock(&self) -> PyResult<MutexGuard<'_, Stepped>> {
        match self.inner.try_lock() {
            Ok(guard) => Ok(guard),
            // A panic inside a call cannot leave a half-written state: the stepper writes its
            // state only when a step is done; the simulator is usable as the panic left it.
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(PyRuntimeError::new_err(
                "this Simulator is in use by another thread (a call on it has not returned): a \
                 Simulator serves one thread at a time; give each thread its own, e.g. copy.copy(sim)",
            )),
        }
    }

    fn of(stepped: Stepped) -> Self {
        Self {
            inner: Mutex::new(stepped),
        }
    }
}

#[pymethods]
impl PySimulator {
    /// The model of ``system`` (``"eps"``, ``"hwa"``, ``"rwa"``) built from ``params`` (a
    /// ``Parameters``, a TOML path, or ``None`` for the embedded set), stepped by the solver the
    /// keywords give.
    #[new]
    #[pyo3(signature = (system, params=None, *, solver=None, dt=None, rtol=None, atol=None))]
    fn new(
        system: &str,
        params: Option<&Bound<'_, PyAny>>,
        solver: Option<&str>,
        dt: Option<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
    ) -> PyResult<Self> {
        let kind = system_kind(system)?;
        let params = params_arg(params)?;
        let solver = options::solver(solver, dt, rtol, atol)?;
        Ok(Self::of(Stepped {
            sim: params.simulator(kind, solver),
            params,
            solver,
        }))
    }

    /// ``"eps"``, ``"hwa"`` or ``"rwa"``.
    #[getter]
    fn system(&self) -> PyResult<&'static str> {
        Ok(self.lock()?.sim.kind().name())
    }

    /// The state variables' names, in state order.
    #[getter]
    fn state_names(&self) -> PyResult<Vec<&'static str>> {
        Ok(self.lock()?.sim.state_names().to_vec())
    }

    /// The model's input ports' names, in the order of ``set_inputs`` with a list.
    #[getter]
    fn ports(&self) -> PyResult<Vec<&'static str>> {
        Ok(self.lock()?.sim.ports().iter().map(|p| p.name()).collect())
    }

    /// The time of the state [s].
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.lock()?.sim.time())
    }

    /// The state (SI units), a new array in ``state_names`` order.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.lock()?.sim.state()))
    }

    /// The state as ``{name: value}``.
    fn state_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let this = self.lock()?;
        let d = PyDict::new(py);
        for (name, value) in this.sim.state_names().iter().zip(this.sim.state()) {
            d.set_item(*name, *value)?;
        }
        Ok(d)
    }

    /// The inputs held, ``{port: value}``.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let this = self.lock()?;
        let d = PyDict::new(py);
        for p in this.sim.ports() {
            d.set_item(p.name(), this.sim.input(*p).py()?)?;
        }
        Ok(d)
    }

    /// The steps taken so far: ``{"accepted_steps", "rejected_steps"}`` (every RK4 step is
    /// accepted).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.lock()?.sim.stats();
        let d = PyDict::new(py);
        d.set_item("accepted_steps", s.accepted)?;
        d.set_item("rejected_steps", s.rejected)?;
        Ok(d)
    }

    /// The parameter set the model was built from (a copy).
    #[getter]
    fn params(&self) -> PyResult<PyParameters> {
        Ok(PyParameters {
            inner: self.lock()?.params.clone(),
        })
    }

    /// The solver: ``{"solver": name, "dt": RK4's step [s] or None, "rtol", "atol": the
    /// adaptive solvers' tolerances or None}``.
    #[getter]
    fn solver<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let solver = self.lock()?.solver;
        let d = PyDict::new(py);
        d.set_item("solver", solver.name())?;
        d.set_item("dt", solver.dt())?;
        d.set_item("rtol", solver.tolerances().map(|t| t.rtol))?;
        d.set_item("atol", solver.tolerances().map(|t| t.atol))?;
        Ok(d)
    }

    /// The value held at ``port`` (name or symbol).
    fn input(&self, port: &str) -> PyResult<f64> {
        self.lock()?.sim.input(port_arg(port)?).py()
    }

    /// Holds ``value`` at ``port`` (``motor_torque``/``T_em`` [N m], ``driver_torque``/``T_dr``
    /// [N m], ``rack_force``/``F_r`` [N]) from now on.
    fn set_input(&self, port: &str, value: f64) -> PyResult<()> {
        let port = port_arg(port)?;
        let value = finite(port.name(), value)?;
        self.lock()?.sim.set_input(port, value).py()
    }

    /// Sets several ports at once: a dict ``{port: value}``, or a sequence with one value per
    /// port in ``ports`` order. Nothing is set if one is refused.
    fn set_inputs(&self, values: &Bound<'_, PyAny>) -> PyResult<()> {
        if let Ok(d) = values.cast::<PyDict>() {
            let mut checked = Vec::with_capacity(d.len());
            for (k, v) in d.iter() {
                let name: String = k.extract()?;
                let port = port_arg(&name)?;
                let value = finite(port.name(), v.extract()?)?;
                checked.push((port, value));
            }
            let mut this = self.lock()?;
            for (port, _) in &checked {
                this.sim.input(*port).py()?; // the model has the port
            }
            for (port, value) in checked {
                this.sim.set_input(port, value).py()?;
            }
            return Ok(());
        }
        let array = float_array("inputs", values)?;
        let list: Vec<f64> = array.readonly().as_array().iter().copied().collect();
        let mut this = self.lock()?;
        for (p, v) in this.sim.ports().iter().zip(&list) {
            finite(p.name(), *v)?;
        }
        this.sim.set_inputs(&list).py()
    }

    /// Advances to the absolute time ``t`` [s] (>= ``time``) with the inputs held. The GIL is
    /// released while it integrates.
    fn advance(&self, py: Python<'_>, t: f64) -> PyResult<()> {
        let t = finite("t", t)?;
        let mut this = self.lock()?;
        let sim = &mut this.sim;
        py.detach(|| sim.advance(t)).py()
    }

    /// Advances by ``dt`` [s]: ``advance(time + dt)``. For long runs prefer ``advance`` with
    /// absolute times (k * dt), which do not accumulate rounding.
    fn step(&self, py: Python<'_>, dt: f64) -> PyResult<()> {
        let dt = finite("dt", dt)?;
        if dt < 0.0 {
            return Err(bad_input(format!(
                "dt = {dt}: cannot step backwards (expected dt >= 0)"
            )));
        }
        let mut this = self.lock()?;
        let t = this.sim.time() + dt;
        let sim = &mut this.sim;
        py.detach(|| sim.advance(t)).py()
    }

    /// Advances to ``t`` [s] with the inputs ramped linearly from the held values to ``end``
    /// (one value per port, ``ports`` order), which are held afterwards.
    fn advance_interpolated(&self, py: Python<'_>, t: f64, end: &Bound<'_, PyAny>) -> PyResult<()> {
        let t = finite("t", t)?;
        let array = float_array("end", end)?;
        let end: Vec<f64> = array.readonly().as_array().iter().copied().collect();
        let mut this = self.lock()?;
        for (p, v) in this.sim.ports().iter().zip(&end) {
            finite(p.name(), *v)?;
        }
        let sim = &mut this.sim;
        py.detach(|| sim.advance_interpolated(t, &end)).py()
    }

    /// Replaces the state and its time: ``x`` has one value per state variable.
    fn set_state(&self, t: f64, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let t = finite("t", t)?;
        let array = float_array("state", x)?;
        let x: Vec<f64> = array.readonly().as_array().iter().copied().collect();
        let mut this = self.lock()?;
        for (name, v) in this.sim.state_names().iter().zip(&x) {
            finite(name, *v)?;
        }
        this.sim.set_state(t, &x).py()
    }

    /// Back to rest at t = 0 with zero inputs.
    fn reset(&self) -> PyResult<()> {
        self.lock()?.sim.reset();
        Ok(())
    }

    /// A copy with the same time, state, held inputs, step counts, parameters and solver,
    /// independent of this one.
    fn copy(&self) -> PyResult<Self> {
        Ok(Self::of(self.lock()?.clone()))
    }

    fn __copy__(&self) -> PyResult<Self> {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.copy()
    }

    /// Pickles as its system, parameter set (TOML text), solver, time, state and held inputs;
    /// ``_restore_simulator`` rebuilds it, and the copy continues bit for bit as the original
    /// (the steppers keep nothing else between calls: each advance starts its own step-size
    /// control from the state).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get().lock()?;
        let restore = py.import("steerfeel._native")?.getattr("_restore_simulator")?;
        let s = &this.sim;
        let inputs: Vec<f64> = s.ports().iter().map(|p| s.input(*p)).collect::<Result<_, _>>().py()?;
        let args = (
            s.kind().name(),
            this.params.to_documented_toml(),
            this.solver.name(),
            this.solver.dt(),
            this.solver.tolerances().map(|t| t.rtol),
            this.solver.tolerances().map(|t| t.atol),
            s.time(),
            s.state().to_vec(),
            inputs,
        )
            .into_pyobject(py)?;
        Ok((restore, args))
    }

    fn __repr__(&self) -> PyResult<String> {
        let this = self.lock()?;
        Ok(format!(
            "<steerfeel.Simulator {} at t = {} s>",
            this.sim.name(),
            this.sim.time()
        ))
    }
}

/// Rebuilds a pickled `Simulator`: the model of `system` from the parameter TOML, the solver
/// from its name and settings, then the time, state and held inputs, each checked.
#[pyfunction]
#[pyo3(name = "_restore_simulator")]
#[allow(clippy::too_many_arguments)]
pub fn restore_simulator(
    system: &str,
    params_toml: &str,
    solver: &str,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    time: f64,
    state: Vec<f64>,
    inputs: Vec<f64>,
) -> PyResult<PySimulator> {
    let kind = system_kind(system)?;
    let params = Parameters::from_toml_str(params_toml, "<pickled simulator>").py()?;
    let solver = options::solver(Some(solver), dt, rtol, atol)?;
    let mut sim = params.simulator(kind, solver);
    sim.set_state(finite("time", time)?, &state).py()?;
    sim.set_inputs(&inputs).py()?;
    Ok(PySimulator::of(Stepped { sim, params, solver }))
}
