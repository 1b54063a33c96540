//! The road and vehicle load on the rack: a linear single-track (bicycle) model at constant speed,
//! a Dahl-friction contact patch for parking at standstill, and the rack travel end stops, united
//! in [`Road`] with one fixed-size state so a closed-loop system can embed it.
//!
//! These are not the paper's equations; each is cited by what it is. Their output is the rack
//! force port F_r of the paper's Eq. 3.5, `m_r a_r = k_r (C_f theta_ww - x_r) - c_r v_r - F_r`:
//! a **positive F_r resists a positive rack position** x_r. The road wheel angle is
//! `delta = x_r / l_arm` (small angles), positive to the left, like the yaw rate and the lateral
//! acceleration.

use crate::error::CoreError;
use crate::params::{section, Constraint, FieldSpec, Section};

section! {
    /// The vehicle of the linear single-track (bicycle) model ([`SingleTrack`]): both wheels of
    /// an axle lumped into one, linear tyres, small angles, constant forward speed. The symbols
    /// are the model's own (the paper has no vehicle). TOML table `[vehicle]`.
    Vehicle {
        mass = 1500.0, "kg", "m", Positive, "Mass of the vehicle";
        yaw_inertia = 2500.0, "kg m^2", "I_z", Positive,
            "Moment of inertia of the vehicle about the vertical axis through its centre of gravity";
        front_axle_distance = 1.2, "m", "a", Positive,
            "Distance from the centre of gravity forward to the front axle (the wheelbase is a + b)";
        rear_axle_distance = 1.5, "m", "b", Positive,
            "Distance from the centre of gravity back to the rear axle";
        front_cornering_stiffness = 1.0e5, "N/rad", "C_alpha_f", Positive,
            "Cornering stiffness of the whole front axle (both tyres): lateral force per radian of \
             slip angle in the linear range, F_yf = -C_alpha_f alpha_f";
        rear_cornering_stiffness = 1.2e5, "N/rad", "C_alpha_r", Positive,
            "Cornering stiffness of the whole rear axle (both tyres), F_yr = -C_alpha_r alpha_r";
        pneumatic_trail = 0.03, "m", "t_p", NonNegative,
            "Pneumatic trail: how far behind the centre of the contact patch the front lateral \
             force acts (constant in the linear range)";
        mechanical_trail = 0.02, "m", "t_m", NonNegative,
            "Mechanical (caster) trail: how far the steering axis meets the ground ahead of the \
             centre of the contact patch; the aligning torque is F_yf (t_p + t_m)";
        steering_arm = 0.12, "m", "l_arm", Positive,
            "Steering arm: rack travel per radian of road wheel angle, delta = x_r / l_arm (with \
             C_f = 0.008 m/rad the overall steering ratio is l_arm / C_f = 15); also the lever \
             from a kingpin torque to the rack force, F_r = T / l_arm";
    }
}

section! {
    /// The contact patches at standstill (parking), a Dahl friction model of their twist about
    /// the steering axes ([`ScrubContact`]). The symbols are the model's own. TOML table
    /// `[standstill]`.
    Standstill {
        torsional_stiffness = 8000.0, "N m/rad", "k_t", Positive,
            "Torsional stiffness of both front tyres about their steering axes, at the contact \
             patches, before they slide: kingpin torque per radian of patch twist";
        scrub_torque = 900.0, "N m", "T_s", NonNegative,
            "Scrub torque: the largest kingpin torque both front contact patches carry before they \
             slide on the ground; 0 means no parking load at all";
    }
}

section! {
    /// The rack travel end stops: a stiff one-sided spring and damper at +-x_max on the rack
    /// ([`RackEndStop`]). The symbols are the model's own. TOML table `[end_stop]`.
    EndStop {
        travel = 0.075, "m", "x_max", Positive,
            "Free rack travel each side of centre; the stop acts beyond +-x_max";
        stiffness = 1.0e7, "N/m", "k_es", Positive, "Stiffness of the end stop per metre of penetration";
        damping = 1.0e5, "N s/m", "c_es", NonNegative,
            "Damping of the end stop while the rack is in it (the stop only pushes, never pulls); the default is about critical for the rack's own 200 kg, so the rack does not bounce on the stop (the motor behind it, 2000 kg reflected to the rack, still rebounds through the rack's compliance k_r)";
    }
}

/// The parameters of the road and vehicle load: the three sections [`Road`] is built from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RoadParams {
    /// `[vehicle]`
    pub vehicle: Vehicle,
    /// `[standstill]`
    pub standstill: Standstill,
    /// `[end_stop]`
    pub end_stop: EndStop,
}

/// What the road gives at one instant. Forces in the F_r convention of Eq. 3.5 (positive resists
/// a positive rack position); angles and rates positive to the left. Lateral acceleration, yaw
/// rate and slip angle are zero at standstill.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RoadOutputs {
    /// The rack force from the road F_r, end stop included: the value for the rack port [N].
    pub rack_force: f64,
    /// The part of `rack_force` from the end stop [N].
    pub end_stop_force: f64,
    /// The torque of the road on both steering axes T (tyres, without the end stop), positive
    /// when it resists a positive road wheel angle [N m].
    pub kingpin_torque: f64,
    /// The lateral acceleration a_y = dv_y/dt + U r [m/s^2].
    pub lateral_acceleration: f64,
    /// The yaw rate r [rad/s].
    pub yaw_rate: f64,
    /// The front slip angle alpha_f [rad].
    pub front_slip_angle: f64,
    /// The road wheel angle delta = x_r / l_arm [rad].
    pub road_wheel_angle: f64,
}

/// The speed as a setting error: `expected` says what was admissible.
fn bad_speed(speed: f64, expected: &'static str) -> CoreError {
    CoreError::InvalidSetting {
        name: "speed",
        value: speed,
        expected,
    }
}

/// The linear single-track (bicycle) model at a constant forward speed U > 0: states lateral
/// velocity v_y and yaw rate r; input the road wheel angle delta.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleTrack {
    vehicle: Vehicle,
    speed: f64,
}

impl SingleTrack {
    /// Names of the state variables: lateral velocity [m/s] and yaw rate [rad/s].
    pub const STATE_NAMES: [&'static str; 2] = ["v_y", "r"];

    /// The model at forward speed `speed` [m/s]; refuses a speed that is not finite and > 0.
    pub fn new(vehicle: &Vehicle, speed: f64) -> Result<Self, CoreError> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(bad_speed(
                speed,
                "a finite forward speed > 0 m/s for the single-track model",
            ));
        }
        Ok(Self {
            vehicle: *vehicle,
            speed,
        })
    }

    /// The forward speed U [m/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The wheelbase L = a + b [m].
    pub fn wheelbase(&self) -> f64 {
        self.vehicle.front_axle_distance + self.vehicle.rear_axle_distance
    }

    /// The understeer gradient K_us = (m / L)(b / C_alpha_f - a / C_alpha_r) [rad/(m/s^2)]:
    /// > 0 understeer, < 0 oversteer (single-track model, steady state).
    pub fn understeer_gradient(&self) -> f64 {
        let v = &self.vehicle;
        v.mass / self.wheelbase()
            * (v.rear_axle_distance / v.front_cornering_stiffness - v.front_axle_distance / v.rear_cornering_stiffness)
    }

    /// The critical speed sqrt(-L / K_us) [m/s] above which an oversteering vehicle is unstable;
    /// `None` for a neutral or understeering one (stable at every speed).
    pub fn critical_speed(&self) -> Option<f64> {
        let k = self.understeer_gradient();
        (k < 0.0).then(|| crate::math::sqrt(-self.wheelbase() / k))
    }

    /// The steady-state yaw rate gain r / delta = U / (L + K_us U^2) [1/s] (single-track model).
    pub fn yaw_rate_gain(&self) -> f64 {
        let u = self.speed;
        u / (self.wheelbase() + self.understeer_gradient() * u * u)
    }

    /// The steady-state lateral acceleration gain a_y / delta = U^2 / (L + K_us U^2)
    /// [(m/s^2)/rad]: the road wheel angle for a target lateral acceleration is a_y over it.
    pub fn lateral_acceleration_gain(&self) -> f64 {
        self.speed * self.yaw_rate_gain()
    }

    /// Writes `d/dt [v_y, r]` into `d_state` at `state = [v_y, r]` and road wheel angle
    /// `road_wheel_angle` [rad], and returns the outputs (no end stop: `end_stop_force` is 0).
    pub fn rates(&self, state: &[f64; 2], road_wheel_angle: f64, d_state: &mut [f64; 2]) -> RoadOutputs {
        let v = &self.vehicle;
        let (u, [v_y, r]) = (self.speed, *state);
        let (a, b) = (v.front_axle_distance, v.rear_axle_distance);
        // Single-track model, slip angles at small angles: alpha_f = (v_y + a r)/U - delta,
        // alpha_r = (v_y - b r)/U.
        let alpha_f = (v_y + a * r) / u - road_wheel_angle;
        let alpha_r = (v_y - b * r) / u;
        // Linear tyres: F_y = -C_alpha alpha.
        let f_yf = -v.front_cornering_stiffness * alpha_f;
        let f_yr = -v.rear_cornering_stiffness * alpha_r;
        // Single-track model: m (dv_y/dt + U r) = F_yf + F_yr, I_z dr/dt = a F_yf - b F_yr.
        let lateral_acceleration = (f_yf + f_yr) / v.mass;
        d_state[0] = lateral_acceleration - u * r;
        d_state[1] = (a * f_yf - b * f_yr) / v.yaw_inertia;
        // Aligning torque of the front lateral force about the steering axes, T = F_yf (t_p + t_m),
        // resisting delta (the force acts behind the axes); to the rack through the steering arm.
        let kingpin_torque = f_yf * (v.pneumatic_trail + v.mechanical_trail);
        RoadOutputs {
            rack_force: kingpin_torque / v.steering_arm,
            end_stop_force: 0.0,
            kingpin_torque,
            lateral_acceleration,
            yaw_rate: r,
            front_slip_angle: alpha_f,
            road_wheel_angle,
        }
    }
}

/// The front contact patches at standstill, Dahl friction on their twist z about the steering
/// axes: `dz/dt = ddelta/dt - |ddelta/dt| z / z_s` with `z_s = T_s / k_t`, kingpin torque
/// `T = k_t z`. Elastic (T = k_t delta) for small motions, sliding at |T| -> T_s for large ones,
/// and rate independent: the torque depends on the path of delta, not on how fast it is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScrubContact {
    stiffness: f64,
    twist_limit: f64,
}

impl ScrubContact {
    /// The contact with its parameters. A scrub torque of 0 gives no load: T = 0, z held.
    pub fn new(standstill: &Standstill) -> Self {
        Self {
            stiffness: standstill.torsional_stiffness,
            twist_limit: standstill.scrub_torque / standstill.torsional_stiffness,
        }
    }

    /// The twist z_s = T_s / k_t the patches reach when they slide [rad].
    pub fn twist_limit(&self) -> f64 {
        self.twist_limit
    }

    /// Dahl friction: dz/dt [rad/s] at twist `twist` [rad] and road wheel rate `road_wheel_rate`
    /// [rad/s]; |z| <= z_s is invariant (at z = z_s sign(ddelta/dt) the rate is zero).
    pub fn twist_rate(&self, twist: f64, road_wheel_rate: f64) -> f64 {
        if self.twist_limit == 0.0 {
            return 0.0;
        }
        road_wheel_rate - road_wheel_rate.abs() * twist / self.twist_limit
    }

    /// The kingpin torque T = k_t z [N m], positive when it resists a positive road wheel angle.
    pub fn torque(&self, twist: f64) -> f64 {
        if self.twist_limit == 0.0 {
            return 0.0;
        }
        self.stiffness * twist
    }
}

/// The rack travel end stops: a one-sided spring and damper at +-x_max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RackEndStop {
    params: EndStop,
}

impl RackEndStop {
    /// The end stops with their parameters.
    pub fn new(end_stop: &EndStop) -> Self {
        Self { params: *end_stop }
    }

    /// The free travel x_max [m].
    pub fn travel(&self) -> f64 {
        self.params.travel
    }

    /// The end-stop force [N] in the F_r convention at rack position `rack_position` [m] and
    /// velocity `rack_velocity` [m/s]: `sign(x_r) max(0, k_es (|x_r| - x_max) + c_es v_into)`
    /// while |x_r| > x_max (v_into = sign(x_r) v_r, the speed further in), else 0. The clamp
    /// keeps the damper from pulling the rack onto the stop as it leaves. The force is
    /// continuous in position at rest and when leaving; entering at speed v it steps by
    /// c_es v (an impact).
    pub fn force(&self, rack_position: f64, rack_velocity: f64) -> f64 {
        let p = &self.params;
        let penetration = rack_position.abs() - p.travel;
        if penetration <= 0.0 {
            return 0.0;
        }
        let side = if rack_position > 0.0 { 1.0 } else { -1.0 };
        let push = p.stiffness * penetration + p.damping * side * rack_velocity;
        if push < 0.0 {
            0.0
        } else {
            side * push
        }
    }
}

/// Which load the road puts on the rack: driving ([`SingleTrack`]) or parking ([`ScrubContact`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RoadMode {
    /// At a constant forward speed U > 0: the single-track model's aligning torque.
    Driving(SingleTrack),
    /// At standstill (U = 0): the contact patches' scrub (Dahl friction).
    Standstill(ScrubContact),
    /// No tyres: a rack on a test rig, loaded by its end stops alone.
    Unloaded,
}

/// The road and vehicle load on the rack, one mode for one constant speed, with one fixed-size
/// state `[v_y, r, z]` whichever the mode (driving keeps z, standstill keeps v_y and r, at
/// whatever they hold: zero from a zero start). Straight ahead at rest is the zero state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Road {
    mode: RoadMode,
    steering_arm: f64,
    end_stop: RackEndStop,
}

impl Road {
    /// Number of state variables.
    pub const N: usize = 3;
    /// Index of the lateral velocity v_y [m/s] in the state.
    pub const LATERAL_VELOCITY: usize = 0;
    /// Index of the yaw rate r [rad/s] in the state.
    pub const YAW_RATE: usize = 1;
    /// Index of the contact patch twist z [rad] in the state.
    pub const PATCH_TWIST: usize = 2;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 3] = ["v_y", "r", "z"];

    /// The road at forward speed `speed` [m/s]: driving for U > 0, standstill for U = 0; refuses
    /// a negative or non-finite speed. The parameters are taken as validated (their
    /// [`FieldSpec`] constraints).
    pub fn new(params: &RoadParams, speed: f64) -> Result<Self, CoreError> {
        let mode = if speed == 0.0 {
            RoadMode::Standstill(ScrubContact::new(&params.standstill))
        } else if speed.is_finite() && speed > 0.0 {
            RoadMode::Driving(SingleTrack::new(&params.vehicle, speed)?)
        } else {
            return Err(bad_speed(speed, "a finite forward speed >= 0 m/s (0: standstill)"));
        };
        Ok(Self {
            mode,
            steering_arm: params.vehicle.steering_arm,
            end_stop: RackEndStop::new(&params.end_stop),
        })
    }

    /// A rack with no road on it, loaded by its end stops alone (a test rig): inside the travel
    /// the rack force is zero, so a loop on it is the open-loop models'.
    pub fn unloaded(params: &RoadParams) -> Self {
        Self {
            mode: RoadMode::Unloaded,
            steering_arm: params.vehicle.steering_arm,
            end_stop: RackEndStop::new(&params.end_stop),
        }
    }

    /// Changes the forward speed U of a driving road to `speed` [m/s] > 0, its state kept: the
    /// single-track model's equations hold U as a parameter, so a U that varies slowly against
    /// the lateral and yaw modes (no longitudinal dynamics) is the same model at each instant.
    /// The mode stays the one the road was made with: a standstill road or a test rig refuses
    /// any other speed than 0, and a driving road a speed of 0 (its tyres' model is the
    /// single-track one; standstill's scrub is another model, with other states).
    pub fn set_speed(&mut self, speed: f64) -> Result<(), CoreError> {
        match &mut self.mode {
            RoadMode::Driving(car) => {
                *car = SingleTrack::new(&car.vehicle, speed)
                    .map_err(|_| bad_speed(speed, "a finite forward speed > 0 m/s: a driving road stays driving"))?;
                Ok(())
            }
            RoadMode::Standstill(_) | RoadMode::Unloaded if speed == 0.0 => Ok(()),
            RoadMode::Standstill(_) | RoadMode::Unloaded => Err(bad_speed(
                speed,
                "0 m/s: a road made at standstill (or a test rig) stays at standstill",
            )),
        }
    }

    /// The forward speed [m/s] (0 at standstill and on a test rig).
    pub fn speed(&self) -> f64 {
        match &self.mode {
            RoadMode::Driving(car) => car.speed(),
            RoadMode::Standstill(_) | RoadMode::Unloaded => 0.0,
        }
    }

    /// The mode, with its model (e.g. the single-track gains to size a manoeuvre).
    pub fn mode(&self) -> &RoadMode {
        &self.mode
    }

    /// The end stops.
    pub fn end_stop(&self) -> &RackEndStop {
        &self.end_stop
    }

    /// Writes the road state's derivatives into `d_road_state` at `road_state`, rack position
    /// `rack_position` [m] and velocity `rack_velocity` [m/s], and returns the outputs; their
    /// `rack_force` (end stop included) is the F_r of Eq. 3.5.
    pub fn rates(
        &self,
        road_state: &[f64; 3],
        rack_position: f64,
        rack_velocity: f64,
        d_road_state: &mut [f64; 3],
    ) -> RoadOutputs {
        // Small angles: the steering arm turns rack travel into road wheel angle.
        let road_wheel_angle = rack_position / self.steering_arm;
        let mut out = match &self.mode {
            RoadMode::Driving(car) => {
                let mut d = [0.0; 2];
                let out = car.rates(&[road_state[0], road_state[1]], road_wheel_angle, &mut d);
                *d_road_state = [d[0], d[1], 0.0];
                out
            }
            RoadMode::Standstill(contact) => {
                let twist = road_state[Self::PATCH_TWIST];
                let road_wheel_rate = rack_velocity / self.steering_arm;
                *d_road_state = [0.0, 0.0, contact.twist_rate(twist, road_wheel_rate)];
                let kingpin_torque = contact.torque(twist);
                RoadOutputs {
                    rack_force: kingpin_torque / self.steering_arm,
                    kingpin_torque,
                    road_wheel_angle,
                    ..RoadOutputs::default()
                }
            }
            RoadMode::Unloaded => {
                *d_road_state = [0.0; 3];
                RoadOutputs {
                    road_wheel_angle,
                    ..RoadOutputs::default()
                }
            }
        };
        out.end_stop_force = self.end_stop.force(rack_position, rack_velocity);
        out.rack_force += out.end_stop_force;
        out
    }
}

#[cfg(test)]
mod tests;
