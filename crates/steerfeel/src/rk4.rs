//! Classical fixed-step fourth-order Runge-Kutta (the paper's method) on `[f64; N]`.
//!
//! The run from 0 to `t_end` is cut at every sample time and every input switch time; each piece
//! is covered by equal steps no longer than `dt`, so RK4 never steps across a pulse edge and keeps
//! its fourth order. The step loop does not allocate.

use crate::error::{Error, Result};
use crate::system::System;

/// The largest float below `x` (`f64::next_down`, stable only since Rust 1.86; MSRV is 1.80).
pub(crate) fn next_down(x: f64) -> f64 {
    if x.is_nan() || x == f64::NEG_INFINITY {
        return x;
    }
    if x == 0.0 {
        return -f64::from_bits(1);
    }
    let bits = x.to_bits();
    f64::from_bits(if x > 0.0 { bits - 1 } else { bits + 1 })
}

/// The fixed-step RK4 integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// Largest step [s]. Default 1e-5 s.
    pub dt: f64,
}

impl Default for Rk4 {
    fn default() -> Self {
        Self { dt: 1e-5 }
    }
}

/// Which times of a run are reported to the observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// End of the run [s].
    pub t_end: f64,
    /// Interval between reported samples [s]; samples at k * interval, the first at t = 0.
    pub interval: f64,
}

impl Sampling {
    /// Number of samples k * interval <= t_end (with a 1e-9 relative allowance for round-off).
    pub fn count(&self) -> usize {
        (self.t_end / self.interval * (1.0 + 1e-12) + 1e-9).floor() as usize + 1
    }

    /// Time of sample `k`.
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.interval
    }

    /// Checks the sampling is usable.
    pub fn validate(&self) -> Result<()> {
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(Error::InvalidSetting {
                name: "t_end".into(),
                value: self.t_end.to_string(),
                expected: "a finite time > 0 s".into(),
            });
        }
        if !(self.interval.is_finite() && self.interval > 0.0 && self.interval <= self.t_end) {
            return Err(Error::InvalidSetting {
                name: "sample".into(),
                value: self.interval.to_string(),
                expected: format!("a finite interval > 0 s and <= t_end = {} s", self.t_end),
            });
        }
        Ok(())
    }
}

impl Rk4 {
    /// An integrator with step `dt`, checked to be finite and positive.
    pub fn new(dt: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidSetting {
                name: "dt".into(),
                value: dt.to_string(),
                expected: "a finite step > 0 s".into(),
            });
        }
        Ok(Self { dt })
    }

    /// One classical RK4 step of size `h` from `(t, x)`; `t_next` is where the last stage is
    /// evaluated (just below a switch time when the step ends on one).
    #[inline(always)]
    pub fn step<S: System<N>, const N: usize>(system: &S, t: f64, h: f64, t_next: f64, x: &mut [f64; N]) {
        let mut k1 = [0.0; N];
        let mut k2 = [0.0; N];
        let mut k3 = [0.0; N];
        let mut k4 = [0.0; N];
        let mut y = [0.0; N];
        system.rhs(t, x, &mut k1);
        for i in 0..N {
            y[i] = x[i] + 0.5 * h * k1[i];
        }
        system.rhs(t + 0.5 * h, &y, &mut k2);
        for i in 0..N {
            y[i] = x[i] + 0.5 * h * k2[i];
        }
        system.rhs(t + 0.5 * h, &y, &mut k3);
        for i in 0..N {
            y[i] = x[i] + h * k3[i];
        }
        system.rhs(t_next, &y, &mut k4);
        for i in 0..N {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }

    /// Integrates `system` from `x0` at t = 0 to `sampling.t_end`, calling `observe(k, t, x)` at
    /// every sample time `k * interval`. Returns the state at `t_end`.
    ///
    /// Stops with [`Error::Diverged`] at the first step whose state is not finite; the observer
    /// never sees a non-finite state.
    pub fn integrate<S: System<N>, const N: usize>(
        &self,
        system: &S,
        x0: [f64; N],
        sampling: Sampling,
        mut observe: impl FnMut(usize, f64, &[f64; N]),
    ) -> Result<[f64; N]> {
        sampling.validate()?;
        let names = system.state_names();
        let switches: Vec<f64> = system
            .switch_times()
            .into_iter()
            .filter(|&s| s > 0.0 && s < sampling.t_end)
            .collect();
        let n_samples = sampling.count();
        let mut x = x0;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(self.diverged(0.0, names[i], x[i]));
        }
        observe(0, 0.0, &x);
        let mut t = 0.0;
        let mut next_sample = 1usize;
        let mut next_switch = 0usize;
        loop {
            let sample_t = if next_sample < n_samples {
                sampling.time(next_sample)
            } else {
                sampling.t_end
            };
            let switch_t = switches.get(next_switch).copied().unwrap_or(f64::INFINITY);
            let (b, is_sample) = if switch_t < sample_t - 1e-12 * sample_t.max(1.0) {
                (switch_t, false)
            } else {
                if (switch_t - sample_t).abs() <= 1e-12 * sample_t.max(1.0) {
                    next_switch += 1; // the switch coincides with the sample
                }
                (sample_t, next_sample < n_samples)
            };
            let len = b - t;
            if len > 0.0 {
                let n = ((len / self.dt) * (1.0 - 1e-12)).ceil().max(1.0) as usize;
                let h = len / n as f64;
                for i in 0..n {
                    let t0 = t + i as f64 * h;
                    let last = i + 1 == n;
                    let t1 = if last { next_down(b) } else { t0 + h };
                    Self::step(system, t0, h, t1, &mut x);
                    if !x.iter().all(|v| v.is_finite()) {
                        let j = x.iter().position(|v| !v.is_finite()).expect("non-finite");
                        return Err(self.diverged(if last { b } else { t0 + h }, names[j], x[j]));
                    }
                }
            }
            t = b;
            if is_sample {
                observe(next_sample, t, &x);
                next_sample += 1;
            } else if switch_t <= b {
                next_switch += 1;
            }
            if next_sample >= n_samples && t >= sampling.t_end - 1e-12 * sampling.t_end.max(1.0) {
                break;
            }
        }
        Ok(x)
    }

    fn diverged(&self, time: f64, variable: &'static str, value: f64) -> Error {
        Error::Diverged {
            time,
            variable,
            value,
            dt: self.dt,
            suggested_dt: self.dt / 10.0,
        }
    }
}
