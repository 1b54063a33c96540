//! Sampled trajectories and the `simulate` entry point (zero initial state, any solver, samples).

use crate::error::Result;
use crate::rk4::Sampling;
use crate::solver::Integrator;
use crate::system::System;

/// A sampled trajectory: a time column and one column per state variable (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    names: Vec<&'static str>,
    times: Vec<f64>,
    /// Row-major: `rows[k * width + i]` is variable `i` at sample `k`.
    rows: Vec<f64>,
}

impl Trajectory {
    /// The state variable names, in column order.
    pub fn names(&self) -> &[&'static str] {
        &self.names
    }

    /// Sample times [s].
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Number of state variables.
    pub fn width(&self) -> usize {
        self.names.len()
    }

    /// The state at sample `k`.
    pub fn row(&self, k: usize) -> &[f64] {
        let w = self.width();
        &self.rows[k * w..(k + 1) * w]
    }

    /// Column `i` as a vector.
    pub fn column(&self, i: usize) -> Vec<f64> {
        (0..self.len()).map(|k| self.rows[k * self.width() + i]).collect()
    }

    /// The column of the variable called `name`, if there is one.
    pub fn column_named(&self, name: &str) -> Option<Vec<f64>> {
        self.names.iter().position(|n| *n == name).map(|i| self.column(i))
    }
}

/// Simulates `system` from rest (zero state, the paper's initial condition) with `solver` (an
/// [`crate::Rk4`], [`crate::Dopri5`], [`crate::Rodas4`] or a [`crate::SolverConfig`]),
/// recording every sample of `sampling`.
pub fn simulate<S: System<N>, I: Integrator<S, N>, const N: usize>(
    system: &S,
    solver: &I,
    sampling: Sampling,
) -> Result<Trajectory> {
    sampling.validate()?;
    let n = sampling.count();
    let mut times = Vec::with_capacity(n);
    let mut rows = Vec::with_capacity(n * N);
    solver.solve(system, [0.0; N], sampling, |_, t, x| {
        times.push(t);
        rows.extend_from_slice(x);
    })?;
    Ok(Trajectory {
        names: system.state_names().to_vec(),
        times,
        rows,
    })
}
