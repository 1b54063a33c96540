//! The manoeuvres `steerfeel feel` runs on both cars: the weave of ISO 13674-1, a slow
//! transition ramp after ISO 13674-2 and a parking sweep, each an angle-driven driver (a steering
//! robot) on a target steering wheel angle sized by the single-track model's closed form.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use steerfeel_core::{CarParams, CarPorts, EpsParams, InputSource, SingleTrack};

use crate::error::{Error, Result};

/// 100 km/h [m/s], the speed of the on-centre tests.
pub const ON_CENTRE_SPEED: f64 = 100.0 / 3.6;

/// A built-in manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Manoeuvre {
    /// ISO 13674-1 weave: 100 km/h, a 0.2 Hz sine of steering wheel angle reaching about
    /// 2 m/s^2 of lateral acceleration; one cycle to settle, three analysed.
    Weave,
    /// After ISO 13674-2: 100 km/h, the steering wheel angle ramped in 10 s from straight
    /// ahead to the angle of 4 m/s^2, then held for 2 s.
    Transition,
    /// Parking: standstill, a 0.2 Hz sine of 5 rad (286 degrees) of steering wheel angle; one
    /// cycle to settle, two analysed.
    Parking,
}

impl Manoeuvre {
    /// Every manoeuvre.
    pub const ALL: [Manoeuvre; 3] = [Manoeuvre::Weave, Manoeuvre::Transition, Manoeuvre::Parking];

    /// The name as the command line writes it.
    pub const fn name(self) -> &'static str {
        match self {
            Manoeuvre::Weave => "weave",
            Manoeuvre::Transition => "transition",
            Manoeuvre::Parking => "parking",
        }
    }
}

impl fmt::Display for Manoeuvre {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Manoeuvre {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Manoeuvre::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| Error::InvalidSetting {
                name: "manoeuvre".into(),
                value: s.into(),
                expected: "one of weave, transition, parking".into(),
            })
    }
}

/// The target steering wheel angle over time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngleTarget {
    /// `amplitude sin(2 pi frequency t)` [rad, Hz].
    Sine {
        /// Amplitude [rad].
        amplitude: f64,
        /// Frequency [Hz].
        frequency: f64,
    },
    /// A ramp from 0 to `angle` [rad] over `duration` [s], then held.
    Ramp {
        /// The final angle [rad].
        angle: f64,
        /// The ramp's duration [s].
        duration: f64,
    },
}

impl AngleTarget {
    /// The largest |target| [rad].
    pub fn peak(&self) -> f64 {
        match *self {
            AngleTarget::Sine { amplitude, .. } => amplitude.abs(),
            AngleTarget::Ramp { angle, .. } => angle.abs(),
        }
    }
}

impl InputSource<CarPorts> for AngleTarget {
    fn value(&self, t: f64) -> CarPorts {
        let target = match *self {
            AngleTarget::Sine { amplitude, frequency } => amplitude * (2.0 * PI * frequency * t).sin(),
            AngleTarget::Ramp { angle, duration } => angle * (t / duration).clamp(0.0, 1.0),
        };
        CarPorts {
            steering_wheel_target: target,
            ..CarPorts::default()
        }
    }

    fn slope(&self, t: f64) -> CarPorts {
        let rate = match *self {
            AngleTarget::Sine { amplitude, frequency } => {
                2.0 * PI * frequency * amplitude * (2.0 * PI * frequency * t).cos()
            }
            AngleTarget::Ramp { angle, duration } if t < duration => angle / duration,
            AngleTarget::Ramp { .. } => 0.0,
        };
        CarPorts {
            steering_wheel_target: rate,
            ..CarPorts::default()
        }
    }

    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        match *self {
            AngleTarget::Ramp { duration, .. } if after < duration => Some(duration),
            _ => None,
        }
    }
}

/// A manoeuvre made concrete for a car: speed, target, duration and the analysed window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManoeuvrePlan {
    /// Which manoeuvre.
    pub manoeuvre: Manoeuvre,
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// The driver's target.
    pub target: AngleTarget,
    /// Run length [s].
    pub duration: f64,
    /// Analysed window [s]: whole cycles after the first.
    pub window: (f64, f64),
    /// Sampling interval of the recorded histories [s].
    pub interval: f64,
    /// The peak lateral acceleration the target is sized to reach on the EPS car [m/s^2]
    /// (`None` at standstill); see [`ManoeuvrePlan::scaled`].
    pub lateral_acceleration: Option<f64>,
}

impl ManoeuvrePlan {
    /// The plan with its target angle scaled by `factor`.
    pub fn scaled(mut self, factor: f64) -> Self {
        self.target = match self.target {
            AngleTarget::Sine { amplitude, frequency } => AngleTarget::Sine {
                amplitude: amplitude * factor,
                frequency,
            },
            AngleTarget::Ramp { angle, duration } => AngleTarget::Ramp {
                angle: angle * factor,
                duration,
            },
        };
        self
    }

    /// The plan of `manoeuvre` for the EPS car of `eps` and `car` (the SBW car gets the same
    /// target: the same steering, so the two are compared at the same input).
    ///
    /// The weave's and transition's amplitudes come from the single-track model's steady-state
    /// lateral acceleration gain `U^2 / (L + K_us U^2)` and the EPS car's overall ratio
    /// `l_arm / C_f`: a rigid steering's angle. The torsion bar's and the rack's compliance take
    /// a share of it (on the default set the weave then reaches 1.2 m/s^2, not 2), so the
    /// comparison resizes it on the EPS car as a weave test's driver does
    /// ([`ManoeuvrePlan::scaled`], [`crate::feel::run_feel`]).
    pub fn new(manoeuvre: Manoeuvre, eps: &EpsParams, car: &CarParams) -> Result<Self> {
        let ratio = car.vehicle.steering_arm / eps.rack.c_factor;
        let angle_for = |lateral_acceleration: f64| -> Result<f64> {
            let track = SingleTrack::new(&car.vehicle, ON_CENTRE_SPEED)?;
            Ok(lateral_acceleration / track.lateral_acceleration_gain() * ratio)
        };
        let interval = 1e-3;
        Ok(match manoeuvre {
            Manoeuvre::Weave => ManoeuvrePlan {
                manoeuvre,
                speed: ON_CENTRE_SPEED,
                target: AngleTarget::Sine {
                    amplitude: angle_for(2.0)?,
                    frequency: 0.2,
                },
                duration: 20.0,
                window: (5.0, 20.0),
                interval,
                lateral_acceleration: Some(2.0),
            },
            Manoeuvre::Transition => ManoeuvrePlan {
                manoeuvre,
                speed: ON_CENTRE_SPEED,
                target: AngleTarget::Ramp {
                    angle: angle_for(4.0)?,
                    duration: 10.0,
                },
                duration: 12.0,
                window: (0.0, 12.0),
                interval,
                lateral_acceleration: Some(4.0),
            },
            Manoeuvre::Parking => ManoeuvrePlan {
                manoeuvre,
                speed: 0.0,
                target: AngleTarget::Sine {
                    amplitude: 5.0,
                    frequency: 0.2,
                },
                duration: 15.0,
                window: (5.0, 15.0),
                interval,
                lateral_acceleration: None,
            },
        })
    }
}
