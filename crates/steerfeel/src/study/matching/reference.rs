//! The reference torque as an ECU receives it: the value to hold over each period, here the
//! mean of the given signal over `[t_k, t_k + h)` (what an EPS controller at the same rate
//! commands: a pulse or step whose edges lie on the period grid is reproduced exactly, a smooth
//! signal to second order in h), and the held HWA torque as an input source.

use steerfeel_core::{HwaPorts, InputSource};

use crate::input::Signal;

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
