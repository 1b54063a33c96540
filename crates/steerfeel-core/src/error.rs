//! The core's typed errors: no allocation, each with the numbers that explain it. They name no
//! command-line flag; a front end adds the hint that fits its own options.

use core::fmt;

use crate::ports::Port;

/// Everything that can go wrong in the core.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CoreError {
    /// The integration produced a non-finite state.
    #[error("simulation diverged at t = {time} s: state `{variable}` became {value} (step {step} s)")]
    Diverged {
        /// Time of the step that produced the non-finite value [s].
        time: f64,
        /// The state variable's name, e.g. `omega_wg`.
        variable: &'static str,
        /// The value (NaN or ±inf).
        value: f64,
        /// The step in use when it happened [s].
        step: f64,
    },
    /// A solver or run setting that cannot work.
    #[error("invalid setting `{name}` = {value}: expected {expected}")]
    InvalidSetting {
        /// The setting, e.g. `dt`, `rtol`, `t_end`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// An input was given to a system that has no such port (e.g. a rack force to the HWA).
    #[error("the {system} has no input port `{}` (its ports: {})", port.name(), PortList(ports))]
    NoSuchPort {
        /// The system, e.g. `HWA`.
        system: &'static str,
        /// The port asked for.
        port: Port,
        /// The ports the system has.
        ports: &'static [Port],
    },
    /// A slice of states or inputs has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    Length {
        /// What the slice holds, e.g. `state of the EPS`.
        what: &'static str,
        /// How many values the system has.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A step was asked to end before the stepper's time.
    #[error("cannot step backwards: asked for t = {requested} s from t = {time} s")]
    Backwards {
        /// The stepper's time [s].
        time: f64,
        /// The end asked for [s].
        requested: f64,
    },
}

/// Port names joined by commas, for messages.
struct PortList(&'static [Port]);

impl fmt::Display for PortList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(p.name())?;
        }
        Ok(())
    }
}
