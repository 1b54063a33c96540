//! Filling a model's input ports over time: [`InputSource`] and the ways the core gives —
//! values held over a step ([`Held`]), interpolated linearly across it ([`Linear`]), or any
//! function of time ([`FromFn`]). Open-loop signals (pulse, step, table, ...) are another, in the
//! `steerfeel` crate; a controller or another model is another.
//!
//! Inputs are right-continuous: a source that jumps at a breakpoint takes its new value there.
//! Integrators stop on every breakpoint and evaluate the last stage of a step just below its end,
//! so a step only ever sees one smooth piece of its inputs.

use crate::ports::{Port, PortValues};

/// The values of a model's input ports as functions of time.
pub trait InputSource<U: PortValues> {
    /// The values at time `t`.
    fn value(&self, t: f64) -> U;

    /// The slopes `du/dt` at `t` (for the Rosenbrock solver). Default: zero.
    fn slope(&self, _t: f64) -> U {
        U::default()
    }

    /// The first time after `after` where a value or a slope jumps, if there is one; integrators
    /// stop there. Default: none.
    fn next_breakpoint(&self, _after: f64) -> Option<f64> {
        None
    }

    /// A port this source drives (with anything but zero) that is not among `ports`, if there
    /// is one: the whole-run driver rejects such a source. Default: none (a source typed by the
    /// system's own ports cannot drive another).
    fn foreign_port(&self, _ports: &[Port]) -> Option<Port> {
        None
    }

    /// Whether whoever drives the run asked it to stop (a notebook's Ctrl-C, a master's cancel):
    /// the steppers ask before each step and return [`crate::CoreError::Stopped`] with the
    /// state of the last step kept. Default: never.
    #[inline(always)]
    fn stop_requested(&self) -> bool {
        false
    }
}

impl<U: PortValues, T: InputSource<U> + ?Sized> InputSource<U> for &T {
    #[inline(always)]
    fn value(&self, t: f64) -> U {
        (**self).value(t)
    }
    fn slope(&self, t: f64) -> U {
        (**self).slope(t)
    }
    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        (**self).next_breakpoint(after)
    }
    fn foreign_port(&self, ports: &[Port]) -> Option<Port> {
        (**self).foreign_port(ports)
    }
    #[inline(always)]
    fn stop_requested(&self) -> bool {
        (**self).stop_requested()
    }
}

/// Values held constant (a zero-order hold, as a controller or a co-simulation master gives them).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Held<U>(pub U);

impl<U: PortValues> InputSource<U> for Held<U> {
    #[inline(always)]
    fn value(&self, _t: f64) -> U {
        self.0
    }
}

/// Values interpolated linearly from `start` at `t0` to `end` at `t1`, held outside (a
/// first-order hold across one communication step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear<U> {
    /// Start of the ramp [s].
    pub t0: f64,
    /// The values at `t0`.
    pub start: U,
    /// End of the ramp [s] (> `t0`).
    pub t1: f64,
    /// The values at `t1`.
    pub end: U,
}

impl<U: PortValues> InputSource<U> for Linear<U> {
    #[inline(always)]
    fn value(&self, t: f64) -> U {
        let k = ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0);
        self.start.lerp(&self.end, k)
    }

    fn slope(&self, t: f64) -> U {
        if t < self.t0 || t >= self.t1 {
            return U::default();
        }
        let inv = 1.0 / (self.t1 - self.t0);
        U::from_fn(|p| (self.end.get(p).unwrap_or(0.0) - self.start.get(p).unwrap_or(0.0)) * inv)
    }

    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        [self.t0, self.t1].into_iter().find(|&b| b > after)
    }
}

/// Any function of time, e.g. a closure `|t| EpsPorts { motor_torque: 2.0 * t, ..Default::default() }`.
/// It must be smooth: it reports no breakpoints, and its slope is a forward difference.
#[derive(Debug, Clone, Copy)]
pub struct FromFn<F>(pub F);

impl<U: PortValues, F: Fn(f64) -> U> InputSource<U> for FromFn<F> {
    #[inline(always)]
    fn value(&self, t: f64) -> U {
        (self.0)(t)
    }

    fn slope(&self, t: f64) -> U {
        let h = 1e-7 * t.abs().max(1.0);
        let (a, b) = ((self.0)(t), (self.0)(t + h));
        U::from_fn(|p| (b.get(p).unwrap_or(0.0) - a.get(p).unwrap_or(0.0)) / h)
    }
}
