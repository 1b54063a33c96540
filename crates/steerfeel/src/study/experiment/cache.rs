//! The HWA runs of one experiment by amplitude, reused across the window iterations.

use steerfeel_core::{Hwa, Sampling, SolverConfig};

use super::hwa_trajectory;
use crate::error::Result;
use crate::io::Parameters;
use crate::run::Trajectory;

/// Simulations of the HWA by amplitude, reused across the fixed-point iterations: each run is
/// kept with its steering wheel angle column (the surrogate's node values).
pub(super) struct Cache<'a> {
    pub params: &'a Parameters,
    pub solver: SolverConfig,
    pub sampling: Sampling,
    pub runs: Vec<Run>,
}

pub(super) struct Run {
    pub amplitude: f64,
    pub trajectory: Trajectory,
    /// The steering wheel angle column of `trajectory`.
    pub angle: Vec<f64>,
}

impl Run {
    /// A run and its angle column.
    pub fn new(amplitude: f64, trajectory: Trajectory) -> Self {
        let angle = trajectory.column(Hwa::STEERING_WHEEL_ANGLE);
        Self {
            amplitude,
            trajectory,
            angle,
        }
    }
}

impl Cache<'_> {
    /// The run of `amplitude`, simulated now if it was not yet.
    pub fn get(&mut self, amplitude: f64) -> Result<&Run> {
        if let Some(i) = self.runs.iter().position(|r| r.amplitude == amplitude) {
            return Ok(&self.runs[i]);
        }
        let t = hwa_trajectory(self.params, amplitude, &self.solver, self.sampling)?;
        self.runs.push(Run::new(amplitude, t));
        Ok(self.runs.last().expect("pushed"))
    }
}
