//! The shared driver of the error-controlled solvers: pieces between input switch times, step-size
//! control, samples by dense output, divergence detection.
//!
//! Each piece `[a, b)` between switch times is integrated on its own: the last step is shortened to
//! end exactly on `b`, every stage of the piece is evaluated below `b` (right-continuous inputs),
//! and the next piece restarts with a fresh derivative and initial step. Steps are not clipped to
//! the sample times: samples inside a step come from the method's dense output.

use crate::error::{Error, Result};
use crate::rk4::{next_down, Sampling};
use crate::system::System;

/// Relative and absolute tolerances of an error-controlled solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance (per state variable, of its magnitude).
    pub rtol: f64,
    /// Absolute tolerance (SI units of each state variable).
    pub atol: f64,
}

impl Tolerances {
    /// Checks the tolerances are usable.
    pub fn validate(&self) -> Result<()> {
        if !(self.rtol.is_finite() && self.rtol >= 1e-14 && self.rtol < 1.0) {
            return Err(Error::InvalidSetting {
                name: "rtol".into(),
                value: self.rtol.to_string(),
                expected: "a relative tolerance in [1e-14, 1)".into(),
            });
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return Err(Error::InvalidSetting {
                name: "atol".into(),
                value: self.atol.to_string(),
                expected: "an absolute tolerance > 0".into(),
            });
        }
        Ok(())
    }
}

/// Counts of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (error too large, or a non-finite trial state).
    pub rejected: usize,
}

/// One error-controlled method, as seen by the driver.
pub(crate) trait Method<S: System<N>, const N: usize> {
    /// Order used in the step-size exponent (the lower order of the embedded pair, plus one).
    const Q: f64;
    /// PI controller weight of the previous error (0: plain I controller).
    const BETA: f64;
    /// Largest step growth factor.
    const GROW: f64;

    /// Attempts a step of size `h` from `(t, x)` with `f0 = f(t, x)`; stages are evaluated at
    /// times clamped to `t_cap`. Writes the new state into `x1` and returns the weighted RMS
    /// error estimate (non-finite if the trial blew up).
    #[allow(clippy::too_many_arguments)]
    fn attempt(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        t_cap: f64,
        x: &[f64; N],
        f0: &[f64; N],
        tol: &Tolerances,
        x1: &mut [f64; N],
    ) -> f64;

    /// The step was accepted: write `f(t1, x1)` into `f1` (FSAL methods copy their last stage).
    fn accept(&mut self, sys: &S, t1: f64, x1: &[f64; N], f1: &mut [f64; N]);

    /// Dense output at `theta` in `(0, 1)` of the last accepted step from `(x0, f0)` to `(x1, f1)`.
    #[allow(clippy::too_many_arguments)]
    fn dense(&self, theta: f64, h: f64, x0: &[f64; N], x1: &[f64; N], f0: &[f64; N], f1: &[f64; N], out: &mut [f64; N]);
}

/// Weighted RMS norm of an error vector: `sqrt(mean((e_i / (atol + rtol max(|x_i|, |y_i|)))^2))`.
#[inline(always)]
pub(crate) fn error_norm<const N: usize>(e: &[f64; N], x: &[f64; N], y: &[f64; N], tol: &Tolerances) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        let sc = tol.atol + tol.rtol * x[i].abs().max(y[i].abs());
        let r = e[i] / sc;
        s += r * r;
    }
    (s / N as f64).sqrt()
}

/// Hairer's initial step guess (explicit Euler probe), at most `h_max`.
#[allow(clippy::too_many_arguments)]
fn initial_step<S: System<N>, const N: usize>(
    sys: &S,
    t: f64,
    t_cap: f64,
    x: &[f64; N],
    f0: &[f64; N],
    tol: &Tolerances,
    order: f64,
    h_max: f64,
) -> f64 {
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..N {
        let sk = tol.atol + tol.rtol * x[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (x[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    let mut y = [0.0; N];
    for i in 0..N {
        y[i] = x[i] + h * f0[i];
    }
    let mut f1 = [0.0; N];
    sys.rhs((t + h).min(t_cap), &y, &mut f1);
    let mut der2 = 0.0;
    for i in 0..N {
        let sk = tol.atol + tol.rtol * x[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12.is_nan() || der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order)
    };
    (100.0 * h).min(h1).min(h_max)
}

fn first_non_finite<const N: usize>(x: &[f64; N]) -> Option<usize> {
    x.iter().position(|v| !v.is_finite())
}

/// Integrates `sys` from `x0` at t = 0 over `sampling` with `method`, calling `observe(k, t, x)`
/// at every sample. Returns the state at `t_end` and the step counts.
pub(crate) fn integrate<S: System<N>, M: Method<S, N>, const N: usize>(
    method: &mut M,
    sys: &S,
    tol: Tolerances,
    x0: [f64; N],
    sampling: Sampling,
    mut observe: impl FnMut(usize, f64, &[f64; N]),
) -> Result<([f64; N], SolverStats)> {
    sampling.validate()?;
    tol.validate()?;
    let names = sys.state_names();
    let t_end = sampling.t_end;
    let mut ends: Vec<f64> = sys
        .switch_times()
        .into_iter()
        .filter(|&s| s > 0.0 && s < t_end)
        .collect();
    ends.push(t_end);
    let n_samples = sampling.count();
    let diverged = |time: f64, h: f64, x: &[f64; N], fallback: usize| {
        let j = first_non_finite(x).unwrap_or(fallback);
        Error::Diverged {
            time,
            variable: names[j],
            value: if x[j].is_finite() { f64::NAN } else { x[j] },
            dt: h,
            suggested_dt: h / 10.0,
        }
    };
    let mut x = x0;
    if first_non_finite(&x).is_some() {
        return Err(diverged(0.0, 0.0, &x, 0));
    }
    observe(0, 0.0, &x);
    let mut stats = SolverStats::default();
    let mut next_sample = 1usize;
    let mut t = 0.0f64;
    let (mut f0, mut f1, mut x1, mut out) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    let expo = 1.0 / M::Q - 0.75 * M::BETA;
    for (piece, &b) in ends.iter().enumerate() {
        let is_switch = piece + 1 < ends.len();
        let t_cap = if is_switch { next_down(b) } else { b };
        let slack = 1e-12 * b.abs().max(1.0);
        if b - t <= slack {
            continue; // a switch within round-off of the previous one
        }
        sys.rhs(t, &x, &mut f0);
        if let Some(j) = first_non_finite(&f0) {
            return Err(diverged(t, 0.0, &f0, j));
        }
        let mut h = initial_step(sys, t, t_cap, &x, &f0, &tol, M::Q, b - t);
        let mut ln_err_old = 1e-4f64.ln();
        let mut rejected = false;
        while t < b {
            let mut last = false;
            if t + 1.01 * h >= b - slack {
                h = b - t;
                last = true;
            }
            let err = method.attempt(sys, t, h, t_cap, &x, &f0, &tol, &mut x1);
            if !(err.is_finite() && first_non_finite(&x1).is_none()) {
                stats.rejected += 1;
                if h <= 1e-14 * t.abs().max(1e-3) {
                    // Name the variable whose slope is not finite, if one is (an implicit solve
                    // spreads a NaN over the whole state), else the first non-finite one.
                    sys.rhs((t + h).min(t_cap), &x, &mut out);
                    if let Some(j) = first_non_finite(&out) {
                        return Err(diverged(t + h, h, &out, j));
                    }
                    return Err(diverged(t + h, h, &x1, 0));
                }
                h *= 0.1;
                rejected = true;
                continue;
            }
            if err <= 1.0 {
                stats.accepted += 1;
                let t1 = if last { b } else { t + h };
                method.accept(sys, t1.min(t_cap), &x1, &mut f1);
                if let Some(j) = first_non_finite(&f1) {
                    return Err(diverged(t1, h, &f1, j));
                }
                let tiny = 1e-12 * t1.abs().max(1.0);
                while next_sample < n_samples {
                    let ts = sampling.time(next_sample);
                    if ts > t1 + tiny {
                        break;
                    }
                    if ts >= t1 - tiny {
                        observe(next_sample, ts, &x1);
                    } else {
                        method.dense((ts - t) / h, h, &x, &x1, &f0, &f1, &mut out);
                        observe(next_sample, ts, &out);
                    }
                    next_sample += 1;
                }
                // PI step-size control (Hairer's DOPRI5 form; BETA = 0 is the I controller):
                // fac = err^expo / err_old^BETA / 0.9, by one ln and one exp.
                let ln_err = err.max(1e-10).ln();
                let fac = ((expo * ln_err - M::BETA * ln_err_old).exp() / 0.9).clamp(1.0 / M::GROW, 5.0);
                let mut h_new = h / fac;
                if rejected {
                    h_new = h_new.min(h);
                }
                ln_err_old = ln_err.max(1e-4f64.ln());
                rejected = false;
                x = x1;
                f0 = f1;
                t = t1;
                h = h_new;
            } else {
                stats.rejected += 1;
                if h <= 1e-14 * t.abs().max(1e-3) {
                    return Err(diverged(t + h, h, &x1, 0));
                }
                h /= (err.powf(1.0 / M::Q) / 0.9).min(5.0);
                rejected = true;
            }
        }
        t = b;
    }
    Ok((x, stats))
}
