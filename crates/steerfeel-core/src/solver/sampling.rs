//! Which times a run reports ([`Sampling`]), the one sample-count rule, and the cursor the
//! steppers advance over the samples.

use crate::error::CoreError;
use crate::math;

/// Which times of a run from t = 0 are reported to the observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// End of the run [s].
    pub t_end: f64,
    /// Interval between reported samples [s]; samples at k * interval, the first at t = 0.
    pub interval: f64,
}

/// Number of samples `k` with `k * interval <= t` (t >= 0), with a relative allowance of 1e-12
/// (and 1e-9 of a sample) for round-off: the one rule for "how many samples up to t".
pub fn samples_up_to(t: f64, interval: f64) -> usize {
    math::floor(t / interval * (1.0 + 1e-12) + 1e-9) as usize + 1
}

/// Round-off slack at time `t`: two times closer than this are the same instant.
#[inline(always)]
pub(crate) fn slack(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

impl Sampling {
    /// Number of samples k * interval <= t_end ([`samples_up_to`]).
    pub fn count(&self) -> usize {
        samples_up_to(self.t_end, self.interval)
    }

    /// Time of sample `k`.
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.interval
    }

    /// Checks the sampling is usable.
    pub fn validate(&self) -> Result<(), CoreError> {
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(CoreError::InvalidSetting {
                name: "t_end",
                value: self.t_end,
                expected: "a finite time > 0 s",
            });
        }
        if !(self.interval.is_finite() && self.interval > 0.0 && self.interval <= self.t_end) {
            return Err(CoreError::InvalidSetting {
                name: "sample",
                value: self.interval,
                expected: "a finite interval > 0 s and <= t_end",
            });
        }
        Ok(())
    }
}

/// The samples still to report: sample `next` onwards, `count` in all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleCursor {
    sampling: Sampling,
    next: usize,
    count: usize,
}

impl SampleCursor {
    /// The samples of `sampling` after the first (the one at t = 0, reported by the caller).
    pub fn after_start(sampling: Sampling) -> Self {
        Self {
            sampling,
            next: 1,
            count: sampling.count(),
        }
    }

    /// No samples: a plain advance.
    pub fn none() -> Self {
        Self {
            sampling: Sampling {
                t_end: 1.0,
                interval: 1.0,
            },
            next: 0,
            count: 0,
        }
    }

    /// The next sample's index and time, if one is left.
    #[inline]
    pub fn peek(&self) -> Option<(usize, f64)> {
        (self.next < self.count).then(|| (self.next, self.sampling.time(self.next)))
    }

    /// Marks the next sample reported.
    #[inline]
    pub fn advance(&mut self) {
        self.next += 1;
    }
}
