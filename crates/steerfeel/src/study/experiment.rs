//! The paper's experiment (section 4): the HWA motor torque amplitude whose steering wheel angle
//! best follows the EPS reference, with tau_HWA, the scaling coefficient and the criterion.
//!
//! Stage a: the EPS under the reference pulse T_max (1(t) - 1(t - tau)) (Eq. 4.5).
//! Stage b: the HWA family of pulses A_j (1(t) - 1(t - tau)) (Eq. 4.6) over a grid of amplitudes,
//! run in parallel, then a refinement of the minimum of the mean relative error (Eq. 4.4) over the
//! window [0, 5 tau_HWA]: Brent on a surrogate that interpolates the simulated angles in the
//! amplitude, each minimiser simulated and added to it until one lies within half the tolerance.
//! tau_HWA depends on the best member and the window on tau_HWA, so both are solved together by
//! fixed-point iteration.

use argmin::core::{CostFunction, Executor};
use argmin::solver::brent::BrentOpt;
use rayon::prelude::*;

use crate::error::{Error, Result};
use steerfeel_core::{samples_up_to, Eps, Hwa, Sampling, SolverConfig};

use crate::study::metric::{mean_relative_error, momentary_relative_error, time_constant, TimeConstantFailure, DEFAULT_TAU_FRACTION};
use crate::io::Parameters;
use crate::input::{Inputs, Signal};
use crate::run::{simulate, Trajectory};

/// The amplitudes of the paper's Table 1 [N m], index 0 to 12.
pub const PAPER_AMPLITUDES: [f64; 13] = [
    0.0, 0.40704, 0.42965, 1.0176, 1.5151, 2.0126, 2.5101, 3.0075, 3.2769, 3.3026, 3.505, 4.0025, 4.5,
];

/// How the experiment is run. Defaults reproduce the paper's procedure.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentConfig {
    /// The grid of HWA amplitudes [N m], each in [0, T_max]. Default: the paper's 13.
    pub amplitudes: Vec<f64>,
    /// The solver (default [`SolverConfig::DEFAULT`]: Dopri5, rtol 1e-6, atol 1e-8).
    pub solver: SolverConfig,
    /// Interval between the samples the error is computed on [s]. Default 1e-3 s.
    pub sample_interval: f64,
    /// Fraction of the settled angle that defines tau_HWA. Default 1 - 1/e (the paper prints
    /// 62.31 %, most likely a transposition of 63.21 %).
    pub tau_fraction: f64,
    /// Accuracy of the refined best amplitude [N m]. Default 1e-4.
    pub refine_tolerance: f64,
    /// Initial length of every simulation [s]; extended automatically when 5 tau needs more.
    /// Default 5.5 s (5 tau_HWA of the paper is 4.915 s).
    pub horizon: f64,
    /// The criterion of Eq. 4.1: the best mean relative error must be at most this [%]. Default 5.
    pub criterion_pct: f64,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            amplitudes: PAPER_AMPLITUDES.to_vec(),
            solver: SolverConfig::default(),
            sample_interval: 1e-3,
            tau_fraction: DEFAULT_TAU_FRACTION,
            refine_tolerance: 1e-4,
            horizon: 5.5,
            criterion_pct: 5.0,
        }
    }
}

/// One simulated HWA run of the experiment: a member of the family (a row of Table 1) or the
/// refined best.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Pulse amplitude T^b_em'(j) [N m].
    pub amplitude: f64,
    /// The HWA motor torque it was run with, T^b_em'(t)(j) (Eq. 4.6).
    pub motor_torque: Signal,
    /// Mean relative error of Eq. 4.4 over [0, 5 tau_HWA] [%].
    pub mean_relative_error_pct: f64,
    /// The HWA trajectory.
    pub trajectory: Trajectory,
}

/// Receives progress of a long experiment (the CLI draws a bar from it).
pub trait Progress: Sync {
    /// A family member finished (`done` of `total`).
    fn member_done(&self, _done: usize, _total: usize) {}
    /// The refinement evaluated `amplitude` with mean relative error `error_pct`.
    fn refinement_evaluated(&self, _amplitude: f64, _error_pct: f64) {}
}

/// A [`Progress`] that reports nothing.
pub struct NoProgress;
impl Progress for NoProgress {}

/// Everything the experiment found.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentResult {
    /// The configuration used.
    pub config: ExperimentConfig,
    /// Reference amplitude T_max [N m].
    pub reference_amplitude: f64,
    /// Pulse duration tau [s].
    pub pulse_duration: f64,
    /// Stage a: the EPS trajectory under the reference pulse.
    pub reference: Trajectory,
    /// The EPS reference motor torque T^a_em(t) (Eq. 4.5).
    pub reference_torque: Signal,
    /// Stage b: the grid family, in grid order (`family[j]` is grid index j).
    pub family: Vec<Member>,
    /// The refined best amplitude, its torque and its trajectory (a simulated run, not an
    /// interpolation; it may coincide with a grid member).
    pub best: Member,
    /// tau_HWA of the best member [s].
    pub tau_hwa: f64,
    /// End of the error window, 5 tau_HWA [s].
    pub window_end: f64,
    /// Number of samples in the window (including t = 0).
    pub window_samples: usize,
    /// Momentary relative error of the best member (Eq. 4.2) at each sample of the window [%]
    /// (`None` where the reference is zero).
    pub momentary_error_pct: Vec<Option<f64>>,
    /// Mean momentary error of the best member inside the excitation window [0, tau] [%].
    pub excitation_window_error_pct: f64,
    /// s_EPS2HWA = best amplitude / T_max (Eq. 5.1).
    pub scaling_coefficient: f64,
    /// Whether the best error meets the criterion of Eq. 4.1.
    pub criterion_met: bool,
    /// Outer fixed-point iterations of (window, best amplitude, tau_HWA).
    pub iterations: usize,
    /// Number of HWA simulations run (grid plus refinement).
    pub hwa_simulations: usize,
}

impl ExperimentConfig {
    fn validate(&self, t_max: f64) -> Result<()> {
        let bad = |name: &str, value: String, expected: String| {
            Err(Error::InvalidSetting {
                name: name.into(),
                value,
                expected,
            })
        };
        if self.amplitudes.is_empty() {
            return bad("amplitudes", "[]".into(), "at least one amplitude".into());
        }
        for &a in &self.amplitudes {
            if !(a.is_finite() && (0.0..=t_max).contains(&a)) {
                return bad(
                    "amplitudes",
                    a.to_string(),
                    format!("amplitudes in [0, T_max = {t_max}] N m"),
                );
            }
        }
        if !(self.sample_interval.is_finite() && self.sample_interval > 0.0) {
            return bad("sample", self.sample_interval.to_string(), "an interval > 0 s".into());
        }
        if !(self.tau_fraction > 0.0 && self.tau_fraction < 1.0) {
            return bad(
                "tau_fraction",
                self.tau_fraction.to_string(),
                "a fraction strictly between 0 and 1".into(),
            );
        }
        if !(self.refine_tolerance.is_finite() && self.refine_tolerance > 0.0) {
            return bad(
                "refine_tolerance",
                self.refine_tolerance.to_string(),
                "a tolerance > 0 N m".into(),
            );
        }
        if !(self.horizon.is_finite() && self.horizon > self.sample_interval) {
            return bad(
                "horizon",
                self.horizon.to_string(),
                "a time > the sample interval".into(),
            );
        }
        if !(self.criterion_pct.is_finite() && self.criterion_pct > 0.0) {
            return bad("criterion", self.criterion_pct.to_string(), "a percentage > 0".into());
        }
        self.solver.validate()?;
        Ok(())
    }
}

/// The reference pulse T_max (1(t) - 1(t - tau)) (Eq. 4.5) of `params.excitation`.
fn reference_pulse(params: &Parameters) -> Signal {
    Signal::pulse(params.excitation.reference_amplitude, params.excitation.duration)
}

/// Stage a: the EPS steering wheel trajectory under the reference pulse (Eq. 4.5).
pub fn reference_trajectory(params: &Parameters, solver: &SolverConfig, sampling: Sampling) -> Result<Trajectory> {
    simulate(&Eps::new(params.eps), &Inputs::motor(reference_pulse(params)), *solver, sampling)
}

/// Stage b: one HWA family member under the pulse of amplitude `amplitude` (Eq. 4.6).
pub fn hwa_trajectory(
    params: &Parameters,
    amplitude: f64,
    solver: &SolverConfig,
    sampling: Sampling,
) -> Result<Trajectory> {
    let pulse = Inputs::motor(Signal::pulse(amplitude, params.excitation.duration));
    simulate(&Hwa::new(params.hwa), &pulse, *solver, sampling)
}

/// Simulations of the HWA by amplitude, reused across the fixed-point iterations: each run is
/// kept with its steering wheel angle column (the surrogate's node values).
struct Cache<'a> {
    params: &'a Parameters,
    solver: SolverConfig,
    sampling: Sampling,
    runs: Vec<Run>,
}

struct Run {
    amplitude: f64,
    trajectory: Trajectory,
    angle: Vec<f64>,
}

impl Run {
    fn new(amplitude: f64, trajectory: Trajectory) -> Self {
        let angle = trajectory.column(Hwa::STEERING_WHEEL_ANGLE);
        Self {
            amplitude,
            trajectory,
            angle,
        }
    }
}

impl Cache<'_> {
    fn get(&mut self, amplitude: f64) -> Result<&Run> {
        if let Some(i) = self.runs.iter().position(|r| r.amplitude == amplitude) {
            return Ok(&self.runs[i]);
        }
        let t = hwa_trajectory(self.params, amplitude, &self.solver, self.sampling)?;
        self.runs.push(Run::new(amplitude, t));
        Ok(self.runs.last().expect("pushed"))
    }
}

/// The surrogate of the refinement: the HWA steering wheel angle at every sample interpolated
/// in the amplitude (Lagrange, through a few simulated nodes), and its mean relative error.
struct Surrogate<'a> {
    nodes: Vec<(f64, &'a [f64])>,
    reference: &'a [f64],
    window: usize,
}

impl Surrogate<'_> {
    /// Eq. 4.4 of the interpolated angle at `amplitude` [%].
    fn error(&self, amplitude: f64) -> f64 {
        let weights = lagrange_weights(&self.nodes, amplitude);
        let mut sum = 0.0;
        let mut n = 0usize;
        for k in 0..self.window {
            let r = self.reference[k];
            if r != 0.0 {
                let c: f64 = self.nodes.iter().zip(&weights).map(|(&(_, a), w)| w * a[k]).sum();
                sum += ((c - r) / r).abs(); // Eq. 4.2 without the 100 %
                n += 1;
            }
        }
        if n == 0 {
            f64::INFINITY
        } else {
            sum / n as f64 * 100.0 // Eq. 4.4
        }
    }
}

impl CostFunction for Surrogate<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, amplitude: &f64) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.error(*amplitude))
    }
}

/// Runs the whole experiment of section 4 on `params`.
pub fn run_experiment(
    params: &Parameters,
    config: &ExperimentConfig,
    progress: &dyn Progress,
) -> Result<ExperimentResult> {
    let t_max = params.excitation.reference_amplitude;
    config.validate(t_max)?;
    let mut horizon = config.horizon;
    loop {
        match run_with_horizon(params, config, horizon, progress)? {
            Outcome::Done(result) => return Ok(*result),
            Outcome::NeedHorizon(needed) => {
                let next = (needed * 1.25).max(horizon * 1.5);
                if next > 600.0 {
                    return Err(Error::TimeConstant {
                        reason: format!("5 tau would need a run longer than {next:.1} s: the system barely settles"),
                    });
                }
                horizon = next;
            }
        }
    }
}

enum Outcome {
    Done(Box<ExperimentResult>),
    NeedHorizon(f64),
}

fn run_with_horizon(
    params: &Parameters,
    config: &ExperimentConfig,
    horizon: f64,
    progress: &dyn Progress,
) -> Result<Outcome> {
    let sampling = Sampling {
        t_end: horizon,
        interval: config.sample_interval,
    };
    let solver = config.solver;
    let interval = config.sample_interval;
    // Stage a and the stage b grid together: the reference runs beside the family (rayon).
    let total = config.amplitudes.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let (reference, grid) = rayon::join(
        || reference_trajectory(params, &solver, sampling),
        || {
            config
                .amplitudes
                .par_iter()
                .map(|&a| {
                    let t = hwa_trajectory(params, a, &solver, sampling);
                    let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    progress.member_done(d, total);
                    t
                })
                .collect::<Result<Vec<Trajectory>>>()
        },
    );
    let reference = reference?;
    let ref_angle = reference.column(Eps::STEERING_WHEEL_ANGLE);
    // The grid's runs are the cache's first `total`, in grid order.
    let mut cache = Cache {
        params,
        solver,
        sampling,
        runs: config
            .amplitudes
            .iter()
            .zip(grid?)
            .map(|(&a, t)| Run::new(a, t))
            .collect(),
    };

    // Start the window from the time constant of the grid's best member under the reference's
    // own window: close to the answer, so the first refinement is nearly the last (the later
    // rounds then mostly hit the cache).
    let ref_tau = match time_constant(&ref_angle, interval, config.tau_fraction) {
        Ok(t) => t,
        Err(TimeConstantFailure::HorizonTooShort { needed }) => return Ok(Outcome::NeedHorizon(needed)),
        Err(f) => return Err(f.into()),
    };
    let t_last = (ref_angle.len() - 1) as f64 * interval;
    let first_window = samples_up_to((5.0 * ref_tau).min(t_last), interval);
    let grid_best = grid_errors(&cache.runs[..total], &ref_angle, first_window)
        .into_iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
        .expect("non-empty grid");
    let grid_tau = match time_constant(&cache.runs[grid_best].angle, interval, config.tau_fraction) {
        Ok(t) => t,
        Err(TimeConstantFailure::HorizonTooShort { needed }) => return Ok(Outcome::NeedHorizon(needed)),
        // The grid's best does not move (e.g. a grid of zeros): start from the reference.
        Err(TimeConstantFailure::NotFound(_)) => ref_tau,
    };
    // Closer still: the fixed point the surrogate of the grid predicts (no simulation).
    let mut tau = surrogate_time_constant(config, &cache.runs, &ref_angle, grid_tau);
    let mut iterations = 0;
    let (best_amplitude, best_error) = loop {
        iterations += 1;
        let window_end = 5.0 * tau;
        if window_end > t_last * (1.0 + 1e-12) {
            return Ok(Outcome::NeedHorizon(window_end));
        }
        let window = samples_up_to(window_end, interval);
        let errors = grid_errors(&cache.runs[..total], &ref_angle, window);
        let (amp, err) = refine(config, &mut cache, &ref_angle, window, &errors, progress)?;
        let next = match time_constant(&cache.get(amp)?.angle, interval, config.tau_fraction) {
            Ok(t) => t,
            Err(TimeConstantFailure::HorizonTooShort { needed }) => return Ok(Outcome::NeedHorizon(needed)),
            Err(f) => return Err(f.into()),
        };
        let converged = (next - tau).abs() <= 1e-9 * tau;
        tau = next;
        if converged {
            break (amp, err);
        }
        if iterations >= 50 {
            return Err(Error::TimeConstant {
                reason: format!(
                    "the window / best amplitude / tau_HWA iteration did not settle in 50 rounds (last tau {tau} s)"
                ),
            });
        }
    };

    let window_end = 5.0 * tau;
    if window_end > t_last * (1.0 + 1e-12) {
        return Ok(Outcome::NeedHorizon(window_end));
    }
    let window = samples_up_to(window_end, interval);
    let hwa_simulations = cache.runs.len();
    let best = cache.get(best_amplitude)?;
    let momentary = momentary_relative_error(&ref_angle[..window], &best.angle[..window]);
    let excitation_samples = samples_up_to(params.excitation.duration, interval).min(window);
    let excitation_window_error_pct = mean_relative_error(&ref_angle, &best.angle, 0..excitation_samples)
        .ok_or_else(|| Error::TimeConstant {
            reason: "the EPS reference stays at 0 over the excitation window [0, tau]: its relative error is undefined"
                .into(),
        })?;
    let best_trajectory = best.trajectory.clone();
    let errors = grid_errors(&cache.runs[..total], &ref_angle, window);
    let duration = params.excitation.duration;
    let family = cache
        .runs
        .into_iter()
        .take(total)
        .zip(errors)
        .map(|(run, mean_relative_error_pct)| Member {
            amplitude: run.amplitude,
            motor_torque: Signal::pulse(run.amplitude, duration),
            mean_relative_error_pct,
            trajectory: run.trajectory,
        })
        .collect::<Vec<_>>();
    Ok(Outcome::Done(Box::new(ExperimentResult {
        config: config.clone(),
        reference_amplitude: params.excitation.reference_amplitude,
        pulse_duration: duration,
        reference_torque: reference_pulse(params),
        reference,
        best: Member {
            amplitude: best_amplitude,
            motor_torque: Signal::pulse(best_amplitude, duration),
            mean_relative_error_pct: best_error,
            trajectory: best_trajectory,
        },
        family,
        tau_hwa: tau,
        window_end,
        window_samples: window,
        momentary_error_pct: momentary,
        excitation_window_error_pct,
        scaling_coefficient: best_amplitude / params.excitation.reference_amplitude,
        criterion_met: best_error <= config.criterion_pct,
        iterations,
        hwa_simulations,
    })))
}

/// Most refinement rounds (one HWA simulation each) before the refinement gives up converging.
const MAX_REFINEMENT_ROUNDS: usize = 30;

/// Eq. 4.4 of each of `runs` over samples `0..window` [%] (infinite where no sample counts).
fn grid_errors(runs: &[Run], reference: &[f64], window: usize) -> Vec<f64> {
    runs.iter()
        .map(|r| mean_relative_error(reference, &r.angle, 0..window).unwrap_or(f64::INFINITY))
        .collect()
}

/// The grid's best member and its neighbours, which bracket the minimum: `(lo, hi, best)`, with
/// `best = (amplitude, error)`. `None` when there is nothing to refine (a single amplitude, or
/// neighbours within `tolerance`).
fn bracket(amplitudes: &[f64], errors: &[f64], tolerance: f64) -> (Option<(f64, f64)>, (f64, f64)) {
    // Sort the grid by amplitude so neighbours bracket the minimum.
    let mut order: Vec<usize> = (0..errors.len()).collect();
    order.sort_by(|&a, &b| amplitudes[a].total_cmp(&amplitudes[b]));
    let pos = (0..order.len())
        .min_by(|&a, &b| errors[order[a]].total_cmp(&errors[order[b]]))
        .expect("non-empty grid");
    let grid_best = (amplitudes[order[pos]], errors[order[pos]]);
    let lo = amplitudes[order[pos.saturating_sub(1)]];
    let hi = amplitudes[order[(pos + 1).min(order.len() - 1)]];
    let range = (order.len() >= 2 && hi - lo > tolerance).then_some((lo, hi));
    (range, grid_best)
}

/// Least node spacing of the surrogate in the bracket `[lo, hi]`.
fn node_spacing(lo: f64, hi: f64, tolerance: f64) -> f64 {
    ((hi - lo) / 64.0).max(2.0 * tolerance)
}

/// Where the surrogate through the runs around `estimate` in `[lo, hi]` has its minimum of
/// Eq. 4.4 over samples `0..window`, to a twentieth of `tolerance` (Brent, argmin).
fn surrogate_minimiser(
    runs: &[Run],
    (lo, hi): (f64, f64),
    estimate: f64,
    tolerance: f64,
    reference: &[f64],
    window: usize,
) -> Result<f64> {
    let nodes = surrogate_nodes(runs, lo, hi, estimate, node_spacing(lo, hi, tolerance));
    let (a, b) = nodes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), n| (a.min(n.0), b.max(n.0)));
    if b - a <= tolerance {
        return Ok(estimate);
    }
    let surrogate = Surrogate {
        nodes,
        reference,
        window,
    };
    // Brent's accuracy is 3 (eps |x| + t): eps = sqrt(machine epsilon).
    let brent = BrentOpt::new(a, b).set_tolerance(f64::EPSILON.sqrt(), tolerance / 60.0);
    let run = Executor::new(surrogate, brent)
        .configure(|s| s.max_iters(500))
        .run()
        .map_err(|e| Error::Optimizer(e.to_string()))?;
    run.state()
        .best_param
        .ok_or_else(|| Error::Optimizer("no best amplitude".into()))
}

/// The fixed point of (window, best amplitude, tau_HWA) found on the surrogate of the grid alone,
/// from `tau`: the window the refinement should start from, so that its first simulation is
/// already near the answer. No simulation is run; where the surrogate cannot say (no bracket, a
/// trajectory without a time constant, no convergence), `tau` is returned unchanged.
fn surrogate_time_constant(config: &ExperimentConfig, runs: &[Run], reference: &[f64], tau: f64) -> f64 {
    let interval = config.sample_interval;
    let t_last = (reference.len() - 1) as f64 * interval;
    let mut current = tau;
    for _ in 0..50 {
        if 5.0 * current > t_last {
            return tau;
        }
        let window = samples_up_to(5.0 * current, interval);
        let errors = grid_errors(&runs[..config.amplitudes.len()], reference, window);
        let (Some(range), grid_best) = bracket(&config.amplitudes, &errors, config.refine_tolerance) else {
            return tau;
        };
        let Ok(a) = surrogate_minimiser(runs, range, grid_best.0, config.refine_tolerance, reference, window) else {
            return tau;
        };
        let nodes = surrogate_nodes(
            runs,
            range.0,
            range.1,
            a,
            node_spacing(range.0, range.1, config.refine_tolerance),
        );
        let angle = interpolate_angle(&nodes, a, reference.len());
        let Ok(next) = time_constant(&angle, interval, config.tau_fraction) else {
            return tau;
        };
        if (next - current).abs() <= 1e-9 * current {
            return next;
        }
        current = next;
    }
    tau
}

/// Refinement of the grid minimum inside its neighbours; returns (amplitude, error), the
/// amplitude one that was simulated and the error that of its simulation.
///
/// Each round interpolates the simulated angles in the amplitude (the surrogate: Lagrange
/// through at most four simulated nodes around the current estimate, at least
/// `(hi - lo) / 64` apart so that the solver's round-off is not differentiated), minimises the
/// surrogate's Eq. 4.4 with Brent (argmin) to a twentieth of the tolerance, and simulates the
/// minimiser, which becomes a node. It ends when a simulated node lies within half the tolerance
/// of the surrogate's minimiser. The surrogate is smooth in the amplitude where the adaptive
/// solver's error is not, so the answer does not jitter with the step sequence; and every
/// simulation lands near the answer, so one or two rounds usually do.
fn refine(
    config: &ExperimentConfig,
    cache: &mut Cache<'_>,
    ref_angle: &[f64],
    window: usize,
    errors: &[f64],
    progress: &dyn Progress,
) -> Result<(f64, f64)> {
    let tol = config.refine_tolerance;
    let (range, grid_best) = bracket(&config.amplitudes, errors, tol);
    let Some((lo, hi)) = range else {
        return Ok(grid_best);
    };
    let real_error = |angle: &[f64]| mean_relative_error(ref_angle, angle, 0..window).unwrap_or(f64::INFINITY);
    let mut estimate = grid_best.0;
    for _ in 0..MAX_REFINEMENT_ROUNDS {
        let minimiser = surrogate_minimiser(&cache.runs, (lo, hi), estimate, tol, ref_angle, window)?;
        let nearest = cache
            .runs
            .iter()
            .filter(|r| (lo..=hi).contains(&r.amplitude))
            .min_by(|x, y| {
                (x.amplitude - minimiser)
                    .abs()
                    .total_cmp(&(y.amplitude - minimiser).abs())
            })
            .expect("the bracket's ends are simulated");
        if (nearest.amplitude - minimiser).abs() <= tol / 2.0 {
            let found = (nearest.amplitude, real_error(&nearest.angle));
            // Never return worse than the grid.
            return Ok(if found.1 <= grid_best.1 { found } else { grid_best });
        }
        let run = cache.get(minimiser)?;
        progress.refinement_evaluated(minimiser, real_error(&run.angle));
        estimate = minimiser;
    }
    Err(Error::Optimizer(format!(
        "the amplitude refinement did not settle in {MAX_REFINEMENT_ROUNDS} rounds in [{lo}, {hi}] N m (last estimate {estimate} N m)"
    )))
}

/// The surrogate's angle at `amplitude` at every one of the first `len` samples.
fn interpolate_angle(nodes: &[(f64, &[f64])], amplitude: f64, len: usize) -> Vec<f64> {
    let weights = lagrange_weights(nodes, amplitude);
    (0..len)
        .map(|k| nodes.iter().zip(&weights).map(|(&(_, a), w)| w * a[k]).sum())
        .collect()
}

/// The Lagrange basis of `nodes` at `amplitude`.
fn lagrange_weights(nodes: &[(f64, &[f64])], amplitude: f64) -> Vec<f64> {
    (0..nodes.len())
        .map(|i| {
            let ai = nodes[i].0;
            nodes
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, &(aj, _))| (amplitude - aj) / (ai - aj))
                .product()
        })
        .collect()
}

/// The surrogate's nodes: the simulated run nearest `estimate` in `[lo, hi]`, then the nearest
/// ones on alternate sides, each at least `spacing` from those taken, four at most.
fn surrogate_nodes(runs: &[Run], lo: f64, hi: f64, estimate: f64, spacing: f64) -> Vec<(f64, &[f64])> {
    let mut inside: Vec<&Run> = runs.iter().filter(|r| (lo..=hi).contains(&r.amplitude)).collect();
    inside.sort_by(|x, y| {
        (x.amplitude - estimate)
            .abs()
            .total_cmp(&(y.amplitude - estimate).abs())
    });
    let mut taken: Vec<&Run> = Vec::with_capacity(4);
    let far_enough = |taken: &[&Run], r: &Run| taken.iter().all(|t| (t.amplitude - r.amplitude).abs() >= spacing);
    if let Some(first) = inside.first() {
        taken.push(first);
    }
    let centre = taken.first().map_or(estimate, |r| r.amplitude);
    let (mut left, mut right): (Vec<&Run>, Vec<&Run>) = inside.iter().skip(1).partition(|r| r.amplitude < centre);
    left.reverse();
    right.reverse();
    // Alternate sides, nearest first; a side that runs out leaves the places to the other.
    let mut side_left = true;
    while taken.len() < 4 && !(left.is_empty() && right.is_empty()) {
        let side = if (side_left && !left.is_empty()) || right.is_empty() {
            &mut left
        } else {
            &mut right
        };
        if let Some(r) = side.pop() {
            if far_enough(&taken, r) {
                taken.push(r);
                side_left = !side_left;
            }
        }
    }
    taken.iter().map(|r| (r.amplitude, r.angle.as_slice())).collect()
}

/// The figures the paper publishes, for side-by-side comparison.
pub mod paper_figures {
    /// Table 1, mean relative error [%] of each of [`super::PAPER_AMPLITUDES`].
    pub const TABLE1_ERROR_PCT: [f64; 13] = [
        96.688, 96.688, 92.303, 69.422, 54.543, 39.854, 25.229, 10.648, 4.568, 4.605, 6.718, 18.556, 32.827,
    ];
    /// The best amplitude T_em'Amp [N m] (Eq. 4.8).
    pub const BEST_AMPLITUDE: f64 = 3.2769;
    /// Its mean relative error [%].
    pub const BEST_ERROR_PCT: f64 = 4.568;
    /// tau_HWA [s].
    pub const TAU_HWA: f64 = 0.983;
    /// s_EPS2HWA (Eq. 5.1).
    pub const SCALING_COEFFICIENT: f64 = 0.7282;
    /// Mean momentary error inside the excitation window [0, 125 ms] [%].
    pub const EXCITATION_WINDOW_ERROR_PCT: f64 = 21.8;

    /// The paper's Table 1 error for an amplitude of its grid, if it is one.
    pub fn table1_error(amplitude: f64) -> Option<f64> {
        super::PAPER_AMPLITUDES
            .iter()
            .position(|&a| a == amplitude)
            .map(|i| TABLE1_ERROR_PCT[i])
    }
}
