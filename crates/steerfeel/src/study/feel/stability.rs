//! The SBW loop's stability computed, not only simulated: the sampled loop linearised
//! ([`LinearPoint`]: one controller period of the plant and both controllers, by central
//! differences of their own code) and closed through the bus's delay lines for each latency.
//! The delay margin reported is the Floquet analysis's ([`Orbit`]): the loop linearised at every
//! controller period of one weave period, the first latency at which a multiplier of the
//! monodromy matrix leaves the unit circle. Beside it, the loop linearised at the weave's centre
//! alone and its eigenvalues (the first latency at which one leaves the unit circle, the mode's
//! frequency from its angle): it freezes the orbit where the rack's friction slides, and on the
//! default car it calls `scale` unstable a period early and `rack-force` unstable from 29 ms,
//! where the simulated sweep and the Floquet multipliers find it stable to 100 ms (its 4.6 Hz
//! mode grows at the centre and is damped by the friction stuck at each reversal).
//!
//! The linear loop per period: the map's state z (plant, HWA and RWA controllers, less the states
//! no other state sees and that hold still, e.g. the tyres' patch twist while driving) with the
//! three bus signals around it, each a shift register of its delay in periods: the angle the RWA
//! takes in (the latency L; at L = 0 the same tick's), the rack force estimate the HWA takes in
//! (L, at least one: the RWA ticks after the HWA), and the predictor's model force at the tick
//! that estimate answers (the estimate's delay plus L less the ticks the RWA bridges).

use faer::Mat;
use serde::Serialize;
use steerfeel_core::{CarParams, HwaStrategy, LinearPoint, PeriodJacobian, LINEAR_PORTS};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::study::feel::floquet::{FloquetMultiplier, Orbit};
use crate::study::feel::manoeuvre::{AngleTarget, ManoeuvrePlan};
use crate::study::feel::run::{sbw_loop, SbwOptions};
use crate::Parameters;

/// A spectral radius above 1 by more than this is unstable [-]: the central differences' error
/// (about 1e-8 relative) with a wide margin, far below a mode that grows by 0.1 % per period.
/// The Floquet multiplier's mean per period is held to the same: a growth by more than
/// `exp(N 1e-6)` (0.5 % at N = 5000) per weave period, where the product of 5000 maps' errors
/// (each about 1e-8) is some 1e-4 at most; the subspace iteration's own error on the centre
/// frozen (the eigenvalues known) is 1e-6 of the radius.
pub const RADIUS_TOLERANCE: f64 = 1e-6;

/// The computed stability of one strategy over latencies: the delay margin reported, the
/// Floquet analysis along the weave's period ([`Orbit`]), and beside it the loop linearised at
/// the weave's centre alone.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayMargin {
    /// The HWA strategy's name.
    pub strategy: &'static str,
    /// The delay margin: the first latency analysed at which the loop linearised along the
    /// weave's period has a Floquet multiplier outside the unit circle (its mean per period
    /// above 1 + [`RADIUS_TOLERANCE`]) [s] (`None`: none up to the last latency analysed).
    pub margin: Option<f64>,
    /// The frequency of the mode whose multiplier leaves the unit circle there [Hz] (its Ritz
    /// vector's trajectory over the period, by zero crossings: [`Orbit::floquet`]).
    pub frequency: Option<f64>,
    /// Each latency analysed [s] with the largest Floquet multiplier's mean per controller
    /// period, `|mu|^(1/N)` [-] (the figure comparable with the centre's spectral radius).
    pub spectral_radius: Vec<(f64, f64)>,
    /// The first latency analysed at which the loop linearised at the weave's centre alone has
    /// an eigenvalue outside the unit circle [s].
    pub centre_margin: Option<f64>,
    /// The frequency of the centre's mode that leaves the unit circle there [Hz].
    pub centre_frequency: Option<f64>,
    /// Each latency analysed [s] with the spectral radius of the loop at the centre [-].
    pub centre_spectral_radius: Vec<(f64, f64)>,
}

/// The loop's state at the weave's centre: the run of the plan (its latency the car file's) up to
/// the first zero crossing of the target after its first period.
fn centre_time(plan: &ManoeuvrePlan) -> Result<f64> {
    match plan.target {
        AngleTarget::Sine { frequency, .. } => Ok(1.0 / frequency),
        _ => Err(Error::InvalidSetting {
            name: "stability".into(),
            value: plan.manoeuvre.to_string(),
            expected: "the weave (the loop is linearised about the weave's centre)".into(),
        }),
    }
}

/// The closed loop's matrix over one period: `j`'s states and the three delay lines, less the
/// states that hold still ([`without_held_states`]).
fn closed_loop(j: &PeriodJacobian, delays: [usize; LINEAR_PORTS]) -> Mat<f64> {
    let n = j.states;
    // Where each line starts in the state; a line of delay d holds y(k-1) .. y(k-d).
    let mut start = [0usize; LINEAR_PORTS];
    let mut size = n;
    for p in 0..LINEAR_PORTS {
        start[p] = size;
        size += delays[p];
    }
    let mut m = Mat::<f64>::zeros(size, size);
    // The input u_p(k) as a row over the state: the line's oldest value, or (delay 0) the
    // output of the same tick, C_p z.
    let input_row = |p: usize| -> Vec<(usize, f64)> {
        if delays[p] == 0 {
            (0..n).map(|i| (i, j.c[p][i])).collect()
        } else {
            vec![(start[p] + delays[p] - 1, 1.0)]
        }
    };
    let inputs: Vec<Vec<(usize, f64)>> = (0..LINEAR_PORTS).map(input_row).collect();
    for row in 0..n {
        for col in 0..n {
            m[(row, col)] += j.a[row][col];
        }
        for (p, input) in inputs.iter().enumerate() {
            for &(col, w) in input {
                m[(row, col)] += j.b[row][p] * w;
            }
        }
    }
    for p in 0..LINEAR_PORTS {
        if delays[p] == 0 {
            continue;
        }
        // The newest value of the line: y_p(k) = C_p z + D_p u.
        let row = start[p];
        for col in 0..n {
            m[(row, col)] += j.c[p][col];
        }
        for (q, input) in inputs.iter().enumerate() {
            for &(col, w) in input {
                m[(row, col)] += j.d[p][q] * w;
            }
        }
        for d in 1..delays[p] {
            m[(row + d, row + d - 1)] = 1.0;
        }
    }
    without_held_states(m)
}

/// `m` without the states that hold still whatever the others do (their row is the unit row):
/// each such state only adds the eigenvalue 1 (`m` is block-triangular about it), which says
/// nothing of the loop's stability (e.g. the emulated EPS of the rack-force strategy, which it
/// never advances); the other eigenvalues stay as they were.
fn without_held_states(m: Mat<f64>) -> Mat<f64> {
    let tiny = 1e-12;
    let n = m.nrows();
    let keep: Vec<usize> = (0..n)
        .filter(|&i| !(0..n).all(|k| (m[(i, k)] - if k == i { 1.0 } else { 0.0 }).abs() < tiny))
        .collect();
    Mat::from_fn(keep.len(), keep.len(), |r, c| m[(keep[r], keep[c])])
}

/// The spectral radius of `m` and the frequency [Hz] of its largest eigenvalue at `period` [s]
/// (`None` if the eigenvalue iteration does not converge).
fn radius_and_frequency(m: Mat<f64>, period: f64) -> Option<(f64, f64)> {
    let eigenvalues = m.eigenvalues().ok()?;
    let (re, im) = eigenvalues
        .iter()
        .map(|z| (z.re, z.im))
        .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
        .unwrap_or((0.0, 0.0));
    Some((re.hypot(im), im.atan2(re).abs() / (2.0 * std::f64::consts::PI * period)))
}

/// The delay margin of `options.strategy` on the SBW car of `params` and `car` in the weave
/// `plan`, over `latencies` [s] (each a whole number of periods, increasing).
pub fn delay_margin(
    params: &Parameters,
    car: &CarParams,
    plan: &ManoeuvrePlan,
    options: &SbwOptions,
    latencies: &[f64],
) -> Result<DelayMargin> {
    let period = car.hwa_controller.period;
    if car.rwa_controller.period != period {
        return Err(Error::InvalidSetting {
            name: "sbw.rwa_controller.period".into(),
            value: format!("{} s", crate::Num(car.rwa_controller.period)),
            expected: format!(
                "the HWA controller's period ({} s): the stability analysis needs one period",
                crate::Num(period)
            ),
        });
    }
    let centre = centre_time(plan)?;
    let mut at_rest = *car;
    at_rest.bus.latency = 0;
    at_rest.bus.frame_loss = 0.0;
    let mut sbw = sbw_loop(params, &at_rest, plan, options)?;
    sbw.advance_to(&plan.target, centre)?;
    let plant = sbw.plant();
    let driver = sbw.plant_input(&plan.target);
    let mut radii = Vec::with_capacity(latencies.len());
    let mut crossing = None;
    for &latency in latencies {
        let (l, delays) = line_delays(car, latency)?;
        let history_delay = delays[2] as u64;
        let point = LinearPoint {
            plant: &plant,
            state: sbw.state(),
            hwa: sbw.hwa(),
            rwa: sbw.rwa(),
            driver,
            period,
            angle_source: car.bus.angle_source,
            latency: l,
            history_delay,
        };
        let j = point.jacobian();
        let (radius, frequency) =
            radius_and_frequency(closed_loop(&j, delays), period).ok_or_else(|| Error::Analysis {
                what: "the delay margin".into(),
                reason: format!(
                    "the eigenvalues of the loop at {} ms did not converge",
                    crate::Num(latency * 1e3)
                ),
            })?;
        if crossing.is_none() && radius > 1.0 + RADIUS_TOLERANCE {
            crossing = Some((latency, frequency));
        }
        radii.push((latency, radius));
    }
    let orbit = Orbit::along_weave(params, car, plan, options)?;
    let floquet: Vec<(f64, FloquetMultiplier)> = latencies
        .par_iter()
        .map(|&latency| {
            let (l, delays) = line_delays(car, latency)?;
            let f = orbit.floquet(delays, l).ok_or_else(|| Error::Analysis {
                what: "the Floquet multipliers".into(),
                reason: format!(
                    "the eigenvalues of the Ritz matrix at {} ms did not converge",
                    crate::Num(latency * 1e3)
                ),
            })?;
            Ok((latency, f))
        })
        .collect::<Result<_>>()?;
    let floquet_crossing = floquet.iter().find(|(_, f)| f.radius > 1.0 + RADIUS_TOLERANCE);
    Ok(DelayMargin {
        strategy: options.strategy.name(),
        margin: floquet_crossing.map(|c| c.0),
        frequency: floquet_crossing.and_then(|c| c.1.frequency),
        spectral_radius: floquet.iter().map(|(l, f)| (*l, f.radius)).collect(),
        centre_margin: crossing.map(|c| c.0),
        centre_frequency: crossing.map(|c| c.1),
        centre_spectral_radius: radii,
    })
}

/// The latency `latency` [s] in periods and the delays [periods] of the three lines around the
/// period map: the angle the RWA takes in (L), the rack force estimate the HWA takes in (L, at
/// least one: the RWA ticks after the HWA), and the predictor's model force at the tick that
/// estimate answers (the estimate's delay plus L less the ticks the RWA bridges, at least one).
pub fn line_delays(car: &CarParams, latency: f64) -> Result<(u64, [usize; LINEAR_PORTS])> {
    let l = crate::feel::latency_periods(car, latency)?;
    let k_l = car.rwa_controller.latency_compensation;
    let bridged = (k_l * l as f64 + 0.5).floor() as u64;
    let force_delay = l.max(1);
    let history_delay = (force_delay + l).saturating_sub(bridged).max(1);
    Ok((l, [l as usize, force_delay as usize, history_delay as usize]))
}

/// [`delay_margin`] of every strategy.
pub fn delay_margins(
    params: &Parameters,
    car: &CarParams,
    plan: &ManoeuvrePlan,
    solver: steerfeel_core::SolverConfig,
    latencies: &[f64],
) -> Result<Vec<DelayMargin>> {
    HwaStrategy::ALL
        .par_iter()
        .map(|&strategy| delay_margin(params, car, plan, &SbwOptions { strategy, solver }, latencies))
        .collect()
}

/// One strategy's stability over latencies: computed ([`DelayMargin`]) and simulated.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrategyStability {
    /// The computed margin, mode and spectral radii.
    #[serde(flatten)]
    pub computed: DelayMargin,
    /// The first latency of the list at which the simulated weave loses stability [s]
    /// (`None`: stable at every one).
    pub simulated: Option<f64>,
}

/// Every strategy's [`DelayMargin`] over `latencies` [s] beside the first unstable latency of its
/// simulated sweep over the same list, on the weave of `report` (its plan and EPS figures).
pub fn stability_analysis(
    params: &Parameters,
    car: &CarParams,
    config: &crate::feel::FeelConfig,
    report: &crate::feel::FeelReport,
    latencies: &[f64],
) -> Result<Vec<StrategyStability>> {
    let margins = delay_margins(params, car, &report.plan, config.solver, latencies)?;
    margins
        .into_iter()
        .zip(HwaStrategy::ALL)
        .map(|(computed, strategy)| {
            let config = crate::feel::FeelConfig { strategy, ..*config };
            let sweep = crate::feel::latency_sweep(params, car, &config, report, latencies)?;
            let simulated = sweep.iter().find(|c| !c.stability.stable).map(|c| c.latency);
            Ok(StrategyStability { computed, simulated })
        })
        .collect()
}
