//! The tracking strategy run against the true HWA: the ECU ([`Tracking`]) once per period on
//! the HWA's sensors as an HWA has them (quantised, one sample old), the HWA (the plant's
//! parameters, its own friction law) integrated over each period under the commanded ramp.
//! What the ECU read and commanded each period is kept as its log (`ecu_log.csv`).

use steerfeel_core::ecu::{HwaMeasured, Real, Tracking, TrackingData};
use steerfeel_core::{DynSimulator, HandWheelRows, Port, SolverConfig, SystemKind};

use crate::error::{Error, Result};
use crate::io::Parameters;

/// The HWA's sensors: the quantisation step of each (0 is an ideal sensor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Steering wheel angle sensor resolution [rad]. Default 1e-3 (about 0.06 degree).
    pub steering_wheel_angle: f64,
    /// Motor encoder resolution [rad]. Default 4e-4 (a 14-bit encoder: 2 pi / 16384 is 3.8e-4).
    pub motor_angle: f64,
    /// Torsion bar torque sensor resolution [N m]. Default 0.02.
    pub torsion_bar_torque: f64,
}

impl Default for Sensors {
    fn default() -> Self {
        Self {
            steering_wheel_angle: 1e-3,
            motor_angle: 4e-4,
            torsion_bar_torque: 0.02,
        }
    }
}

impl Sensors {
    /// Checks that every resolution is finite and not negative.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("angle-resolution", self.steering_wheel_angle),
            ("encoder-resolution", self.motor_angle),
            ("torque-resolution", self.torsion_bar_torque),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidSetting {
                    name: name.into(),
                    value: value.to_string(),
                    expected: "a resolution >= 0 (0 is an ideal sensor)".into(),
                });
            }
        }
        Ok(())
    }
}

/// `value` rounded to the nearest multiple of `step` (`step` = 0: `value`).
fn quantise(value: f64, step: f64) -> f64 {
    if step > 0.0 {
        step * (value / step + 0.5).floor()
    } else {
        value
    }
}

/// One ECU period of the log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EcuLogRow {
    /// The period's start t_k [s].
    pub time: f64,
    /// The EPS reference motor torque at the period's start and just before its end [N m].
    pub reference: (f64, f64),
    /// What the sensors read one period before (at t_(k-1); at rest for the first period).
    pub measured: HwaMeasured<f64>,
    /// The HWA motor torque commanded at the period's two ends [N m].
    pub command: (f64, f64),
}

/// The tracking strategy's run: its commanded ramps and its log.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopRun {
    /// The HWA motor torque at each period's two ends [N m].
    pub ramps: Vec<(f64, f64)>,
    /// What the ECU read and commanded, per period.
    pub log: Vec<EcuLogRow>,
}

/// Runs the tracking ECU of `data` in the number type `R` (the library's own runs are `f64`;
/// `f32` is the ECU's other form) on the HWA of `plant` for the reference ramps `reference` (one
/// per period of `data`'s rate), the plant integrated by `solver`. The log holds what the ECU
/// read and commanded, in f64.
pub fn run_tracking<R: Real>(
    plant: &Parameters,
    data: &TrackingData,
    reference: &[(f64, f64)],
    sensors: &Sensors,
    solver: SolverConfig,
) -> Result<ClosedLoopRun> {
    let period = data.emulation.period();
    let mut ecu = Tracking::<R>::new(data);
    let mut hwa = plant.simulator(SystemKind::Hwa, solver);
    let bar = HandWheelRows::new(&plant.hwa().steering_wheel, &plant.hwa().torsion_bar);
    let measure = |x: &[f64]| HwaMeasured {
        steering_wheel_angle: quantise(x[0], sensors.steering_wheel_angle),
        motor_angle: quantise(x[3], sensors.motor_angle),
        // Eq. 3.6: the torsion bar torque the sensor reads.
        torsion_bar_torque: quantise(bar.torsion_bar_torque(x[0] - x[1]), sensors.torsion_bar_torque),
    };
    let mut measured = measure(hwa.state());
    let mut ramps = Vec::with_capacity(reference.len());
    let mut log = Vec::with_capacity(reference.len());
    for (k, &(start, end)) in reference.iter().enumerate() {
        let time = k as f64 * period;
        let as_r = HwaMeasured {
            steering_wheel_angle: R::from_f64(measured.steering_wheel_angle),
            motor_angle: R::from_f64(measured.motor_angle),
            torsion_bar_torque: R::from_f64(measured.torsion_bar_torque),
        };
        let (a, b) = ecu.step(R::from_f64(start), R::from_f64(end), &as_r);
        let command = (a.to_f64(), b.to_f64());
        if !(command.0.is_finite() && command.1.is_finite()) {
            return Err(Error::StrategyFailed {
                strategy: "tracking",
                time,
                value: if command.0.is_finite() { command.1 } else { command.0 },
                reason: "its real-time model (the ECU's fixed substeps) does not resolve this set's \
                         stiffest mode; the optimal strategy runs on the chosen solver",
            });
        }
        log.push(EcuLogRow {
            time,
            reference: (start, end),
            measured,
            command,
        });
        ramps.push(command);
        // The sample at t_k is read now and reaches the ECU at t_(k+1).
        measured = measure(hwa.state());
        hwa.set_input(Port::MotorTorque, command.0)?;
        hwa.advance_interpolated((k + 1) as f64 * period, &[command.1, 0.0])?;
    }
    Ok(ClosedLoopRun { ramps, log })
}
