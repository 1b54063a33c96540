//! `steerfeel.Parameters`: a whole parameter set (the embedded default, a TOML file or text),
//! get/set by dotted TOML path with the library's validation and eps→hwa/rwa inheritance, the
//! documented TOML writer; and `steerfeel.schema()`, every key's unit, symbol, meaning and default.

use std::path::PathBuf;

use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyIterator, PyList, PyTuple};
use steerfeel::{FieldSpec, Parameters};

use crate::errors::{bad_input, IntoPyResult};

/// A steerfeel parameter set: the EPS, the HWA, the RWA and the excitation, SI units (angles in
/// degrees only where the key ends in ``_deg``).
///
/// ``Parameters()`` is the embedded default set (``params/paper.toml``, the paper's values);
/// ``Parameters(path)`` reads and validates a TOML file. Values are read and written by dotted
/// path, ``p["eps.rack.damping"]`` or ``p.get(...)`` / ``p.set(...)``; setting an ``eps`` key also
/// sets the ``hwa``/``rwa`` keys that inherit it (the paper's equal-parameter case), setting an
/// ``hwa``/``rwa`` key overrides it. Every value is checked against its constraint: a bad value
/// raises ``SteerfeelError`` and changes nothing. A set is a mapping of the TOML file's dotted
/// keys: ``keys()``, ``values()``, ``items()``, ``for key in p``, ``len(p)``, ``key in p``,
/// ``dict(p)``; ``p[key]`` of an unknown key raises ``KeyError`` naming it and the closest key.
#[pyclass(name = "Parameters", module = "steerfeel")]
#[derive(Clone)]
pub struct PyParameters {
    /// The library's parameter set.
    pub inner: Parameters,
}

/// The schema entry of a key as a dict: unit, symbol, meaning, expected, default.
fn spec_dict<'py>(py: Python<'py>, path: &str, spec: &FieldSpec) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("path", path)?;
    d.set_item("unit", spec.unit)?;
    d.set_item("symbol", spec.symbol)?;
    d.set_item("meaning", spec.meaning)?;
    d.set_item("expected", spec.constraint.expected())?;
    d.set_item("default", Parameters::default().get(path).py()?)?;
    Ok(d)
}

#[pymethods]
impl PyParameters {
    /// The embedded default set, or the validated TOML file at ``path`` (str or os.PathLike).
    #[new]
    #[pyo3(signature = (path=None))]
    fn new(path: Option<PathBuf>) -> PyResult<Self> {
        match path {
            None => Ok(Self::embedded()),
            Some(p) => Self::from_file(p),
        }
    }

    /// The embedded default set (``params/paper.toml``), the paper's values.
    #[staticmethod]
    fn embedded() -> Self {
        Self {
            inner: Parameters::embedded(),
        }
    }

    /// Reads and validates the TOML parameter file at ``path``.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: Parameters::from_file(&path).py()?,
        })
    }

    /// Parses and validates parameter TOML text; ``name`` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, name="<string>"))]
    fn from_toml(text: &str, name: &str) -> PyResult<Self> {
        Ok(Self {
            inner: Parameters::from_toml_str(text, name).py()?,
        })
    }

    /// Every parameter path (``eps.rack.damping``, ``excitation.duration``, ...) in file order.
    #[staticmethod]
    fn paths() -> Vec<String> {
        Parameters::paths()
    }

    /// The schema entry of one path: a dict with ``path``, ``unit`` (SI), ``symbol`` (the
    /// paper's), ``meaning``, ``expected`` (the admissible values) and ``default``.
    #[staticmethod]
    fn spec<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyDict>> {
        let spec = Parameters::spec(path).py()?;
        spec_dict(py, path, &spec)
    }

    /// The value at a dotted path, e.g. ``"eps.rack.damping"`` (SI units).
    fn get(&self, path: &str) -> PyResult<f64> {
        self.inner.get(path).py()
    }

    /// Sets the value at a dotted path after checking its constraint (see the class docs for
    /// the eps→hwa/rwa inheritance). A rejected value raises ``SteerfeelError`` and changes nothing.
    fn set(&mut self, path: &str, value: f64) -> PyResult<()> {
        self.inner.set(path, value).py()
    }

    /// The value at a dotted path (``p["eps.rack.damping"]``); an unknown path raises
    /// ``KeyError`` naming it and the closest known path.
    fn __getitem__(&self, path: &str) -> PyResult<f64> {
        known_path(path)?;
        self.get(path)
    }

    /// ``p[path] = value``: ``set`` (checked, with the eps→hwa/rwa inheritance and the record of
    /// overrides); an unknown path raises ``KeyError``, a rejected value ``SteerfeelError``.
    fn __setitem__(&mut self, path: &str, value: f64) -> PyResult<()> {
        known_path(path)?;
        self.set(path, value)
    }

    /// Whether ``key`` is a parameter path (anything but a known path string is not).
    fn __contains__(&self, key: &Bound<'_, PyAny>) -> bool {
        key.extract::<String>()
            .is_ok_and(|path| Parameters::spec(&path).is_ok())
    }

    /// The number of parameter paths (every set has them all).
    fn __len__(&self) -> usize {
        Parameters::paths().len()
    }

    /// An iterator over the paths, in file order (so ``dict(p)`` and ``for path in p`` work).
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyIterator>> {
        PyList::new(py, Parameters::paths())?.try_iter()
    }

    /// The dotted paths, in file order: the keys of the TOML file (``eps.rack.damping``, ...).
    fn keys(&self) -> Vec<String> {
        Parameters::paths()
    }

    /// The values, in ``keys()`` order (SI units).
    fn values(&self) -> Vec<f64> {
        self.inner.entries().into_iter().map(|(_, v, _)| v).collect()
    }

    /// The ``(path, value)`` pairs, in ``keys()`` order.
    fn items(&self) -> Vec<(String, f64)> {
        self.inner.entries().into_iter().map(|(p, v, _)| (p, v)).collect()
    }

    /// Whether an ``hwa``/``rwa`` key was given explicitly rather than inherited from ``eps``.
    fn is_overridden(&self, path: &str) -> PyResult<bool> {
        Parameters::spec(path).py()?;
        Ok(self.inner.is_overridden(path))
    }

    /// Every parameter as a dict ``{path: value}``, in file order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (path, value, _) in self.inner.entries() {
            d.set_item(path, value)?;
        }
        Ok(d)
    }

    /// The set as a documented TOML file (every key with its meaning, unit and symbol; the
    /// ``hwa``/``rwa`` keys only where overridden). ``Parameters.from_toml`` of it gives back an
    /// equal set.
    fn to_toml(&self) -> String {
        self.inner.to_documented_toml()
    }

    /// A copy (sets are mutable; a copy changes independently).
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyParameters>()
            .is_ok_and(|o| o.borrow().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let overridden = Parameters::paths()
            .into_iter()
            .filter(|p| self.inner.is_overridden(p))
            .count();
        format!(
            "<steerfeel.Parameters: {} keys, {overridden} hwa/rwa overrides, T_max = {} N m, tau = {} s>",
            Parameters::paths().len(),
            self.inner.excitation().reference_amplitude,
            self.inner.excitation().duration
        )
    }

    /// Pickles as its TOML text (which parses back to an equal set).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let from_toml = py.get_type::<PyParameters>().getattr("from_toml")?;
        let args = PyTuple::new(py, [slf.borrow().inner.to_documented_toml(), "<pickled>".to_string()])?;
        Ok((from_toml, args))
    }
}

/// `Ok` for a known parameter path, else a `KeyError` with the library's message (the path and
/// the closest known one).
fn known_path(path: &str) -> PyResult<()> {
    Parameters::spec(path)
        .map(|_| ())
        .map_err(|e| PyKeyError::new_err(e.to_string()))
}

/// The schema of every parameter: ``{path: {"path", "unit", "symbol", "meaning", "expected",
/// "default"}}`` in file order. ``unit`` is SI (degrees for ``_deg`` keys), ``symbol`` the
/// paper's, ``expected`` the admissible values, ``default`` the embedded default.
#[pyfunction]
pub fn schema(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for path in Parameters::paths() {
        let spec = Parameters::spec(&path).py()?;
        d.set_item(&path, spec_dict(py, &path, &spec)?)?;
    }
    Ok(d)
}

/// Where the parameter set an argument names comes from, as the command line's
/// `parameter_file`: the path as given, the embedded set's name for ``None``, and
/// ``<steerfeel.Parameters>`` for a set built in Python (it has no file).
pub fn params_source(obj: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(steerfeel::EMBEDDED_NAME.to_string());
    };
    if obj.cast::<PyParameters>().is_ok() {
        return Ok("<steerfeel.Parameters>".to_string());
    }
    Ok(obj
        .extract::<PathBuf>()
        .map_or_else(|_| "<unknown>".to_string(), |p| p.display().to_string()))
}

/// The parameter set an argument names: ``None`` (the embedded set), a ``Parameters``, or the
/// path of a TOML file.
pub fn params_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Parameters> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Parameters::embedded());
    };
    if let Ok(p) = obj.cast::<PyParameters>() {
        return Ok(p.borrow().inner.clone());
    }
    match obj.extract::<PathBuf>() {
        Ok(path) => Parameters::from_file(&path).py(),
        Err(_) => Err(bad_input(format!(
            "params: expected a steerfeel.Parameters, the path of a TOML file or None, got {}",
            obj.get_type().name()?
        ))),
    }
}
