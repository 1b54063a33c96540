//! `steerfeel.Signal`: the input forms of `steerfeel simulate` (pulse, step, ramp, sine, table)
//! for the ports T_em, T_dr and F_r, and the rule that turns a Python value (a `Signal`, a
//! number, a (t, value) array) into one.

use numpy::{PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use steerfeel::{Signal, Table};

use crate::arrays::{float_array, rows_of};
use crate::errors::{bad_input, reason, IntoPyResult};

/// A signal whose length may still be the parameter set's pulse duration
/// (`excitation.duration`), as `steerfeel simulate --duration` defaults to it.
#[derive(Debug, Clone, PartialEq)]
enum Form {
    /// A finished signal.
    Ready(Signal),
    /// A pulse of the parameter set's duration.
    PulseOfExcitation {
        /// Amplitude [N m or N].
        amplitude: f64,
        /// Start time [s].
        start: f64,
    },
}

/// An input signal of time for one port (the motor torque T_em [N m], the driver torque T_dr
/// [N m] or the rack force F_r [N]): the forms of ``steerfeel simulate``. Build one with
/// ``Signal.pulse``, ``Signal.step``, ``Signal.ramp``, ``Signal.sine``, ``Signal.table`` or
/// ``Signal.table_csv``. Signals are right-continuous: at a switch time they take the new value.
#[pyclass(name = "Signal", module = "steerfeel", frozen)]
#[derive(Debug, Clone, PartialEq)]
pub struct PySignal {
    form: Form,
}

impl PySignal {
    fn ready(signal: Signal) -> PyResult<Self> {
        signal.validate("signal").py()?;
        Ok(Self {
            form: Form::Ready(signal),
        })
    }

    /// The signal, with a pulse of unspecified duration given `default_duration` [s].
    pub fn resolve(&self, default_duration: f64) -> PyResult<Signal> {
        match &self.form {
            Form::Ready(s) => Ok(s.clone()),
            Form::PulseOfExcitation { amplitude, start } => {
                let s = Signal::Pulse {
                    amplitude: *amplitude,
                    start: *start,
                    duration: default_duration,
                };
                s.validate("signal").py()?;
                Ok(s)
            }
        }
    }

    /// The paper's pulse of `amplitude` [N m] from t = 0 for the parameter set's
    /// `excitation.duration` (taken when resolved).
    pub fn pulse_of(amplitude: f64) -> PyResult<Self> {
        Self::pulse(amplitude, None, 0.0)
    }

    fn table_of(times: Vec<f64>, values: Vec<f64>) -> PyResult<Self> {
        Self::ready(Signal::Table(Table::new(times, values, "table").py()?))
    }
}

#[pymethods]
impl PySignal {
    /// Zero at all times (the default of every port).
    #[staticmethod]
    fn zero() -> Self {
        Self {
            form: Form::Ready(Signal::Zero),
        }
    }

    /// The paper's pulse ``A (1(t - start) - 1(t - start - duration))`` (Eq. 4.5). Without
    /// ``duration`` [s] the pulse lasts the parameter set's ``excitation.duration`` (0.125 s by
    /// default), as ``steerfeel simulate --input pulse``.
    #[staticmethod]
    #[pyo3(signature = (amplitude, duration=None, start=0.0))]
    fn pulse(amplitude: f64, duration: Option<f64>, start: f64) -> PyResult<Self> {
        match duration {
            Some(duration) => Self::ready(Signal::Pulse {
                amplitude,
                start,
                duration,
            }),
            None => {
                // Checked now with a placeholder length, so a bad amplitude fails here.
                Signal::Pulse {
                    amplitude,
                    start,
                    duration: 1.0,
                }
                .validate("signal")
                .py()?;
                Ok(Self {
                    form: Form::PulseOfExcitation { amplitude, start },
                })
            }
        }
    }

    /// ``A 1(t - start)``: a step to ``amplitude`` at ``start`` [s].
    #[staticmethod]
    #[pyo3(signature = (amplitude, start=0.0))]
    fn step(amplitude: f64, start: f64) -> PyResult<Self> {
        Self::ready(Signal::Step { amplitude, start })
    }

    /// ``rate (t - start)`` from ``start`` [s], held after ``start + duration`` (never, without
    /// ``duration``).
    #[staticmethod]
    #[pyo3(signature = (rate, duration=None, start=0.0))]
    fn ramp(rate: f64, duration: Option<f64>, start: f64) -> PyResult<Self> {
        Self::ready(Signal::Ramp {
            rate,
            start,
            end: start + duration.unwrap_or(f64::INFINITY),
        })
    }

    /// ``A sin(2 pi f (t - start))`` for ``t >= start``, zero before; ``frequency`` in Hz.
    #[staticmethod]
    #[pyo3(signature = (amplitude, frequency, start=0.0))]
    fn sine(amplitude: f64, frequency: f64, start: f64) -> PyResult<Self> {
        Self::ready(Signal::Sine {
            amplitude,
            frequency,
            start,
        })
    }

    /// A piecewise-linear table, held constant before its first and after its last row:
    /// ``Signal.table(data)`` with ``data`` of shape (n, 2) (columns t [s], value), or
    /// ``Signal.table(times, values)`` with two 1-D arrays. Times must increase strictly and
    /// every number be finite (a NaN raises ``SteerfeelError`` with its row).
    #[staticmethod]
    #[pyo3(signature = (data, values=None))]
    fn table(data: &Bound<'_, PyAny>, values: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        match values {
            None => {
                let rows = rows_of("table", data, Some(2))?;
                let (times, values) = rows.into_iter().map(|r| (r[0], r[1])).unzip();
                Self::table_of(times, values)
            }
            Some(values) => {
                let one_d = |what: &str, obj: &Bound<'_, PyAny>| -> PyResult<Vec<f64>> {
                    let a = float_array(what, obj)?;
                    if a.ndim() != 1 {
                        return Err(bad_input(format!(
                            "{what}: expected a 1-D array, got shape {:?}",
                            a.shape()
                        )));
                    }
                    Ok(a.readonly().as_array().iter().copied().collect())
                };
                Self::table_of(one_d("table times", data)?, one_d("table values", values)?)
            }
        }
    }

    /// A table read from a two-column CSV file (t [s], value; a first row that is not numeric
    /// is a header), as ``steerfeel simulate --table``.
    #[staticmethod]
    fn table_csv(path: std::path::PathBuf) -> PyResult<Self> {
        Self::ready(Signal::Table(Table::from_csv_path(&path).py()?))
    }

    /// The value at each time of ``t`` (a number or an array), as the simulation sees it. A
    /// pulse of the parameter set's duration is taken with the default 0.125 s.
    fn __call__(&self, py: Python<'_>, t: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let signal = self.resolve(steerfeel::Parameters::embedded().excitation().duration)?;
        if let Ok(x) = t.extract::<f64>() {
            return Ok(signal.value(x).into_pyobject(py)?.into_any().unbind());
        }
        let a = float_array("t", t)?;
        let values: Vec<f64> = a.readonly().as_array().iter().map(|&x| signal.value(x)).collect();
        let out = numpy::PyArray1::from_vec(py, values).reshape(a.shape())?;
        Ok(out.into_any().unbind())
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PySignal>().is_ok_and(|o| o.get() == self)
    }

    /// Pickles as its form and numbers (a table as its times and values), rebuilt and checked
    /// by ``_restore_signal``: the copy equals the original and gives the same values bit for bit.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let restore = py.import("steerfeel._native")?.getattr("_restore_signal")?;
        let (form, numbers, values): (&str, Vec<f64>, Option<Vec<f64>>) = match &slf.get().form {
            Form::Ready(Signal::Zero) => ("zero", vec![], None),
            Form::Ready(Signal::Pulse {
                amplitude,
                start,
                duration,
            }) => ("pulse", vec![*amplitude, *start, *duration], None),
            Form::PulseOfExcitation { amplitude, start } => ("pulse_of_excitation", vec![*amplitude, *start], None),
            Form::Ready(Signal::Step { amplitude, start }) => ("step", vec![*amplitude, *start], None),
            Form::Ready(Signal::Ramp { rate, start, end }) => ("ramp", vec![*rate, *start, *end], None),
            Form::Ready(Signal::Sine {
                amplitude,
                frequency,
                start,
            }) => ("sine", vec![*amplitude, *frequency, *start], None),
            Form::Ready(Signal::Table(t)) => ("table", t.times().to_vec(), Some(t.values().to_vec())),
        };
        Ok((restore, (form, numbers, values).into_pyobject(py)?))
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf // immutable: a copy may be the object itself
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    fn __repr__(&self) -> String {
        match &self.form {
            Form::Ready(Signal::Zero) => "Signal.zero()".into(),
            Form::Ready(Signal::Pulse {
                amplitude,
                start,
                duration,
            }) => format!("Signal.pulse({amplitude}, duration={duration}, start={start})"),
            Form::PulseOfExcitation { amplitude, start } => format!("Signal.pulse({amplitude}, start={start})"),
            Form::Ready(Signal::Step { amplitude, start }) => format!("Signal.step({amplitude}, start={start})"),
            Form::Ready(Signal::Ramp { rate, start, end }) => {
                format!("Signal.ramp({rate}, duration={}, start={start})", end - start)
            }
            Form::Ready(Signal::Sine {
                amplitude,
                frequency,
                start,
            }) => format!("Signal.sine({amplitude}, {frequency}, start={start})"),
            Form::Ready(Signal::Table(t)) => format!("<Signal.table: {} rows>", t.times().len()),
        }
    }
}

/// Rebuilds a pickled `Signal` from its form (`zero`, `pulse`, `pulse_of_excitation`, `step`,
/// `ramp`, `sine`, `table`) and numbers (a table's times, with its values), checked as when built.
#[pyfunction]
#[pyo3(name = "_restore_signal", signature = (form, numbers, values=None))]
pub fn restore_signal(form: &str, numbers: Vec<f64>, values: Option<Vec<f64>>) -> PyResult<PySignal> {
    let n = |count: usize| -> PyResult<&[f64]> {
        if numbers.len() == count {
            Ok(&numbers)
        } else {
            Err(bad_input(format!(
                "a pickled {form} signal with {} numbers: expected {count}",
                numbers.len()
            )))
        }
    };
    let signal = match (form, values) {
        ("zero", None) => {
            n(0)?;
            Signal::Zero
        }
        ("pulse", None) => {
            let v = n(3)?;
            Signal::Pulse {
                amplitude: v[0],
                start: v[1],
                duration: v[2],
            }
        }
        ("pulse_of_excitation", None) => {
            let v = n(2)?;
            return PySignal::pulse(v[0], None, v[1]);
        }
        ("step", None) => {
            let v = n(2)?;
            Signal::Step {
                amplitude: v[0],
                start: v[1],
            }
        }
        ("ramp", None) => {
            let v = n(3)?;
            Signal::Ramp {
                rate: v[0],
                start: v[1],
                end: v[2],
            }
        }
        ("sine", None) => {
            let v = n(3)?;
            Signal::Sine {
                amplitude: v[0],
                frequency: v[1],
                start: v[2],
            }
        }
        ("table", Some(values)) => return PySignal::table_of(numbers, values),
        (other, _) => {
            return Err(bad_input(format!(
                "a pickled signal of form `{other}`: expected zero, pulse, pulse_of_excitation, step, ramp, \
                 sine or table (a table with its values)"
            )))
        }
    };
    PySignal::ready(signal)
}

/// The signal a port argument gives: ``None`` (zero), a ``Signal``, a number (a step to it at
/// t = 0, i.e. a constant), or an array-like of shape (n, 2) (a table t, value).
pub fn port_signal(name: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<PySignal> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(PySignal::zero());
    };
    if let Ok(s) = obj.cast::<PySignal>() {
        return Ok(s.get().clone());
    }
    if let Ok(x) = obj.extract::<f64>() {
        return PySignal::step(x, 0.0).map_err(|e| bad_input(format!("{name}: {}", reason(obj.py(), &e))));
    }
    let rows = rows_of(name, obj, Some(2))?;
    let (times, values) = rows.into_iter().map(|r| (r[0], r[1])).unzip();
    Ok(PySignal {
        form: Form::Ready(Signal::Table(Table::new(times, values, name).py()?)),
    })
}
