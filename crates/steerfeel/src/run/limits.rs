//! How large a run may be before it starts: the samples it will record and the fixed steps it
//! will take, checked against limits a user can raise, so that a mistyped `--t-end 1e9` or
//! `--dt 1e-12` is refused with the figure instead of exhausting memory or running for days.
//! (Adaptive solvers are bounded while they run, by their step budget: [`crate::MIN_MEAN_STEP`].)

use steerfeel_core::{Sampling, SolverConfig};

use crate::error::{Error, Result};

/// The limits a run is checked against before it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunLimits {
    /// Most samples one run may record (rows of a trajectory). Default 10 000 000: 5 000 s at
    /// the default 1 ms, about 0.5 GB of positions and velocities in memory and 1 GB of CSV.
    pub max_samples: u64,
    /// Most fixed (RK4) steps one run may take. Default 1 000 000 000: 1 000 s at dt = 1 us,
    /// about two minutes at 125 ns a step.
    pub max_steps: u64,
    /// Most points one scaling study may hold (each one search: an EPS run and a few HWA runs).
    /// Default 1 000 000: about six hours on two cores at 40 ms a point.
    pub max_points: u64,
    /// Most bootstrap draws (resamples times base samples) of the Sobol' indices' intervals.
    /// Default 100 000 000: 0.8 GB of drawn indices.
    pub max_draws: u64,
}

impl Default for RunLimits {
    fn default() -> Self {
        Self {
            max_samples: 10_000_000,
            max_steps: steerfeel_core::DEFAULT_MAX_FIXED_STEPS,
            max_points: 1_000_000,
            max_draws: 100_000_000,
        }
    }
}

impl RunLimits {
    /// Checks a run over `sampling` with `solver` against the limits: its sample count
    /// (`t_end / interval + 1`) and, for RK4, its step count (`t_end / dt`). `Error::TooLarge`
    /// names the figure, the limit and the setting that raises it.
    pub fn check(&self, solver: &SolverConfig, sampling: Sampling) -> Result<()> {
        let samples = sampling.t_end / sampling.interval + 1.0;
        if samples.is_nan() || samples > self.max_samples as f64 {
            return Err(Error::TooLarge {
                what: format!(
                    "{} s sampled every {} s",
                    steerfeel_core::Num(sampling.t_end),
                    steerfeel_core::Num(sampling.interval)
                ),
                needed: samples,
                unit: "samples",
                limit: self.max_samples as f64,
                setting: "max_samples",
            });
        }
        if let Some(dt) = solver.dt() {
            let steps = sampling.t_end / dt;
            if steps.is_nan() || steps > self.max_steps as f64 {
                return Err(Error::TooLarge {
                    what: format!(
                        "{} s at a fixed step of {} s",
                        steerfeel_core::Num(sampling.t_end),
                        steerfeel_core::Num(dt)
                    ),
                    needed: steps,
                    unit: "steps",
                    limit: self.max_steps as f64,
                    setting: "max_steps",
                });
            }
        }
        Ok(())
    }

    /// Checks a study of `points` points (`what` describes it, e.g. `1 factor x 4294967297
    /// values`) against [`RunLimits::max_points`]: `Error::TooLarge` with the figure.
    pub fn check_points(&self, what: String, points: f64) -> Result<()> {
        Self::check_count(what, points, "points", self.max_points, "max_points")
    }

    /// Checks a bootstrap of `resamples` resamples of `samples` base samples against
    /// [`RunLimits::max_draws`]: `Error::TooLarge` with the figure.
    pub fn check_draws(&self, resamples: usize, samples: usize) -> Result<()> {
        Self::check_count(
            format!("{resamples} bootstrap resamples of {samples} base samples"),
            resamples as f64 * samples as f64,
            "draws",
            self.max_draws,
            "max_draws",
        )
    }

    fn check_count(what: String, needed: f64, unit: &'static str, limit: u64, setting: &'static str) -> Result<()> {
        if needed.is_nan() || needed > limit as f64 {
            return Err(Error::TooLarge {
                what,
                needed,
                unit,
                limit: limit as f64,
                setting,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use steerfeel_core::Rk4;

    use super::*;

    #[test]
    fn runs_beyond_the_limits_are_refused_with_their_figures() {
        let limits = RunLimits::default();
        let rk4 = SolverConfig::Rk4(Rk4 { dt: 1e-5 });
        let ok = Sampling {
            t_end: 5.0,
            interval: 1e-3,
        };
        limits.check(&rk4, ok).unwrap();
        limits.check(&SolverConfig::DEFAULT, ok).unwrap();
        let long = Sampling {
            t_end: 1e9,
            interval: 1e-3,
        };
        let e = limits.check(&SolverConfig::DEFAULT, long).unwrap_err().to_string();
        assert!(e.contains("1e12 samples") && e.contains("limit of 1e7"), "{e}");
        let fine = SolverConfig::Rk4(Rk4 { dt: 1e-12 });
        let e = limits.check(&fine, ok).unwrap_err().to_string();
        assert!(e.contains("5e12 steps") && e.contains("max_steps"), "{e}");
        let nan = Sampling {
            t_end: f64::NAN,
            interval: 1e-3,
        };
        assert!(limits.check(&SolverConfig::DEFAULT, nan).is_err(), "NaN is no size");
    }

    #[test]
    fn studies_and_bootstraps_beyond_the_limits_are_refused_with_their_figures() {
        let limits = RunLimits::default();
        limits.check_points("a sweep".into(), 90.0).unwrap();
        let e = limits
            .check_points("a sweep".into(), 4294967297.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("4.295e9 points") && e.contains("limit of 1e6"), "{e}");
        limits.check_draws(1000, 64).unwrap();
        let e = limits.check_draws(1 << 20, 1 << 16).unwrap_err().to_string();
        assert!(e.contains("6.872e10 draws") && e.contains("limit of 1e8"), "{e}");
    }
}
