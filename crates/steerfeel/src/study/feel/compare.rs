//! The comparison `steerfeel feel` reports: one manoeuvre on the EPS car and on the SBW car, the
//! figures of each (the ISO 13674-1 weave figures for the weave, peaks and gradients for the
//! transition and parking), their difference in %, the RWA's tracking, and the loop's stability;
//! and the same over a sweep of bus latencies.

use rayon::prelude::*;
use serde::Serialize;
use steerfeel_core::{CarParams, HwaStrategy, SolverConfig};

use crate::error::{Error, Result};
use crate::study::feel::manoeuvre::{Manoeuvre, ManoeuvrePlan};
use crate::study::feel::metrics::{
    difference_pct, floors, line_slope, pct, tracking, weave_figures, AnalysisWindow, FigureDifferences, Tracking,
    WeaveFigures, WeaveSeries,
};
use crate::study::feel::run::{run_eps_car, run_sbw_car, CarHistory, LoopOutcome, SbwOptions};
use crate::Parameters;

/// What `steerfeel feel` compares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeelConfig {
    /// The manoeuvre.
    pub manoeuvre: Manoeuvre,
    /// The HWA's feedback strategy.
    pub strategy: HwaStrategy,
    /// The solver of both cars' mechanics.
    pub solver: SolverConfig,
    /// The vehicle speed [m/s] (`None`: the manoeuvre's own; see [`ManoeuvrePlan::at_speed`]).
    pub speed: Option<f64>,
}

impl Default for FeelConfig {
    fn default() -> Self {
        Self {
            manoeuvre: Manoeuvre::Weave,
            strategy: HwaStrategy::DEFAULT,
            solver: SolverConfig::default(),
            speed: None,
        }
    }
}

/// The figures of the manoeuvres other than the weave (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepFigures {
    /// Largest |steering wheel torque| in the window [N m].
    pub peak_steering_wheel_torque: f64,
    /// Largest |steering wheel angle| in the window [rad].
    pub peak_steering_wheel_angle: f64,
    /// Largest |lateral acceleration| in the window [m/s^2].
    pub peak_lateral_acceleration: f64,
    /// Transition: the least-squares slope of steering wheel torque against lateral
    /// acceleration while 0.5 < |a_y| < 3.5 m/s^2 on the ramp [N m/(m/s^2)]; `None` at standstill.
    pub torque_gradient: Option<f64>,
    /// The least-squares slope of steering wheel torque against steering wheel angle over the
    /// window [N m/rad] (at parking: the effort of turning against the scrub).
    pub steering_stiffness: f64,
}

/// Per figure of [`SweepFigures`], 100 (sbw - eps) / |eps| [%] (`None` below the floors of
/// [`FigureDifferences`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepDifferences {
    /// Of the peak torque [%].
    pub peak_steering_wheel_torque: Option<f64>,
    /// Of the peak angle [%].
    pub peak_steering_wheel_angle: Option<f64>,
    /// Of the peak lateral acceleration [%].
    pub peak_lateral_acceleration: Option<f64>,
    /// Of the torque gradient [%].
    pub torque_gradient: Option<f64>,
    /// Of the steering stiffness [%].
    pub steering_stiffness: Option<f64>,
}

/// The release's figures: how the steering wheel returns once the driver lets go (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReleaseFigures {
    /// The steering wheel angle at the release [rad].
    pub release_angle: f64,
    /// The largest angle past centre after the release, on the side opposite the release
    /// angle (0 if the wheel never crosses centre) [rad].
    pub overshoot: f64,
    /// Where the wheel settles: its mean angle over the last second [rad].
    pub residual_angle: f64,
    /// From the release until the angle stays within 5 % of the release angle of where it
    /// settles [s].
    pub settling_time: f64,
    /// The largest |yaw rate| after the release [rad/s].
    pub peak_yaw_rate: f64,
}

/// Per figure of [`ReleaseFigures`], 100 (sbw - eps) / |eps| [%] (`None` below the floors of
/// [`FigureDifferences`]; the settling time's floor is one sample interval).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReleaseDifferences {
    /// Of the release angle [%].
    pub release_angle: Option<f64>,
    /// Of the overshoot [%].
    pub overshoot: Option<f64>,
    /// Of the residual angle [%].
    pub residual_angle: Option<f64>,
    /// Of the settling time [%].
    pub settling_time: Option<f64>,
    /// Of the peak yaw rate [%].
    pub peak_yaw_rate: Option<f64>,
}

/// A car's figures over a manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Figures {
    /// The weave's ISO 13674-1 figures.
    Weave(WeaveFigures),
    /// The transition's and parking's.
    Sweep(SweepFigures),
    /// The release's.
    Release(ReleaseFigures),
}

/// The difference of two cars' [`Figures`] [%].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Differences {
    /// Of weave figures.
    Weave(FigureDifferences),
    /// Of transition or parking figures.
    Sweep(SweepDifferences),
    /// Of release figures.
    Release(ReleaseDifferences),
}

/// The RWA's tracking: its rack against the rack target (the rack's compliance F_r / k_r
/// included, as in the EPS), and its pinion (`C_f theta_ww''`, the position the controller
/// holds through the motor) against the same target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RackTracking {
    /// The rack [m, m, s].
    pub rack: Tracking,
    /// The pinion [m, m, s].
    pub pinion: Tracking,
}

/// The SBW loop's stability in the JSON: `stable`, and when and why it was lost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// Whether the loop stayed stable to the end.
    pub stable: bool,
    /// When it was seen to lose stability [s].
    pub time: Option<f64>,
    /// What was seen.
    pub reason: Option<String>,
}

impl From<&LoopOutcome> for Stability {
    fn from(o: &LoopOutcome) -> Self {
        match o {
            LoopOutcome::Stable => Stability {
                stable: true,
                time: None,
                reason: None,
            },
            LoopOutcome::Unstable { time, reason } => Stability {
                stable: false,
                time: Some(*time),
                reason: Some(reason.clone()),
            },
        }
    }
}

/// The SBW car at one setting, compared with the EPS car.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SbwComparison {
    /// The bus latency [s].
    pub latency: f64,
    /// The loop's stability.
    pub stability: Stability,
    /// The SBW car's figures (`None` when the loop lost stability).
    pub sbw: Option<Figures>,
    /// Their difference from the EPS car's [%].
    pub difference_pct: Option<Differences>,
    /// The RWA's tracking.
    pub tracking: Option<RackTracking>,
    /// The SBW car's histories (not in the JSON: the CSV and figures have them).
    #[serde(skip)]
    pub history: CarHistory,
}

/// One manoeuvre on both cars.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FeelReport {
    /// The manoeuvre's name.
    pub manoeuvre: &'static str,
    /// The HWA strategy's name.
    pub strategy: &'static str,
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// The analysed window [s].
    pub window: [f64; 2],
    /// The EPS car's figures.
    pub eps: Figures,
    /// The SBW car at the car file's latency.
    #[serde(flatten)]
    pub sbw: SbwComparison,
    /// The EPS car's histories.
    #[serde(skip)]
    pub eps_history: CarHistory,
    /// The plan both cars ran (its target sized on the EPS car).
    #[serde(skip)]
    pub plan: ManoeuvrePlan,
}

pub(super) fn figures(plan: &ManoeuvrePlan, h: &CarHistory) -> Result<Figures> {
    let window = AnalysisWindow {
        start: plan.window.0,
        end: plan.window.1,
    };
    if plan.manoeuvre == Manoeuvre::Weave {
        let series = WeaveSeries {
            time: &h.time,
            steering_wheel_angle: &h.steering_wheel_angle,
            steering_wheel_torque: &h.steering_wheel_torque,
            lateral_acceleration: &h.lateral_acceleration,
        };
        return Ok(Figures::Weave(weave_figures(&series, window)?));
    }
    if let Some(release) = plan.target.release_time() {
        return release_figures(plan, h, release).map(Figures::Release);
    }
    let inside: Vec<usize> = (0..h.time.len())
        .filter(|&k| h.time[k] >= window.start && h.time[k] <= window.end)
        .collect();
    let peak = |v: &[f64]| inside.iter().map(|&k| v[k].abs()).fold(0.0, f64::max);
    let pick = |v: &[f64], keep: &dyn Fn(usize) -> bool| -> Vec<f64> {
        inside.iter().copied().filter(|&k| keep(k)).map(|k| v[k]).collect()
    };
    let all = |_: usize| true;
    let steering_stiffness = line_slope(
        &pick(&h.steering_wheel_angle, &all),
        &pick(&h.steering_wheel_torque, &all),
    )
    .ok_or_else(|| Error::Analysis {
        what: format!("{} analysis", plan.manoeuvre),
        reason: "the steering wheel angle does not move in the window".into(),
    })?;
    let torque_gradient = if plan.speed > 0.0 {
        let on_ramp = |k: usize| (0.5..3.5).contains(&h.lateral_acceleration[k].abs());
        line_slope(
            &pick(&h.lateral_acceleration, &on_ramp),
            &pick(&h.steering_wheel_torque, &on_ramp),
        )
    } else {
        None
    };
    Ok(Figures::Sweep(SweepFigures {
        peak_steering_wheel_torque: peak(&h.steering_wheel_torque),
        peak_steering_wheel_angle: peak(&h.steering_wheel_angle),
        peak_lateral_acceleration: peak(&h.lateral_acceleration),
        torque_gradient,
        steering_stiffness,
    }))
}

/// The return after the release at `release` [s]: the angle there, past centre, where it
/// settles and how soon, and the yaw rate on the way.
fn release_figures(plan: &ManoeuvrePlan, h: &CarHistory, release: f64) -> Result<ReleaseFigures> {
    let after: Vec<usize> = (0..h.time.len()).filter(|&k| h.time[k] >= release).collect();
    let last_second = after
        .iter()
        .copied()
        .filter(|&k| h.time[k] >= plan.duration - 1.0)
        .collect::<Vec<_>>();
    let (Some(&first), false) = (after.first(), last_second.is_empty()) else {
        return Err(Error::Analysis {
            what: "release analysis".into(),
            reason: format!(
                "the run ends before a second after the release at {} s",
                crate::Num(release)
            ),
        });
    };
    let angle = &h.steering_wheel_angle;
    let release_angle = angle[first];
    let side = release_angle.signum();
    let overshoot = after.iter().map(|&k| (-side * angle[k]).max(0.0)).fold(0.0, f64::max);
    let residual_angle = last_second.iter().map(|&k| angle[k]).sum::<f64>() / last_second.len() as f64;
    let band = 0.05 * release_angle.abs();
    let settled_from = after
        .iter()
        .rev()
        .find(|&&k| (angle[k] - residual_angle).abs() > band)
        .map_or(release, |&k| h.time[k]);
    Ok(ReleaseFigures {
        release_angle,
        overshoot,
        residual_angle,
        settling_time: settled_from - release,
        peak_yaw_rate: after.iter().map(|&k| h.yaw_rate[k].abs()).fold(0.0, f64::max),
    })
}

fn differences(eps: &Figures, sbw: &Figures) -> Option<Differences> {
    Some(match (eps, sbw) {
        (Figures::Weave(a), Figures::Weave(b)) => Differences::Weave(difference_pct(a, b)),
        (Figures::Sweep(a), Figures::Sweep(b)) => Differences::Sweep(SweepDifferences {
            peak_steering_wheel_torque: pct(
                a.peak_steering_wheel_torque,
                b.peak_steering_wheel_torque,
                floors::TORQUE,
            ),
            peak_steering_wheel_angle: pct(a.peak_steering_wheel_angle, b.peak_steering_wheel_angle, floors::ANGLE),
            peak_lateral_acceleration: pct(
                a.peak_lateral_acceleration,
                b.peak_lateral_acceleration,
                floors::ACCELERATION,
            ),
            torque_gradient: a
                .torque_gradient
                .zip(b.torque_gradient)
                .and_then(|(x, y)| pct(x, y, floors::GRADIENT)),
            steering_stiffness: pct(a.steering_stiffness, b.steering_stiffness, floors::STIFFNESS),
        }),
        (Figures::Release(a), Figures::Release(b)) => Differences::Release(ReleaseDifferences {
            release_angle: pct(a.release_angle, b.release_angle, floors::ANGLE),
            overshoot: pct(a.overshoot, b.overshoot, floors::ANGLE),
            residual_angle: pct(a.residual_angle, b.residual_angle, floors::ANGLE),
            settling_time: pct(a.settling_time, b.settling_time, floors::TIME),
            peak_yaw_rate: pct(a.peak_yaw_rate, b.peak_yaw_rate, floors::YAW_RATE),
        }),
        _ => return None,
    })
}

/// Runs the SBW car of `car` (its bus latency as given) and compares it with the EPS car's
/// figures.
pub(super) fn compare_sbw(
    params: &Parameters,
    car: &CarParams,
    plan: &ManoeuvrePlan,
    config: &FeelConfig,
    eps: &Figures,
) -> Result<SbwComparison> {
    let options = SbwOptions {
        strategy: config.strategy,
        solver: config.solver,
    };
    let (history, outcome) = run_sbw_car(params, car, plan, &options).map_err(|e| in_car("SBW", e))?;
    let latency = car.bus.latency as f64 * car.hwa_controller.period;
    if outcome != LoopOutcome::Stable {
        return Ok(SbwComparison {
            latency,
            stability: Stability::from(&outcome),
            sbw: None,
            difference_pct: None,
            tracking: None,
            history,
        });
    }
    let sbw = figures(plan, &history)?;
    let tracking = RackTracking {
        rack: tracking(&history.time, &history.rack_target, &history.rack_position)?,
        pinion: tracking(&history.time, &history.rack_target, &history.pinion_position)?,
    };
    Ok(SbwComparison {
        latency,
        stability: Stability::from(&outcome),
        difference_pct: differences(eps, &sbw),
        sbw: Some(sbw),
        tracking: Some(tracking),
        history,
    })
}

/// How many times the target is resized on the EPS car: the steering is close to linear in the
/// angle on centre, so the second resize leaves the peak within 0.1 % of the aim.
const SIZING_PASSES: usize = 2;

/// The manoeuvre's plan with its target resized so that the EPS car reaches the plan's lateral
/// acceleration (2 m/s^2 in the weave, 4 m/s^2 at the end of the transition), as a weave
/// test's driver adjusts the amplitude; and the EPS car's run of it. Both cars then get this
/// target.
pub fn sized_plan(params: &Parameters, car: &CarParams, config: &FeelConfig) -> Result<(ManoeuvrePlan, CarHistory)> {
    let (manoeuvre, solver) = (config.manoeuvre, config.solver);
    let mut plan = ManoeuvrePlan::at_speed(manoeuvre, params.eps(), car, config.speed)?;
    let mut history = run_eps_car(params, car, &plan, solver).map_err(|e| in_car("EPS", e))?;
    if let Some(aim) = plan.lateral_acceleration {
        for _ in 0..SIZING_PASSES {
            let reached = (0..history.time.len())
                .filter(|&k| history.time[k] >= plan.window.0 && history.time[k] <= plan.window.1)
                .map(|k| history.lateral_acceleration[k].abs())
                .fold(0.0, f64::max);
            if reached.is_nan() || reached <= 0.0 {
                return Err(Error::Analysis {
                    what: format!("sizing the {manoeuvre}"),
                    reason: "the EPS car reaches no lateral acceleration".into(),
                });
            }
            plan = plan.scaled(aim / reached);
            history = run_eps_car(params, car, &plan, solver).map_err(|e| in_car("EPS", e))?;
        }
    }
    Ok((plan, history))
}

/// `e` as an error of the `car` car ([`Error::InCar`]); an input error stays as it is (it names
/// its own file and key).
fn in_car(car: &'static str, e: Error) -> Error {
    match e.class() {
        crate::ErrorClass::BadInput => e,
        _ => Error::InCar {
            car,
            source: Box::new(e),
        },
    }
}

/// Runs `config.manoeuvre` on the EPS car and on the SBW car and compares them (the target
/// sized on the EPS car, [`sized_plan`]).
pub fn run_feel(params: &Parameters, car: &CarParams, config: &FeelConfig) -> Result<FeelReport> {
    let (plan, eps_history) = sized_plan(params, car, config)?;
    let eps = figures(&plan, &eps_history)?;
    let sbw = compare_sbw(params, car, &plan, config, &eps)?;
    Ok(FeelReport {
        manoeuvre: config.manoeuvre.name(),
        strategy: config.strategy.name(),
        speed: plan.speed,
        window: [plan.window.0, plan.window.1],
        eps,
        sbw,
        eps_history,
        plan,
    })
}

/// The bus latency `latency` [s] in whole periods of the HWA controller (the frames' sender in
/// both directions runs at its own period; the latency is asked of both).
pub fn latency_periods(car: &CarParams, latency: f64) -> Result<u64> {
    let bad = |expected: String| Error::InvalidSetting {
        name: "latency".into(),
        value: format!("{} s", crate::Num(latency)),
        expected,
    };
    if !(latency.is_finite() && latency >= 0.0) {
        return Err(bad("a latency >= 0 s".into()));
    }
    let mut periods = None;
    for period in [car.hwa_controller.period, car.rwa_controller.period] {
        let n = (latency / period).round();
        if (n * period - latency).abs() > 1e-9 * period.max(latency) {
            return Err(bad(format!(
                "a whole number of controller periods ({} s)",
                crate::Num(period)
            )));
        }
        if periods.is_some_and(|p| p != n) {
            return Err(bad("the same number of periods of both controllers".into()));
        }
        periods = Some(n);
    }
    let n = periods.unwrap_or(0.0);
    if n > steerfeel_core::MAX_LATENCY as f64 {
        return Err(bad(format!("at most {} periods", steerfeel_core::MAX_LATENCY)));
    }
    // A whole number in [0, MAX_LATENCY]: exact as an integer.
    Ok(n as u64)
}

/// The SBW car at each latency [s] of `latencies`, compared with the EPS car of `report` (runs
/// in parallel; same input, same output, whatever the threads).
pub fn latency_sweep(
    params: &Parameters,
    car: &CarParams,
    config: &FeelConfig,
    report: &FeelReport,
    latencies: &[f64],
) -> Result<Vec<SbwComparison>> {
    let plan = report.plan;
    let cars = latencies
        .iter()
        .map(|&l| {
            let mut c = *car;
            c.bus.latency = latency_periods(car, l)?;
            Ok(c)
        })
        .collect::<Result<Vec<_>>>()?;
    cars.par_iter()
        .map(|c| compare_sbw(params, c, &plan, config, &report.eps))
        .collect()
}
