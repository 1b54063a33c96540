//! The package's exceptions and the one place a library error becomes one, by the library's
//! [`steerfeel::ErrorClass`] (the classes the command line's exit codes follow): bad input is a
//! `SteerfeelError` (a `ValueError`), a run that failed (diverged, out of steps, no time constant,
//! a strategy's model or an analysis that failed, a search that did not settle) a
//! `SimulationError` (a `RuntimeError`), an output that could not be written an `OSError`, a file that does not exist a
//! `FileNotFoundError` (with its path); each with the library's message.

use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::types::PyAnyMethods;
use pyo3::PyErr;
use steerfeel::ErrorClass;

create_exception!(
    steerfeel,
    SteerfeelError,
    PyValueError,
    "Bad input to steerfeel: an unknown system, parameter path or port, a value outside its \
     domain, an ill-formed table or array, a step backwards in time. A ValueError; the message \
     is the library's (what, which value, what was expected)."
);

create_exception!(
    steerfeel,
    SimulationError,
    PyRuntimeError,
    "A run that failed on valid input: the simulation diverged (a non-finite state, with the \
     time, the variable and the step) or used up its step budget, the time constant was not \
     found, a matching strategy's model failed, the histories could not be analysed, or the \
     amplitude search did not settle. A RuntimeError; the message is the library's."
);

/// The Python exception of a library error, by its [`ErrorClass`]: [`SteerfeelError`] for bad
/// input, [`SimulationError`] for a failed run, `OSError` for an output not written (the command
/// line's exit codes 2, 1 and 3).
pub fn to_py(e: steerfeel::Error) -> PyErr {
    if let steerfeel::Error::Io { path, source } = e.root() {
        if source.kind() == std::io::ErrorKind::NotFound {
            return not_found(path, source);
        }
    }
    let message = with_sources(&e);
    match e.class() {
        ErrorClass::BadInput => SteerfeelError::new_err(message),
        ErrorClass::RunFailed => SimulationError::new_err(message),
        ErrorClass::OutputFailed => PyOSError::new_err(message),
        ErrorClass::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err(message),
    }
}

/// The `FileNotFoundError` of a file that does not exist, as Python's own `open` raises it:
/// `errno`, `strerror` (the operating system's reason) and `filename` (the path as given), so
/// that `str(e)` reads `[Errno 2] No such file or directory: 'PATH'`.
pub fn not_found(path: &std::path::Path, source: &std::io::Error) -> PyErr {
    let errno = source.raw_os_error().unwrap_or(2);
    // std's text of an OS error ends in ` (os error N)`, which Python's errno already says.
    let reason = source.to_string();
    let reason = reason
        .strip_suffix(&format!(" (os error {errno})"))
        .unwrap_or(&reason)
        .to_string();
    PyFileNotFoundError::new_err((errno, reason, path.display().to_string()))
}

/// The text of a Python exception without its class name (`str(e)`, not `ValueError: ...`),
/// for a message of ours that quotes it.
pub fn reason(py: pyo3::Python<'_>, e: &PyErr) -> String {
    e.value(py)
        .str()
        .map_or_else(|_| "(no message)".to_string(), |s| s.to_string())
}

/// The error's message followed by its sources' (a file's operating-system reason, say), as the
/// command line prints them: `a: b: c`.
fn with_sources(e: &dyn std::error::Error) -> String {
    let mut message = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        message.push_str(": ");
        message.push_str(&s.to_string());
        source = s.source();
    }
    message
}

/// The Python exception of a core (stepping) error, by the same rule as [`to_py`].
pub fn core_to_py(e: steerfeel::CoreError) -> PyErr {
    to_py(e.into())
}

/// A [`SteerfeelError`] with this message.
pub fn bad_input(message: impl Into<String>) -> PyErr {
    SteerfeelError::new_err(message.into())
}

/// `Result<T, steerfeel::Error>` into a `PyResult<T>`.
pub trait IntoPyResult<T> {
    /// The value, or the Python exception of the error.
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPyResult<T> for Result<T, steerfeel::Error> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}

impl<T> IntoPyResult<T> for Result<T, steerfeel::CoreError> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(core_to_py)
    }
}
