//! The transient phase, the paper's second open problem: an HWA motor torque T_em'(t) whose
//! steering wheel angle matches the EPS's inside the excitation window too, not only over
//! [0, 5 tau_HWA] as the scaled pulse of Eq. 5.2 does.
//!
//! Strategies ([`Strategy`]), each run as an ECU would run it: at the ECU rate, sample by sample
//! on the reference torque held over each period ([`reference`]), nothing known of the future:
//!
//! * `scale` — Eq. 5.2 with the searched s* ([`crate::scaling_coefficient`]): the baseline.
//! * `filter` — the model-matching filter F = G_HWA^-1 G_EPS of the linearised, reduced models
//!   as second-order sections ([`filter`]).
//! * `emulation` — the EPS model run on the ECU and the HWA's dynamics inverted from its state
//!   (the core's [`steerfeel_core::ecu::Emulation`], the ECU form), open loop.
//! * `tracking` — the emulation's inverse fed forward, with feedback on what the HWA measures
//!   (its motor encoder, quantised, one sample old): the core's
//!   [`steerfeel_core::ecu::Tracking`], run against the true HWA ([`closed_loop`]).
//! * `optimal` — offline, not real time: the piecewise-linear torque that minimises Eq. 4.2 by
//!   least squares knowing the whole reference ([`optimal`]): the lower bound.
//!
//! Each result is the held torque and its errors against the EPS under the reference as given
//! (Eq. 4.2 momentary, its mean over the excitation window [0, tau], Eq. 4.4 over
//! [0, 5 tau_HWA] with tau_HWA of the paper's run on the same parameters), checked against the
//! targets ([`Targets`]) with a status that says when a target is missed.
//!
//! The ECU's models (the EPS it emulates, the HWA it inverts, the filter's and s*'s sets) come
//! from a *model* parameter set, which may differ from the true one (`--params`, the plant that
//! is simulated and judged): [`match_eps_with_model`]. A real ECU has its HWA's parameters from
//! a bench identification, within some per cent.

pub mod closed_loop;
pub mod cost;
pub mod ecu_files;
pub mod filter;
mod json;
pub mod optimal;
pub mod reference;
pub mod study;

pub use json::comparison_json;

use std::str::FromStr;

use steerfeel_core::ecu::{Emulation, EmulationData, TrackingData};
use steerfeel_core::{samples_up_to, FrictionLaw, Hwa, HwaParams, LuGreFriction, Sampling, SolverConfig, SystemKind};

use crate::error::{did_you_mean, Error, Result};
use crate::input::{Inputs, Signal};
use crate::io::Parameters;
use crate::run::{simulate, simulate_kind, RunLimits, Trajectory};
use crate::study::metric::{mean_relative_error, momentary_relative_error};
use crate::study::scaling::{scaling_coefficient, ScalingConfig, ScalingResult};
use closed_loop::{run_tracking, EcuLogRow, Sensors};
use cost::{emulation_cost, emulation_ramp_cost, tracking_cost, OperationCount};
use filter::ModelMatchingFilter;
use optimal::{optimal_torque, OptimalConfig, Target};
use reference::{ramps_to_table, sample_reference, sample_reference_ramps, HeldTorque, TorqueCommand};

/// A way to compute the HWA torque from the EPS reference torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Eq. 5.2: `T_em' = s* T_em` with the searched s* (the baseline).
    Scale,
    /// The model-matching filter F = G_HWA^-1 G_EPS as second-order sections.
    Filter,
    /// The EPS model on the ECU and the HWA's dynamics inverted from its state, open loop.
    Emulation,
    /// The emulation's inverse fed forward, and feedback on the HWA's motor encoder and
    /// steering wheel angle ([`steerfeel_core::ecu::Tracking`]).
    Tracking,
    /// Offline, not real time: the piecewise-linear torque that minimises Eq. 4.2 by least
    /// squares over [0, 5 tau_HWA], knowing the whole reference (the lower bound).
    Optimal,
}

impl Strategy {
    /// Every strategy, in the order of the comparison.
    pub const ALL: [Strategy; 5] = [
        Strategy::Scale,
        Strategy::Filter,
        Strategy::Emulation,
        Strategy::Tracking,
        Strategy::Optimal,
    ];

    /// The default: the real-time strategy that meets the targets on more parameter sets
    /// (tracking: `match study` compares them over a random design of HWAs, exact and with the
    /// ECU's model off; the tests hold it), and the one the ECU form implements.
    /// Only a real-time strategy can be the default ([`Strategy::is_real_time`], checked when
    /// the crate is compiled): `optimal` needs the whole reference in advance, so it is the
    /// bound the default is measured against, never the default.
    pub const DEFAULT: Strategy = Strategy::Tracking;

    /// Whether an ECU can run the strategy as the reference arrives, sample by sample with
    /// nothing known of the future (every strategy but `optimal`).
    pub const fn is_real_time(self) -> bool {
        match self {
            Strategy::Scale | Strategy::Filter | Strategy::Emulation | Strategy::Tracking => true,
            Strategy::Optimal => false,
        }
    }

    /// The name on the command line and in the outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Strategy::Scale => "scale",
            Strategy::Filter => "filter",
            Strategy::Emulation => "emulation",
            Strategy::Tracking => "tracking",
            Strategy::Optimal => "optimal",
        }
    }
}

// The rule of the default, checked by the compiler: it is a real-time strategy.
const _: () = assert!(Strategy::DEFAULT.is_real_time());

impl std::fmt::Display for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Strategy {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Strategy::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Strategy::ALL.iter().map(|k| k.name()).collect();
            Error::InvalidSetting {
                name: "strategy".into(),
                value: s.into(),
                expected: format!("one of {}{}", names.join(", "), did_you_mean(s, names.iter().copied())),
            }
        })
    }
}

/// What the emulation's ECU receives of the reference over each period, and what it commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// A zero-order hold: the reference's mean over the period in, one value held over the
    /// same period out ([`Emulation::step`]).
    Zero,
    /// A first-order hold (the default): the reference at the period's two ends in (the ramp
    /// the EPS's controller commands), the HWA torque at both ends out, ramped between them
    /// ([`Emulation::step_ramp`]); the HWA's current loop follows the ramp.
    #[default]
    FirstOrder,
}

impl Hold {
    /// The name on the command line and in the outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Hold::Zero => "zero",
            Hold::FirstOrder => "first",
        }
    }
}

/// The longest window [0, 5 tau_HWA] one match judges [s]: a dozen times the default set's.
pub const MAX_WINDOW: f64 = 60.0;
/// Most ECU periods one match runs (the default set's window at 100 kHz).
pub const MAX_PERIODS: usize = 600_000;

/// The highest ECU rate accepted [Hz]: a period of 10 us, the cars' shortest controller period.
pub const MAX_RATE_HZ: f64 = 1e5;
/// The shortest and the longest interval between the error samples [s].
pub const MIN_SAMPLE_INTERVAL: f64 = 1e-5;
/// See [`MIN_SAMPLE_INTERVAL`].
pub const MAX_SAMPLE_INTERVAL: f64 = 0.1;

/// How the strategies are run and judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchConfig {
    /// ECU rate [Hz]. Default 1000.
    pub rate_hz: f64,
    /// The solver of the EPS reference, of the HWA runs that judge each torque and of the s*
    /// search (default [`SolverConfig::DEFAULT`]).
    pub solver: SolverConfig,
    /// Interval between the samples the errors are computed on [s]. Default 1e-3.
    pub sample_interval: f64,
    /// How the `optimal` strategy searches its torque (default [`OptimalConfig::default`]).
    pub optimal: OptimalConfig,
    /// The emulation's hold (default [`Hold::FirstOrder`]); `scale` and `filter` hold their
    /// output over each period either way, `tracking` ramps it.
    pub hold: Hold,
    /// The HWA's sensors, as the tracking strategy reads them (default [`Sensors::default`]).
    pub sensors: Sensors,
}

impl Default for MatchConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            solver: SolverConfig::default(),
            sample_interval: 1e-3,
            optimal: OptimalConfig::default(),
            hold: Hold::default(),
            sensors: Sensors::default(),
        }
    }
}

/// The targets of the comparison: the excitation-window error and Eq. 4.4 over [0, 5 tau_HWA].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// Largest mean momentary error over the excitation window [0, tau] [%].
    pub window_pct: f64,
    /// Largest mean relative error over [0, 5 tau_HWA] [%].
    pub whole_window_pct: f64,
    /// Whether the HWA's parameters equal the EPS's (the paper's case, the stricter targets).
    pub equal_parameters: bool,
    /// The offline optimum's window target [%]: 0.5 where the parameters are equal; where they
    /// differ the issue sets none stricter than the real-time one, so [`Self::window_pct`].
    pub optimal_window_pct: f64,
    /// The offline optimum's whole-window target [%]: 0.3 where the parameters are equal, else
    /// [`Self::whole_window_pct`].
    pub optimal_whole_window_pct: f64,
}

impl Targets {
    /// 2 % and 1 % where the HWA's parameters equal the EPS's (the paper's case); 5 % and 2 %
    /// where they differ.
    pub fn for_params(params: &Parameters) -> Self {
        let equal = hwa_equals_eps(params);
        let (window_pct, whole_window_pct) = if equal { (2.0, 1.0) } else { (5.0, 2.0) };
        Self {
            window_pct,
            whole_window_pct,
            equal_parameters: equal,
            optimal_window_pct: if equal { 0.5 } else { window_pct },
            optimal_whole_window_pct: if equal { 0.3 } else { whole_window_pct },
        }
    }

    /// The (window, whole-window) targets of `strategy` [%]: the real-time ones, or the
    /// optimum's.
    pub fn limits(&self, strategy: Strategy) -> (f64, f64) {
        if strategy.is_real_time() {
            (self.window_pct, self.whole_window_pct)
        } else {
            (self.optimal_window_pct, self.optimal_whole_window_pct)
        }
    }
}

/// Whether every HWA section equals the EPS's.
fn hwa_equals_eps(p: &Parameters) -> bool {
    let e = p.eps();
    *p.hwa()
        == HwaParams {
            steering_wheel: e.steering_wheel,
            torsion_bar: e.torsion_bar,
            column: e.column,
            worm: e.worm,
            motor: e.motor,
            worm_drive: e.worm_drive,
        }
}

/// Whether a strategy met the targets on this set, and if not, which and by how much.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Both errors within their targets.
    Meets,
    /// A target missed: the reason, e.g. `window 23.7 % > 2 %`.
    Misses(String),
}

impl Status {
    /// `meets`, or `misses: <reason>`.
    pub fn text(&self) -> String {
        match self {
            Status::Meets => "meets".into(),
            Status::Misses(r) => format!("misses: {r}"),
        }
    }
}

/// The errors of one torque against the EPS reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    /// Mean momentary error (Eq. 4.2) over the excitation window [0, tau] [%].
    pub window_pct: f64,
    /// Mean relative error (Eq. 4.4) over [0, 5 tau_HWA] [%].
    pub whole_window_pct: f64,
    /// Largest momentary error over (10 ms, 5 tau_HWA] [%].
    pub max_after_10ms_pct: f64,
}

/// The ECU cost of a strategy per sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cost {
    /// Multiply-adds per sample ([`OperationCount::multiply_adds`]).
    pub multiply_adds: usize,
    /// Divisions per sample.
    pub divisions: usize,
    /// Exponentials per sample.
    pub exponentials: usize,
}

impl From<OperationCount> for Cost {
    fn from(c: OperationCount) -> Self {
        Self {
            multiply_adds: c.multiply_adds(),
            divisions: c.divisions,
            exponentials: c.exponentials,
        }
    }
}

/// One strategy's torque and how well it matches.
#[derive(Debug, Clone, PartialEq)]
pub struct StrategyResult {
    /// The strategy.
    pub strategy: Strategy,
    /// The HWA motor torque: held over each ECU period, or piecewise linear (`optimal`).
    pub torque: TorqueCommand,
    /// The HWA steering wheel angle under it, at the error samples [rad].
    pub angle: Vec<f64>,
    /// Its momentary error (Eq. 4.2) at each sample of [0, 5 tau_HWA] [%] (`None` where the
    /// reference is zero).
    pub momentary_error_pct: Vec<Option<f64>>,
    /// The errors.
    pub errors: Errors,
    /// Largest |T_em'| [N m].
    pub peak_torque: f64,
    /// Largest |dT_em'/dt|: a staircase's steps over one period, a piecewise-linear torque's
    /// steepest segment ([`TorqueCommand::peak_rate`]) [N m/s].
    pub peak_torque_rate: f64,
    /// ECU cost per sample.
    pub cost: Cost,
    /// Against the targets.
    pub status: Status,
    /// What the ECU read and commanded each period (the strategies with feedback: `tracking`).
    pub ecu_log: Option<Vec<EcuLogRow>>,
}

/// The comparison of the strategies on one parameter set and one reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Matching {
    /// The EPS reference motor torque T_em(t).
    pub reference: Signal,
    /// The configuration used.
    pub config: MatchConfig,
    /// The paper's run on the same parameters (s*, tau_HWA, its errors).
    pub scaling: ScalingResult,
    /// End of the error window, 5 tau_HWA [s].
    pub window_end: f64,
    /// Samples in [0, tau] (the excitation window, t = 0 included).
    pub excitation_samples: usize,
    /// Samples in [0, 5 tau_HWA].
    pub window_samples: usize,
    /// The error sample times [s].
    pub times: Vec<f64>,
    /// The EPS steering wheel angle under the reference [rad].
    pub eps_angle: Vec<f64>,
    /// The targets for this set.
    pub targets: Targets,
    /// One result per strategy asked for that ran, in the order asked.
    pub results: Vec<StrategyResult>,
    /// The strategies asked for that failed on this set, in the order asked.
    pub failures: Vec<StrategyFailure>,
    /// Whether the ECU's models were the plant's own parameters.
    pub model_is_plant: bool,
}

/// A strategy whose run failed on a set (its model diverged, a run ran out of steps): the
/// others are judged all the same.
#[derive(Debug, Clone, PartialEq)]
pub struct StrategyFailure {
    /// The strategy.
    pub strategy: Strategy,
    /// Why (the run's error).
    pub reason: String,
}

impl Matching {
    /// The result of `strategy`, if it was run.
    pub fn result(&self, strategy: Strategy) -> Option<&StrategyResult> {
        self.results.iter().find(|r| r.strategy == strategy)
    }
}

/// The fastest mode the strategies keep [Hz], and the rate it asks for: the modes of the reduced
/// models (the filter's poles and zeros, which are also what the emulation's inverse
/// differentiates: the steering wheels on their torsion bars, the rigid-body lags, the rack).
pub fn fastest_kept_mode_hz(params: &Parameters) -> Result<f64> {
    Ok(ModelMatchingFilter::new(params.eps(), params.hwa(), 1000.0)?.fastest_mode_hz())
}

impl MatchConfig {
    /// Checks the settings (the rate against the modes the strategies keep on `params`).
    pub fn validate(&self, params: &Parameters) -> Result<()> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= MAX_RATE_HZ) {
            return Err(Error::InvalidSetting {
                name: "rate".into(),
                value: crate::io::number_text(self.rate_hz),
                expected: format!(
                    "an ECU rate > 0 Hz and at most {} Hz (a period of at least 10 us, the shortest \
                     controller period of the cars)",
                    crate::io::number_text(MAX_RATE_HZ)
                ),
            });
        }
        let fastest = fastest_kept_mode_hz(params)?;
        if self.rate_hz < 2.0 * fastest {
            return Err(Error::InvalidSetting {
                name: "rate".into(),
                value: format!("{} Hz", self.rate_hz),
                expected: format!(
                    "at least twice the fastest mode the strategies keep ({fastest:.2} Hz): >= {:.2} Hz",
                    2.0 * fastest
                ),
            });
        }
        if !(self.sample_interval.is_finite()
            && (MIN_SAMPLE_INTERVAL..=MAX_SAMPLE_INTERVAL).contains(&self.sample_interval))
        {
            return Err(Error::InvalidSetting {
                name: "sample".into(),
                value: crate::io::number_text(self.sample_interval),
                expected: format!(
                    "an interval in [{}, {}] s (the errors are means over [0, 5 tau_HWA], a few \
                     seconds)",
                    crate::io::number_text(MIN_SAMPLE_INTERVAL),
                    crate::io::number_text(MAX_SAMPLE_INTERVAL)
                ),
            });
        }
        Ok(self.solver.validate()?)
    }
}

/// The emulation's ECU data for `params` at `rate_hz` (the tanh friction law only: a set
/// that selects another is refused).
pub fn emulation_data(params: &Parameters, rate_hz: f64) -> Result<EmulationData> {
    // The inverse solves the HWA's contact (Eqs. 3.22-3.28) with the friction a function of the
    // sliding velocity; under LuGre it depends on the bristle deflection z, which no HWA sensor
    // measures: there is no inverse from what the ECU has.
    params.require_tanh(
        "the ECU emulation (its inverse needs the friction as a function of the sliding velocity; \
         LuGre's depends on the unmeasured bristle deflection)",
        &[SystemKind::Eps, SystemKind::Hwa],
    )?;
    Ok(EmulationData::new(params.eps(), params.hwa(), rate_hz)?)
}

/// Runs `strategies` on `params` for the EPS reference torque `reference` and judges each, the
/// ECU's models exact ([`match_eps_with_model`] with `params` as the model too).
pub fn match_eps(
    params: &Parameters,
    reference: &Signal,
    strategies: &[Strategy],
    config: &MatchConfig,
) -> Result<Matching> {
    match_eps_with_model(params, params, reference, strategies, config)
}

/// Runs `strategies` with the ECU's models from `model` (the EPS it emulates, the HWA it
/// inverts, the filter's and s*'s sets, the optimum's HWA) on the true `plant` (the EPS whose
/// steering wheel angle is the reference, the HWA each torque is judged on) for the EPS
/// reference torque `reference`, and judges each.
pub fn match_eps_with_model(
    plant: &Parameters,
    model: &Parameters,
    reference: &Signal,
    strategies: &[Strategy],
    config: &MatchConfig,
) -> Result<Matching> {
    // The default strategy (emulation) has no inverse under LuGre (see `emulation_data`), and
    // the comparison runs every strategy. The plant may have either law: a model with the other
    // law than the plant is a mismatch like any other.
    model.require_tanh(
        "the matching study's model (match --model: its default strategy inverts the HWA's contact)",
        &[SystemKind::Eps, SystemKind::Hwa],
    )?;
    config.validate(model)?;
    config.sensors.validate()?;
    reference.validate("reference")?;
    let scaling_config = ScalingConfig {
        solver: config.solver,
        sample_interval: config.sample_interval,
        ..ScalingConfig::default()
    };
    // The run plan, before any run: the s* search's first horizon, then (below) the window.
    let limits = RunLimits::default();
    limits.check(
        &config.solver,
        Sampling {
            t_end: scaling_config.horizon,
            interval: config.sample_interval,
        },
    )?;
    let scaling = scaling_coefficient(plant, &scaling_config)?;
    let model_is_plant = model == plant;
    let model_scaling = if model_is_plant {
        scaling
    } else {
        scaling_coefficient(model, &scaling_config)?
    };
    let window_end = 5.0 * scaling.tau_hwa;
    let period = 1.0 / config.rate_hz;
    // Periods covering at least [0, 5 tau_HWA], and one more so the last sample lies inside.
    let periods = (window_end / period).ceil() as usize + 1;
    let t_end = periods as f64 * period;
    let sampling = Sampling {
        t_end: window_end,
        interval: config.sample_interval,
    };
    // A steering HWA's window is seconds (4.9 s on the default set); a set whose tau_HWA is
    // minutes would keep the closed loop and the judging runs going for minutes: refused.
    let what = || {
        format!(
            "matching over [0, 5 tau_HWA] = [0, {} s] at {} Hz (tau_HWA = {} s)",
            steerfeel_core::Num(window_end),
            steerfeel_core::Num(config.rate_hz),
            steerfeel_core::Num(scaling.tau_hwa)
        )
    };
    if window_end > MAX_WINDOW {
        return Err(Error::TooLarge {
            what: what(),
            needed: window_end,
            unit: "s of window",
            limit: MAX_WINDOW,
            setting: "matching::MAX_WINDOW",
        });
    }
    if periods > MAX_PERIODS {
        return Err(Error::TooLarge {
            what: what(),
            needed: periods as f64,
            unit: "ECU periods",
            limit: MAX_PERIODS as f64,
            setting: "matching::MAX_PERIODS",
        });
    }
    // Every strategy runs `periods` ECU periods and samples the window: both within the limits.
    limits.check(
        &config.solver,
        Sampling {
            t_end,
            interval: period.min(config.sample_interval),
        },
    )?;
    let eps_run = |p: &Parameters| {
        simulate_kind(
            SystemKind::Eps,
            p,
            &Inputs::motor(reference.clone()),
            config.solver,
            sampling,
        )
    };
    let eps = eps_run(plant)?;
    let eps_angle = eps.column(0);
    let model_eps_angle =
        if model.eps() == plant.eps() && model.friction(SystemKind::Eps) == plant.friction(SystemKind::Eps) {
            eps_angle.clone()
        } else {
            eps_run(model)?.column(0)
        };
    let window_samples = eps_angle.len();
    let excitation_samples = samples_up_to(plant.excitation().duration, config.sample_interval).min(window_samples);
    let held = sample_reference(reference, period, periods);
    let targets = Targets::for_params(plant);
    let context = Context {
        plant,
        model,
        scaling: &model_scaling,
        held: &held,
        config,
        reference,
        eps_angle: &model_eps_angle,
    };
    let mut results = Vec::with_capacity(strategies.len());
    let mut failures = Vec::new();
    for &strategy in strategies {
        // Each strategy is judged apart: one whose model fails on this set (a run failure, not
        // bad input) is reported as failed and the others go on.
        let judged = run_strategy(strategy, &context).and_then(|run| {
            let torque = run.torque;
            debug_assert!(torque.end() >= window_end.min(t_end) - 1e-9);
            let hwa = simulate_plant_hwa(plant, &torque, config.solver, sampling)?;
            let angle = hwa.column(Hwa::STEERING_WHEEL_ANGLE);
            let errors = errors(&eps_angle, &angle, excitation_samples, config.sample_interval)?;
            let status = judge(&errors, targets.limits(strategy));
            Ok(StrategyResult {
                strategy,
                peak_torque: torque.peak(),
                peak_torque_rate: torque.peak_rate(period),
                momentary_error_pct: momentary_relative_error(&eps_angle, &angle),
                torque,
                angle,
                errors,
                cost: run.cost,
                status,
                ecu_log: run.ecu_log,
            })
        });
        match judged {
            Ok(result) => results.push(result),
            // A strategy's own model failing (its real-time model diverged, its search found no
            // optimum) fails that strategy; a run out of steps is the set's stiffness, which
            // `--solver auto` answers by running the whole comparison again on Rodas4.
            Err(e @ (Error::StrategyFailed { .. } | Error::Optimizer(_))) => failures.push(StrategyFailure {
                strategy,
                reason: e.to_string(),
            }),
            Err(e) => return Err(e),
        }
    }
    Ok(Matching {
        reference: reference.clone(),
        config: *config,
        scaling,
        window_end,
        excitation_samples,
        window_samples,
        times: eps.times().to_vec(),
        eps_angle,
        targets,
        results,
        failures,
        model_is_plant,
    })
}

/// The true HWA of `plant`, under its own friction law, under `torque` from rest.
fn simulate_plant_hwa(
    plant: &Parameters,
    torque: &TorqueCommand,
    solver: SolverConfig,
    sampling: Sampling,
) -> Result<Trajectory> {
    let friction = plant.friction(SystemKind::Hwa);
    match friction.law {
        FrictionLaw::Tanh => simulate(&Hwa::new(*plant.hwa()), torque, solver, sampling),
        FrictionLaw::LuGre => simulate(
            &Hwa::with_friction(*plant.hwa(), LuGreFriction::new(&friction.lugre)),
            torque,
            solver,
            sampling,
        ),
    }
}

/// What the strategies are run on.
struct Context<'a> {
    /// The true parameters (the HWA the feedback strategies run against).
    plant: &'a Parameters,
    /// The ECU's models.
    model: &'a Parameters,
    /// The paper's run on the model (s* of `scale`).
    scaling: &'a ScalingResult,
    /// The reference held over each ECU period.
    held: &'a [f64],
    config: &'a MatchConfig,
    /// The reference as given (`optimal` knows all of it).
    reference: &'a Signal,
    /// The model EPS's steering wheel angle at the error samples (what `optimal` fits).
    eps_angle: &'a [f64],
}

/// One strategy's command, its ECU cost and (with feedback) its log.
struct StrategyRun {
    torque: TorqueCommand,
    cost: Cost,
    ecu_log: Option<Vec<EcuLogRow>>,
}

/// The HWA torque of `strategy` for the reference, and its ECU cost.
fn run_strategy(strategy: Strategy, c: &Context<'_>) -> Result<StrategyRun> {
    let (model, held, rate_hz) = (c.model, c.held, c.config.rate_hz);
    let period = 1.0 / rate_hz;
    let open_loop = |torque, cost| StrategyRun {
        torque,
        cost,
        ecu_log: None,
    };
    let held_torque = |values: Vec<f64>| TorqueCommand::Held(HeldTorque { period, values });
    let (values, cost) = match strategy {
        Strategy::Scale => {
            let s = c.scaling.scaling_coefficient;
            // Eq. 5.2: T_em' = s_EPS2HWA T_em
            let cost = Cost {
                multiply_adds: 1,
                divisions: 0,
                exponentials: 0,
            };
            (held.iter().map(|t| s * t).collect(), cost)
        }
        Strategy::Filter => {
            let filter = ModelMatchingFilter::new(model.eps(), model.hwa(), rate_hz)?;
            let mut runner = filter.runner();
            let cost = Cost {
                multiply_adds: filter.multiply_adds(),
                divisions: 0,
                exponentials: 0,
            };
            (held.iter().map(|&t| runner.step(t)).collect(), cost)
        }
        Strategy::Emulation if c.config.hold == Hold::FirstOrder => {
            let data = emulation_data(model, rate_hz)?;
            let mut ecu = Emulation::<f64>::new(&data);
            let ramps = sample_reference_ramps(c.reference, period, held.len());
            let out: Vec<(f64, f64)> = ramps.iter().map(|&(a, b)| ecu.step_ramp(a, b)).collect();
            first_non_finite(
                strategy,
                out.iter().map(|&(a, b)| if a.is_finite() { b } else { a }),
                period,
            )?;
            let cost = emulation_ramp_cost(&data, &ramps[..ramps.len().min(200)]).into();
            return Ok(open_loop(
                TorqueCommand::PiecewiseLinear(ramps_to_table(&out, period)?),
                cost,
            ));
        }
        Strategy::Emulation => {
            let data = emulation_data(model, rate_hz)?;
            let mut ecu = Emulation::<f64>::new(&data);
            let values: Vec<f64> = held.iter().map(|&t| ecu.step(t)).collect();
            let sample = &held[..held.len().min(200)];
            (values, emulation_cost(&data, sample).into())
        }
        Strategy::Tracking => {
            let data = tracking_data(model, rate_hz)?;
            let ramps = sample_reference_ramps(c.reference, period, held.len());
            // The feedforward is the emulation's: where its real-time model diverges (fixed
            // substeps on a set stiffer than they resolve), tracking fails as it does, before
            // a diverging command is put on the plant.
            let mut feedforward = Emulation::<f64>::new(&data.emulation);
            first_non_finite(
                strategy,
                ramps.iter().map(|&(a, b)| {
                    let (a, b) = feedforward.step_ramp(a, b);
                    if a.is_finite() {
                        b
                    } else {
                        a
                    }
                }),
                period,
            )?;
            let run = run_tracking::<f64>(c.plant, &data, &ramps, &c.config.sensors, c.config.solver)?;
            let n = ramps.len().min(200);
            let measured: Vec<_> = run.log[..n].iter().map(|r| r.measured).collect();
            let cost = tracking_cost(&data, &ramps[..n], &measured).into();
            return Ok(StrategyRun {
                torque: TorqueCommand::PiecewiseLinear(ramps_to_table(&run.ramps, period)?),
                cost,
                ecu_log: Some(run.log),
            });
        }
        Strategy::Optimal => {
            let (torque, cost) = optimal_command(c)?;
            return Ok(open_loop(torque, cost));
        }
    };
    first_non_finite(strategy, values.iter().copied(), period)?;
    Ok(open_loop(held_torque(values), cost))
}

/// The tracking strategy's ECU data for the model `params` at `rate_hz` (the emulation's, with
/// the gains [`steerfeel_core::ecu::TrackingGains::for_hwa`] derives).
pub fn tracking_data(params: &Parameters, rate_hz: f64) -> Result<TrackingData> {
    Ok(TrackingData::new(emulation_data(params, rate_hz)?))
}

/// A run failure for the first non-finite HWA torque of a command held over periods of
/// `period` [s]: a strategy whose real-time model diverged (the ECU's fixed substeps on a set
/// stiffer than they resolve) has failed, not been given bad input.
fn first_non_finite(strategy: Strategy, torques: impl Iterator<Item = f64>, period: f64) -> Result<()> {
    match torques.enumerate().find(|(_, v)| !v.is_finite()) {
        Some((k, value)) => Err(Error::StrategyFailed {
            strategy: strategy.name(),
            time: k as f64 * period,
            value,
            reason: "its real-time model (the ECU's fixed substeps) does not resolve this set's \
                     stiffest mode; the optimal strategy runs on the chosen solver",
        }),
        None => Ok(()),
    }
}

/// The `optimal` strategy's torque and its playback cost.
fn optimal_command(c: &Context<'_>) -> Result<(TorqueCommand, Cost)> {
    let params = c.model;
    let target = Target {
        eps_angle: c.eps_angle,
        sample_interval: c.config.sample_interval,
        excitation: params.excitation().duration,
        tau_hwa: c.scaling.tau_hwa,
        reference: c.reference,
    };
    let found = optimal_torque(&Hwa::new(*params.hwa()), &target, c.config.solver, &c.config.optimal)?;
    // Offline: the ECU plays a stored table back, one multiply-add per sample (the value
    // plus the segment's slope times the time into it).
    let cost = Cost {
        multiply_adds: 1,
        divisions: 0,
        exponentials: 0,
    };
    Ok((TorqueCommand::PiecewiseLinear(found.table()?), cost))
}

/// The errors of `angle` against `reference` (both sampled alike over [0, 5 tau_HWA]).
pub fn errors(reference: &[f64], angle: &[f64], excitation_samples: usize, interval: f64) -> Result<Errors> {
    let n = reference.len().min(angle.len());
    let undefined = |what: &str| Error::TimeConstant {
        reason: format!("the EPS reference stays at 0 over {what}: its relative error is undefined"),
    };
    let window_pct = mean_relative_error(reference, angle, 0..excitation_samples.min(n))
        .ok_or_else(|| undefined("the excitation window [0, tau]"))?;
    let whole_window_pct = mean_relative_error(reference, angle, 0..n).ok_or_else(|| undefined("[0, 5 tau_HWA]"))?;
    let first = samples_up_to(0.010, interval);
    let max_after_10ms_pct = (first..n)
        .filter(|&k| reference[k] != 0.0)
        .map(|k| ((angle[k] - reference[k]) / reference[k]).abs() * 100.0)
        .fold(0.0, f64::max);
    Ok(Errors {
        window_pct,
        whole_window_pct,
        max_after_10ms_pct,
    })
}

/// The status of `errors` against the (window, whole-window) targets `limits` [%]
/// ([`Targets::limits`]).
pub fn judge(errors: &Errors, limits: (f64, f64)) -> Status {
    let (window, whole) = limits;
    let mut missed = Vec::new();
    if errors.window_pct > window {
        missed.push(format!("window {:.3} % > {window} %", errors.window_pct));
    }
    if errors.whole_window_pct > whole {
        missed.push(format!("whole window {:.3} % > {whole} %", errors.whole_window_pct));
    }
    if missed.is_empty() {
        Status::Meets
    } else {
        Status::Misses(missed.join("; "))
    }
}
