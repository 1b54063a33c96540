//! Sampled trajectories and the `simulate` entry point: any system, any input source, any solver,
//! from rest or a given state.

use steerfeel_core::{
    integrate, AnySimulator, EndStop, EndStopped, Eps, EpsPorts, FrictionLaw, FrictionModel, Hwa, HwaPorts,
    InputSource, LuGreFriction, Rwa, RwaPorts, Sampling, SolverConfig, System, SystemKind, TanhFriction,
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
    simulate_kind_from(kind, params, inputs, solver, None, sampling)
}

/// [`simulate_kind`] from the state `x0` at t = 0 (`None`: from rest, the zero state), one value
/// per state variable of the model of `kind` under its friction law, in its state order (the
/// trajectory's [`Trajectory::names`]; with LuGre the bristle deflection `z` last), under any
/// source of the three models' inputs (an [`Inputs`], or a caller's wrapper of one). A wrong
/// length is an error ([`crate::Error::Stepping`]), a non-finite value a divergence at t = 0.
pub fn simulate_kind_from<I>(
    kind: SystemKind,
    params: &Parameters,
    inputs: &I,
    solver: impl Into<SolverConfig>,
    x0: Option<&[f64]>,
    sampling: Sampling,
) -> Result<Trajectory>
where
    I: InputSource<EpsPorts> + InputSource<HwaPorts> + InputSource<RwaPorts>,
{
    let solver = solver.into();
    let friction = params.friction(kind);
    match friction.law {
        FrictionLaw::Tanh => simulate_with::<_, _, 10, 8, 8>(kind, params, TanhFriction, inputs, solver, x0, sampling),
        FrictionLaw::LuGre => {
            let law = LuGreFriction::new(&friction.lugre);
            simulate_with::<_, _, 11, 9, 9>(kind, params, law, inputs, solver, x0, sampling)
        }
    }
}

/// The initial state `x0` as an array of the model's `N` states (`None`: the zero state).
fn initial_state<const N: usize>(x0: Option<&[f64]>) -> Result<[f64; N]> {
    match x0 {
        None => Ok([0.0; N]),
        Some(x) => x.try_into().map_err(|_| {
            Error::from(steerfeel_core::CoreError::Length {
                what: "initial state x0",
                expected: N,
                got: x.len(),
            })
        }),
    }
}

/// [`simulate_kind_from`] under the friction law `friction` (`E`, `H`, `R`: the EPS's, the
/// HWA's and the RWA's numbers of states under it).
#[allow(clippy::too_many_arguments)]
fn simulate_with<F, I, const E: usize, const H: usize, const R: usize>(
    kind: SystemKind,
    params: &Parameters,
    friction: F,
    inputs: &I,
    solver: SolverConfig,
    x0: Option<&[f64]>,
    sampling: Sampling,
) -> Result<Trajectory>
where
    F: FrictionModel,
    I: InputSource<EpsPorts> + InputSource<HwaPorts> + InputSource<RwaPorts>,
    Eps<F>: System<E, Input = EpsPorts>,
    Hwa<F>: System<H, Input = HwaPorts>,
    Rwa<F>: System<R, Input = RwaPorts>,
{
    match kind {
        SystemKind::Eps => {
            let model = Eps::with_friction(*params.eps(), friction);
            simulate_from(&model, inputs, solver, initial_state(x0)?, sampling)
        }
        SystemKind::Hwa => {
            let model = Hwa::with_friction(*params.hwa(), friction);
            simulate_from(&model, inputs, solver, initial_state(x0)?, sampling)
        }
        SystemKind::Rwa => {
            let model = Rwa::with_friction(*params.rwa(), friction);
            simulate_from(&model, inputs, solver, initial_state(x0)?, sampling)
        }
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
    let solver = solver.into();
    let friction = params.friction(kind);
    match friction.law {
        FrictionLaw::Tanh => end_stopped_with::<_, 10, 8>(kind, params, TanhFriction, stop, inputs, solver, sampling),
        FrictionLaw::LuGre => {
            let law = LuGreFriction::new(&friction.lugre);
            end_stopped_with::<_, 11, 9>(kind, params, law, stop, inputs, solver, sampling)
        }
    }
}

/// [`simulate_end_stopped`] under the friction law `friction` (`E`, `R`: the EPS's and the
/// RWA's numbers of states under it).
fn end_stopped_with<F, const E: usize, const R: usize>(
    kind: SystemKind,
    params: &Parameters,
    friction: F,
    stop: &EndStop,
    inputs: &Inputs,
    solver: SolverConfig,
    sampling: Sampling,
) -> Result<Trajectory>
where
    F: FrictionModel,
    Eps<F>: System<E, Input = EpsPorts>,
    Rwa<F>: System<R, Input = RwaPorts>,
{
    match kind {
        SystemKind::Eps => {
            let model = EndStopped::eps(Eps::with_friction(*params.eps(), friction), stop);
            simulate(&model, inputs, solver, sampling)
        }
        SystemKind::Rwa => {
            let model = EndStopped::rwa(Rwa::with_friction(*params.rwa(), friction), stop);
            simulate(&model, inputs, solver, sampling)
        }
        SystemKind::Hwa => Err(Error::InvalidSetting {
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
