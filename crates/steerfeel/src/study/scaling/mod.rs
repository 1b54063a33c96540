//! The scaling coefficient s_EPS2HWA of Eq. 5.1 for one parameter set, fast: the amplitude
//! T_em'Amp of the HWA pulse whose steering wheel angle best follows the EPS reference (the
//! minimum of Eq. 4.4 over [0, 5 tau_HWA]), found from one EPS run and a few HWA runs, with no
//! family grid and no bound on the amplitude.
//!
//! The HWA is nearly linear in the pulse amplitude (only the worm friction and the one-sided
//! contacts are not), so between two runs at amplitudes a and b its angle at each sample is
//! nearly affine in the amplitude, `theta_k(A) = theta_k(a) + (A - a) d_k`. Eq. 4.4 of that angle,
//! `sum_k |theta_k(a) - r_k + (A - a) d_k| / |r_k|`, is a sum of `w_k |A - c_k|` with
//! `w_k = |d_k / r_k|` and `c_k = a - (theta_k(a) - r_k) / d_k`: its minimum is the weighted
//! median of the `c_k`. The first run (at the reference amplitude T_max) gives the homogeneous
//! model `theta_k(A) = A theta_k(T_max) / T_max`; each further run sits at the previous model's
//! minimum (the second at least four node spacings from the first), so the model is a secant,
//! then a parabola, through the runs nearest the answer and converges as a secant does. tau_HWA
//! (and so the window) is that of the model's angle at its minimum, and of the simulated best at
//! the end: the window, the best amplitude and tau_HWA are one fixed point,
//! as in the full search ([`crate::run_experiment`]).

mod design;
mod json;
mod manifest;
mod median;
mod points;
mod ratios;
mod sobol;
mod study;

pub use design::{saltelli_unit_points, Block, Design, DesignKind, DesignPoint, Range, MAX_SAMPLES};
pub use json::{indices_json, prediction_json};
pub use manifest::{parse_study_json, study_json, BootstrapSettings, Settings, Study, StudyKind, FORMAT, STUDY_JSON};
pub use points::{check_points, points_csv, points_header, read_points, PointRow};
pub use ratios::{Factor, Ratio};
pub use sobol::{
    first_order, normal_quantile, sobol_indices, total_order, Bootstrap, Estimate, FactorIndices, SaltelliOutputs,
    SobolIndices,
};
pub use study::{
    merge_shards, prediction_accuracy, run_design, study_indices, sweeps, FactorSweep, Outcome, PointResult,
    PredictionAccuracy, Shard, StudyProgress,
};

use steerfeel_core::{samples_up_to, Hwa, Sampling, SolverConfig};

use crate::error::{Error, Result};
use crate::io::Parameters;
use crate::study::experiment::refine::interpolate_angle;
use crate::study::experiment::{
    check_pulse_fits_horizon, hwa_trajectory, reference_trajectory, run_experiment, ExperimentConfig, NoProgress,
    MAX_HORIZON,
};
use crate::study::metric::{mean_relative_error, time_constant, TimeConstantFailure};
use median::weighted_median;

/// How the scaling coefficient is searched. Defaults are the experiment's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingConfig {
    /// The solver (default [`SolverConfig::DEFAULT`]).
    pub solver: SolverConfig,
    /// Interval between the samples of Eq. 4.4 [s]. Default 1e-3 s.
    pub sample_interval: f64,
    /// Fraction of the settled angle that defines tau_HWA. Default 1 - 1/e.
    pub tau_fraction: f64,
    /// Accuracy of the best amplitude [N m]. Default 1e-4.
    pub tolerance: f64,
    /// Initial length of every run [s]; extended when 5 tau_HWA needs more. Default 5.5 s.
    pub horizon: f64,
    /// The criterion of Eq. 4.1 [%]. Default 5.
    pub criterion_pct: f64,
}

impl Default for ScalingConfig {
    fn default() -> Self {
        Self::from(&ExperimentConfig::default())
    }
}

impl From<&ExperimentConfig> for ScalingConfig {
    /// The experiment's settings (its amplitude grid is not needed).
    fn from(c: &ExperimentConfig) -> Self {
        Self {
            solver: c.solver,
            sample_interval: c.sample_interval,
            tau_fraction: c.tau_fraction,
            tolerance: c.refine_tolerance,
            horizon: c.horizon,
            criterion_pct: c.criterion_pct,
        }
    }
}

impl ScalingConfig {
    fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: f64, expected: &str| {
            Err(Error::InvalidSetting {
                name: name.into(),
                value: value.to_string(),
                expected: expected.into(),
            })
        };
        if !(self.sample_interval.is_finite() && self.sample_interval > 0.0) {
            return bad("sample", self.sample_interval, "an interval > 0 s");
        }
        if !(self.tau_fraction > 0.0 && self.tau_fraction < 1.0) {
            return bad("tau_fraction", self.tau_fraction, "a fraction strictly between 0 and 1");
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("tolerance", self.tolerance, "a tolerance > 0 N m");
        }
        if !(self.horizon.is_finite() && self.horizon > self.sample_interval) {
            return bad("horizon", self.horizon, "a time > the sample interval");
        }
        if !(self.criterion_pct.is_finite() && self.criterion_pct > 0.0) {
            return bad("criterion", self.criterion_pct, "a percentage > 0");
        }
        Ok(self.solver.validate()?)
    }
}

/// The scaling coefficient of one parameter set and what goes with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingResult {
    /// s*_EPS2HWA = T_em'Amp / T_max (Eq. 5.1).
    pub scaling_coefficient: f64,
    /// The best HWA pulse amplitude T_em'Amp [N m] (a simulated run).
    pub amplitude: f64,
    /// Its mean relative error, Eq. 4.4 over [0, 5 tau_HWA] [%].
    pub mean_relative_error_pct: f64,
    /// Its mean momentary error inside the excitation window [0, tau] [%].
    pub excitation_window_error_pct: f64,
    /// tau_HWA of the best run [s].
    pub tau_hwa: f64,
    /// Whether the best error meets the criterion of Eq. 4.1.
    pub criterion_met: bool,
    /// HWA runs made (the EPS reference is one more).
    pub hwa_runs: usize,
}

/// Most HWA runs before the search gives up converging.
const MAX_RUNS: usize = 12;

/// One HWA run: its amplitude and steering wheel angle at every sample.
struct Run {
    amplitude: f64,
    angle: Vec<f64>,
}

/// The scaling coefficient s* of `params` (Eq. 5.1 for unequal EPS and HWA parameters): see the
/// module documentation for the method. Equal to the full search's best amplitude to the
/// tolerance (tested), from one EPS run and usually three HWA runs.
///
/// Where the fast search does not settle in its runs (5 of the 768 points of a Saltelli design
/// of the ten factors over [0.25, 4], all at 11 to 19 % error, far from the criterion), the full
/// search of the experiment (the family grid and its refinement) answers instead; `hwa_runs`
/// then counts its runs.
pub fn scaling_coefficient(params: &Parameters, config: &ScalingConfig) -> Result<ScalingResult> {
    config.validate()?;
    check_pulse_fits_horizon(params, config.tau_fraction)?;
    match fast_scaling_coefficient(params, config) {
        Err(Error::Optimizer(_)) => full_search(params, config),
        other => other,
    }
}

/// s* from the full search of the paper's experiment ([`crate::run_experiment`]).
fn full_search(params: &Parameters, config: &ScalingConfig) -> Result<ScalingResult> {
    let experiment = ExperimentConfig {
        solver: config.solver,
        sample_interval: config.sample_interval,
        tau_fraction: config.tau_fraction,
        refine_tolerance: config.tolerance,
        horizon: config.horizon,
        criterion_pct: config.criterion_pct,
        ..ExperimentConfig::default()
    };
    let r = run_experiment(params, &experiment, &NoProgress)?;
    Ok(ScalingResult {
        scaling_coefficient: r.scaling_coefficient,
        amplitude: r.best.amplitude,
        mean_relative_error_pct: r.best.mean_relative_error_pct,
        excitation_window_error_pct: r.excitation_window_error_pct,
        tau_hwa: r.tau_hwa,
        criterion_met: r.criterion_met,
        hwa_runs: r.hwa_simulations,
    })
}

/// The fast search: one EPS run and a few HWA runs (the module documentation).
fn fast_scaling_coefficient(params: &Parameters, config: &ScalingConfig) -> Result<ScalingResult> {
    let mut horizon = config.horizon;
    loop {
        match search(params, config, horizon)? {
            Ok(result) => return Ok(result),
            Err(needed) => {
                let next = (needed * 1.25).max(horizon * 1.5);
                if next > MAX_HORIZON {
                    return Err(Error::TimeConstant {
                        reason: format!("5 tau would need a run longer than {next:.1} s: the system barely settles"),
                    });
                }
                horizon = next;
            }
        }
    }
}

/// The search with runs of length `horizon`: the result, or the horizon 5 tau_HWA needs.
fn search(
    params: &Parameters,
    config: &ScalingConfig,
    horizon: f64,
) -> Result<std::result::Result<ScalingResult, f64>> {
    let interval = config.sample_interval;
    let sampling = Sampling {
        t_end: horizon,
        interval,
    };
    let t_max = params.excitation().reference_amplitude;
    let run = |amplitude: f64| -> Result<Run> {
        let t = hwa_trajectory(params, amplitude, &config.solver, sampling)?;
        Ok(Run {
            amplitude,
            angle: t.column(Hwa::STEERING_WHEEL_ANGLE),
        })
    };
    // The first HWA run sits at T_max. (Starting at the predicted amplitude, within 1 % of s*,
    // saved few runs: 76 against 77 over 24 points in [0.5, 2], at the price of the prediction,
    // 37 M instructions against about 100 M for an HWA run: 9 % more per s*.)
    let (reference, first) = rayon::join(|| reference_trajectory(params, &config.solver, sampling), || run(t_max));
    let reference = reference?.column(steerfeel_core::Eps::STEERING_WHEEL_ANGLE);
    let mut runs = vec![first?];
    let tau_of = |angle: &[f64]| time_constant(angle, interval, config.tau_fraction);
    let window_of = |tau: f64| -> std::result::Result<usize, f64> {
        let end = 5.0 * tau;
        let t_last = (reference.len() - 1) as f64 * interval;
        if end > t_last * (1.0 + 1e-12) {
            Err(end)
        } else {
            Ok(samples_up_to(end, interval))
        }
    };
    let mut estimate = t_max;
    loop {
        // The model's angle at the estimate, its tau_HWA and window, and its minimum there.
        let model = Model::through(&runs, estimate, config.tolerance);
        let angle = model.angle(estimate);
        let tau = match tau_of(&angle) {
            Ok(t) => t,
            Err(TimeConstantFailure::HorizonTooShort { needed }) => return Ok(Err(needed)),
            Err(f) => return Err(f.into()),
        };
        let window = match window_of(tau) {
            Ok(w) => w,
            Err(needed) => return Ok(Err(needed)),
        };
        let minimum = model
            .minimiser(&reference[..window], estimate, config.tolerance)
            .ok_or_else(|| {
                Error::Optimizer(
                    "the HWA angle does not depend on the pulse amplitude: no amplitude follows the EPS".into(),
                )
            })?;
        let nearest = runs
            .iter()
            .min_by(|x, y| (x.amplitude - minimum).abs().total_cmp(&(y.amplitude - minimum).abs()))
            .expect("at least one run");
        if (nearest.amplitude - minimum).abs() <= config.tolerance / 2.0 && runs.len() >= 2 {
            // The best is a simulated run; its own tau_HWA sets the window it is judged on.
            let tau = match tau_of(&nearest.angle) {
                Ok(t) => t,
                Err(TimeConstantFailure::HorizonTooShort { needed }) => return Ok(Err(needed)),
                Err(f) => return Err(f.into()),
            };
            let window = match window_of(tau) {
                Ok(w) => w,
                Err(needed) => return Ok(Err(needed)),
            };
            let undefined = || Error::TimeConstant {
                reason: "the EPS reference stays at 0 over the error window: Eq. 4.4 is undefined".into(),
            };
            let error = mean_relative_error(&reference, &nearest.angle, 0..window).ok_or_else(undefined)?;
            let excitation = samples_up_to(params.excitation().duration, interval).min(window);
            let excitation_error =
                mean_relative_error(&reference, &nearest.angle, 0..excitation).ok_or_else(undefined)?;
            return Ok(Ok(ScalingResult {
                scaling_coefficient: nearest.amplitude / t_max,
                amplitude: nearest.amplitude,
                mean_relative_error_pct: error,
                excitation_window_error_pct: excitation_error,
                tau_hwa: tau,
                criterion_met: error <= config.criterion_pct,
                hwa_runs: runs.len(),
            }));
        }
        if runs.len() >= MAX_RUNS {
            return Err(Error::Optimizer(format!(
                "the scaling coefficient did not settle in {MAX_RUNS} HWA runs (last estimate {minimum} N m)"
            )));
        }
        // The second run is at least four node spacings (1 %) from the first, towards the
        // homogeneous model's minimum: every later run then lies more than a spacing from one
        // of the two, so the model keeps a secant at least (a run closer than a spacing to a
        // nearer one is left out of it), and the secant differentiates the HWA, not the
        // solver's noise.
        let next = match runs.as_slice() {
            [only] => {
                let step = 4.0 * Model::spacing(only.amplitude, config.tolerance);
                if (minimum - only.amplitude).abs() >= step {
                    minimum
                } else {
                    only.amplitude + if minimum < only.amplitude { -step } else { step }
                }
            }
            _ => minimum,
        };
        runs.push(run(next)?);
        estimate = minimum;
    }
}

/// The HWA angle as a function of the amplitude: the Lagrange polynomial through the (at most
/// three) runs nearest an estimate, each at least [`Model::spacing`] from the others (runs closer
/// than that would differentiate the solver's round-off, not the HWA); homogeneous
/// (`theta(A) = A theta(a) / a`) while there is only one run.
struct Model<'a> {
    nodes: Vec<(f64, &'a [f64])>,
}

impl<'a> Model<'a> {
    /// Least distance between two nodes [N m]: 0.25 % of the amplitude, at least twice the
    /// tolerance.
    fn spacing(amplitude: f64, tolerance: f64) -> f64 {
        (2.5e-3 * amplitude.abs()).max(2.0 * tolerance)
    }

    fn through(runs: &'a [Run], estimate: f64, tolerance: f64) -> Self {
        let mut order: Vec<&Run> = runs.iter().collect();
        order.sort_by(|x, y| {
            (x.amplitude - estimate)
                .abs()
                .total_cmp(&(y.amplitude - estimate).abs())
        });
        let spacing = Self::spacing(estimate, tolerance);
        let mut nodes: Vec<(f64, &[f64])> = Vec::with_capacity(3);
        for r in order {
            if nodes.len() < 3 && nodes.iter().all(|n| (n.0 - r.amplitude).abs() >= spacing) {
                nodes.push((r.amplitude, &r.angle));
            }
        }
        Self { nodes }
    }

    /// The model's angle at `amplitude` at every sample.
    fn angle(&self, amplitude: f64) -> Vec<f64> {
        match self.nodes.as_slice() {
            [(a, angle)] => angle.iter().map(|v| v * amplitude / a).collect(),
            nodes => interpolate_angle(nodes, amplitude, nodes[0].1.len()),
        }
    }

    /// The amplitude that minimises Eq. 4.4 of the model's angle against `reference` (over its
    /// samples), from `estimate`: Newton-like, each round the weighted median of the model
    /// linearised at the current amplitude (`theta_k(A) = theta_k(e) + (A - e) d_k`: the minimum
    /// of `sum_k w_k |A - c_k|` with `c_k = e - (theta_k(e) - r_k) / d_k`, `w_k = |d_k / r_k|`),
    /// until it moves by less than a hundredth of `tolerance`. Samples where the reference is
    /// zero (left out of Eq. 4.4) or the angle does not depend on the amplitude do not count.
    fn minimiser(&self, reference: &[f64], estimate: f64, tolerance: f64) -> Option<f64> {
        let mut e = estimate;
        for _ in 0..50 {
            let h = 1e-3 * Self::spacing(e, tolerance);
            let (lo, mid, hi) = (self.angle(e - h), self.angle(e), self.angle(e + h));
            let points: Vec<(f64, f64)> = (0..reference.len())
                .filter_map(|k| {
                    let (r, d) = (reference[k], (hi[k] - lo[k]) / (2.0 * h));
                    (r != 0.0 && d != 0.0).then(|| (e - (mid[k] - r) / d, (d / r).abs()))
                })
                .collect();
            let next = weighted_median(points)?;
            if (next - e).abs() <= tolerance / 100.0 {
                return Some(next);
            }
            e = next;
        }
        Some(e)
    }
}
