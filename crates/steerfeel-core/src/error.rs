//! The core's typed errors: no allocation, each with the numbers that explain it. They name no
//! command-line flag; a front end adds the hint that fits its own options.

use core::fmt::{self, Write as _};

use crate::ports::Port;

/// Everything that can go wrong in the core.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CoreError {
    /// The integration produced a non-finite state.
    #[error(
        "simulation diverged at t = {} s: state `{variable}` became {value} (step {} s)",
        Num(*time),
        Num(*step)
    )]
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
    #[error("invalid setting `{name}` = {}: expected {expected}", Num(*value))]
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
    /// An error-controlled solver used up its step budget before the end of an advance: its
    /// steps shrank to a mean below [`crate::MIN_MEAN_STEP`], which on these models means a
    /// stiff set at an explicit method's stability limit (or inputs too large or too fast).
    #[error("{}", BudgetText { start: *start, time: *time, end: *end, steps: *steps })]
    StepBudget {
        /// Where the advance started [s].
        start: f64,
        /// Where the budget ran out [s].
        time: f64,
        /// Where the advance was to end [s].
        end: f64,
        /// The steps taken (accepted and rejected).
        steps: u64,
    },
    /// The run was asked to stop (its input source's [`crate::InputSource::stop_requested`]).
    #[error("stopped on request at t = {} s", Num(*time))]
    Stopped {
        /// The time of the state the stepper holds [s].
        time: f64,
    },
    /// A step was asked to end before the stepper's time.
    #[error("cannot step backwards: asked for t = {} s from t = {} s", Num(*requested), Num(*time))]
    Backwards {
        /// The stepper's time [s].
        time: f64,
        /// The end asked for [s].
        requested: f64,
    },
}

/// The message of [`CoreError::StepBudget`]: how far the steps got, or, where they got nowhere
/// (the step fell to nothing at once), where they stuck.
struct BudgetText {
    start: f64,
    time: f64,
    end: f64,
    steps: u64,
}

impl fmt::Display for BudgetText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let BudgetText {
            start,
            time,
            end,
            steps,
        } = *self;
        let advanced = time - start;
        // NaN or nothing that shows in four digits is no progress: "from t = 0 s to 0 s (mean
        // step 0 s)" says nothing.
        let moved = advanced > 1e-4 * (end - start).abs();
        if moved {
            write!(
                f,
                "the solver took {steps} steps from t = {} s to {} s without reaching {} s (mean step {} s)",
                Num(start),
                Num(time),
                Num(end),
                Num(advanced / steps.max(1) as f64)
            )?;
        } else {
            write!(
                f,
                "the solver took {steps} steps at t = {} s and got no nearer to {} s (its step shrank to \
                 nothing at once)",
                Num(time),
                Num(end)
            )?;
        }
        f.write_str(": the system is too stiff here for its step control (or its inputs too large or too fast)")
    }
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

/// A number as messages show it: four significant digits, in fixed notation from 1e-3 to 1e6
/// and with an exponent outside (never the 17 digits of round-off `{}` can print).
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{x}");
        }
        let mut buf = Buf::default();
        let a = x.abs();
        if (1e-3..1e6).contains(&a) {
            let mut exponent = 0i32;
            let mut m = a;
            while m >= 10.0 {
                m /= 10.0;
                exponent += 1;
            }
            while m < 1.0 {
                m *= 10.0;
                exponent -= 1;
            }
            let decimals = (3 - exponent).max(0) as usize;
            write!(buf, "{x:.decimals$}")?;
            f.write_str(trim_zeros(buf.as_str()))
        } else {
            write!(buf, "{x:.3e}")?;
            let text = buf.as_str();
            let (mantissa, exponent) = text.split_at(text.find('e').unwrap_or(text.len()));
            f.write_str(trim_zeros(mantissa))?;
            f.write_str(exponent)
        }
    }
}

/// `1.2500` -> `1.25`, `3.000` -> `3`; numbers without a point are left alone.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// A small stack buffer to format one number into (no allocation).
struct Buf {
    bytes: [u8; 48],
    len: usize,
}

impl Default for Buf {
    fn default() -> Self {
        Self { bytes: [0; 48], len: 0 }
    }
}

impl Buf {
    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("?")
    }
}

impl fmt::Write for Buf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::format;

    use super::Num;

    #[test]
    fn numbers_in_messages_are_short() {
        let cases = [
            (0.0010000000000000009, "0.001"),
            (0.125, "0.125"),
            (1.0 / 3.0, "0.3333"),
            (12345.678, "12346"),
            (5.5, "5.5"),
            (-2.0, "-2"),
            (1e-12, "1e-12"),
            (2.5e-5, "2.5e-5"),
            (1e300, "1e300"),
            (f64::NAN, "NaN"),
        ];
        for (x, want) in cases {
            assert_eq!(format!("{}", Num(x)), want, "{x}");
        }
    }
}
