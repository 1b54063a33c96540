//! `--max-samples`, `--max-steps`: the run-size limits ([`steerfeel::RunLimits`]) every command
//! that integrates checks before its first step, and the message that names the flag to raise.

use anyhow::Result;
use steerfeel::{RunLimits, Sampling, SolverConfig};

use crate::BadInput;

/// The limit options, flattened into each command that integrates.
#[derive(Debug, Clone, clap::Args)]
pub struct LimitArgs {
    /// Most samples one run may record; a longer or finer run is refused before it starts.
    #[arg(long, value_name = "N", default_value_t = RunLimits::default().max_samples)]
    pub max_samples: u64,
    /// Most fixed (RK4) steps one run may take; a longer run or a finer --dt is refused before it
    /// starts.
    #[arg(long, value_name = "N", default_value_t = RunLimits::default().max_steps)]
    pub max_steps: u64,
}

impl LimitArgs {
    /// Checks a run over `sampling` with `solver`: an input error naming the figure and the flag.
    /// Times that are no size at all (non-finite, or an interval <= 0) pass: the command's own
    /// validation names them by their option.
    pub fn check(&self, solver: &SolverConfig, sampling: Sampling) -> Result<()> {
        if !(sampling.interval.is_finite() && sampling.interval > 0.0 && sampling.t_end.is_finite()) {
            return Ok(());
        }
        let limits = RunLimits {
            max_samples: self.max_samples,
            max_steps: self.max_steps,
            ..RunLimits::default()
        };
        limits.check(solver, sampling).map_err(|e| {
            let flag = match &e {
                steerfeel::Error::TooLarge {
                    setting: "max_steps", ..
                } => "--max-steps",
                _ => "--max-samples",
            };
            BadInput(format!("{e}: check the times, or raise {flag} if you mean it")).into()
        })
    }
}
