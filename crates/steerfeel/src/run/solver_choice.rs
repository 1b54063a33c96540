//! The solver as a user chooses it: one solver, or `auto`, which starts on Dopri5 and runs a
//! whole computation again on Rodas4 where Dopri5 uses up its step budget (the signature of a
//! stiff set), and reports that it did.

use std::fmt;

use steerfeel_core::{CoreError, Dopri5, Rodas4, SolverConfig, Tolerances, SOLVER_NAMES};

use crate::error::{Error, Result};
use crate::run::solver_options::solver_from_options;

/// How the solver of a computation (a run, an experiment, a search) is chosen.
///
/// `Auto` is deterministic: Dopri5 (the fast explicit method on the sets that come with
/// steerfeel) runs first; if any of its runs uses up its step budget ([`CoreError::StepBudget`]:
/// steps at a mean below [`steerfeel_core::MIN_MEAN_STEP`], an explicit method at its stability
/// limit), the whole computation is run again from the start on Rodas4 with the same
/// tolerances, so its answer is Rodas4's, bit for bit, and one that Dopri5 finishes is
/// Dopri5's, bit for bit. Other failures (a divergence, no time constant) are not retried.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverChoice {
    /// This solver, whatever happens.
    Fixed(SolverConfig),
    /// Dopri5 at these tolerances, and Rodas4 at the same ones where Dopri5 runs out of steps.
    Auto(Tolerances),
}

impl SolverChoice {
    /// The name of the automatic choice, beside [`SOLVER_NAMES`].
    pub const AUTO_NAME: &'static str = "auto";

    /// The automatic choice at relative tolerance `rtol` and absolute tolerance `atol`, checked.
    pub fn auto(rtol: f64, atol: f64) -> Result<Self> {
        Ok(Self::Auto(Dopri5::new(rtol, atol)?.tol))
    }

    /// `auto`, or the fixed solver's name (`rk4`, `dopri5`, `rodas4`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Fixed(solver) => solver.name(),
            Self::Auto(_) => Self::AUTO_NAME,
        }
    }

    /// The solver that runs first (the only one of a fixed choice; Dopri5 for `auto`).
    pub fn first(&self) -> SolverConfig {
        match self {
            Self::Fixed(solver) => *solver,
            Self::Auto(tol) => SolverConfig::Dopri5(Dopri5 { tol: *tol }),
        }
    }

    /// Runs `computation` with the first solver and, for `auto`, again with Rodas4 where that
    /// ended in [`CoreError::StepBudget`]. The outcome carries the solver whose result (or
    /// failure) it is, and the switch if there was one.
    pub fn run<T>(&self, mut computation: impl FnMut(SolverConfig) -> Result<T>) -> ChosenRun<T> {
        let first = self.first();
        let result = computation(first);
        match (self, &result) {
            (Self::Auto(tol), Err(e)) if is_step_budget(e) => {
                let to = SolverConfig::Rodas4(Rodas4 { tol: *tol });
                ChosenRun {
                    result: computation(to),
                    solver: to,
                    switch: Some(SolverSwitch { from: first, to }),
                }
            }
            _ => ChosenRun {
                result,
                solver: first,
                switch: None,
            },
        }
    }
}

impl From<SolverConfig> for SolverChoice {
    fn from(solver: SolverConfig) -> Self {
        Self::Fixed(solver)
    }
}

impl Default for SolverChoice {
    /// [`SolverConfig::DEFAULT`], fixed.
    fn default() -> Self {
        Self::Fixed(SolverConfig::DEFAULT)
    }
}

impl fmt::Display for SolverChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fixed(solver) => solver.fmt(f),
            Self::Auto(tol) => write!(
                f,
                "auto (Dopri5, Rodas4 where it runs out of steps) rtol = {:e}, atol = {:e}",
                tol.rtol, tol.atol
            ),
        }
    }
}

/// Whether `e` is a used-up step budget: what makes `auto` switch.
fn is_step_budget(e: &Error) -> bool {
    matches!(e, Error::Stepping(CoreError::StepBudget { .. }))
}

/// The switch `auto` made: from Dopri5, which used up its step budget, to Rodas4 with the same
/// tolerances, on which the computation was run again from the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSwitch {
    /// The solver that ran out of steps (Dopri5).
    pub from: SolverConfig,
    /// The solver the computation was run again on (Rodas4).
    pub to: SolverConfig,
}

impl fmt::Display for SolverSwitch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} used up its step budget (the set is stiff: a mode faster than the explicit method can \
             follow), so the run was restarted on {}",
            self.from, self.to
        )
    }
}

/// The outcome of [`SolverChoice::run`].
#[derive(Debug)]
pub struct ChosenRun<T> {
    /// The computation's result with [`ChosenRun::solver`].
    pub result: Result<T>,
    /// The solver the result (or the failure) is from.
    pub solver: SolverConfig,
    /// The switch `auto` made, if it made one.
    pub switch: Option<SolverSwitch>,
}

/// [`solver_from_options`] that also accepts the name `auto` ([`SolverChoice::Auto`], which
/// takes `rtol`/`atol` as the adaptive solvers do and no `dt`).
pub fn solver_choice_from_options(
    name: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    key_prefix: &str,
) -> Result<SolverChoice> {
    if name != Some(SolverChoice::AUTO_NAME) {
        return solver_from_options(name, dt, rtol, atol, key_prefix)
            .map(SolverChoice::Fixed)
            .map_err(|e| match e {
                Error::InvalidSetting { name, value, .. } if name == format!("{key_prefix}solver") => {
                    Error::InvalidSetting {
                        name,
                        value,
                        expected: format!("one of {}, {}", SOLVER_NAMES.join(", "), SolverChoice::AUTO_NAME),
                    }
                }
                other => other,
            });
    }
    if let Some(dt) = dt {
        return Err(Error::InvalidSetting {
            name: format!("{key_prefix}dt"),
            value: crate::number_text(dt),
            expected: "no dt with the auto solver (it takes rtol/atol; dt is rk4's step)".into(),
        });
    }
    // The tolerances are Dopri5's (and Rodas4's): checked, and named, as they are.
    let dopri5 = solver_from_options(Some("dopri5"), None, rtol, atol, key_prefix)?;
    let tol = dopri5.tolerances().expect("Dopri5 has tolerances");
    Ok(SolverChoice::Auto(tol))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn budget() -> Error {
        Error::Stepping(CoreError::StepBudget {
            start: 0.0,
            time: 0.01,
            end: 0.125,
            steps: 25_000,
        })
    }

    #[test]
    fn auto_reruns_on_rodas4_only_after_a_used_up_step_budget() {
        let auto = SolverChoice::auto(1e-6, 1e-8).unwrap();
        let mut tried = Vec::new();
        let run = auto.run(|s| {
            tried.push(s.name());
            match s {
                SolverConfig::Dopri5(_) => Err(budget()),
                _ => Ok(s.tolerances()),
            }
        });
        assert_eq!(tried, ["dopri5", "rodas4"]);
        assert_eq!(run.solver.name(), "rodas4");
        assert_eq!(run.result.unwrap(), auto.first().tolerances(), "the same tolerances");
        let switch = run.switch.expect("a switch");
        assert_eq!((switch.from.name(), switch.to.name()), ("dopri5", "rodas4"));
        assert!(switch.to_string().contains("step budget"), "{switch}");

        // Another failure is Dopri5's own, not retried.
        let mut tries = 0;
        let diverged = auto.run(|_| -> Result<()> {
            tries += 1;
            Err(Error::Optimizer("no".into()))
        });
        assert_eq!((tries, diverged.solver.name(), diverged.switch), (1, "dopri5", None));

        // A fixed Dopri5 is never switched.
        let fixed = SolverChoice::Fixed(auto.first());
        let out = fixed.run(|_| -> Result<()> { Err(budget()) });
        assert!(out.switch.is_none() && is_step_budget(&out.result.unwrap_err()));
    }

    #[test]
    fn auto_is_read_by_the_options_rule_and_takes_no_step() {
        let auto = solver_choice_from_options(Some("auto"), None, Some(1e-7), None, "--").unwrap();
        assert_eq!(auto.name(), "auto");
        assert_eq!(auto.first().tolerances().unwrap().rtol, 1e-7);
        assert_eq!(auto.first().tolerances().unwrap().atol, SolverConfig::DEFAULT_ATOL);
        let e = solver_choice_from_options(Some("auto"), Some(1e-5), None, None, "--").unwrap_err();
        assert!(
            e.to_string().contains("`--dt`") && e.to_string().contains("auto"),
            "{e}"
        );
        let e = solver_choice_from_options(Some("auto"), None, Some(2.0), None, "--").unwrap_err();
        assert!(e.to_string().contains("`--rtol`"), "{e}");
        let e = solver_choice_from_options(Some("euler"), None, None, None, "--").unwrap_err();
        assert!(e.to_string().contains("rodas4, auto"), "{e}");
        let fixed = solver_choice_from_options(None, Some(1e-5), None, None, "--").unwrap();
        assert_eq!(
            fixed,
            SolverChoice::Fixed(SolverConfig::Rk4(steerfeel_core::Rk4 { dt: 1e-5 }))
        );
    }
}
