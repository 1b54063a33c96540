//! The solver and search keywords every running function takes, turned into the library's
//! configurations by the command line's own rules (`steerfeel::solver_from_options`; the
//! defaults of `steerfeel::ExperimentConfig`).

use pyo3::prelude::*;
use steerfeel::{ExperimentConfig, ScalingConfig, SolverConfig};

use crate::errors::{bad_input, IntoPyResult};

/// The solver: ``solver`` names it (``"rk4"``, ``"dopri5"``, ``"rodas4"``); without a name,
/// ``dt`` alone selects RK4 and nothing selects the default Dopri5 (rtol 1e-6, atol 1e-8). A
/// step given to an adaptive solver, or tolerances to RK4, are errors (as on the command line).
pub fn solver(name: Option<&str>, dt: Option<f64>, rtol: Option<f64>, atol: Option<f64>) -> PyResult<SolverConfig> {
    steerfeel::solver_from_options(name, dt, rtol, atol, "").py()
}

/// Refuses an RK4 step longer than the sampling interval: RK4 steps from sample to sample, so a
/// longer `dt` would silently run with the interval instead. The error says both values.
pub fn check_step(solver: &SolverConfig, sample: f64) -> PyResult<()> {
    match solver.dt() {
        Some(dt) if dt > sample => Err(bad_input(format!(
            "dt = {dt} s is longer than sample = {sample} s: RK4 steps at most from one sample to \
             the next, so it would run with steps of {sample} s; expected dt <= sample (a smaller \
             dt, or a larger sample)"
        ))),
        _ => Ok(()),
    }
}

/// The settings of the amplitude search (the paper's experiment and the scaling coefficient),
/// as the keywords give them; `None` takes the library's default.
#[derive(Debug, Clone, Copy)]
pub struct SearchOptions {
    /// The solver.
    pub solver: SolverConfig,
    /// Interval between the samples of Eq. 4.4 [s].
    pub sample: Option<f64>,
    /// Fraction of the settled angle defining tau_HWA.
    pub tau_fraction: Option<f64>,
    /// Accuracy of the best amplitude [N m].
    pub refine_tol: Option<f64>,
    /// Initial run length [s].
    pub horizon: Option<f64>,
}

impl SearchOptions {
    /// The settings the keywords give, an RK4 step longer than the sampling interval (default
    /// 1 ms) refused ([`check_step`]).
    pub fn new(
        solver: SolverConfig,
        sample: Option<f64>,
        tau_fraction: Option<f64>,
        refine_tol: Option<f64>,
        horizon: Option<f64>,
    ) -> PyResult<Self> {
        check_step(&solver, sample.unwrap_or(ExperimentConfig::default().sample_interval))?;
        Ok(Self {
            solver,
            sample,
            tau_fraction,
            refine_tol,
            horizon,
        })
    }

    /// The experiment's configuration with these settings and the family `amplitudes`
    /// (default: the paper's 13).
    pub fn experiment(&self, amplitudes: Option<Vec<f64>>) -> ExperimentConfig {
        let d = ExperimentConfig::default();
        ExperimentConfig {
            amplitudes: amplitudes.unwrap_or(d.amplitudes),
            solver: self.solver,
            sample_interval: self.sample.unwrap_or(d.sample_interval),
            tau_fraction: self.tau_fraction.unwrap_or(d.tau_fraction),
            refine_tolerance: self.refine_tol.unwrap_or(d.refine_tolerance),
            horizon: self.horizon.unwrap_or(d.horizon),
            criterion_pct: d.criterion_pct,
        }
    }

    /// The scaling coefficient's configuration with these settings.
    pub fn scaling(&self) -> ScalingConfig {
        ScalingConfig::from(&self.experiment(Some(Vec::new())))
    }
}

/// A rayon pool of `threads` threads, or `None` for rayon's global pool (every core).
pub fn thread_pool(threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match threads {
        None => Ok(None),
        Some(0) => Err(bad_input(
            "threads = 0: expected at least 1 thread (or None for every core)",
        )),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Some)
            .map_err(|e| bad_input(format!("threads = {n}: cannot start the thread pool ({e})"))),
    }
}

/// Runs `f` in `pool` (or on the global pool).
pub fn in_pool<T: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}
