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

mod cache;
pub mod paper_figures;
pub(crate) mod refine;

use rayon::prelude::*;

use crate::error::{Error, Result};
use steerfeel_core::{samples_up_to, Eps, Sampling, SolverConfig, SystemKind};

use crate::input::{Inputs, Signal};
use crate::io::Parameters;
use crate::run::{simulate_kind, Trajectory};
use crate::study::metric::{
    mean_relative_error, momentary_relative_error, time_constant, TimeConstantFailure, DEFAULT_TAU_FRACTION,
};
use cache::{Cache, Run};
use refine::{refine, surrogate_time_constant};

/// The amplitudes of the paper's Table 1 [N m], index 0 to 12.
pub const PAPER_AMPLITUDES: [f64; 13] = [
    0.0, 0.40704, 0.42965, 1.0176, 1.5151, 2.0126, 2.5101, 3.0075, 3.2769, 3.3026, 3.505, 4.0025, 4.5,
];

/// The longest run the experiment (and the fast search of s*) extends its horizon to [s]: where
/// 5 tau_HWA needs more, the search fails with [`Error::TimeConstant`].
pub const MAX_HORIZON: f64 = 600.0;

/// Refuses, before any run, a pulse longer than [`MAX_HORIZON`] where the search is certain to
/// need a longer run (`tau_fraction` at least 0.5, as the paper's 63 %): under a held torque the
/// HWA has nothing to hold it (no spring to ground: the hand wheel, column and drive turn against
/// damping and friction only), so from rest its angle grows at least about linearly while the
/// pulse lasts, and `theta(tau) / theta(5 tau)` stays near 0.2 or below, never the fraction
/// (which asks the wheel to slow to a seventh of its speed with the torque still on). The
/// fixed point 5 tau_HWA therefore lies after the pulse's end, beyond the longest run. Without
/// this check such a set was simulated for minutes (a 4 072 s pulse: 83 s) before that failure.
pub(crate) fn check_pulse_fits_horizon(params: &Parameters, tau_fraction: f64) -> Result<()> {
    let duration = params.excitation().duration;
    if tau_fraction >= 0.5 && duration > MAX_HORIZON {
        return Err(Error::InvalidSetting {
            name: "excitation.duration".into(),
            value: steerfeel_core::Num(duration).to_string(),
            expected: format!(
                "a pulse of at most {MAX_HORIZON} s, the longest run the search makes: under a held torque the \
                 HWA keeps turning (nothing holds it), so 5 tau_HWA lies after the pulse's end"
            ),
        });
    }
    Ok(())
}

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
    /// Whether the refined best lies outside the range of the family's amplitudes (the search
    /// is not bounded by the grid: beyond it, it steps on until the error rises).
    pub best_outside_family: bool,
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
    fn validate(&self) -> Result<()> {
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
            if !(a.is_finite() && a >= 0.0) {
                return bad("amplitudes", a.to_string(), "finite amplitudes >= 0 N m".into());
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

/// The reference pulse T_max (1(t) - 1(t - tau)) (Eq. 4.5) of `params.excitation()`.
fn reference_pulse(params: &Parameters) -> Signal {
    Signal::pulse(params.excitation().reference_amplitude, params.excitation().duration)
}

/// Stage a: the EPS steering wheel trajectory under the reference pulse (Eq. 4.5), with the
/// EPS's friction law ([`Eps`], or `Eps<LuGreFriction>` whose extra bristle column comes last).
pub fn reference_trajectory(params: &Parameters, solver: &SolverConfig, sampling: Sampling) -> Result<Trajectory> {
    let pulse = Inputs::motor(reference_pulse(params));
    simulate_kind(SystemKind::Eps, params, &pulse, *solver, sampling)
}

/// Stage b: one HWA family member under the pulse of amplitude `amplitude` (Eq. 4.6), with the
/// HWA's friction law (`Hwa`, or `Hwa<LuGreFriction>` whose extra bristle column comes last).
pub fn hwa_trajectory(
    params: &Parameters,
    amplitude: f64,
    solver: &SolverConfig,
    sampling: Sampling,
) -> Result<Trajectory> {
    let pulse = Inputs::motor(Signal::pulse(amplitude, params.excitation().duration));
    simulate_kind(SystemKind::Hwa, params, &pulse, *solver, sampling)
}

/// Runs the whole experiment of section 4 on `params`.
pub fn run_experiment(
    params: &Parameters,
    config: &ExperimentConfig,
    progress: &dyn Progress,
) -> Result<ExperimentResult> {
    config.validate()?;
    check_pulse_fits_horizon(params, config.tau_fraction)?;
    let mut horizon = config.horizon;
    loop {
        match run_with_horizon(params, config, horizon, progress)? {
            Outcome::Done(result) => return Ok(*result),
            Outcome::NeedHorizon(needed) => {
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
    let excitation_samples = samples_up_to(params.excitation().duration, interval).min(window);
    let excitation_window_error_pct =
        mean_relative_error(&ref_angle, &best.angle, 0..excitation_samples).ok_or_else(|| Error::TimeConstant {
            reason: "the EPS reference stays at 0 over the excitation window [0, tau]: its relative error is undefined"
                .into(),
        })?;
    let best_trajectory = best.trajectory.clone();
    let errors = grid_errors(&cache.runs[..total], &ref_angle, window);
    let duration = params.excitation().duration;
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
        reference_amplitude: params.excitation().reference_amplitude,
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
        best_outside_family: {
            let (lo, hi) = config
                .amplitudes
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                    (lo.min(a), hi.max(a))
                });
            best_amplitude < lo || best_amplitude > hi
        },
        scaling_coefficient: best_amplitude / params.excitation().reference_amplitude,
        criterion_met: best_error <= config.criterion_pct,
        iterations,
        hwa_simulations,
    })))
}

/// Eq. 4.4 of each of `runs` over samples `0..window` [%] (infinite where no sample counts).
fn grid_errors(runs: &[Run], reference: &[f64], window: usize) -> Vec<f64> {
    runs.iter()
        .map(|r| mean_relative_error(reference, &r.angle, 0..window).unwrap_or(f64::INFINITY))
        .collect()
}
