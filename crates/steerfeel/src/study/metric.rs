//! The paper's error measures (Eqs. 4.2 to 4.4) and the time constant tau_HWA (section 4).
//!
//! Conventions, stated once: both trajectories are sampled at the same times (every 1 ms by
//! default). A sample where the reference angle is exactly zero (t = 0, from rest) has no
//! relative error and is left out of every mean; so is nothing else.

use steerfeel_core::interp;

use crate::error::Error;

/// The momentary relative error of Eq. 4.2 in percent, `|cand - ref| / |ref| * 100`;
/// `None` where the reference is exactly zero.
pub fn momentary_relative_error(reference: &[f64], candidate: &[f64]) -> Vec<Option<f64>> {
    reference
        .iter()
        .zip(candidate)
        .map(|(&r, &c)| (r != 0.0).then(|| ((c - r) / r).abs() * 100.0))
        .collect()
}

/// The mean relative error of Eq. 4.4 in percent over samples `range` (a half-open index range),
/// leaving out samples where the reference is exactly zero. `None` if no sample is left.
pub fn mean_relative_error(reference: &[f64], candidate: &[f64], range: std::ops::Range<usize>) -> Option<f64> {
    let mut sum = 0.0;
    let mut n = 0usize;
    for k in range {
        let r = reference[k];
        if r != 0.0 {
            sum += ((candidate[k] - r) / r).abs(); // Eq. 4.2 without the 100 %
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64 * 100.0) // Eq. 4.3 / 4.4
}

pub use steerfeel_core::samples_up_to;

/// The first time the sampled signal reaches `target` (with the signal's sign), interpolated
/// linearly between samples.
fn first_crossing(values: &[f64], interval: f64, target: f64) -> Option<f64> {
    let s = target.signum();
    let target = target.abs();
    let k = values.iter().position(|&v| s * v >= target)?;
    if k == 0 {
        return Some(0.0);
    }
    let (a, b) = (s * values[k - 1], s * values[k]);
    Some(((k - 1) as f64 + (target - a) / (b - a)) * interval)
}

/// How a time constant search ended without an answer.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeConstantFailure {
    /// The trajectory is too short: `5 tau` reached `needed` seconds.
    HorizonTooShort {
        /// The length of trajectory needed [s].
        needed: f64,
    },
    /// No answer exists (no motion, or no convergence): the reason.
    NotFound(String),
}

impl From<TimeConstantFailure> for Error {
    fn from(f: TimeConstantFailure) -> Self {
        Error::TimeConstant {
            reason: match f {
                TimeConstantFailure::HorizonTooShort { needed } => {
                    format!("the trajectory must reach at least t = {needed:.4} s (5 tau); extend the horizon")
                }
                TimeConstantFailure::NotFound(r) => r,
            },
        }
    }
}

/// The time constant as the paper defines tau_HWA: the first time the angle reaches `fraction`
/// of its value at `t = 5 tau`, solved as the fixed point `tau = g(tau)` by iteration from
/// `tau = t_last / 5`. Angles are sampled every `interval` from t = 0; values between samples are
/// interpolated linearly, so tau is not quantised to the sampling.
pub fn time_constant(angle: &[f64], interval: f64, fraction: f64) -> std::result::Result<f64, TimeConstantFailure> {
    if angle.len() < 2 {
        return Err(TimeConstantFailure::NotFound("fewer than two samples".into()));
    }
    let t_last = (angle.len() - 1) as f64 * interval;
    let mut tau = t_last / 5.0;
    for _ in 0..200 {
        let end = 5.0 * tau;
        if end > t_last * (1.0 + 1e-12) {
            return Err(TimeConstantFailure::HorizonTooShort { needed: end });
        }
        let settled = interp::uniform(angle, interval, end);
        if settled == 0.0 || !settled.is_finite() {
            return Err(TimeConstantFailure::NotFound(format!(
                "the angle at t = 5 tau = {end:.4} s is {settled}: the system does not move"
            )));
        }
        let next = first_crossing(angle, interval, fraction * settled).ok_or_else(|| {
            TimeConstantFailure::NotFound(format!("the angle never reaches {fraction} of its value at {end:.4} s"))
        })?;
        if next <= 0.0 {
            return Err(TimeConstantFailure::NotFound("the crossing is at t = 0".into()));
        }
        if (next - tau).abs() <= 1e-12 * tau.max(1e-9) {
            return Ok(next);
        }
        tau = next;
    }
    Err(TimeConstantFailure::NotFound(
        "the fixed-point iteration tau = g(tau) did not converge in 200 iterations".into(),
    ))
}

/// The fraction of the settled angle that defines the time constant: `1 - 1/e` (63.21 %).
///
/// The paper prints 62.31 %, most likely a transposition of 63.21 %; pass 0.6231 to use it.
pub const DEFAULT_TAU_FRACTION: f64 = 1.0 - 1.0 / std::f64::consts::E;
