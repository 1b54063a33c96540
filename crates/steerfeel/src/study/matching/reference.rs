//! The reference torque as an ECU receives it: the value to hold over each period, here the
//! mean of the given signal over `[t_k, t_k + h)` (what an EPS controller at the same rate
//! commands: a pulse or step whose edges lie on the period grid is reproduced exactly, a smooth
//! signal to second order in h), and the held HWA torque as an input source.

use steerfeel_core::{HwaPorts, InputSource};

use crate::input::{Signal, Table};

/// Three-point Gauss-Legendre nodes on [0, 1] and their weights: exact for polynomials up to
/// degree 5 (the ramp and table pieces are linear; a sine's error is `(2 pi f h)^6`-small).
const NODES: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// The mean of `signal` over `[a, b)`, split at its breakpoints.
pub fn interval_mean(signal: &Signal, a: f64, b: f64) -> f64 {
    let mut sum = 0.0;
    let mut lo = a;
    while lo < b {
        let hi = signal.next_breakpoint(lo).filter(|&t| t < b).unwrap_or(b);
        let w = hi - lo;
        sum += NODES.iter().map(|&(x, g)| g * signal.value(lo + x * w)).sum::<f64>() * w;
        lo = hi;
    }
    sum / (b - a)
}

/// The reference held over each of `count` periods of length `period` from t = 0.
pub fn sample_reference(signal: &Signal, period: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| interval_mean(signal, k as f64 * period, (k + 1) as f64 * period))
        .collect()
}

/// A torque held over each ECU period from t = 0 (the last value held after the end).
#[derive(Debug, Clone, PartialEq)]
pub struct HeldTorque {
    /// The ECU period h [s].
    pub period: f64,
    /// The value held over `[k h, (k + 1) h)` [N m].
    pub values: Vec<f64>,
}

/// The width of the vertical edge of each step in [`HeldTorque::corners`] [s]: a table needs
/// strictly increasing times, and an edge 1 ns wide changes the impulse by under 1e-9 of a
/// period's.
pub const EDGE_WIDTH: f64 = 1e-9;

impl HeldTorque {
    /// The end of the last period [s].
    pub fn end(&self) -> f64 {
        self.values.len() as f64 * self.period
    }

    /// The value at `t`.
    pub fn value_at(&self, t: f64) -> f64 {
        if self.values.is_empty() {
            return 0.0;
        }
        self.values[self.period_index(t).min(self.values.len() - 1)]
    }

    /// The index k of the period holding `t`: the largest k with `k h <= t`, compared with the
    /// very times [`InputSource::next_breakpoint`] reports (`k as f64 * h`), so a stage just
    /// below a breakpoint still reads the period before it.
    fn period_index(&self, t: f64) -> usize {
        let h = self.period;
        let mut k = (t / h).floor().max(0.0) as usize;
        while k > 0 && k as f64 * h > t {
            k -= 1;
        }
        while (k + 1) as f64 * h <= t {
            k += 1;
        }
        k
    }

    /// The held torque as piecewise-linear rows (t, value): each period's start and, one
    /// [`EDGE_WIDTH`] before the next period, its end; the last row at the end of the last period.
    pub fn corners(&self) -> (Vec<f64>, Vec<f64>) {
        let mut times = Vec::with_capacity(2 * self.values.len() + 1);
        let mut values = Vec::with_capacity(2 * self.values.len() + 1);
        for (k, &u) in self.values.iter().enumerate() {
            times.push(k as f64 * self.period);
            values.push(u);
            times.push((k + 1) as f64 * self.period - EDGE_WIDTH);
            values.push(u);
        }
        if let Some(&last) = self.values.last() {
            times.push(self.end());
            values.push(last);
        }
        (times, values)
    }

    /// The largest |value| [N m].
    pub fn peak(&self) -> f64 {
        self.values.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// The largest |u_(k+1) - u_k| / h, the slope of the staircase's steps read as one ECU
    /// period each (a held torque's own slope is zero or infinite) [N m/s]; the first step from
    /// rest counts.
    pub fn peak_rate(&self) -> f64 {
        let mut prev = 0.0;
        let mut peak = 0.0f64;
        for &u in &self.values {
            peak = peak.max((u - prev).abs() / self.period);
            prev = u;
        }
        peak
    }
}

impl InputSource<HwaPorts> for HeldTorque {
    fn value(&self, t: f64) -> HwaPorts {
        HwaPorts {
            motor_torque: self.value_at(t),
            driver_torque: 0.0,
        }
    }

    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        let k = self.period_index(after) + 1;
        (k < self.values.len()).then_some(k as f64 * self.period)
    }
}

/// A strategy's HWA torque command: held over each ECU period (the real-time strategies), or
/// piecewise linear between knots (the offline optimum).
#[derive(Debug, Clone, PartialEq)]
pub enum TorqueCommand {
    /// Held over each ECU period, as a zero-order hold.
    Held(HeldTorque),
    /// Piecewise linear between the rows of a table (t [s], T_em' [N m]), held after the last.
    PiecewiseLinear(Table),
}

impl TorqueCommand {
    /// The command as piecewise-linear rows (t, value), what `torque.csv` holds: a held torque's
    /// step corners ([`HeldTorque::corners`]) or the table's rows.
    pub fn corners(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            TorqueCommand::Held(h) => h.corners(),
            TorqueCommand::PiecewiseLinear(t) => (t.times().to_vec(), t.values().to_vec()),
        }
    }

    /// The held torque, if the command is one.
    pub fn held(&self) -> Option<&HeldTorque> {
        match self {
            TorqueCommand::Held(h) => Some(h),
            TorqueCommand::PiecewiseLinear(_) => None,
        }
    }

    /// The end of the command's last row or period [s].
    pub fn end(&self) -> f64 {
        match self {
            TorqueCommand::Held(h) => h.end(),
            TorqueCommand::PiecewiseLinear(t) => t.times().last().copied().unwrap_or(0.0),
        }
    }

    /// The largest |value| [N m].
    pub fn peak(&self) -> f64 {
        let (_, values) = self.corners();
        values.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// The largest |dT/dt| [N m/s]: a held torque's [`HeldTorque::peak_rate`]; a piecewise-linear
    /// one's steepest segment, its first value from rest and its jumps (edges [`EDGE_WIDTH`]
    /// wide) counted as steps over one ECU period `period`, as the held torques count theirs.
    pub fn peak_rate(&self, period: f64) -> f64 {
        match self {
            TorqueCommand::Held(h) => h.peak_rate(),
            TorqueCommand::PiecewiseLinear(t) => {
                let (times, values) = (t.times(), t.values());
                let first = values.first().map_or(0.0, |v| v.abs() / period);
                // A jump, written as an edge EDGE_WIDTH wide, counts as a step over one period.
                times
                    .windows(2)
                    .zip(values.windows(2))
                    .map(|(t, v)| {
                        let dt = t[1] - t[0];
                        (v[1] - v[0]).abs() / if dt <= 2.0 * EDGE_WIDTH { period } else { dt }
                    })
                    .fold(first, f64::max)
            }
        }
    }
}

impl InputSource<HwaPorts> for TorqueCommand {
    fn value(&self, t: f64) -> HwaPorts {
        match self {
            TorqueCommand::Held(h) => h.value(t),
            TorqueCommand::PiecewiseLinear(table) => HwaPorts {
                motor_torque: table.value(t),
                driver_torque: 0.0,
            },
        }
    }

    fn slope(&self, t: f64) -> HwaPorts {
        match self {
            TorqueCommand::Held(_) => HwaPorts::default(),
            TorqueCommand::PiecewiseLinear(table) => {
                // The slope of the segment holding t (right-continuous), 0 outside the rows.
                let (ts, vs) = (table.times(), table.values());
                let i = ts.partition_point(|&x| x <= t);
                let motor_torque = if i == 0 || i >= ts.len() {
                    0.0
                } else {
                    (vs[i] - vs[i - 1]) / (ts[i] - ts[i - 1])
                };
                HwaPorts {
                    motor_torque,
                    driver_torque: 0.0,
                }
            }
        }
    }

    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        match self {
            TorqueCommand::Held(h) => h.next_breakpoint(after),
            TorqueCommand::PiecewiseLinear(table) => {
                let times = table.times();
                times.get(times.partition_point(|&x| x <= after)).copied()
            }
        }
    }
}

/// The left limit of `signal` at `t`, its value just before (the end of a ramp over the period
/// that ends at `t`; a pulse's value before its falling edge).
pub fn value_before(signal: &Signal, t: f64) -> f64 {
    signal.value(t - EDGE_WIDTH * 1e-3)
}

/// The reference at each of `count` periods' two ends: `(T(t_k), T(t_(k+1)-))`, the ramp a
/// first-order hold commands over the period (continuous where the signal is; a jump on the
/// period grid falls between two periods).
pub fn sample_reference_ramps(signal: &Signal, period: f64, count: usize) -> Vec<(f64, f64)> {
    (0..count)
        .map(|k| {
            (
                signal.value(k as f64 * period),
                value_before(signal, (k + 1) as f64 * period),
            )
        })
        .collect()
}

/// The piecewise-linear torque of a first-order hold from the ramp ends `(a_k, b_k)` of each
/// period of length `period` from t = 0: a row `(t_k, a_k)` per period, and `(t_(k+1) - EDGE_WIDTH,
/// b_k)` where the next period starts elsewhere (a jump); the last value held after the end.
pub fn ramps_to_table(ramps: &[(f64, f64)], period: f64) -> crate::error::Result<Table> {
    let mut times = Vec::with_capacity(ramps.len() + 1);
    let mut values = Vec::with_capacity(ramps.len() + 1);
    for (k, &(a, b)) in ramps.iter().enumerate() {
        times.push(k as f64 * period);
        values.push(a);
        let next = ramps.get(k + 1).map(|r| r.0);
        if next != Some(b) {
            let end = (k + 1) as f64 * period;
            if next.is_some() {
                times.push(end - EDGE_WIDTH);
            } else {
                times.push(end);
            }
            values.push(b);
        }
    }
    Table::new(times, values, "first-order hold torque")
}
