//! Sampled trajectories and the `simulate` entry point: any system, any input source, any solver,
//! from rest or a given state.

use steerfeel_core::{
    integrate, AnySimulator, EndStop, EndStopped, Eps, FrictionLaw, Hwa, InputSource, LuGreFriction, Rwa, Sampling,
    SolverConfig, System, SystemKind,
};

use crate::input::Inputs;
use crate::io::Parameters;

use crate::error::{Error, Result};

/// A sampled trajectory: a time column and one column per state variable (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    names: Vec<&'static str>,
    times: Vec<f64>,
    /// Row-major: `rows[k * width + i]` is variable `i` at sample `k`.
    rows: Vec<f64>,
}

impl Trajectory {
    /// A trajectory from its parts: `rows` holds `times.len()` rows of `names.len()` values
    /// (row-major), e.g. a measurement to compare a run with.
    pub fn new(names: Vec<&'static str>, times: Vec<f64>, rows: Vec<f64>) -> Result<Self> {
        if rows.len() != times.len() * names.len() {
            return Err(Error::InvalidSetting {
                name: "trajectory rows".into(),
                value: rows.len().to_string(),
                expected: format!(
                    "{} times x {} variables = {} values",
                    times.len(),
                    names.len(),
                    times.len() * names.len()
                ),
            });
        }
        Ok(Self { names, times, rows })
    }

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

/// Simulates `system` under `inputs` from rest (the zero state, the paper's initial condition)
/// with `solver`, recording every sample of `sampling`. See [`simulate_from`].
pub fn simulate<S: System<N>, I: InputSource<S::Input>, const N: usize>(
    system: &S,
    inputs: &I,
    solver: impl Into<SolverConfig>,
    sampling: Sampling,
) -> Result<Trajectory> {
    simulate_from(system, inputs, solver, [0.0; N], sampling)
}

/// Simulates `system` under `inputs` from the state `x0` at t = 0 with `solver`, recording every
/// sample of `sampling`: [`steerfeel_core::integrate`] on the solver's stepper (the same stepper
/// a stepwise caller advances), with the samples kept.
///
/// Inputs for a port the system does not have are an error ([`crate::Error::Stepping`]); a state that
/// turns non-finite stops the run with [`crate::Error::Diverged`].
pub fn simulate_from<S: System<N>, I: InputSource<S::Input>, const N: usize>(
    system: &S,
    inputs: &I,
    solver: impl Into<SolverConfig>,
    x0: [f64; N],
    sampling: Sampling,
) -> Result<Trajectory> {
    sampling.validate()?;
    let solver = solver.into();
    solver.validate()?;
    let n = sampling.count();
    let mut times = Vec::with_capacity(n);
    let mut rows = Vec::with_capacity(n * N);
    let mut stepper = solver.stepper::<N>();
    integrate(&mut stepper, system, inputs, x0, sampling, |_, t, x| {
        times.push(t);
        rows.extend_from_slice(x);
    })?;
    Ok(Trajectory {
        names: system.state_names().to_vec(),
        times,
        rows,
    })
}

/// Simulates the model of `kind` built from `params` under `inputs` from rest: the run-time
/// choice of [`simulate`] (inputs for a port the model lacks are an error), with the friction
/// law of `kind`'s worm contact (the LuGre models add the bristle deflection `z` as the last
/// column).
pub fn simulate_kind(
    kind: SystemKind,
    params: &Parameters,
    inputs: &Inputs,
    solver: impl Into<SolverConfig>,
    sampling: Sampling,
) -> Result<Trajectory> {
    let lugre = params.friction(kind).lugre;
    match (kind, params.friction_law(kind)) {
        (SystemKind::Eps, FrictionLaw::Tanh) => simulate(&Eps::new(*params.eps()), inputs, solver, sampling),
        (SystemKind::Hwa, FrictionLaw::Tanh) => simulate(&Hwa::new(*params.hwa()), inputs, solver, sampling),
        (SystemKind::Rwa, FrictionLaw::Tanh) => simulate(&Rwa::new(*params.rwa()), inputs, solver, sampling),
        (SystemKind::Eps, FrictionLaw::LuGre) => simulate(
            &Eps::with_friction(*params.eps(), LuGreFriction::new(&lugre)),
            inputs,
            solver,
            sampling,
        ),
        (SystemKind::Hwa, FrictionLaw::LuGre) => simulate(
            &Hwa::with_friction(*params.hwa(), LuGreFriction::new(&lugre)),
            inputs,
            solver,
            sampling,
        ),
        (SystemKind::Rwa, FrictionLaw::LuGre) => simulate(
            &Rwa::with_friction(*params.rwa(), LuGreFriction::new(&lugre)),
            inputs,
            solver,
            sampling,
        ),
    }
}

/// Simulates the model of `kind` (the EPS or the RWA: the models with a rack) built from `params`
/// with its friction law and the end stops `stop` on its rack ([`EndStopped`]), under `inputs`
/// from rest. The HWA has no rack: an [`Error::InvalidSetting`].
pub fn simulate_end_stopped(
    kind: SystemKind,
    params: &Parameters,
    stop: &EndStop,
    inputs: &Inputs,
    solver: impl Into<SolverConfig>,
    sampling: Sampling,
) -> Result<Trajectory> {
    let lugre = LuGreFriction::new(&params.friction(kind).lugre);
    match (kind, params.friction_law(kind)) {
        (SystemKind::Eps, FrictionLaw::Tanh) => simulate(
            &EndStopped::eps(Eps::new(*params.eps()), stop),
            inputs,
            solver,
            sampling,
        ),
        (SystemKind::Rwa, FrictionLaw::Tanh) => simulate(
            &EndStopped::rwa(Rwa::new(*params.rwa()), stop),
            inputs,
            solver,
            sampling,
        ),
        (SystemKind::Eps, FrictionLaw::LuGre) => simulate(
            &EndStopped::eps(Eps::with_friction(*params.eps(), lugre), stop),
            inputs,
            solver,
            sampling,
        ),
        (SystemKind::Rwa, FrictionLaw::LuGre) => simulate(
            &EndStopped::rwa(Rwa::with_friction(*params.rwa(), lugre), stop),
            inputs,
            solver,
            sampling,
        ),
        (SystemKind::Hwa, _) => Err(Error::InvalidSetting {
            name: "system".into(),
            value: kind.name().into(),
            expected: "eps or rwa: end stops are on a rack, and the HWA has none".into(),
        }),
    }
}

impl Parameters {
    /// The model of `kind` built from these parameters, with its friction law (tanh, Eq. 3.26,
    /// or LuGre and its bristle state), at rest at t = 0 with zero inputs, for stepping through
    /// [`steerfeel_core::DynSimulator`].
    pub fn simulator(&self, kind: SystemKind, solver: SolverConfig) -> AnySimulator {
        AnySimulator::with_friction(kind, self.eps(), self.hwa(), self.rwa(), self.friction(kind), solver)
    }
}
