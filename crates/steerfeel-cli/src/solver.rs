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

/// The solver options. Without `--solver`, `--dt` alone selects RK4 and otherwise the default
/// is Dopri5; a step given to an adaptive solver, or tolerances given to RK4, are input errors.
#[derive(Debug, Clone, clap::Args)]
pub struct SolverArgs {
    /// The integrator [default: dopri5, or rk4 when only --dt is given].
    #[arg(long, value_enum)]
    pub solver: Option<SolverKind>,
    /// RK4 step [s] (--solver rk4 only) [default: 1e-5].
    #[arg(long)]
    pub dt: Option<f64>,
    /// Relative tolerance of the adaptive solvers (dopri5, rodas4) [default: 1e-6].
    #[arg(long)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive solvers [rad, m, rad/s, m/s] [default: 1e-8].
    #[arg(long)]
    pub atol: Option<f64>,
}

impl SolverArgs {
    /// Whether any solver option was given.
    pub fn any_given(&self) -> bool {
        self.solver.is_some() || self.dt.is_some() || self.rtol.is_some() || self.atol.is_some()
    }

    /// The library's solver configuration ([`steerfeel::solver_from_options`]: `--dt` alone selects
    /// RK4; mismatched options are input errors).
    pub fn config(&self) -> Result<SolverConfig> {
        let name = self.solver.map(|kind| match kind {
            SolverKind::Rk4 => "rk4",
            SolverKind::Dopri5 => "dopri5",
            SolverKind::Rodas4 => "rodas4",
        });
        Ok(steerfeel::solver_from_options(name, self.dt, self.rtol, self.atol, "--")?)
    }
}
