//! Bench identification with honest uncertainty (`steerfeel identify`): free parameters of an
//! EPS, HWA or RWA fitted to bench logs ([`BenchLog`]) by least squares on every sample, with
//! their standard errors, 95 % intervals and correlations, and, for an HWA, the scaling
//! coefficient s* of the fitted set with its interval.
//!
//! The fit is Levenberg on `ln p` (so every parameter stays positive; [`fit`]), with the
//! trajectory's sensitivities from the forward sensitivity equations integrated with the state
//! ([`sensitivity`]), from rest at each log's first row. Each measured column `c` has a noise
//! level `sigma_c`, given or estimated from its residuals (again after every successful step),
//! and weights its residuals by `1 / sigma_c^2`; columns of the same name in several logs are
//! one sensor. A free body's angles drift without bound away from a wrong set, so the whole log
//! is far from linear in the parameters at the start, and a lightly damped mode's ringing puts
//! a minimum at every cycle slipped: the fit runs on the logs' first 0.3 s, then on 1.5 times
//! as much, and so on up to the whole logs, each from the last (a growing horizon). The covariance of `ln p` is the
//! Gauss-Newton one, `s^2 (J^T W J)^-1` with `s^2` the weighted residual variance
//! `sum (r / sigma)^2 / (n - P)`; intervals are `p e^{+-1.96 se}` (symmetric in `ln p`).
//!
//! For an HWA, s* of the fitted set is the fast search's ([`crate::scaling_coefficient`]), its
//! interval the covariance propagated through the gradient of [`steerfeel_core::predict_scaling`]
//! in `ln p` (the delta method), checked by drawing sets from the covariance and searching s* of
//! each ([`ScalingCheck`]).

mod advice;
pub(crate) mod data;
pub(crate) mod fit;
mod json;
pub(crate) mod protocol;
pub(crate) mod sensitivity;

use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use steerfeel_core::{predict_scaling, FrictionLaw, SystemKind, Tolerances};

pub use data::{BenchLog, Measured, Output, TIME_COLUMN, TORSION_BAR_TORQUE};
pub use json::report_json;
pub use protocol::{
    bench_protocol, protocol_csv, protocol_inputs, simulate_bench, BenchNoise, ProtocolConfig, ProtocolPart,
    BENCH_TOLERANCES, PARTS,
};
pub use sensitivity::{evaluate, Evaluation, LOG_STEP, MAX_FREE};

use crate::error::{Error, Result};
use crate::io::Parameters;
use crate::study::scaling::{normal_quantile, scaling_coefficient, ScalingConfig};
use fit::{cholesky, inverse, Normal};
use sensitivity::enters_model;

/// How an identification runs. Defaults in brackets.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyConfig {
    /// The free parameters by dotted path (`hwa.motor.damping`), each once, at most
    /// [`MAX_FREE`]; each must enter the model identified and start > 0.
    pub free: Vec<String>,
    /// Noise levels given per measured column, in the column's unit (`theta_sw` 1e-3 rad); the
    /// others are estimated from their residuals [none given].
    pub noise: Vec<(String, f64)>,
    /// Dopri5's tolerances for the model and its sensitivities [rtol 1e-8, atol 1e-10: the
    /// integration error must stay below the sensors' noise on angles of a thousand radians
    /// (the motor after the paper's pulse): 1e-8 of 1300 rad is 1.3e-5 rad against the motor
    /// encoder's 2e-4; at the library's 1e-6 it would be 1.3e-3, a bias of six standard errors
    /// on the motor damping].
    pub tolerances: Tolerances,
    /// Most Levenberg iterations (trial steps), over every horizon [200].
    pub max_iterations: usize,
    /// The fit has converged when no `ln p` moves by more than this in a step [1e-7] ...
    pub step_tolerance: f64,
    /// ... or when the Gauss-Newton step would lower the weighted cost by less than this, in
    /// units where a standard error's move costs 1/2 [1e-6]: the estimate is then within
    /// `sqrt(2e-6)`, 0.0014, of a standard error of the minimum in every direction (directions
    /// the data hardly see included, where steps in `ln p` stay large).
    pub decrement_tolerance: f64,
    /// The check of s*'s interval by sampling (HWA only; `None`: no check) [200 sets, seed 1].
    pub scaling_check: Option<ScalingCheck>,
}

impl Default for IdentifyConfig {
    fn default() -> Self {
        Self {
            free: Vec::new(),
            noise: Vec::new(),
            tolerances: Tolerances {
                rtol: 1e-8,
                atol: 1e-10,
            },
            max_iterations: 200,
            step_tolerance: 1e-7,
            decrement_tolerance: 1e-6,
            scaling_check: Some(ScalingCheck::default()),
        }
    }
}

/// The check of s*'s propagated interval: parameter sets drawn from the fit's covariance (in
/// `ln p`), s* of each by the fast search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScalingCheck {
    /// Sets drawn [200].
    pub samples: usize,
    /// Seed of the draws (Xoshiro256++) [1].
    pub seed: u64,
}

impl Default for ScalingCheck {
    fn default() -> Self {
        Self { samples: 200, seed: 1 }
    }
}

/// One identified parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterEstimate {
    /// The dotted path.
    pub path: String,
    /// The starting value (the start set's).
    pub start: f64,
    /// The fitted value.
    pub estimate: f64,
    /// Its standard error, `estimate * se(ln p)` (first order), in the parameter's unit.
    pub std: f64,
    /// The standard error of `ln p` (the fit's own coordinate).
    pub log_std: f64,
    /// The 95 % interval `estimate e^{+-1.96 se(ln p)}`.
    pub ci95: [f64; 2],
}

/// One measured column (a sensor, over every log that has it).
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnFit {
    /// The column's name (`theta_sw`, ...).
    pub name: String,
    /// RMS of measured minus model at the fit, in the column's unit.
    pub residual_rms: f64,
    /// The noise level that weighted it: given, or estimated (then equal to the RMS up to the
    /// floor `1e-9` of the column's RMS).
    pub noise: f64,
    /// Whether the noise level was given.
    pub noise_given: bool,
    /// Measured values.
    pub values: usize,
}

/// s* of the fitted HWA with its interval.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingEstimate {
    /// s* of the fitted set by the fast search ([`crate::scaling_coefficient`]).
    pub estimate: f64,
    /// The 95 % interval propagated from the covariance through the prediction's gradient.
    pub ci95: [f64; 2],
    /// The check by sampling, if asked for.
    pub sampled: Option<SampledScaling>,
}

/// s* over parameter sets drawn from the fit's covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledScaling {
    /// The 2.5 % and 97.5 % quantiles of the sets' s*.
    pub ci95: [f64; 2],
    /// The sets whose s* was found.
    pub samples: usize,
    /// The sets whose search failed (or that a parameter refused).
    pub failed: usize,
}

/// What an identification found.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The system identified.
    pub kind: SystemKind,
    /// The whole fitted parameter set (the start set with the free parameters at their
    /// estimates).
    pub params: Parameters,
    /// Each free parameter, in the order given.
    pub parameters: Vec<ParameterEstimate>,
    /// The correlation matrix of the estimates (of `ln p`), in the same order.
    pub correlation: Vec<Vec<f64>>,
    /// Each measured column, in order of first appearance over the logs.
    pub columns: Vec<ColumnFit>,
    /// The weighted residual variance `sum (r / sigma)^2 / (n - P)` that scales the covariance.
    pub residual_variance: f64,
    /// For an HWA, s* of the fitted set against the start set's EPS, with its interval (`None`
    /// for the EPS and the RWA, or where no s* is found: then a warning says why).
    pub scaling: Option<ScalingEstimate>,
    /// Plain warnings: parameters the data cannot tell apart (correlation above 0.99) or
    /// determine (an interval wider than the estimate), with the experiment that would; a fit
    /// that did not converge; a column the model does not explain to its given noise.
    pub warnings: Vec<String>,
    /// Levenberg-Marquardt iterations (trial steps).
    pub iterations: usize,
    /// Whether the fit ended by its step or decrement tolerance (not by its iteration budget or
    /// a damping that grew without a step succeeding).
    pub converged: bool,
}

/// Correlations above this warn that two parameters cannot be told apart.
pub const CORRELATION_WARNING: f64 = 0.99;

/// Checks the free parameters and the noise before any run.
fn check_inputs(kind: SystemKind, start: &Parameters, logs: &[BenchLog], config: &IdentifyConfig) -> Result<()> {
    let bad = |path: &str, reason: String| Error::FreeParameter {
        path: path.to_string(),
        reason,
    };
    if config.free.is_empty() {
        return Err(Error::InvalidSetting {
            name: "free".into(),
            value: "none".into(),
            expected: "at least one free parameter".into(),
        });
    }
    if config.free.len() > MAX_FREE {
        return Err(Error::InvalidSetting {
            name: "free".into(),
            value: format!("{} parameters", config.free.len()),
            expected: format!("at most {MAX_FREE} free parameters"),
        });
    }
    for (i, path) in config.free.iter().enumerate() {
        let value = start.get(path)?; // an unknown path: UnknownParameter with a hint
        if config.free[..i].contains(path) {
            return Err(bad(path, "given twice: expected each free parameter once".into()));
        }
        if !(value > 0.0 && value.is_finite()) {
            return Err(bad(
                path,
                format!("starts at {value}: the fit moves ln p, so it needs a start > 0"),
            ));
        }
        if !enters_model(kind, start, path)? {
            return Err(bad(
                path,
                format!(
                    "does not enter the {} model (it has no such part, or the path is another system's): \
                     its logs cannot see it; free a `{}.*` path instead",
                    kind.name().to_uppercase(),
                    kind.name()
                ),
            ));
        }
    }
    for log in logs {
        if log.kind != kind {
            return Err(Error::BenchLog {
                file: log.source.clone(),
                line: None,
                column: None,
                reason: format!("a log of the {}, not of the {}", log.kind, kind),
            });
        }
    }
    let names: Vec<&str> = logs
        .iter()
        .flat_map(|l| l.measured.iter().map(|m| m.name.as_str()))
        .collect();
    for (column, sigma) in &config.noise {
        if !names.contains(&column.as_str()) {
            return Err(Error::InvalidSetting {
                name: format!("noise.{column}"),
                value: sigma.to_string(),
                expected: format!("a measured column of the logs ({})", unique(&names).join(", ")),
            });
        }
        if !(sigma.is_finite() && *sigma > 0.0) {
            return Err(Error::InvalidSetting {
                name: format!("noise.{column}"),
                value: sigma.to_string(),
                expected: "a noise level > 0 in the column's unit".into(),
            });
        }
    }
    let values: usize = logs.iter().map(BenchLog::values).sum();
    if values <= config.free.len() {
        return Err(Error::TooFewSamples {
            values,
            free: config.free.len(),
        });
    }
    config.tolerances.validate()?;
    Ok(())
}

/// The distinct names of `names`, in order of first appearance.
fn unique<'a>(names: &[&'a str]) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for n in names {
        if !out.contains(n) {
            out.push(n);
        }
    }
    out
}

/// The start set with `ln p = theta` at the free paths; a value a parameter refuses is an error.
fn apply(start: &Parameters, free: &[String], theta: &[f64]) -> Result<Parameters> {
    let mut p = start.clone();
    for (path, &t) in free.iter().zip(theta) {
        p.set(path, t.exp())?;
    }
    Ok(p)
}

/// The sensors: each column name with its index in every log (`None` where a log lacks it).
struct Sensors {
    names: Vec<String>,
    /// `index[log][column of the log]` = the sensor's index.
    index: Vec<Vec<usize>>,
}

impl Sensors {
    fn new(logs: &[BenchLog]) -> Self {
        let mut names: Vec<String> = Vec::new();
        let index = logs
            .iter()
            .map(|log| {
                log.measured
                    .iter()
                    .map(|m| match names.iter().position(|n| *n == m.name) {
                        Some(i) => i,
                        None => {
                            names.push(m.name.clone());
                            names.len() - 1
                        }
                    })
                    .collect()
            })
            .collect();
        Self { names, index }
    }
}

/// Per sensor: the residuals' sum of squares, their count and the measured values' sum of
/// squares.
fn residual_sums(logs: &[BenchLog], sensors: &Sensors, eval: &Evaluation) -> Vec<(f64, usize, f64)> {
    let mut sums = vec![(0.0, 0, 0.0); sensors.names.len()];
    for (l, log) in logs.iter().enumerate() {
        for (c, m) in log.measured.iter().enumerate() {
            let s = &mut sums[sensors.index[l][c]];
            for (y, yhat) in m.values.iter().zip(&eval.predicted[l][c]) {
                s.0 += (y - yhat) * (y - yhat);
                s.2 += y * y;
            }
            s.1 += m.values.len();
        }
    }
    sums
}

/// The normal equations of `eval` with the noise levels `sigma` (per sensor).
fn normal(logs: &[BenchLog], sensors: &Sensors, eval: &Evaluation, sigma: &[f64], p: usize) -> Normal {
    let mut n = Normal::new(p);
    for (l, log) in logs.iter().enumerate() {
        for (c, m) in log.measured.iter().enumerate() {
            let w = 1.0 / (sigma[sensors.index[l][c]] * sigma[sensors.index[l][c]]);
            for (k, (y, yhat)) in m.values.iter().zip(&eval.predicted[l][c]).enumerate() {
                n.add(y - yhat, w, &eval.sensitivity[l][c][k * p..(k + 1) * p]);
            }
        }
    }
    n.symmetrise();
    n
}

/// The noise estimate of a sensor from its residual sums: their RMS, floored at 1e-9 of the
/// measured values' RMS (a noise-free log fits to the integration's accuracy, not to zero).
fn estimated_noise((sum, count, measured): (f64, usize, f64)) -> f64 {
    let rms = (sum / count as f64).sqrt();
    let floor = 1e-9 * (measured / count as f64).sqrt();
    rms.max(floor).max(f64::MIN_POSITIVE)
}

/// The first horizon of the growing-horizon fit [s]: a few cycles of the torsion bar's lightly
/// damped mode after the protocol's first step (0.2 s), so that a wrong stiffness or inertia
/// cannot slip by a whole cycle of it (the cost would have a minimum per cycle slipped).
const FIRST_HORIZON: f64 = 0.3;

/// The factor of each next horizon.
const HORIZON_GROWTH: f64 = 1.5;

/// Most iterations of the fit on one prefix of the logs.
const PREFIX_ITERATIONS: usize = 15;

/// The decrement tolerance of the fit on a prefix (it only brings the next one near its
/// minimum: a tenth of a standard error).
const PREFIX_DECREMENT: f64 = 1e-2;

/// The state of a fit: the logs' sensors and noise given, the current `ln p`, the iterations.
struct Fit<'a> {
    kind: SystemKind,
    start: &'a Parameters,
    config: &'a IdentifyConfig,
    sensors: &'a Sensors,
    given: &'a [Option<f64>],
    theta: Vec<f64>,
    iterations: usize,
    /// The damping, carried from one horizon to the next.
    lambda: f64,
}

impl Fit<'_> {
    /// The noise levels at `eval`: given, or estimated from its residuals.
    fn noise(&self, logs: &[BenchLog], eval: &Evaluation) -> Vec<f64> {
        residual_sums(logs, self.sensors, eval)
            .into_iter()
            .zip(self.given)
            .map(|(s, g)| g.unwrap_or_else(|| estimated_noise(s)))
            .collect()
    }

    /// Fits `theta` to `logs` (up to `budget` iterations in all): Levenberg-Marquardt with the
    /// noise levels re-estimated from the residuals after every step that lowers the cost (a
    /// trial is compared with the current point at the same levels). Returns the evaluation at
    /// the end, the noise levels and whether the fit converged.
    fn run(&mut self, logs: &[BenchLog], budget: usize, decrement: f64) -> Result<(Evaluation, Vec<f64>, bool)> {
        let (free, p, config) = (&self.config.free, self.config.free.len(), self.config);
        let set = apply(self.start, free, &self.theta)?;
        let mut eval = evaluate(self.kind, &set, free, logs, config.tolerances)?;
        let mut sigma = self.noise(logs, &eval);
        let mut normal_eq = normal(logs, self.sensors, &eval, &sigma, p);
        let mut lambda = self.lambda;
        while self.iterations < budget {
            if normal_eq.decrement().is_some_and(|d| d < decrement) {
                self.lambda = lambda;
                return Ok((eval, sigma, true));
            }
            let Some(delta) = normal_eq.step(lambda) else {
                lambda *= 4.0;
                if lambda > MAX_DAMPING {
                    break;
                }
                continue;
            };
            self.iterations += 1;
            let trial: Vec<f64> = self.theta.iter().zip(&delta).map(|(t, d)| t + d).collect();
            // A trial set a parameter refuses, or whose run diverges, is a failed step.
            let tried = apply(self.start, free, &trial)
                .and_then(|set| evaluate(self.kind, &set, free, logs, config.tolerances));
            let small = delta.iter().all(|d| d.abs() <= config.step_tolerance);
            match tried {
                Ok(next) if normal(logs, self.sensors, &next, &sigma, p).cost <= normal_eq.cost => {
                    self.theta = trial;
                    eval = next;
                    sigma = self.noise(logs, &eval);
                    normal_eq = normal(logs, self.sensors, &eval, &sigma, p);
                    lambda = (lambda / 3.0).max(1e-12);
                    if small {
                        self.lambda = lambda;
                        return Ok((eval, sigma, true));
                    }
                }
                // No descent left at the step tolerance: the minimum, to it.
                Ok(_) if small => {
                    self.lambda = lambda;
                    return Ok((eval, sigma, true));
                }
                _ => lambda *= 4.0,
            }
            if lambda > MAX_DAMPING {
                break;
            }
        }
        self.lambda = lambda.min(1.0);
        Ok((eval, sigma, false))
    }
}

/// The damping at which the fit gives up a round (no step of any length lowers the cost).
const MAX_DAMPING: f64 = 1e12;

/// Identifies `config.free` of `start` (the model of `kind`) from `logs`: see the module
/// documentation. Bad input (a free path that is unknown, repeated, outside the model or at
/// zero, a noise for a column no log has, fewer values than free parameters, a LuGre set) is an
/// error before any run.
pub fn identify(
    kind: SystemKind,
    start: &Parameters,
    logs: &[BenchLog],
    config: &IdentifyConfig,
) -> Result<Identification> {
    check_inputs(kind, start, logs, config)?;
    let free = &config.free;
    let p = free.len();
    let sensors = Sensors::new(logs);
    let given: Vec<Option<f64>> = sensors
        .names
        .iter()
        .map(|n| config.noise.iter().find(|(c, _)| c == n).map(|&(_, s)| s))
        .collect();
    let mut fit = Fit {
        kind,
        start,
        config,
        sensors: &sensors,
        given: &given,
        theta: free.iter().map(|f| start.get(f).map(f64::ln)).collect::<Result<_>>()?,
        iterations: 0,
        lambda: 1e-3,
    };
    // The growing horizon (the module documentation).
    let span = logs
        .iter()
        .map(|l| l.times[l.times.len() - 1] - l.times[0])
        .fold(0.0, f64::max);
    let mut horizon = FIRST_HORIZON;
    while horizon < span {
        let prefix: Vec<BenchLog> = logs.iter().map(|l| l.until(l.times[0] + horizon)).collect();
        let budget = (fit.iterations + PREFIX_ITERATIONS).min(config.max_iterations);
        fit.run(&prefix, budget, PREFIX_DECREMENT)?;
        horizon *= HORIZON_GROWTH;
    }
    let (eval, sigma, converged) = fit.run(logs, config.max_iterations, config.decrement_tolerance)?;
    let Fit { theta, iterations, .. } = fit;
    let fitted = apply(start, free, &theta)?;
    let normal_eq = normal(logs, &sensors, &eval, &sigma, p);
    let values: usize = logs.iter().map(BenchLog::values).sum();
    let residual_variance = 2.0 * normal_eq.cost / (values - p) as f64;
    let l = cholesky(&normal_eq.a).ok_or_else(|| Error::Identification {
        reason: format!(
            "the normal matrix is singular: the logs do not determine {} together (a parameter \
             without effect on the measured columns, or two that act only as one)",
            free.join(", ")
        ),
    })?;
    let covariance: Vec<Vec<f64>> = inverse(&l)
        .into_iter()
        .map(|row| row.into_iter().map(|v| v * residual_variance).collect())
        .collect();
    let z = normal_quantile(0.975);
    let parameters: Vec<ParameterEstimate> = free
        .iter()
        .enumerate()
        .map(|(j, path)| {
            let estimate = theta[j].exp();
            let se = covariance[j][j].sqrt();
            ParameterEstimate {
                path: path.clone(),
                start: start.get(path).expect("checked"),
                estimate,
                std: estimate * se,
                log_std: se,
                ci95: [estimate * (-z * se).exp(), estimate * (z * se).exp()],
            }
        })
        .collect();
    let correlation: Vec<Vec<f64>> = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| covariance[i][j] / (covariance[i][i] * covariance[j][j]).sqrt())
                .collect()
        })
        .collect();
    let columns: Vec<ColumnFit> = residual_sums(logs, &sensors, &eval)
        .into_iter()
        .enumerate()
        .map(|(i, s)| ColumnFit {
            name: sensors.names[i].clone(),
            residual_rms: (s.0 / s.1 as f64).sqrt(),
            noise: sigma[i],
            noise_given: given[i].is_some(),
            values: s.1,
        })
        .collect();
    let mut warnings = advice::warnings(&parameters, &correlation, &columns);
    if !converged {
        warnings.push(format!(
            "the fit did not converge in {iterations} iterations (the last steps still moved ln p by more \
             than {}): the estimates and intervals are those of the last iterate",
            config.step_tolerance
        ));
    }
    let scaling = if kind == SystemKind::Hwa && fitted.friction_law(SystemKind::Hwa) != FrictionLaw::Tanh {
        warnings.push(
            "no scaling coefficient s* for the fitted set: its propagation runs the prediction, whose reduced models \
             are the tanh law's (`steerfeel paper --params FITTED.toml` searches s* on the LuGre models)"
                .into(),
        );
        None
    } else if kind == SystemKind::Hwa {
        match scaling_estimate(&fitted, free, &theta, &covariance, config.scaling_check) {
            Ok(s) => Some(s),
            Err(e) => {
                warnings.push(format!("no scaling coefficient s* for the fitted set: {e}"));
                None
            }
        }
    } else {
        None
    };
    Ok(Identification {
        kind,
        params: fitted,
        parameters,
        correlation,
        columns,
        residual_variance,
        scaling,
        warnings,
        iterations,
        converged,
    })
}

/// The step in `ln p` of the central difference of the predicted s* (the prediction is smooth on
/// this scale; on much finer ones its inner minimisation's tolerance shows).
const SCALING_LOG_STEP: f64 = 1e-3;

/// s* of the fitted HWA `fitted` with its interval: see the module documentation.
fn scaling_estimate(
    fitted: &Parameters,
    free: &[String],
    theta: &[f64],
    covariance: &[Vec<f64>],
    check: Option<ScalingCheck>,
) -> Result<ScalingEstimate> {
    let config = ScalingConfig::default();
    let estimate = scaling_coefficient(fitted, &config)?.scaling_coefficient;
    let ln_predicted = |set: &Parameters| -> Result<f64> {
        predict_scaling(set.eps(), set.hwa(), set.excitation())
            .map(|p| p.scaling_coefficient.ln())
            .map_err(|e| Error::Identification {
                reason: format!("the predicted s* of a set beside the fit: {e}"),
            })
    };
    let mut gradient = Vec::with_capacity(free.len());
    for j in 0..free.len() {
        let shifted = |h: f64| {
            let mut t = theta.to_vec();
            t[j] += h;
            apply(fitted, free, &t).and_then(|s| ln_predicted(&s))
        };
        gradient.push((shifted(SCALING_LOG_STEP)? - shifted(-SCALING_LOG_STEP)?) / (2.0 * SCALING_LOG_STEP));
    }
    let variance: f64 = (0..free.len())
        .flat_map(|i| (0..free.len()).map(move |j| (i, j)))
        .map(|(i, j)| gradient[i] * covariance[i][j] * gradient[j])
        .sum();
    let z = normal_quantile(0.975);
    let sd = variance.max(0.0).sqrt();
    let sampled = match check {
        Some(check) if check.samples > 0 => Some(sample_scaling(fitted, free, theta, covariance, check, &config)?),
        _ => None,
    };
    Ok(ScalingEstimate {
        estimate,
        ci95: [estimate * (-z * sd).exp(), estimate * (z * sd).exp()],
        sampled,
    })
}

/// A standard normal draw from `rng` (the inverse distribution function of a uniform in (0, 1)).
pub(crate) fn normal_draw(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    normal_quantile(u)
}

/// s* over `check.samples` sets drawn from the covariance of `ln p` around `theta`.
fn sample_scaling(
    fitted: &Parameters,
    free: &[String],
    theta: &[f64],
    covariance: &[Vec<f64>],
    check: ScalingCheck,
    config: &ScalingConfig,
) -> Result<SampledScaling> {
    let l = cholesky(covariance).ok_or_else(|| Error::Identification {
        reason: "the covariance is not positive definite: no sets can be drawn from it".into(),
    })?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(check.seed);
    let draws: Vec<Vec<f64>> = (0..check.samples)
        .map(|_| {
            let z: Vec<f64> = (0..free.len()).map(|_| normal_draw(&mut rng)).collect();
            (0..free.len())
                .map(|i| theta[i] + (0..=i).map(|k| l[i][k] * z[k]).sum::<f64>())
                .collect()
        })
        .collect();
    let found: Vec<Option<f64>> = draws
        .par_iter()
        .map(|t| {
            apply(fitted, free, t)
                .and_then(|set| scaling_coefficient(&set, config))
                .ok()
                .map(|r| r.scaling_coefficient)
        })
        .collect();
    let mut values: Vec<f64> = found.iter().flatten().copied().collect();
    values.sort_by(f64::total_cmp);
    let failed = check.samples - values.len();
    if values.is_empty() {
        return Err(Error::Identification {
            reason: format!(
                "no s* found for any of the {} sets drawn from the covariance",
                check.samples
            ),
        });
    }
    Ok(SampledScaling {
        ci95: [quantile(&values, 0.025), quantile(&values, 0.975)],
        samples: values.len(),
        failed,
    })
}

/// The `q` quantile of the sorted `values` (linear between order statistics).
fn quantile(values: &[f64], q: f64) -> f64 {
    let x = q * (values.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let next = values[(i + 1).min(values.len() - 1)];
    values[i] + f * (next - values[i])
}
