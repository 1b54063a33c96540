//! `--solver`, `--dt`, `--rtol`, `--atol`: the solver options shared by every command that integrates.

use anyhow::Result;
use clap::ValueEnum;
use steerfeel::SolverConfig;

/// The solver names of `--solver`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverKind {
    /// The paper's fixed-step classical RK4 (step --dt).
    Rk4,
    /// Dormand-Prince 5(4), explicit, error-controlled (--rtol, --atol); the default.
    Dopri5,
    /// Rodas4, stiff Rosenbrock with the analytic Jacobian (--rtol, --atol).
    Rodas4,
}

/// The solver options.
#[derive(Debug, Clone, clap::Args)]
pub struct SolverArgs {
    /// The integrator.
    #[arg(long, value_enum, default_value = "dopri5")]
    pub solver: SolverKind,
    /// RK4 step [s] (--solver rk4 only).
    #[arg(long, default_value_t = 1e-5)]
    pub dt: f64,
    /// Relative tolerance of the adaptive solvers (dopri5, rodas4).
    #[arg(long, default_value_t = SolverConfig::DEFAULT_RTOL)]
    pub rtol: f64,
    /// Absolute tolerance of the adaptive solvers [rad, m, rad/s, m/s].
    #[arg(long, default_value_t = SolverConfig::DEFAULT_ATOL)]
    pub atol: f64,
}

impl SolverArgs {
    /// The library's solver configuration.
    pub fn config(&self) -> Result<SolverConfig> {
        let name = match self.solver {
            SolverKind::Rk4 => "rk4",
            SolverKind::Dopri5 => "dopri5",
            SolverKind::Rodas4 => "rodas4",
        };
        Ok(SolverConfig::from_name(name, self.dt, self.rtol, self.atol)?)
    }
}
