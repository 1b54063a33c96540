//! Open-loop input signals T_em(t), T_dr(t), F_r(t): the paper's pulse (Eqs. 4.5, 4.6), step,
//! ramp, sine, and a piecewise-linear table read from CSV; [`Inputs`] fills a model's ports with
//! them (one [`InputSource`]).
//!
//! Signals are right-continuous: at a switch time they take the new value. Each reports its
//! breakpoints ([`Signal::next_breakpoint`]) so the integrator can stop there and keep RK4's order
//! across the edge.

use std::path::Path;

use steerfeel_core::{interp, InputSource, Num, Port, PortValues};

use crate::error::{Error, Result};
use crate::io::csv::{csv_error, NumericCsv};

/// A piecewise-linear table: strictly increasing times, values held constant outside.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    times: Vec<f64>,
    values: Vec<f64>,
}

impl Table {
    /// Builds a table; `source` names it in errors.
    pub fn new(times: Vec<f64>, values: Vec<f64>, source: &str) -> Result<Self> {
        let err = |message: String| Error::Signal {
            source_name: source.to_string(),
            message,
        };
        if times.is_empty() || times.len() != values.len() {
            return Err(err(format!(
                "a table needs at least one (t, value) row; got {} times and {} values",
                times.len(),
                values.len()
            )));
        }
        for (i, (&t, &v)) in times.iter().zip(&values).enumerate() {
            if !t.is_finite() || !v.is_finite() {
                return Err(err(format!(
                    "row {}: t = {t}, value = {v}: expected finite numbers",
                    i + 1
                )));
            }
            if i > 0 && t <= times[i - 1] {
                return Err(err(format!(
                    "row {}: t = {t} s is not after the previous row's t = {} s: times must increase",
                    i + 1,
                    times[i - 1]
                )));
            }
            // The integrators evaluate the interpolated value and its slope between the rows:
            // both must be finite numbers, not only the rows themselves.
            if i > 0 {
                let (dt, dv) = (t - times[i - 1], v - values[i - 1]);
                let slope = dv / dt;
                if !(dt.is_finite() && dv.is_finite() && slope.is_finite()) {
                    return Err(err(format!(
                        "rows {} to {}: from (t = {} s, {}) to (t = {t} s, {v}) the slope is {slope}: \
                         expected a finite slope (rows closer in time or values nearer each other)",
                        i,
                        i + 1,
                        times[i - 1],
                        values[i - 1]
                    )));
                }
            }
        }
        Ok(Self { times, values })
    }

    /// Reads a two-column CSV `t,value` (SI units). A first row that is not numeric is a header.
    pub fn from_csv_path(path: &Path) -> Result<Self> {
        Self::from_csv(NumericCsv::from_path(path)?, &path.display().to_string())
    }

    /// Parses a two-column CSV `t,value`; `source` names it in errors.
    pub fn from_csv_str(text: &str, source: &str) -> Result<Self> {
        Self::from_csv(NumericCsv::parse(text, source)?, source)
    }

    fn from_csv(table: NumericCsv, source: &str) -> Result<Self> {
        let (mut times, mut values) = (Vec::new(), Vec::new());
        for row in &table.rows {
            let [t, v] = row.values[..] else {
                return Err(csv_error(
                    source,
                    format!(
                        "line {}: expected 2 columns (t, value), found {}",
                        row.line,
                        row.values.len()
                    ),
                ));
            };
            times.push(t);
            values.push(v);
        }
        Self::new(times, values, source)
    }

    /// The interpolated value at `t` (held constant before the first and after the last row).
    pub fn value(&self, t: f64) -> f64 {
        interp::piecewise_linear(&self.times, |i| self.values[i], t)
    }

    /// The table's times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The table's values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// An input signal of time.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Signal {
    /// Identically zero (the paper's T_dr and F_r).
    #[default]
    Zero,
    /// The paper's pulse `A (1(t - start) - 1(t - start - duration))` (Eqs. 4.5, 4.6; start 0).
    Pulse {
        /// Amplitude A.
        amplitude: f64,
        /// Start time [s].
        start: f64,
        /// Duration tau [s].
        duration: f64,
    },
    /// `A 1(t - start)`.
    Step {
        /// Amplitude A.
        amplitude: f64,
        /// Start time [s].
        start: f64,
    },
    /// `rate (t - start)` from `start` to `end`, held after `end`.
    Ramp {
        /// Slope per second.
        rate: f64,
        /// Start time [s].
        start: f64,
        /// End time [s] (the value is held afterwards; `f64::INFINITY` for none).
        end: f64,
    },
    /// `A sin(2 pi f (t - start))` for `t >= start`.
    Sine {
        /// Amplitude A.
        amplitude: f64,
        /// Frequency f [Hz].
        frequency: f64,
        /// Start time [s].
        start: f64,
    },
    /// A piecewise-linear table.
    Table(Table),
}

impl Signal {
    /// The paper's pulse of amplitude `amplitude` and duration `duration` starting at t = 0.
    pub fn pulse(amplitude: f64, duration: f64) -> Self {
        Signal::Pulse {
            amplitude,
            start: 0.0,
            duration,
        }
    }

    /// The value at time `t`.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Zero => 0.0,
            Signal::Pulse {
                amplitude,
                start,
                duration,
            } => {
                // Eq. 4.5/4.6: A (1(t) - 1(t - tau)), shifted to `start`
                if t >= *start && t < start + duration {
                    *amplitude
                } else {
                    0.0
                }
            }
            Signal::Step { amplitude, start } => {
                if t >= *start {
                    *amplitude
                } else {
                    0.0
                }
            }
            Signal::Ramp { rate, start, end } => rate * (t.min(*end) - start).max(0.0),
            Signal::Sine {
                amplitude,
                frequency,
                start,
            } => {
                if t >= *start {
                    amplitude * (2.0 * std::f64::consts::PI * frequency * (t - start)).sin()
                } else {
                    0.0
                }
            }
            Signal::Table(table) => table.value(t),
        }
    }

    /// The slope d/dt at `t` (right-continuous like the value; zero for the pulse and step).
    pub fn derivative(&self, t: f64) -> f64 {
        match self {
            Signal::Zero | Signal::Pulse { .. } | Signal::Step { .. } => 0.0,
            Signal::Ramp { rate, start, end } => {
                if t >= *start && t < *end {
                    *rate
                } else {
                    0.0
                }
            }
            Signal::Sine {
                amplitude,
                frequency,
                start,
            } => {
                if t >= *start {
                    let w = 2.0 * std::f64::consts::PI * frequency;
                    amplitude * w * (w * (t - start)).cos()
                } else {
                    0.0
                }
            }
            Signal::Table(table) => {
                let (ts, vs) = (&table.times, &table.values);
                let n = ts.len();
                if n < 2 || t < ts[0] || t >= ts[n - 1] {
                    return 0.0;
                }
                let i = ts.partition_point(|&x| x <= t);
                (vs[i] - vs[i - 1]) / (ts[i] - ts[i - 1])
            }
        }
    }

    /// The first time after `after` where the signal or its slope jumps; integrators stop there.
    pub fn next_breakpoint(&self, after: f64) -> Option<f64> {
        let first_after = |times: &[f64]| times.iter().copied().find(|&b| b > after);
        match self {
            Signal::Zero => None,
            Signal::Pulse { start, duration, .. } => first_after(&[*start, start + duration]),
            Signal::Step { start, .. } | Signal::Sine { start, .. } => first_after(&[*start]),
            Signal::Ramp { start, end, .. } => first_after(&[*start, *end]).filter(|b| b.is_finite()),
            Signal::Table(t) => t.times.get(t.times.partition_point(|&x| x <= after)).copied(),
        }
    }

    /// The signal multiplied by `k` (e.g. `-1` for the mirror image).
    pub fn scaled(&self, k: f64) -> Self {
        match self {
            Signal::Zero => Signal::Zero,
            Signal::Pulse {
                amplitude,
                start,
                duration,
            } => Signal::Pulse {
                amplitude: k * amplitude,
                start: *start,
                duration: *duration,
            },
            Signal::Step { amplitude, start } => Signal::Step {
                amplitude: k * amplitude,
                start: *start,
            },
            Signal::Ramp { rate, start, end } => Signal::Ramp {
                rate: k * rate,
                start: *start,
                end: *end,
            },
            Signal::Sine {
                amplitude,
                frequency,
                start,
            } => Signal::Sine {
                amplitude: k * amplitude,
                frequency: *frequency,
                start: *start,
            },
            Signal::Table(t) => Signal::Table(Table {
                times: t.times.clone(),
                values: t.values.iter().map(|v| k * v).collect(),
            }),
        }
    }

    /// Checks that the signal's numbers are finite and its times sensible.
    pub fn validate(&self, name: &str) -> Result<()> {
        let bad = |message: String| {
            Err(Error::Signal {
                source_name: name.to_string(),
                message,
            })
        };
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match self {
            Signal::Zero | Signal::Table(_) => Ok(()),
            Signal::Pulse {
                amplitude,
                start,
                duration,
            } => {
                if !finite(&[*amplitude, *start, *duration]) || *duration <= 0.0 || *start < 0.0 {
                    bad(format!(
                        "pulse amplitude {} N m, start {} s, duration {} s: expected finite numbers, start >= 0 \
                         and duration > 0",
                        Num(*amplitude),
                        Num(*start),
                        Num(*duration)
                    ))
                } else {
                    Ok(())
                }
            }
            Signal::Step { amplitude, start } => {
                if !finite(&[*amplitude, *start]) || *start < 0.0 {
                    bad(format!(
                        "step amplitude {} N m, start {} s: expected finite numbers, start >= 0",
                        Num(*amplitude),
                        Num(*start)
                    ))
                } else {
                    Ok(())
                }
            }
            Signal::Ramp { rate, start, end } => {
                if !rate.is_finite() {
                    bad(format!("ramp rate {} N m/s: expected a finite rate", Num(*rate)))
                } else if !start.is_finite() || *start < 0.0 || end.is_nan() || *end <= *start {
                    bad(format!(
                        "ramp start {} s, end {} s (start plus the ramp's length): expected 0 <= start < end",
                        Num(*start),
                        Num(*end)
                    ))
                } else {
                    Ok(())
                }
            }
            Signal::Sine {
                amplitude,
                frequency,
                start,
            } => {
                if !finite(&[*amplitude, *frequency, *start]) || *frequency <= 0.0 || *start < 0.0 {
                    bad(format!(
                        "sine amplitude {} N m, frequency {} Hz, start {} s: expected finite numbers, frequency > \
                         0, start >= 0",
                        Num(*amplitude),
                        Num(*frequency),
                        Num(*start)
                    ))
                } else {
                    Ok(())
                }
            }
        }
    }
}

/// The open-loop inputs of a model: one signal per port. Defaults: all zero (the paper's
/// T_dr = 0, F_r = 0).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Inputs {
    /// Motor driving torque T_em(t) [N m].
    pub motor_torque: Signal,
    /// Driver's torque on the steering wheel T_dr(t) [N m] (EPS, HWA).
    pub driver_torque: Signal,
    /// Rack force on the tie rods F_r(t) [N] (EPS, RWA).
    pub rack_force: Signal,
}

impl Inputs {
    /// Only a motor torque; T_dr = 0, F_r = 0.
    pub fn motor(motor_torque: Signal) -> Self {
        Self {
            motor_torque,
            ..Self::default()
        }
    }

    /// All inputs multiplied by `k` (`-1` gives the mirror image).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            motor_torque: self.motor_torque.scaled(k),
            driver_torque: self.driver_torque.scaled(k),
            rack_force: self.rack_force.scaled(k),
        }
    }

    /// The first time after `after` where one of the signals jumps or kinks.
    pub fn next_breakpoint(&self, after: f64) -> Option<f64> {
        Port::ALL
            .into_iter()
            .filter_map(|p| self.signal(p).next_breakpoint(after))
            .min_by(f64::total_cmp)
    }

    /// The signal at `port` (zero at a port that is not one of the open-loop three).
    pub fn signal(&self, port: Port) -> &Signal {
        match port {
            Port::MotorTorque => &self.motor_torque,
            Port::DriverTorque => &self.driver_torque,
            Port::RackForce => &self.rack_force,
            // The open-loop signals drive the three open-loop ports; the others stay at zero.
            _ => &NO_SIGNAL,
        }
    }
}

/// The signal of a port that [`Inputs`] does not drive.
static NO_SIGNAL: Signal = Signal::Zero;

impl<U: PortValues> InputSource<U> for Inputs {
    #[inline(always)]
    fn value(&self, t: f64) -> U {
        U::from_fn(|p| self.signal(p).value(t))
    }

    fn slope(&self, t: f64) -> U {
        U::from_fn(|p| self.signal(p).derivative(t))
    }

    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        Inputs::next_breakpoint(self, after)
    }

    fn foreign_port(&self, ports: &[Port]) -> Option<Port> {
        Port::ALL
            .into_iter()
            .find(|p| !ports.contains(p) && *self.signal(*p) != Signal::Zero)
    }
}
