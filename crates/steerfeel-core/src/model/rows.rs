//! The physics rows of the parts in the form of their deflections, generic over the number type:
//! the one definition of Eqs. 3.1 to 3.13 (the worm contact's, Eqs. 3.16 to 3.28, are
//! [`crate::WormContact`]'s) that the host models ([`super::parts`], `f64`), the closed-loop
//! cars and the ECU form ([`crate::ecu`], `f32`, `f64` or a counting type) all evaluate.
//!
//! Each row takes what its spring or damper acts on (a twist, a stretch, a rate) rather than the
//! absolute angles: the host forms those from its absolute state, the ECU from its relative
//! coordinates (see [`crate::ecu`]), where `f32` would lose them to cancellation in absolute
//! angles of tens of radians. A row returns each generalised force with the sign it enters its
//! equation with, so an equation is the sum of its rows' terms in the order of its parts.

use crate::params::{Column, Motor, Rack, SteeringWheel, TorsionBar};
use crate::real::Real;

/// Declares a rows struct generic over the number type: its constants (each with its doc and the
/// parameter struct's field it is read from), `new` from that parameter struct (`f64`) and `cast`
/// to another number type.
macro_rules! rows {
    ($(#[$doc:meta])* $name:ident from $param:ident { $($(#[$fdoc:meta])* $field:ident = $source:ident),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name<R = f64> {
            $( $(#[$fdoc])* pub $field: R, )+
        }

        impl $name {
            #[doc = concat!("The rows of a [`", stringify!($param), "`].")]
            pub fn new(p: &$param) -> Self {
                Self { $( $field: p.$source, )+ }
            }
        }

        impl<R: Real> $name<R> {
            /// The same rows in another number type (each constant rounded once).
            pub fn cast<S: Real>(&self) -> $name<S> {
                $name { $( $field: S::from_f64(self.$field.to_f64()), )+ }
            }
        }
    };
}

/// The steering wheel on its torsion bar: Eq. 3.1 / 3.6 and the torsion bar's torque on the
/// column in Eq. 3.2 / 3.7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandWheelRows<R = f64> {
    /// Steering wheel damping c_sw [N m s/rad].
    pub wheel_damping: R,
    /// Torsion bar stiffness k_tb [N m/rad].
    pub torsion_bar_stiffness: R,
}

/// The torques of [`HandWheelRows`]: on the steering wheel and on the column [N m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandWheelTorques<R> {
    /// `-k_tb (theta_sw - theta_ww) - c_sw omega_sw + T_dr` (Eq. 3.1 / 3.6).
    pub on_wheel: R,
    /// `+k_tb (theta_sw - theta_ww)`, the torsion bar torque (Eq. 3.2 / 3.7).
    pub on_column: R,
}

impl HandWheelRows {
    /// The rows of a steering wheel and its torsion bar.
    pub fn new(wheel: &SteeringWheel, bar: &TorsionBar) -> Self {
        Self {
            wheel_damping: wheel.damping,
            torsion_bar_stiffness: bar.stiffness,
        }
    }
}

impl<R: Real> HandWheelRows<R> {
    /// The torsion bar torque `k_tb (theta_sw - theta_ww)` at its twist [rad] (what the EPS's
    /// and the HWA's torque sensors read) [N m].
    #[inline(always)]
    pub fn torsion_bar_torque(&self, twist: R) -> R {
        self.torsion_bar_stiffness * twist
    }

    /// The torques at the torsion bar's twist `theta_sw - theta_ww` [rad], the steering wheel's
    /// rate [rad/s] and the driver's torque [N m].
    #[inline(always)]
    pub fn torques(&self, twist: R, wheel_rate: R, driver_torque: R) -> HandWheelTorques<R> {
        let torsion = self.torsion_bar_torque(twist);
        HandWheelTorques {
            // Eq. 3.1 / 3.6: -k_tb (theta_sw - theta_ww) - c_sw omega_sw + T_dr
            on_wheel: -torsion - self.wheel_damping * wheel_rate + driver_torque,
            // Eq. 3.2 / 3.7: + k_tb (theta_sw - theta_ww)
            on_column: torsion,
        }
    }

    /// The same rows in another number type (each constant rounded once).
    pub fn cast<S: Real>(&self) -> HandWheelRows<S> {
        HandWheelRows {
            wheel_damping: S::from_f64(self.wheel_damping.to_f64()),
            torsion_bar_stiffness: S::from_f64(self.torsion_bar_stiffness.to_f64()),
        }
    }
}

rows! {
    /// The rack and pinion: Eq. 3.5 / 3.13 on the rack and the rack's torque
    /// `-r_p C_f k_r (theta_ww - x_r / C_f) = -r_p k_r (C_f theta_ww - x_r)` on the column in
    /// Eq. 3.2 / 3.10.
    RackRows from Rack {
        /// Rack stiffness k_r [N/m].
        stiffness = stiffness,
        /// Rack damping c_r [N s/m].
        damping = damping,
        /// Pinion radius r_p of Eq. 3.2 [m].
        pinion_radius = pinion_radius,
    }
}

/// The forces of [`RackRows`]: the torque on the column [N m] and the force on the rack [N].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RackForces<R> {
    /// `-r_p k_r (C_f theta_ww - x_r)` (Eq. 3.2 / 3.10).
    pub on_column: R,
    /// `k_r (C_f theta_ww - x_r) - c_r v_r - F_r` (Eq. 3.5 / 3.13).
    pub on_rack: R,
}

impl<R: Real> RackRows<R> {
    /// The forces at the rack's stretch `C_f theta_ww - x_r` [m], its rate v_r [m/s] and the
    /// rack force F_r [N].
    #[inline(always)]
    pub fn forces(&self, stretch: R, rack_rate: R, rack_force: R) -> RackForces<R> {
        RackForces {
            // Eq. 3.2 / 3.10: - r_p k_r (C_f theta_ww - x_r)
            on_column: -(self.pinion_radius * self.stiffness * stretch),
            // Eq. 3.5 / 3.13: k_r (C_f theta_ww - x_r) - c_r v_r - F_r
            on_rack: self.stiffness * stretch - self.damping * rack_rate - rack_force,
        }
    }
}

rows! {
    /// The column's viscous damping `-c_ww omega_ww` in Eqs. 3.2, 3.7 and 3.10.
    ColumnRows from Column {
        /// Column damping c_ww [N m s/rad].
        damping = damping,
    }
}

impl<R: Real> ColumnRows<R> {
    /// `-c_ww omega_ww` at the column's rate [rad/s] [N m].
    #[inline(always)]
    pub fn torque(&self, column_rate: R) -> R {
        -(self.damping * column_rate)
    }
}

rows! {
    /// The motor and its shaft onto the worm: Eq. 3.4 / 3.9 / 3.12 on the motor and the shaft's
    /// torque in Eq. 3.3 / 3.8 / 3.11 on the worm.
    MotorShaftRows from Motor {
        /// Motor shaft stiffness k_ms [N m/rad].
        shaft_stiffness = shaft_stiffness,
        /// Motor shaft damping c_ms [N m s/rad].
        shaft_damping = shaft_damping,
        /// Motor damping c_em [N m s/rad].
        motor_damping = damping,
    }
}

/// The torques of [`MotorShaftRows`] [N m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorShaftTorques<R> {
    /// `k_ms (theta_em - theta_wg) + c_ms (omega_em - omega_wg)` on the worm (Eq. 3.3 / 3.8 / 3.11).
    pub on_worm: R,
    /// `T_em - k_ms (theta_em - theta_wg) - c_ms (omega_em - omega_wg) - c_em omega_em` on the
    /// motor (Eq. 3.4 / 3.9 / 3.12).
    pub on_motor: R,
}

impl<R: Real> MotorShaftRows<R> {
    /// The torques at the shaft's twist `theta_em - theta_wg` [rad] and its rate [rad/s], the
    /// motor's rate [rad/s] and the motor torque T_em [N m].
    #[inline(always)]
    pub fn torques(&self, twist: R, twist_rate: R, motor_rate: R, motor_torque: R) -> MotorShaftTorques<R> {
        // k_ms (theta_em - theta_wg) + c_ms (omega_em - omega_wg)
        let shaft = self.shaft_stiffness * twist + self.shaft_damping * twist_rate;
        MotorShaftTorques {
            // Eq. 3.3 / 3.8 / 3.11: the shaft's torque on the worm (the contact's comes beside it)
            on_worm: shaft,
            // Eq. 3.4 / 3.9 / 3.12: T_em - shaft - c_em omega_em
            on_motor: motor_torque - shaft - self.motor_damping * motor_rate,
        }
    }
}
