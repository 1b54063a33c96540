//! The model's outputs at a bench log's rows and their sensitivities to the free parameters, by
//! the forward sensitivity equations integrated with the state.
//!
//! With `x' = f(x, u; p)` and `s_j = dx / d ln p_j`, the sensitivities obey
//! `s_j' = J(x) s_j + d f / d ln p_j`, `s_j(0) = 0` (the log starts from rest whatever the
//! parameters). `J` is the model's analytic Jacobian ([`System::jacobian`]); `d f / d ln p_j` is
//! a central difference of the model's right-hand side between the models built at
//! `p_j e^{+-h}` ([`LOG_STEP`]): two evaluations per parameter and state, accurate to about
//! 1e-10 relative (the right-hand side is smooth in every parameter), far cheaper than
//! differentiating each parameter's place in the rows by hand. State and sensitivities are one
//! augmented system of `N (1 + MAX_FREE)` states stepped by Dopri5 under the log's inputs, its
//! error control over all of them, landing on every row of the log (the rows are the input
//! tables' breakpoints anyway). The outputs are linear in the state (an angle, a velocity, the
//! torsion bar torque `k_tb (theta_sw - theta_ww)`), so `dy/d ln p_j = C s_j + d y / d ln p_j`
//! at fixed state, the last term again a central difference (it is `y` itself for `k_tb`).

use steerfeel_core::{Dopri5, Eps, FrictionLaw, Hwa, LuGreFriction, Rwa, Stepper, System, SystemKind, Tolerances};

use super::data::{BenchLog, Output};
use crate::error::{Error, Result};
use crate::io::Parameters;

/// Most free parameters of one identification (the augmented system's size is fixed by it).
pub const MAX_FREE: usize = 12;

/// The step in `ln p` of the forward differences in a parameter: the truncation error (`h / 2`
/// of the second derivative) and the rounding (`1e-16 / h`) are both about 1e-8 to 1e-7.
pub const LOG_STEP: f64 = 1e-7;

/// A model that `identify` can fit: built from a parameter set, with its outputs.
pub(crate) trait BenchModel<const N: usize>: System<N> + Sized {
    /// The model of `params` (its friction law the type's: `evaluate` picks the type by the
    /// set's law).
    fn build(params: &Parameters) -> Self;
    /// The torsion bar torque at `x` [N m], for a model that has a torsion bar.
    fn torsion_bar(&self, x: &[f64; N]) -> Option<f64>;

    /// The value of `output` at the state `x`.
    fn output(&self, output: Output, x: &[f64; N]) -> f64 {
        match output {
            Output::State(i) => x[i],
            Output::TorsionBarTorque => self
                .torsion_bar(x)
                .expect("a log's torsion bar column is only read for a model with a torsion bar"),
        }
    }
}

impl BenchModel<10> for Eps {
    fn build(params: &Parameters) -> Self {
        Eps::new(*params.eps())
    }
    fn torsion_bar(&self, x: &[f64; 10]) -> Option<f64> {
        Some(self.torsion_bar_torque(x))
    }
}

impl BenchModel<8> for Hwa {
    fn build(params: &Parameters) -> Self {
        Hwa::new(*params.hwa())
    }
    fn torsion_bar(&self, x: &[f64; 8]) -> Option<f64> {
        Some(self.torsion_bar_torque(x))
    }
}

impl BenchModel<8> for Rwa {
    fn build(params: &Parameters) -> Self {
        Rwa::new(*params.rwa())
    }
    fn torsion_bar(&self, _x: &[f64; 8]) -> Option<f64> {
        None
    }
}

/// The LuGre law of `kind`'s contact in `params`.
fn lugre(params: &Parameters, kind: SystemKind) -> LuGreFriction {
    LuGreFriction::new(&params.friction(kind).lugre)
}

impl BenchModel<11> for Eps<LuGreFriction> {
    fn build(params: &Parameters) -> Self {
        Eps::with_friction(*params.eps(), lugre(params, SystemKind::Eps))
    }
    fn torsion_bar(&self, x: &[f64; 11]) -> Option<f64> {
        Some(self.torsion_bar_torque(x))
    }
}

impl BenchModel<9> for Hwa<LuGreFriction> {
    fn build(params: &Parameters) -> Self {
        Hwa::with_friction(*params.hwa(), lugre(params, SystemKind::Hwa))
    }
    fn torsion_bar(&self, x: &[f64; 9]) -> Option<f64> {
        Some(self.torsion_bar_torque(x))
    }
}

impl BenchModel<9> for Rwa<LuGreFriction> {
    fn build(params: &Parameters) -> Self {
        Rwa::with_friction(*params.rwa(), lugre(params, SystemKind::Rwa))
    }
    fn torsion_bar(&self, _x: &[f64; 9]) -> Option<f64> {
        None
    }
}

/// The model and its sensitivity equations as one system of `M = N (1 + P)` states: the state,
/// then `s_j` for each free parameter `j` (zero beyond the free ones).
struct Augmented<'a, S, const N: usize, const M: usize> {
    model: &'a S,
    /// The models at `p_j e^h`, one per free parameter.
    shifted: &'a [S],
    names: [&'static str; M],
}

impl<S: System<N>, const N: usize, const M: usize> System<M> for Augmented<'_, S, N, M> {
    type Input = S::Input;

    fn name(&self) -> &'static str {
        self.model.name()
    }

    fn state_names(&self) -> [&'static str; M] {
        self.names
    }

    fn rhs(&self, t: f64, x: &[f64; M], u: &S::Input, dx: &mut [f64; M]) {
        let state: &[f64; N] = x[..N].try_into().expect("N states first");
        let mut f = [0.0; N];
        self.model.rhs(t, state, u, &mut f);
        dx[..N].copy_from_slice(&f);
        let mut jac = [[0.0; N]; N];
        self.model.jacobian(t, state, u, &mut jac);
        let mut up = [0.0; N];
        for (j, plus) in self.shifted.iter().enumerate() {
            plus.rhs(t, state, u, &mut up);
            let s = &x[N * (j + 1)..N * (j + 2)];
            for i in 0..N {
                let js: f64 = jac[i].iter().zip(s).map(|(a, b)| a * b).sum();
                dx[N * (j + 1) + i] = js + (up[i] - f[i]) / LOG_STEP;
            }
        }
        dx[N * (self.shifted.len() + 1)..].fill(0.0);
    }
}

/// The model's outputs at every row of every log, and their sensitivities.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// `predicted[log][column][row]`: the model's value of the log's measured column.
    pub predicted: Vec<Vec<Vec<f64>>>,
    /// `sensitivity[log][column][row * free + j]`: `d y / d ln p_j` there.
    pub sensitivity: Vec<Vec<Vec<f64>>>,
}

/// The parameter set `params` with the free parameter `path` multiplied by `factor`.
pub(crate) fn scaled(params: &Parameters, path: &str, factor: f64) -> Result<Parameters> {
    let mut p = params.clone();
    p.set(path, params.get(path)? * factor)?;
    Ok(p)
}

/// Evaluates the model of `params` on `logs` with the sensitivities to `free` (dotted paths, at
/// most [`MAX_FREE`], each a parameter that [`Parameters::set`] takes), Dopri5 at `tol`: the
/// model's value of every measured column at every row, and `d y / d ln p_j` there.
pub fn evaluate(
    kind: SystemKind,
    params: &Parameters,
    free: &[String],
    logs: &[BenchLog],
    tol: Tolerances,
) -> Result<Evaluation> {
    // The model of the set's friction law at `kind`'s contact (LuGre adds the bristle deflection
    // z, from 0 at rest like the rest of the state).
    match (kind, params.friction_law(kind)) {
        (SystemKind::Eps, FrictionLaw::Tanh) => {
            sized::<Eps, 10, 50, 100, { 10 * (1 + MAX_FREE) }>(params, free, logs, tol)
        }
        (SystemKind::Hwa, FrictionLaw::Tanh) => {
            sized::<Hwa, 8, 40, 80, { 8 * (1 + MAX_FREE) }>(params, free, logs, tol)
        }
        (SystemKind::Rwa, FrictionLaw::Tanh) => {
            sized::<Rwa, 8, 40, 80, { 8 * (1 + MAX_FREE) }>(params, free, logs, tol)
        }
        (SystemKind::Eps, FrictionLaw::LuGre) => {
            sized::<Eps<LuGreFriction>, 11, 55, 110, { 11 * (1 + MAX_FREE) }>(params, free, logs, tol)
        }
        (SystemKind::Hwa, FrictionLaw::LuGre) => {
            sized::<Hwa<LuGreFriction>, 9, 45, 90, { 9 * (1 + MAX_FREE) }>(params, free, logs, tol)
        }
        (SystemKind::Rwa, FrictionLaw::LuGre) => {
            sized::<Rwa<LuGreFriction>, 9, 45, 90, { 9 * (1 + MAX_FREE) }>(params, free, logs, tol)
        }
    }
}

/// [`evaluate_model`] on the smallest augmented system that holds `free`: room for 4, 9 or
/// [`MAX_FREE`] parameters (`M4`, `M9`, `M12` states).
fn sized<S: BenchModel<N>, const N: usize, const M4: usize, const M9: usize, const M12: usize>(
    params: &Parameters,
    free: &[String],
    logs: &[BenchLog],
    tol: Tolerances,
) -> Result<Evaluation> {
    match free.len() {
        0..=4 => evaluate_model::<S, N, M4>(params, free, logs, tol),
        5..=9 => evaluate_model::<S, N, M9>(params, free, logs, tol),
        _ => evaluate_model::<S, N, M12>(params, free, logs, tol),
    }
}

fn evaluate_model<S: BenchModel<N>, const N: usize, const M: usize>(
    params: &Parameters,
    free: &[String],
    logs: &[BenchLog],
    tol: Tolerances,
) -> Result<Evaluation> {
    assert!(M % N == 0 && free.len() < M / N, "room for every free parameter");
    let model = S::build(params);
    let factor = LOG_STEP.exp();
    let shifted = free
        .iter()
        .map(|path| Ok(S::build(&scaled(params, path, factor)?)))
        .collect::<Result<Vec<S>>>()?;
    let mut names = ["sensitivity"; M];
    names[..N].copy_from_slice(&model.state_names());
    let system = Augmented::<S, N, M> {
        model: &model,
        shifted: &shifted,
        names,
    };
    let dopri = Dopri5::new(tol.rtol, tol.atol).map_err(Error::from)?;
    let p = free.len();
    let mut out = Evaluation {
        predicted: Vec::with_capacity(logs.len()),
        sensitivity: Vec::with_capacity(logs.len()),
    };
    for log in logs {
        let rows = log.times.len();
        let mut predicted = vec![Vec::with_capacity(rows); log.measured.len()];
        let mut sensitivity = vec![Vec::with_capacity(rows * p); log.measured.len()];
        let mut stepper = dopri.stepper::<M>();
        stepper.set_state(log.times[0], [0.0; M]);
        for (k, &t) in log.times.iter().enumerate() {
            if k > 0 {
                stepper.advance_to(&system, &log.inputs, t).map_err(Error::from)?;
            }
            let x = stepper.state();
            let state: &[f64; N] = x[..N].try_into().expect("N states first");
            for (c, m) in log.measured.iter().enumerate() {
                predicted[c].push(model.output(m.output, state));
                let y = model.output(m.output, state);
                for (j, plus) in shifted.iter().enumerate() {
                    let s: &[f64; N] = x[N * (j + 1)..N * (j + 2)].try_into().expect("N per parameter");
                    let direct = (plus.output(m.output, state) - y) / LOG_STEP;
                    sensitivity[c].push(output_along(&model, m.output, s) + direct);
                }
            }
        }
        out.predicted.push(predicted);
        out.sensitivity.push(sensitivity);
    }
    Ok(out)
}

/// `C s`: the change of the (linear) output along the state direction `s`.
fn output_along<S: BenchModel<N>, const N: usize>(model: &S, output: Output, s: &[f64; N]) -> f64 {
    model.output(output, s) - model.output(output, &[0.0; N])
}

/// Whether the model of `kind` changes when the parameter `path` does: a free parameter that
/// does not enter the model (the rack with an HWA, a `[*.lugre]` key under the tanh law) cannot
/// be identified from its logs.
pub(crate) fn enters_model(kind: SystemKind, params: &Parameters, path: &str) -> Result<bool> {
    let moved = scaled(params, path, 1.001)?;
    let mechanics = match kind {
        SystemKind::Eps => moved.eps() != params.eps(),
        SystemKind::Hwa => moved.hwa() != params.hwa(),
        SystemKind::Rwa => moved.rwa() != params.rwa(),
    };
    let lugre = params.friction_law(kind) == FrictionLaw::LuGre && moved.friction(kind) != params.friction(kind);
    Ok(mechanics || lugre)
}
