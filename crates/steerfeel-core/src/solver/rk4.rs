//! Classical fixed-step fourth-order Runge-Kutta (the paper's method) on `[f64; N]`.
//!
//! Each advance is cut at every sample time inside it; each cut is covered by equal steps no
//! longer than `dt`, so RK4 never steps across an input breakpoint (the driver stops on those)
//! and keeps its fourth order. The step loop does not allocate.

use crate::error::CoreError;
use crate::input::InputSource;
use crate::math;
use crate::solver::sampling::slack;
use crate::solver::{check_forward, first_non_finite, held_state_accessors, SampleCursor, SolverStats, Stepper};
use crate::system::System;

/// The fixed-step RK4 solver's settings.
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

impl Rk4 {
    /// RK4 with step `dt`, checked to be finite and positive.
    pub fn new(dt: f64) -> Result<Self, CoreError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(CoreError::InvalidSetting {
                name: "dt",
                value: dt,
                expected: "a finite step > 0 s",
            });
        }
        Ok(Self { dt })
    }

    /// A stepper with these settings, at rest at t = 0.
    pub fn stepper<const N: usize>(&self) -> Rk4Stepper<N> {
        Rk4Stepper {
            dt: self.dt,
            t: 0.0,
            x: [0.0; N],
            stats: SolverStats::default(),
        }
    }

    /// One classical RK4 step of size `h` from `(t, x)`; `t_last` is where the last stage is
    /// evaluated (just below the end of a smooth piece when the step ends on one).
    #[inline(always)]
    pub fn step<S: System<N>, I: InputSource<S::Input>, const N: usize>(
        system: &S,
        input: &I,
        t: f64,
        h: f64,
        t_last: f64,
        x: &mut [f64; N],
    ) {
        let mut k1 = [0.0; N];
        let mut k2 = [0.0; N];
        let mut k3 = [0.0; N];
        let mut k4 = [0.0; N];
        let mut y = [0.0; N];
        let t_mid = t + 0.5 * h;
        let u_mid = input.value(t_mid);
        system.rhs(t, x, &input.value(t), &mut k1);
        for i in 0..N {
            y[i] = x[i] + 0.5 * h * k1[i];
        }
        system.rhs(t_mid, &y, &u_mid, &mut k2);
        for i in 0..N {
            y[i] = x[i] + 0.5 * h * k2[i];
        }
        system.rhs(t_mid, &y, &u_mid, &mut k3);
        for i in 0..N {
            y[i] = x[i] + h * k3[i];
        }
        system.rhs(t_last, &y, &input.value(t_last), &mut k4);
        for i in 0..N {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }
}

/// RK4 holding a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Stepper<const N: usize> {
    dt: f64,
    t: f64,
    x: [f64; N],
    stats: SolverStats,
}

impl<const N: usize> Rk4Stepper<N> {
    /// Equal steps no longer than `dt` from the held time to `end`.
    fn run_to<S: System<N>, I: InputSource<S::Input>>(
        &mut self,
        system: &S,
        input: &I,
        end: f64,
    ) -> Result<(), CoreError> {
        let len = end - self.t;
        if len > 0.0 {
            let n = math::ceil((len / self.dt) * (1.0 - 1e-12)).max(1.0) as usize;
            let h = len / n as f64;
            let mut x = self.x;
            for i in 0..n {
                let t0 = self.t + i as f64 * h;
                let last = i + 1 == n;
                let t1 = if last { end.next_down() } else { t0 + h };
                Rk4::step(system, input, t0, h, t1, &mut x);
                if let Some(j) = first_non_finite(&x) {
                    return Err(CoreError::Diverged {
                        time: if last { end } else { t0 + h },
                        variable: system.state_names()[j],
                        value: x[j],
                        step: h,
                    });
                }
                self.stats.accepted += 1;
            }
            self.x = x;
        }
        self.t = end;
        Ok(())
    }
}

impl<const N: usize> Stepper<N> for Rk4Stepper<N> {
    held_state_accessors!();

    fn advance_sampled<S, I, F>(
        &mut self,
        system: &S,
        input: &I,
        t_next: f64,
        samples: &mut SampleCursor,
        mut observe: F,
    ) -> Result<(), CoreError>
    where
        S: System<N>,
        I: InputSource<S::Input>,
        F: FnMut(usize, f64, &[f64; N]),
    {
        check_forward(self.t, t_next)?;
        loop {
            // Cut at the next sample inside the advance; a sample within round-off of its end
            // is reported with the end state.
            let (cut, sample) = match samples.peek() {
                Some((k, ts)) if ts < t_next - slack(ts) => (ts, Some((k, ts))),
                Some((k, ts)) if ts <= t_next + slack(ts) => (t_next, Some((k, ts))),
                _ => (t_next, None),
            };
            self.run_to(system, input, cut)?;
            if let Some((k, ts)) = sample {
                observe(k, ts, &self.x);
                samples.advance();
            }
            if cut == t_next {
                return Ok(());
            }
        }
    }
}
