//! Fitting parameters to targets: the paper's published results (Table 1 rows, tau_HWA, the best
//! amplitude and errors) or measured trajectories, with Nelder-Mead (argmin) inside bounds.
//!
//! Each free parameter is named by its TOML path and moves inside `[lower, upper]` through the
//! smooth map `p = lower + (upper - lower) (1 + sin x) / 2` (in log space for scale parameters),
//! so the unconstrained simplex never leaves the bounds. The cost is
//! `sum (weight * residual)^2` with residuals in percentage points or percent (see
//! [`TargetSpec`]). Everything is deterministic: same spec, same result, bit for bit.

mod json;
mod spec;
mod targets;

use std::cell::{Cell, RefCell};

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;

pub use json::calibration_json;
pub use spec::{CalibrationSpec, FitSettings, FreeParameter, Scale, TargetSpec};
pub use targets::TargetFit;
use targets::{bad, check_targets, cost_of, evaluate, Target};

use crate::error::{Error, Result};
use crate::io::Parameters;
use crate::study::experiment::NoProgress;

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterFit {
    /// TOML path.
    pub path: String,
    /// Starting value.
    pub start: f64,
    /// Fitted value.
    pub fitted: f64,
    /// Bounds.
    pub lower: f64,
    /// Bounds.
    pub upper: f64,
    /// Whether the fit ended within 0.1 % (of the range) of a bound.
    pub at_bound: bool,
}

/// What a calibration found.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationResult {
    /// The fitted parameter set.
    pub params: Parameters,
    /// The cost at the start.
    pub start_cost: f64,
    /// The cost at the end.
    pub cost: f64,
    /// Cost evaluations made.
    pub evaluations: usize,
    /// Evaluations whose simulation failed (diverged, no time constant): given a large cost.
    pub failed_evaluations: usize,
    /// Each target at the end.
    pub targets: Vec<TargetFit>,
    /// Each parameter at the end.
    pub parameters: Vec<ParameterFit>,
}

/// Receives the progress of a fit.
pub trait CalibrationProgress: Sync {
    /// Evaluation `n` (of at most `max`) had `cost`; the best so far is `best`.
    fn evaluated(&self, _n: usize, _max: usize, _cost: f64, _best: f64) {}
}

impl CalibrationProgress for NoProgress {}

/// The cost given to a parameter set whose simulation fails.
const FAILED_COST: f64 = 1e12;
/// A free parameter with its bounds checked and its map to the unconstrained coordinate.
#[derive(Debug, Clone)]
struct Mapped {
    path: String,
    lo: f64,
    hi: f64,
    log: bool,
    start: f64,
}

impl Mapped {
    fn to_value(&self, x: f64) -> f64 {
        let u = 0.5 * (1.0 + x.sin());
        if self.log {
            (self.lo.ln() + u * (self.hi.ln() - self.lo.ln()))
                .exp()
                .clamp(self.lo, self.hi)
        } else {
            (self.lo + u * (self.hi - self.lo)).clamp(self.lo, self.hi)
        }
    }

    fn to_coordinate(&self, p: f64) -> f64 {
        let u = if self.hi == self.lo {
            0.5
        } else if self.log {
            (p.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (p - self.lo) / (self.hi - self.lo)
        };
        (2.0 * u - 1.0).clamp(-1.0, 1.0).asin()
    }
}

/// Checks the spec's settings and free parameters, and maps each to its coordinate.
fn check_parameters(base: &Parameters, spec: &CalibrationSpec) -> Result<Vec<Mapped>> {
    let file = "calibration spec";
    let s = &spec.settings;
    if spec.parameters.is_empty() {
        return Err(bad(file, "parameter".into(), "[]".into(), "at least one [[parameter]]"));
    }
    if spec.targets.is_empty() {
        return Err(bad(file, "target".into(), "[]".into(), "at least one [[target]]"));
    }
    if s.max_evaluations == 0 {
        return Err(bad(file, "settings.max_evaluations".into(), "0".into(), "at least 1"));
    }
    let mut mapped = Vec::new();
    for (i, p) in spec.parameters.iter().enumerate() {
        let field = Parameters::spec(&p.path)?;
        let key = |k: &str| format!("parameter[{i}] ({}).{k}", p.path);
        for (k, v) in [("lower", p.lower), ("upper", p.upper)] {
            if !field.constraint.admits(v) {
                return Err(bad(file, key(k), v.to_string(), "a value the parameter admits"));
            }
        }
        if p.lower > p.upper {
            return Err(bad(
                file,
                key("lower"),
                format!("{} > upper {}", p.lower, p.upper),
                "lower <= upper",
            ));
        }
        let log = match p.scale {
            Some(Scale::Log) if p.lower <= 0.0 => {
                return Err(bad(
                    file,
                    key("scale"),
                    "log".into(),
                    "linear scale for a lower bound <= 0",
                ))
            }
            Some(Scale::Log) => true,
            Some(Scale::Linear) => false,
            None => p.lower > 0.0,
        };
        let start = match p.start {
            Some(v) => v,
            None => base.get(&p.path)?,
        };
        if !(start >= p.lower && start <= p.upper) {
            return Err(bad(
                file,
                key("start"),
                start.to_string(),
                &format!("a start inside [{}, {}]", p.lower, p.upper),
            ));
        }
        if mapped.iter().any(|m: &Mapped| m.path == p.path) {
            return Err(bad(file, key("path"), p.path.clone(), "each parameter once"));
        }
        mapped.push(Mapped {
            path: p.path.clone(),
            lo: p.lower,
            hi: p.upper,
            log,
            start,
        });
    }
    Ok(mapped)
}
fn apply(base: &Parameters, mapped: &[Mapped], x: &[f64]) -> Result<Parameters> {
    let mut p = base.clone();
    for (m, &xi) in mapped.iter().zip(x) {
        p.set(&m.path, m.to_value(xi))?;
    }
    Ok(p)
}

struct Problem<'a> {
    base: &'a Parameters,
    mapped: &'a [Mapped],
    targets: &'a [(Target, f64)],
    settings: &'a FitSettings,
    progress: &'a dyn CalibrationProgress,
    evaluations: Cell<usize>,
    failures: Cell<usize>,
    best: RefCell<(f64, Vec<f64>)>,
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        // The start, and each restart's centre, is the best point so far and already costed:
        // evaluations are deterministic, so its cost is reused instead of simulated again.
        {
            let best = self.best.borrow();
            if best.1 == *x {
                return Ok(best.0);
            }
        }
        let n = self.evaluations.get() + 1;
        if n > self.settings.max_evaluations {
            // Past the budget every point costs the same and nothing is simulated: the simplex
            // collapses at once and the best point found stays the answer.
            return Ok(FAILED_COST);
        }
        self.evaluations.set(n);
        let cost = match apply(self.base, self.mapped, x).and_then(|p| evaluate(&p, self.targets, self.settings)) {
            Ok(fits) => cost_of(&fits),
            Err(_) => {
                self.failures.set(self.failures.get() + 1);
                FAILED_COST
            }
        };
        let mut best = self.best.borrow_mut();
        if cost < best.0 {
            *best = (cost, x.clone());
        }
        self.progress.evaluated(n, self.settings.max_evaluations, cost, best.0);
        Ok(cost)
    }
}

/// Fits `spec.parameters` of `base` to `spec.targets`.
pub fn calibrate(
    base: &Parameters,
    spec: &CalibrationSpec,
    progress: &dyn CalibrationProgress,
) -> Result<CalibrationResult> {
    let mapped = check_parameters(base, spec)?;
    let targets = check_targets(base, spec)?;
    let settings = &spec.settings;
    let x0: Vec<f64> = mapped.iter().map(|m| m.to_coordinate(m.start)).collect();
    let start_params = apply(base, &mapped, &x0)?;
    // A start whose simulation fails is costed like any failed point: the fit moves away from it.
    let (start_cost, start_failed) = match evaluate(&start_params, &targets, settings) {
        Ok(fits) => (cost_of(&fits), 0),
        Err(_) => (FAILED_COST, 1),
    };
    let mut problem = Problem {
        base,
        mapped: &mapped,
        targets: &targets,
        settings,
        progress,
        evaluations: Cell::new(0),
        failures: Cell::new(start_failed),
        best: RefCell::new((start_cost, x0.clone())),
    };
    // Nelder-Mead, restarted from the best point with a fresh simplex while a round improves the
    // cost and budget is left (a restart undoes the simplex's collapse in a few directions).
    for _ in 0..=settings.restarts {
        let (cost_before, centre) = problem.best.borrow().clone();
        if problem.evaluations.get() >= settings.max_evaluations {
            break;
        }
        let mut simplex = vec![centre.clone()];
        for i in 0..centre.len() {
            let mut v = centre.clone();
            // Step towards the middle of the range so the first moves stay inside it.
            v[i] += if centre[i] > 0.0 {
                -settings.initial_step
            } else {
                settings.initial_step
            };
            simplex.push(v);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(settings.tolerance)
            .map_err(|e| Error::Optimizer(e.to_string()))?;
        let run = Executor::new(problem, solver)
            .configure(|s| s.max_iters(settings.max_evaluations as u64))
            .run()
            .map_err(|e| Error::Optimizer(e.to_string()))?;
        problem = run.problem.problem.expect("the problem is returned");
        if problem.best.borrow().0 >= cost_before {
            break;
        }
    }
    let (_, best_x) = problem.best.into_inner();
    let params = apply(base, &mapped, &best_x)?;
    let fits = evaluate(&params, &targets, settings)?;
    let parameters = mapped
        .iter()
        .zip(&best_x)
        .map(|(m, &x)| {
            let v = m.to_value(x);
            let span = m.hi - m.lo;
            ParameterFit {
                path: m.path.clone(),
                start: m.start,
                fitted: v,
                lower: m.lo,
                upper: m.hi,
                at_bound: span > 0.0 && ((v - m.lo) < 1e-3 * span || (m.hi - v) < 1e-3 * span),
            }
        })
        .collect();
    Ok(CalibrationResult {
        cost: cost_of(&fits),
        params,
        start_cost,
        evaluations: problem.evaluations.get(),
        failed_evaluations: problem.failures.get(),
        targets: fits,
        parameters,
    })
}
