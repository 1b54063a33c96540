//! Long runs that honour Ctrl-C (a notebook kernel's interrupt): the work runs on a thread of
//! its own while the calling thread, with the GIL released, waits for it in slices of
//! [`POLL`] and checks Python's pending signals between them (`py.check_signals()`). On a
//! signal the call raises at once (`KeyboardInterrupt`) and asks the work to stop ([`Stop`]):
//! work made of pieces (a design's points, a sweep's latencies) stops at the end of its current
//! piece; a simulation stops before its next step (its inputs, [`StoppableInputs`], answer the
//! steppers' `stop_requested` with the request), and the error that gives is dropped.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use steerfeel::{InputSource, Inputs, Port, PortValues};

/// How long the calling thread waits for the work between two checks for a signal: the
/// longest delay between a Ctrl-C and the `KeyboardInterrupt`.
pub const POLL: Duration = Duration::from_millis(50);

/// The request to stop that an interrupted call leaves for its work.
#[derive(Debug, Clone, Default)]
pub struct Stop(Arc<AtomicBool>);

impl Stop {
    /// Whether the caller was interrupted: the work should return (its result is dropped).
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Runs `work` on its own thread and returns its result, or raises the exception of a signal
/// that arrives first (`KeyboardInterrupt` for Ctrl-C) within [`POLL`] of it, leaving `work` a
/// [`Stop`] request. `work` returns `None` when it stopped on the request.
pub fn run_stoppable<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&Stop) -> Option<T> + Send + 'static,
) -> PyResult<T> {
    let stop = Stop::default();
    let theirs = stop.clone();
    let (tx, rx) = sync_channel(1);
    std::thread::Builder::new()
        .name("steerfeel-run".into())
        .spawn(move || {
            // The caller may have gone (interrupted): then nobody takes the result.
            let _ = tx.send(work(&theirs));
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the run's thread: {e}")))?;
    let mut rx = rx;
    loop {
        // The receiver goes to the waiting (GIL-free) side and back: it may not be shared.
        let (received, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
        rx = back;
        match received {
            Ok(Some(value)) => return Ok(value),
            Ok(None) => return Err(PyKeyboardInterrupt::new_err("the run stopped on a request to stop")),
            Err(RecvTimeoutError::Timeout) => {
                if let Err(signal) = py.check_signals() {
                    stop.request();
                    return Err(signal);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "the run's thread ended without a result (an internal error: please report it)",
                ))
            }
        }
    }
}

/// [`run_stoppable`] for work of one piece: on a signal the call raises at once and the work
/// runs on to its end on its thread, its result dropped.
pub fn run_interruptible<T: Send + 'static>(py: Python<'_>, work: impl FnOnce() -> T + Send + 'static) -> PyResult<T> {
    run_stoppable(py, move |_| Some(work()))
}

/// A simulation's inputs that a [`Stop`] request ends: exactly the wrapped [`Inputs`] (the
/// same values, slopes and breakpoints, so the run is bit for bit the plain one), and the
/// request as their `stop_requested`, which the library's steppers ask before every step (they
/// return `CoreError::Stopped` with the state of the last step).
pub struct StoppableInputs<'a> {
    /// The inputs.
    pub inputs: &'a Inputs,
    /// The request to stop.
    pub stop: &'a Stop,
}

impl<U: PortValues> InputSource<U> for StoppableInputs<'_> {
    #[inline(always)]
    fn value(&self, t: f64) -> U {
        InputSource::<U>::value(self.inputs, t)
    }

    fn slope(&self, t: f64) -> U {
        InputSource::<U>::slope(self.inputs, t)
    }

    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        self.inputs.next_breakpoint(after)
    }

    fn foreign_port(&self, ports: &[Port]) -> Option<Port> {
        InputSource::<U>::foreign_port(self.inputs, ports)
    }

    #[inline(always)]
    fn stop_requested(&self) -> bool {
        self.stop.requested()
    }
}
