//! The options of the amplitude search, shared by `steerfeel paper` and `steerfeel scaling`: the
//! solver, the sampling of Eq. 4.4, tau_HWA's fraction, the tolerance and the first horizon.

use anyhow::Result;
use steerfeel::{ExperimentConfig, Sampling, SolverChoice, SolverConfig};

use crate::limits::LimitArgs;
use crate::solver::SolverArgs;

/// The search options, flattened into each command that searches an amplitude.
#[derive(Debug, Clone, clap::Args)]
pub struct SearchArgs {
    /// The solver and its step or tolerances.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Interval between the samples the errors are computed on [s].
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-3)]
    pub sample: f64,
    /// Fraction of the settled angle defining tau_HWA (default 1 - 1/e = 0.6321; the paper
    /// prints 62.31 %, most likely a transposition).
    #[arg(long, allow_negative_numbers = true)]
    pub tau_fraction: Option<f64>,
    /// Accuracy of the best amplitude [N m].
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-4)]
    pub refine_tol: f64,
    /// Initial simulation length [s] (extended automatically when 5 tau_HWA needs more).
    #[arg(long, allow_negative_numbers = true, default_value_t = 5.5)]
    pub horizon: f64,
    /// The run-size limits, checked on the first horizon.
    #[command(flatten)]
    pub limits: LimitArgs,
}

impl SearchArgs {
    /// The experiment's configuration with these settings and the family `amplitudes` (the
    /// scaling study takes its settings from it: `ScalingConfig::from`); `--solver auto` is an
    /// input error here (see [`SolverArgs::config`]).
    pub fn experiment_config(&self, amplitudes: Vec<f64>) -> Result<ExperimentConfig> {
        self.config_with(self.solver.config()?, amplitudes)
    }

    /// The solver choice (`auto` included) and the experiment's configuration with its first
    /// solver ([`SolverChoice::first`]), for a command that runs one search.
    pub fn experiment_choice(&self, amplitudes: Vec<f64>) -> Result<(ExperimentConfig, SolverChoice)> {
        let choice = self.solver.choice()?;
        Ok((self.config_with(choice.first(), amplitudes)?, choice))
    }

    fn config_with(&self, solver: SolverConfig, amplitudes: Vec<f64>) -> Result<ExperimentConfig> {
        let defaults = ExperimentConfig::default();
        self.limits.check(
            &solver,
            Sampling {
                t_end: self.horizon,
                interval: self.sample,
            },
        )?;
        Ok(ExperimentConfig {
            amplitudes,
            solver,
            sample_interval: self.sample,
            tau_fraction: self.tau_fraction.unwrap_or(defaults.tau_fraction),
            refine_tolerance: self.refine_tol,
            horizon: self.horizon,
            criterion_pct: defaults.criterion_pct,
        })
    }
}
