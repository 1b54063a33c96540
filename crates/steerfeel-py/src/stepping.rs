//! `steerfeel.Simulator`: one model stepped from Python, as a co-simulation master or a
//! controller drives it — inputs set by port name and held over each step, advance to any later
//! time, the state read by name, reset — on the library's object-safe `AnySimulator`.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use steerfeel::{AnySimulator, DynSimulator, Port};

use crate::arrays::float_array;
use crate::errors::{bad_input, IntoPyResult};
use crate::options;
use crate::params::params_arg;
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
#[pyclass(name = "Simulator", module = "steerfeel")]
pub struct PySimulator {
    inner: AnySimulator,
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
        Ok(Self {
            inner: params.simulator(kind, solver),
        })
    }

    /// ``"eps"``, ``"hwa"`` or ``"rwa"``.
    #[getter]
    fn system(&self) -> &'static str {
        self.inner.kind().name()
    }

    /// The state variables' names, in state order.
    #[getter]
    fn state_names(&self) -> Vec<&'static str> {
        self.inner.state_names().to_vec()
    }

    /// The model's input ports' names, in the order of ``set_inputs`` with a list.
    #[getter]
    fn ports(&self) -> Vec<&'static str> {
        self.inner.ports().iter().map(|p| p.name()).collect()
    }

    /// The time of the state [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The state (SI units), a new array in ``state_names`` order.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.state())
    }

    /// The state as ``{name: value}``.
    fn state_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, value) in self.inner.state_names().iter().zip(self.inner.state()) {
            d.set_item(*name, *value)?;
        }
        Ok(d)
    }

    /// The inputs held, ``{port: value}``.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in self.inner.ports() {
            d.set_item(p.name(), self.inner.input(*p).py()?)?;
        }
        Ok(d)
    }

    /// The steps taken so far: ``{"accepted_steps", "rejected_steps"}`` (every RK4 step is
    /// accepted).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.stats();
        let d = PyDict::new(py);
        d.set_item("accepted_steps", s.accepted)?;
        d.set_item("rejected_steps", s.rejected)?;
        Ok(d)
    }

    /// The value held at ``port`` (name or symbol).
    fn input(&self, port: &str) -> PyResult<f64> {
        self.inner.input(port_arg(port)?).py()
    }

    /// Holds ``value`` at ``port`` (``motor_torque``/``T_em`` [N m], ``driver_torque``/``T_dr``
    /// [N m], ``rack_force``/``F_r`` [N]) from now on.
    fn set_input(&mut self, port: &str, value: f64) -> PyResult<()> {
        let port = port_arg(port)?;
        let value = finite(port.name(), value)?;
        self.inner.set_input(port, value).py()
    }

    /// Sets several ports at once: a dict ``{port: value}``, or a sequence with one value per
    /// port in ``ports`` order. Nothing is set if one is refused.
    fn set_inputs(&mut self, values: &Bound<'_, PyAny>) -> PyResult<()> {
        if let Ok(d) = values.cast::<PyDict>() {
            let mut checked = Vec::with_capacity(d.len());
            for (k, v) in d.iter() {
                let name: String = k.extract()?;
                let port = port_arg(&name)?;
                let value = finite(port.name(), v.extract()?)?;
                self.inner.input(port).py()?; // the model has the port
                checked.push((port, value));
            }
            for (port, value) in checked {
                self.inner.set_input(port, value).py()?;
            }
            return Ok(());
        }
        let array = float_array("inputs", values)?;
        let list: Vec<f64> = array.readonly().as_array().iter().copied().collect();
        for (p, v) in self.inner.ports().iter().zip(&list) {
            finite(p.name(), *v)?;
        }
        self.inner.set_inputs(&list).py()
    }

    /// Advances to the absolute time ``t`` [s] (>= ``time``) with the inputs held. The GIL is
    /// released while it integrates.
    fn advance(&mut self, py: Python<'_>, t: f64) -> PyResult<()> {
        let t = finite("t", t)?;
        let inner = &mut self.inner;
        py.detach(|| inner.advance(t)).py()
    }

    /// Advances by ``dt`` [s]: ``advance(time + dt)``. For long runs prefer ``advance`` with
    /// absolute times (k * dt), which do not accumulate rounding.
    fn step(&mut self, py: Python<'_>, dt: f64) -> PyResult<()> {
        let dt = finite("dt", dt)?;
        if dt < 0.0 {
            return Err(bad_input(format!(
                "dt = {dt}: cannot step backwards (expected dt >= 0)"
            )));
        }
        let t = self.inner.time() + dt;
        self.advance(py, t)
    }

    /// Advances to ``t`` [s] with the inputs ramped linearly from the held values to ``end``
    /// (one value per port, ``ports`` order), which are held afterwards.
    fn advance_interpolated(&mut self, py: Python<'_>, t: f64, end: &Bound<'_, PyAny>) -> PyResult<()> {
        let t = finite("t", t)?;
        let array = float_array("end", end)?;
        let end: Vec<f64> = array.readonly().as_array().iter().copied().collect();
        for (p, v) in self.inner.ports().iter().zip(&end) {
            finite(p.name(), *v)?;
        }
        let inner = &mut self.inner;
        py.detach(|| inner.advance_interpolated(t, &end)).py()
    }

    /// Replaces the state and its time: ``x`` has one value per state variable.
    fn set_state(&mut self, t: f64, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let t = finite("t", t)?;
        let array = float_array("state", x)?;
        let x: Vec<f64> = array.readonly().as_array().iter().copied().collect();
        for (name, v) in self.inner.state_names().iter().zip(&x) {
            finite(name, *v)?;
        }
        self.inner.set_state(t, &x).py()
    }

    /// Back to rest at t = 0 with zero inputs.
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "<steerfeel.Simulator {} at t = {} s>",
            self.inner.name(),
            self.inner.time()
        )
    }
}
