//! `--solver`, `--dt`, `--rtol`, `--atol`: the solver options shared by every command that
//! integrates (`--solver auto` where one run or one search is made), the hint a diverged run gets
//! in terms of those options, and the note `auto` prints when it switches.

use anyhow::Result;
use clap::ValueEnum;
use steerfeel::{ChosenRun, SolverChoice, SolverConfig, SolverSwitch};

use crate::progress::GlobalOptions;
use crate::BadInput;

/// The solver names of `--solver`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SolverKind {
    /// The paper's fixed-step classical RK4 (step --dt).
    Rk4,
    /// Dormand-Prince 5(4), explicit, error-controlled (--rtol, --atol); the default.
    Dopri5,
    /// Rodas4, stiff Rosenbrock with the analytic Jacobian (--rtol, --atol).
    Rodas4,
    /// Dopri5, and where it uses up its step budget (a stiff set) the whole run again on Rodas4
    /// with the same --rtol/--atol, with a note on stderr (simulate, paper, match, scaling
    /// predict).
    Auto,
}

/// The solver options. Without `--solver`, `--dt` alone selects RK4 and otherwise the default
/// is Dopri5; a step given to an adaptive solver, or tolerances given to RK4, are input errors.
#[derive(Debug, Clone, clap::Args)]
pub struct SolverArgs {
    /// The integrator [default: dopri5, or rk4 when only --dt is given]. auto: Dopri5, restarted
    /// on Rodas4 if it runs out of steps.
    #[arg(long, value_enum)]
    pub solver: Option<SolverKind>,
    /// RK4 step [s] (--solver rk4 only) [default: 1e-5].
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Relative tolerance of the adaptive solvers (dopri5, rodas4, auto) [default: 1e-6].
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive solvers [rad, m, rad/s, m/s] [default: 1e-8].
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
}

impl SolverArgs {
    /// Whether any solver option was given.
    pub fn any_given(&self) -> bool {
        self.solver.is_some() || self.dt.is_some() || self.rtol.is_some() || self.atol.is_some()
    }

    /// The library's solver choice ([`steerfeel::solver_choice_from_options`]: `--dt` alone
    /// selects RK4; mismatched options are input errors), `auto` included.
    pub fn choice(&self) -> Result<SolverChoice> {
        let name = self.solver.map(|kind| match kind {
            SolverKind::Rk4 => "rk4",
            SolverKind::Dopri5 => "dopri5",
            SolverKind::Rodas4 => "rodas4",
            SolverKind::Auto => SolverChoice::AUTO_NAME,
        });
        Ok(steerfeel::solver_choice_from_options(
            name, self.dt, self.rtol, self.atol, "--",
        )?)
    }

    /// The one solver of a command that runs many models whose results are compared (a fit, a
    /// study, the two cars of `feel`), where `--solver auto` is an input error: one run's switch
    /// would change the solver of a part of the results only.
    pub fn config(&self) -> Result<SolverConfig> {
        match self.choice()? {
            SolverChoice::Fixed(solver) => Ok(solver),
            SolverChoice::Auto(_) => Err(BadInput(
                "--solver auto: not for a command whose runs are compared with each other (calibrate, \
                 scaling sweep/design/eval, feel): choose dopri5, or rodas4 for stiff sets"
                    .into(),
            )
            .into()),
        }
    }
}

/// How a command's solver was chosen and what `auto` did: `solver_choice` and `solver_switch` in
/// its JSON.
#[derive(Debug, Clone, Copy)]
pub struct SolverUsed {
    /// The choice (`auto`, or a solver).
    pub choice: SolverChoice,
    /// The switch `auto` made, if it made one.
    pub switch: Option<SolverSwitch>,
}

impl SolverUsed {
    /// The two JSON keys: `solver_choice` (`auto` or the solver's name) and `solver_switch`
    /// (null, or why and to what `auto` switched).
    pub fn add_to_json(&self, v: &mut serde_json::Value) {
        v["solver_choice"] = self.choice.name().into();
        v["solver_switch"] = self.switch.map(|s| s.to_string()).into();
    }
}

/// A run of [`SolverChoice::run`] as the command reports it: `auto`'s switch noted on stderr
/// (unless `--quiet`), a failure with the hint of the solver it is from.
pub fn finish_run<T>(run: ChosenRun<T>, choice: SolverChoice, global: GlobalOptions) -> Result<(T, SolverUsed)> {
    if let (Some(switch), false) = (&run.switch, global.quiet) {
        eprintln!("steerfeel: note: --solver auto: {switch}");
    }
    let value = hinted(run.result, &run.solver, Auto::Taken)?;
    Ok((
        value,
        SolverUsed {
            choice,
            switch: run.switch,
        },
    ))
}

/// A number as a short option value: two significant digits, shortest form (`1e-4`, `2.5e-5`).
pub fn compact(x: f64) -> String {
    let rounded: f64 = format!("{x:.1e}").parse().unwrap_or(x);
    format!("{rounded:e}")
}

/// What to try after a run with `solver` diverged, in the command line's options: a smaller step
/// for RK4, the stiff solver or tighter tolerances for Dopri5, tighter tolerances for Rodas4.
pub fn divergence_hint(solver: &SolverConfig) -> String {
    match solver {
        SolverConfig::Rk4(rk4) => format!("try a smaller step, e.g. --dt {}", compact(rk4.dt / 10.0)),
        SolverConfig::Dopri5(_) => "the model may be stiff there: try --solver rodas4, or tighter --rtol/--atol".into(),
        SolverConfig::Rodas4(r) => format!(
            "try tighter --rtol/--atol, e.g. --rtol {} --atol {}",
            compact(r.tol.rtol / 100.0),
            compact(r.tol.atol / 100.0)
        ),
    }
}

/// Whether the command takes `--solver auto` (a hint names only options the command takes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Auto {
    /// It does (simulate, paper, match, scaling predict).
    Taken,
    /// It refuses it (calibrate, feel: their runs are compared with each other).
    Refused,
}

/// What to try after an adaptive run used up its step budget ([`steerfeel::CoreError::StepBudget`]):
/// the stiff solver for Dopri5 (and `auto` where the command takes it); for Rodas4 (which steps
/// over stiff modes) a look at the inputs.
pub fn step_budget_hint(solver: &SolverConfig, auto: Auto) -> String {
    match (solver, auto) {
        (SolverConfig::Rodas4(_), _) => "even the stiff solver cannot follow it: check the inputs (amplitude, \
                                         frequency, table) and the parameter file for values far outside their \
                                         usual range"
            .into(),
        (_, Auto::Taken) => "if the parameter set is stiff (a mode faster than the explicit method can follow), try \
                             --solver rodas4 (or --solver auto, which switches to it when this happens); if the \
                             inputs are very large or very fast, check them"
            .into(),
        (_, Auto::Refused) => "if the parameter set is stiff (a mode faster than the explicit method can follow), \
                               try --solver rodas4; if the inputs are very large or very fast, check them"
            .into(),
    }
}

/// [`divergence_hint`] for a run that diverged with a step of `step`: RK4 is cut at every sample,
/// so its step may have been smaller than `--dt`; the smaller step is the one to divide.
pub fn divergence_hint_at(solver: &SolverConfig, step: f64) -> String {
    match solver {
        SolverConfig::Rk4(rk4) if step > 0.0 && step < rk4.dt => {
            format!("try a smaller step, e.g. --dt {}", compact(step / 10.0))
        }
        _ => divergence_hint(solver),
    }
}

/// A diverged run, or one out of steps, with the hint that fits its solver: the library's message, then the hint.
/// It stands for the library's error (the exit code is that of [`steerfeel::Error::Diverged`]).
#[derive(Debug)]
pub struct DivergedRun {
    /// The library's [`steerfeel::Error::Diverged`].
    pub error: steerfeel::Error,
    /// What to try, from [`divergence_hint`].
    pub hint: String,
}

impl std::error::Error for DivergedRun {}

impl std::fmt::Display for DivergedRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}; {}", self.error, self.hint)
    }
}

/// Adds the divergence hint to a library result run with a given solver by a command that
/// refuses `--solver auto` (other errors pass as they are).
pub trait HintDivergence<T> {
    /// The result, a [`steerfeel::Error::Diverged`] turned into a [`DivergedRun`] for `solver`.
    fn hint_divergence(self, solver: &SolverConfig) -> Result<T>;
}

impl<T> HintDivergence<T> for steerfeel::Result<T> {
    fn hint_divergence(self, solver: &SolverConfig) -> Result<T> {
        hinted(self, solver, Auto::Refused)
    }
}

/// A diverged run or one out of steps (also under [`steerfeel::Error::InCar`]) with its hint.
fn hinted<T>(result: steerfeel::Result<T>, solver: &SolverConfig, auto: Auto) -> Result<T> {
    result.map_err(|error| {
        let hint = match error.root() {
            steerfeel::Error::Diverged { step, .. } => Some(divergence_hint_at(solver, *step)),
            steerfeel::Error::Stepping(steerfeel::CoreError::StepBudget { .. }) => Some(step_budget_hint(solver, auto)),
            _ => None,
        };
        match hint {
            Some(hint) => DivergedRun { error, hint }.into(),
            None => error.into(),
        }
    })
}

#[cfg(test)]
mod tests {
    use steerfeel::{Dopri5, Rk4, Rodas4};

    use super::*;

    #[test]
    fn compact_numbers_have_two_significant_digits_at_most() {
        assert_eq!(compact(1e-3 / 10.0), "1e-4");
        assert_eq!(compact(1e-5 / 10.0), "1e-6");
        assert_eq!(compact(2.5e-4 / 10.0), "2.5e-5");
        assert_eq!(compact(1.0 / 3.0 * 1e-4), "3.3e-5");
        assert_eq!(compact(0.1), "1e-1");
    }

    #[test]
    fn each_solver_gets_its_own_hint() {
        let rk4 = divergence_hint(&SolverConfig::Rk4(Rk4 { dt: 1e-5 }));
        assert_eq!(rk4, "try a smaller step, e.g. --dt 1e-6");
        let dopri5 = divergence_hint(&SolverConfig::Dopri5(Dopri5::new(1e-6, 1e-8).unwrap()));
        assert!(
            dopri5.contains("--solver rodas4") && dopri5.contains("--rtol/--atol"),
            "{dopri5}"
        );
        let rodas4 = divergence_hint(&SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap()));
        assert_eq!(rodas4, "try tighter --rtol/--atol, e.g. --rtol 1e-8 --atol 1e-10");
        for adaptive in [dopri5, rodas4] {
            assert!(!adaptive.contains("--dt"), "no step for an adaptive solver: {adaptive}");
        }
    }

    #[test]
    fn only_a_divergence_gets_the_hint() {
        let solver = SolverConfig::Rk4(Rk4 { dt: 2.5e-4 });
        let diverged: steerfeel::Result<()> = Err(steerfeel::Error::Diverged {
            time: 0.25,
            variable: "omega_wg",
            value: f64::NAN,
            step: 2.5e-4,
        });
        let err = diverged.hint_divergence(&solver).unwrap_err();
        assert_eq!(
            format!("{err:#}"),
            "simulation diverged at t = 0.25 s: state `omega_wg` became NaN (step 2.5e-4 s); \
             try a smaller step, e.g. --dt 2.5e-5"
        );
        assert!(err.downcast_ref::<DivergedRun>().is_some());
        let other: steerfeel::Result<()> = Err(steerfeel::Error::Optimizer("no".into()));
        let err = other.hint_divergence(&solver).unwrap_err();
        assert!(err.downcast_ref::<steerfeel::Error>().is_some() && !format!("{err}").contains("try"));
    }
}
