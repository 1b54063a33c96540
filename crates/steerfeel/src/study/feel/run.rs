//! Running a manoeuvre on the EPS car and on the SBW car, recorded as time histories of what a
//! steering engineer reads (steering wheel angle and torque, lateral acceleration, rack), and
//! the SBW loop's stability: a run whose loop loses stability is reported with when and why,
//! never written as NaN.

use steerfeel_core::{
    AnySbwPlant, CarOutputs, CarParams, CarPorts, CoreError, EpsCar, FrictionLaw, HwaControl, HwaStrategy, InputSource,
    LuGreFriction, Road, RwaControl, Sampling, SbwLoop, SolverConfig, System, SystemKind,
};

use crate::error::Result;
use crate::study::feel::manoeuvre::{AngleTarget, ManoeuvrePlan};
use crate::{simulate, Parameters};

/// Time histories of one car over a manoeuvre (SI units, one entry per sample).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CarHistory {
    /// Time [s].
    pub time: Vec<f64>,
    /// The driver's target steering wheel angle [rad].
    pub target_angle: Vec<f64>,
    /// Steering wheel angle [rad].
    pub steering_wheel_angle: Vec<f64>,
    /// Steering wheel torque, the driver's [N m].
    pub steering_wheel_torque: Vec<f64>,
    /// Torsion bar torque [N m].
    pub torsion_bar_torque: Vec<f64>,
    /// Motor torque: the EPS's assist, or the HWA's [N m].
    pub motor_torque: Vec<f64>,
    /// Lateral acceleration [m/s^2].
    pub lateral_acceleration: Vec<f64>,
    /// Yaw rate [rad/s].
    pub yaw_rate: Vec<f64>,
    /// Rack position [m].
    pub rack_position: Vec<f64>,
    /// Rack force from the road and the end stops [N].
    pub rack_force: Vec<f64>,
    /// SBW only: the rack position the RWA controller asks for [m].
    pub rack_target: Vec<f64>,
    /// SBW only: the RWA motor torque [N m].
    pub rwa_motor_torque: Vec<f64>,
    /// SBW only: the rack force estimate sent to the HWA [N].
    pub rack_force_estimate: Vec<f64>,
    /// SBW only: the rack position at the pinion, `C_f theta_ww''` (the rack less its
    /// compliance) [m].
    pub pinion_position: Vec<f64>,
}

impl CarHistory {
    fn push(&mut self, t: f64, target: f64, o: &CarOutputs) {
        self.time.push(t);
        self.target_angle.push(target);
        self.steering_wheel_angle.push(o.steering_wheel_angle);
        self.steering_wheel_torque.push(o.steering_wheel_torque);
        self.torsion_bar_torque.push(o.torsion_bar_torque);
        self.motor_torque.push(o.motor_torque);
        self.lateral_acceleration.push(o.road.lateral_acceleration);
        self.yaw_rate.push(o.road.yaw_rate);
        self.rack_position.push(o.rack_position);
        self.rack_force.push(o.rack_force);
    }

    /// The SI unit of the column `name` of [`CarHistory::columns`] (`""` for a name that is not
    /// one): what the CSV headers and Python's `units` say.
    pub fn unit(name: &str) -> &'static str {
        match name {
            "t" => "s",
            "target_angle" | "steering_wheel_angle" => "rad",
            "steering_wheel_torque" | "torsion_bar_torque" | "motor_torque" | "rwa_motor_torque" => "N m",
            "lateral_acceleration" => "m/s^2",
            "yaw_rate" => "rad/s",
            "rack_position" | "rack_target" | "pinion_position" => "m",
            "rack_force" | "rack_force_estimate" => "N",
            _ => "",
        }
    }

    /// The columns by name, in CSV order (the SBW's own columns only where they were recorded).
    pub fn columns(&self) -> Vec<(&'static str, &[f64])> {
        let mut out: Vec<(&'static str, &[f64])> = vec![
            ("t", &self.time),
            ("target_angle", &self.target_angle),
            ("steering_wheel_angle", &self.steering_wheel_angle),
            ("steering_wheel_torque", &self.steering_wheel_torque),
            ("torsion_bar_torque", &self.torsion_bar_torque),
            ("motor_torque", &self.motor_torque),
            ("lateral_acceleration", &self.lateral_acceleration),
            ("yaw_rate", &self.yaw_rate),
            ("rack_position", &self.rack_position),
            ("rack_force", &self.rack_force),
        ];
        if !self.rack_target.is_empty() {
            out.push(("rack_target", &self.rack_target));
            out.push(("rwa_motor_torque", &self.rwa_motor_torque));
            out.push(("rack_force_estimate", &self.rack_force_estimate));
            out.push(("pinion_position", &self.pinion_position));
        }
        out
    }
}

/// How an SBW run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum LoopOutcome {
    /// The loop stayed stable to the end.
    Stable,
    /// The loop lost stability at `time` [s]; the history stops there.
    Unstable {
        /// When it was seen [s].
        time: f64,
        /// What was seen, e.g. "rack tracking error 3.2 mm exceeds the rack target's amplitude".
        reason: String,
    },
}

/// The SBW car's options beside its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SbwOptions {
    /// The HWA's feedback strategy.
    pub strategy: HwaStrategy,
    /// The solver that integrates the plant between the controllers' ticks.
    pub solver: SolverConfig,
}

impl Default for SbwOptions {
    fn default() -> Self {
        Self {
            strategy: HwaStrategy::DEFAULT,
            solver: SolverConfig::default(),
        }
    }
}

fn sampling(plan: &ManoeuvrePlan) -> Sampling {
    Sampling {
        t_end: plan.duration,
        interval: plan.interval,
    }
}

/// Runs the manoeuvre on the EPS car (the steering system of `params.eps()`, with the friction
/// law of its worm contact).
pub fn run_eps_car(
    params: &Parameters,
    car: &CarParams,
    plan: &ManoeuvrePlan,
    solver: SolverConfig,
) -> Result<CarHistory> {
    let road = Road::new(&car.road(), plan.speed)?;
    let friction = params.friction(SystemKind::Eps);
    match friction.law {
        FrictionLaw::Tanh => {
            let model = EpsCar::new(params.eps(), car.eps_ecu(), car.driver, road);
            eps_history(&model, plan, solver, |t, x, u| model.outputs(t, x, u))
        }
        FrictionLaw::LuGre => {
            let law = LuGreFriction::new(&friction.lugre);
            let model = EpsCar::with_friction(params.eps(), law, car.eps_ecu(), car.driver, road);
            eps_history(&model, plan, solver, |t, x, u| model.outputs(t, x, u))
        }
    }
}

/// The EPS car `model`'s history over the manoeuvre, `outputs` what it shows at each sample.
fn eps_history<M: System<N, Input = CarPorts>, const N: usize>(
    model: &M,
    plan: &ManoeuvrePlan,
    solver: SolverConfig,
    outputs: impl Fn(f64, &[f64; N], &CarPorts) -> CarOutputs,
) -> Result<CarHistory> {
    let traj = simulate(model, &plan.target, solver, sampling(plan))?;
    let mut h = CarHistory::default();
    for (k, &t) in traj.times().iter().enumerate() {
        let mut x = [0.0; N];
        x.copy_from_slice(traj.row(k));
        let u = plan.target.value(t);
        h.push(t, u.steering_wheel_target, &outputs(t, &x, &u));
    }
    Ok(h)
}

/// The SBW car's loop at rest at t = 0 for the plan's speed: the plant of `params.hwa()` and
/// `params.rwa()` (each with its worm contact's friction law) on the road, the HWA's controller
/// emulating the EPS of `params.eps()` (its model of the road the car file's, its friction the
/// tanh law: an ECU's model), the RWA's, and the car file's bus.
pub fn sbw_loop(params: &Parameters, car: &CarParams, plan: &ManoeuvrePlan, options: &SbwOptions) -> Result<SbwLoop> {
    let road = Road::new(&car.road(), plan.speed)?;
    let plant = AnySbwPlant::new(
        (params.hwa(), params.friction(SystemKind::Hwa)),
        (params.rwa(), params.friction(SystemKind::Rwa)),
        car.driver,
        road,
    );
    let hwa = HwaControl::new(params.eps(), params.hwa(), car, options.strategy, road);
    let rwa = RwaControl::new(params.rwa(), car, plan.speed);
    Ok(SbwLoop::new(
        plant,
        options.solver,
        hwa,
        rwa,
        &car.bus,
        car.hwa_controller.period,
        car.rwa_controller.period,
    )?)
}

/// Runs the manoeuvre on the SBW car ([`sbw_loop`]). A loop that loses stability ends the run
/// with [`LoopOutcome::Unstable`] and the history up to then.
pub fn run_sbw_car(
    params: &Parameters,
    car: &CarParams,
    plan: &ManoeuvrePlan,
    options: &SbwOptions,
) -> Result<(CarHistory, LoopOutcome)> {
    let mut sbw = sbw_loop(params, car, plan, options)?;
    let steering_arm = car.vehicle.steering_arm;
    let ratio = car.ratio.at(plan.speed);
    // What the loop may not exceed while it holds the manoeuvre: a rack tracking error or a
    // steering wheel angle error as large as the manoeuvre's own amplitude.
    let angle_limit = plan.target.peak().max(1e-3);
    let rack_limit = angle_limit / ratio * steering_arm;
    let mut h = CarHistory::default();
    let n = sampling(plan).count();
    for k in 0..n {
        let t = k as f64 * plan.interval;
        if let Err(e) = sbw.advance_to(&plan.target, t) {
            return match e {
                CoreError::Diverged { .. } | CoreError::StepBudget { .. } => Ok((
                    h,
                    LoopOutcome::Unstable {
                        time: sbw.time(),
                        reason: e.to_string(),
                    },
                )),
                other => Err(other.into()),
            };
        }
        let s = sbw.sample(&plan.target);
        let target = plan.target.value(t).steering_wheel_target;
        h.push(t, target, &s.plant.car);
        h.rack_target.push(s.rwa.rack_target);
        h.rwa_motor_torque.push(s.plant.rwa_motor_torque);
        h.rack_force_estimate.push(s.rwa.rack_force_estimate);
        h.pinion_position
            .push(params.rwa().rack.c_factor * s.plant.pinion_angle);
        let rack_error = (s.plant.car.rack_position - s.rwa.rack_target).abs();
        // Once the driver has let go, no one holds the wheel to the target.
        let held = plan.target.release_time().is_none_or(|release| t < release);
        let angle_error = if held {
            (s.plant.car.steering_wheel_angle - target).abs()
        } else {
            0.0
        };
        let reason = if rack_error > rack_limit {
            Some(format!(
                "rack tracking error {} m exceeds the manoeuvre's rack amplitude {} m",
                crate::Num(rack_error),
                crate::Num(rack_limit)
            ))
        } else if angle_error > angle_limit {
            Some(format!(
                "steering wheel angle error {} rad exceeds the manoeuvre's amplitude {} rad",
                crate::Num(angle_error),
                crate::Num(angle_limit)
            ))
        } else {
            None
        };
        if let Some(reason) = reason {
            return Ok((h, LoopOutcome::Unstable { time: t, reason }));
        }
    }
    if let Some(reason) = sustained_oscillation(plan, &h) {
        return Ok((
            h,
            LoopOutcome::Unstable {
                time: plan.duration,
                reason,
            },
        ));
    }
    Ok((h, LoopOutcome::Stable))
}

/// The share of the steering wheel torque that does not settle [-] above which a loop that
/// stayed bounded is reported as oscillating: a settled loop repeats its periodic input's period
/// (or holds still after a ramp) to well under 1 % (0.02 % at zero latency on the default set).
pub const OSCILLATION_LIMIT: f64 = 0.05;

/// Whether the steering wheel settles as a stable loop's would: under a periodic target its
/// torque repeats with the target's period over the last cycle; after a ramp its torque holds
/// still over the last second; after a release its angle holds still over the last second. A
/// bounded limit cycle (a loop with too much latency) does none of these.
fn sustained_oscillation(plan: &ManoeuvrePlan, h: &CarHistory) -> Option<String> {
    let torque = &h.steering_wheel_torque;
    let n = torque.len();
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (sum, count) = v.fold((0.0, 0usize), |(s, c), x| (s + x * x, c + 1));
        (sum / count.max(1) as f64).sqrt()
    };
    let (change, scale, what) = match plan.target {
        AngleTarget::Sine { frequency, .. } => {
            let period = (1.0 / (frequency * plan.interval)).round() as usize;
            if n < 2 * period + 1 {
                return None;
            }
            let last = n - period..n;
            let change = rms(&mut last.clone().map(|k| torque[k] - torque[k - period]));
            let scale = rms(&mut last.map(|k| torque[k]));
            (
                change,
                scale,
                format!(
                    "does not repeat with the target's {} s period",
                    crate::Num(1.0 / frequency)
                ),
            )
        }
        AngleTarget::Ramp { duration, .. } => {
            let hold = ((plan.duration - duration).min(1.0) / plan.interval).round() as usize;
            if hold < 2 || n <= hold {
                return None;
            }
            let last = &torque[n - hold..];
            let mean = last.iter().sum::<f64>() / hold as f64;
            let change = rms(&mut last.iter().map(|x| x - mean));
            (change, mean.abs(), "does not hold still after the ramp".to_string())
        }
        AngleTarget::Released { amplitude, release, .. } => {
            let hold = ((plan.duration - release).min(1.0) / plan.interval).round() as usize;
            let angle = &h.steering_wheel_angle;
            if hold < 2 || angle.len() <= hold {
                return None;
            }
            let last = &angle[angle.len() - hold..];
            let mean = last.iter().sum::<f64>() / hold as f64;
            let change = rms(&mut last.iter().map(|x| x - mean));
            let what = "steering wheel angle does not hold still after the release".to_string();
            return (change > OSCILLATION_LIMIT * amplitude.abs()).then(|| {
                format!(
                    "the {what}: it changes by {} rad RMS over the last second, {} % of the {} rad released (a sustained oscillation)",
                    crate::Num(change),
                    crate::Num(100.0 * change / amplitude.abs()),
                    crate::Num(amplitude.abs())
                )
            });
        }
    };
    (scale > 0.0 && change > OSCILLATION_LIMIT * scale).then(|| {
        format!(
            "the steering wheel torque {what}: it changes by {} N m RMS, {} % of its {} N m RMS (a sustained oscillation)",
            crate::Num(change),
            crate::Num(100.0 * change / scale),
            crate::Num(scale)
        )
    })
}
