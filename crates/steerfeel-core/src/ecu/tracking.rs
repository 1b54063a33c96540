//! The tracking strategy on the ECU: the emulation's inverse fed forward ([`Emulation`]), and
//! feedback on what an HWA measures (its motor encoder), so the HWA's steering wheel follows the
//! emulated EPS's even where the ECU's model of the HWA is only roughly right.
//!
//! # Structure, and why
//!
//! The open-loop inverse is exact only for the HWA it was derived from: a motor damping 10 % off
//! integrates into a drift of the angle over the seconds after a pulse, an inertia 10 % off
//! scales the early acceleration. The feedback is **a PD on the motor angle, collocated with the
//! motor torque**: the inverse gives the motor angle theta_em'* that goes with the reference
//! ([`Emulation::hwa_targets`]); the encoder's angle is compared with it and `K_p e + K_d de/dt`
//! is added to the feedforward. Collocated, the PD is a spring and a damper between the motor and
//! a moving reference: it adds no energy to the drive (the shaft and mesh modes near 1 kHz stay
//! passive under the sampled loop, as in the car's HWA controller), and with a driver's hand on
//! the wheel it stays passive at the driver's port (the feedforward does not depend on the HWA's
//! state). It corrects what the model gets wrong below the torsion bar (the drive's inertias,
//! dampings, friction), and the drift the wheel's damping would cause, since the column is held
//! on its target; what it cannot correct is the wheel's own transient on its torsion bar where
//! the model's J_sw', c_sw' or k_tb' is off (the column target of Eq. 3.6 is the model's).
//!
//! Rejected, each measured over a random design (the README's matching section):
//! - an integral of the steering wheel angle error into the column target (an outer loop at
//!   1 Hz): the wheel is not collocated with the motor, and its mode on the torsion bar (8.8 Hz on
//!   the default set, damping ratio 0.007) made the loop unstable (torques above 1 000 N m on the
//!   default set); a gain low enough to stay stable (below 0.06 Hz) is too slow to matter within
//!   5 tau_HWA;
//! - a PD of the steering wheel angle error into the column target (`K_w (y - theta_sw') +
//!   D_w (y' - theta_sw'')` on the angle sensor, D_w for a damping ratio zeta_w of the wheel on
//!   its torsion bar), the loop that would correct the wheel's own transient: over the 256-point
//!   design with the model 10 % off it meets the targets on 71.5 % at K_w = 0, zeta_w = 0.3
//!   (61.7 % without it), 67.6 % at K_w = 1, zeta_w = 0.1 and 44.9 % at K_w = 2 (window median
//!   4.31 % -> 3.12 %), and on every setting some HWAs go unstable over 5 tau_HWA. The wheel
//!   error grows in the first tens of milliseconds, and a loop on a sensor above the torsion bar
//!   reaches the wheel through the column loop (25 Hz) and a sample of delay: its bandwidth stays
//!   near the wheel's own mode (about 9 Hz), too slow to cut that error and too close to the mode
//!   to stay stable on every HWA. Using the encoder and the torsion bar torque for the wheel's
//!   rate (a finer rate than the quantised angle's) was unstable at once: its derivative carries
//!   the drive's shaft and mesh deflections (modes near 1 kHz). What cuts this error is a better
//!   model of the wheel (J_sw', c_sw', k_tb' identified on a bench: `steerfeel identify`);
//! - a higher bandwidth (40 Hz): no smaller window error (that error is the wheel's), a larger
//!   whole-window error on some sets (less phase margin against the delay);
//! - a disturbance observer on the drive does what the PD does at the cost of the drive's
//!   nominal model in the loop (the model that is off); adapting the model's parameters needs a
//!   persistent excitation that a pulse does not give.
//!
//! # Gains
//!
//! From the model's HWA ([`TrackingGains::for_hwa`]): a second-order response of
//! `f = min(25 Hz, rate / 40)` with damping ratio 0.35 on the drive's inertia seen at the motor,
//! `J = J_em' + J_wg' + J_ww' / N'^2`: `K_p = J (2 pi f)^2`, `K_d = 2 0.35 J (2 pi f)`. The
//! damping ratio is low on purpose: the derivative is a backward difference of a quantised
//! encoder one period old, and at 0.7 its kicks (K_d / h per count) set up a limit cycle with the
//! contact's friction on some HWAs (measured: one of 120 random HWAs drifted to 22 % over
//! 5 tau_HWA at 0.7, none at 0.35 or 0.25); the feedforward carries the motion, the loop only
//! what the model misses.
//!
//! The motor angle target includes the HWA's own deflections under the torques the inverse
//! solves for (its mesh under the flank force, Eqs. 3.18 to 3.20, its shaft under Eq. 3.8's
//! shaft torque), not the EPS's: the EPS's mesh carries the rack's load too, so its deflection
//! (up to a tenth of a radian at the motor) is no target for an HWA.
//!
//! # Timing
//!
//! At the start of ECU period k (time t_k) the ECU receives the reference ramp over the period
//! (as [`Emulation::step_ramp`]) and the measurement sampled at t_(k-1) (one sample of delay);
//! it compares that measurement with the target it computed at t_(k-1), and commands the ramp of
//! the coming period: the inverse's plus the feedback, held over the period.

use crate::ecu::emulation::{Emulation, EmulationData, HwaTargets};
use crate::error::CoreError;
use crate::real::Real;

/// The loop's bandwidth at most [Hz], and the most of the ECU rate it takes (1/40).
const BANDWIDTH_HZ: f64 = 25.0;
const BANDWIDTH_OF_RATE: f64 = 1.0 / 40.0;
/// The loop's damping ratio.
const DAMPING_RATIO: f64 = 0.35;

/// The tracking strategy's feedback gains (plain data).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingGains {
    /// Stiffness pulling the HWA motor onto the target motor angle, at the motor [N m/rad]
    /// (K_p').
    pub motor_stiffness: f64,
    /// Damping on the motor angle error's rate, at the motor [N m s/rad] (K_d').
    pub motor_damping: f64,
}

impl TrackingGains {
    /// The gains the module doc derives from the model's HWA at `rate_hz`.
    pub fn for_hwa(data: &EmulationData) -> Self {
        let h = &data.hwa;
        let inertia = h.j_em + h.j_wg + h.j_ww / (h.ratio * h.ratio);
        let omega = 2.0 * core::f64::consts::PI * BANDWIDTH_HZ.min(data.rate_hz * BANDWIDTH_OF_RATE);
        Self {
            motor_stiffness: inertia * omega * omega,
            motor_damping: 2.0 * DAMPING_RATIO * inertia * omega,
        }
    }

    /// Checks that every gain is finite and not negative.
    pub fn validate(&self) -> Result<(), CoreError> {
        for (name, value) in [
            ("tracking.motor_stiffness", self.motor_stiffness),
            ("tracking.motor_damping", self.motor_damping),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(CoreError::InvalidSetting {
                    name,
                    value,
                    expected: "a finite gain >= 0",
                });
            }
        }
        Ok(())
    }
}

/// Everything the tracking strategy's ECU runs on: the emulation's data and the gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingData {
    /// The emulated EPS and the model of the HWA.
    pub emulation: EmulationData,
    /// The feedback gains.
    pub gains: TrackingGains,
}

impl TrackingData {
    /// The data with the gains of [`TrackingGains::for_hwa`].
    pub fn new(emulation: EmulationData) -> Self {
        Self {
            emulation,
            gains: TrackingGains::for_hwa(&emulation),
        }
    }
}

/// What the HWA's sensors read at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HwaMeasured<R> {
    /// The steering wheel angle sensor, theta_sw' [rad] (logged; the loop does not use it, see
    /// the module doc).
    pub steering_wheel_angle: R,
    /// The motor encoder, theta_em' [rad].
    pub motor_angle: R,
    /// The torsion bar torque sensor, k_tb' (theta_sw' - theta_ww') [N m] (logged; the loop does
    /// not use it).
    pub torsion_bar_torque: R,
}

/// The ECU form of the tracking strategy in the number type `R`: call [`Tracking::step`] once
/// per ECU period. No allocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking<R> {
    emulation: Emulation<R>,
    motor_stiffness: R,
    /// K_d' / h.
    motor_damping_rate: R,
    /// The targets at the instant the next measurement was sampled.
    pending: HwaTargets<R>,
    /// The motor angle error at the last measurement [rad].
    last_motor_error: R,
}

impl<R: Real> Tracking<R> {
    /// The ECU form of `data`, with the EPS and the HWA at rest.
    pub fn new(data: &TrackingData) -> Self {
        let h = data.emulation.period();
        Self {
            emulation: Emulation::new(&data.emulation),
            motor_stiffness: R::from_f64(data.gains.motor_stiffness),
            motor_damping_rate: R::from_f64(data.gains.motor_damping / h),
            pending: HwaTargets {
                steering_wheel_angle: R::zero(),
                column_angle: R::zero(),
                motor_angle: R::zero(),
            },
            last_motor_error: R::zero(),
        }
    }

    /// The emulation inside (its state, the emulated EPS's).
    pub fn emulation(&self) -> &Emulation<R> {
        &self.emulation
    }

    /// One ECU period: `t_em_start` and `t_em_end` the EPS reference motor torque at the start of
    /// the coming period and just before its end [N m] (as [`Emulation::step_ramp`]), `measured`
    /// what the HWA's sensors read one period ago; returns the HWA motor torque at the period's
    /// two ends [N m], the ramp to command.
    pub fn step(&mut self, t_em_start: R, t_em_end: R, measured: &HwaMeasured<R>) -> (R, R) {
        // A PD on the motor angle, its rate by the backward difference.
        let motor_error = self.pending.motor_angle - measured.motor_angle;
        let feedback =
            self.motor_stiffness * motor_error + self.motor_damping_rate * (motor_error - self.last_motor_error);
        self.last_motor_error = motor_error;
        // The targets now, against which the measurement sampled now is compared next period.
        self.pending = self.emulation.hwa_targets(t_em_start);
        let (start, end) = self.emulation.step_ramp(t_em_start, t_em_end);
        (start + feedback, end + feedback)
    }
}
