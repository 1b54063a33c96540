//! The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9): hand wheel, column,
//! drive; no rack (no mechanical link to the road).

use crate::model::parts::{reciprocals, ColumnDamping, Drive, HandWheel};
use crate::model::steering_model;
use crate::model::worm::WormContact;
use crate::params::HwaParams;
use crate::ports::HwaPorts;

/// The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, omega_sw, omega_ww, omega_wg, omega_em]`;
/// inputs: [`HwaPorts`] (T_em', T_dr).
#[derive(Debug, Clone, PartialEq)]
pub struct Hwa {
    params: HwaParams,
    hand_wheel: HandWheel,
    column: ColumnDamping,
    drive: Drive,
    /// (J_sw', J_ww', J_wg', J_em').
    inertia: [f64; 4],
    inv_inertia: [f64; 4],
}

impl Hwa {
    /// Number of state variables.
    pub const N: usize = 8;
    /// Index of the steering wheel angle theta_sw' in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 8] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "omega_sw", "omega_ww", "omega_wg", "omega_em",
    ];

    /// The HWA with its parameters.
    pub fn new(params: HwaParams) -> Self {
        let rate = 4;
        let inertia = [
            params.steering_wheel.inertia,
            params.column.inertia,
            params.worm.inertia,
            params.motor.inertia,
        ];
        Self {
            hand_wheel: HandWheel {
                steering_wheel: 0,
                column: 1,
                rate,
                wheel: params.steering_wheel,
                bar: params.torsion_bar,
            },
            // Eq. 3.7 has no rack term: nothing but the damping and the contact joins the column.
            column: ColumnDamping {
                column: 1,
                rate,
                params: params.column,
            },
            drive: Drive {
                column: 1,
                worm: 2,
                motor_angle: 3,
                rate,
                motor: params.motor,
                contact: WormContact::new(&params.worm_drive),
            },
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
        }
    }

    /// The parameters the model was built with.
    pub fn params(&self) -> &HwaParams {
        &self.params
    }

    /// The worm drive contact derived from `params().worm_drive`.
    pub fn contact(&self) -> &WormContact {
        &self.drive.contact
    }
}

steering_model!(Hwa, 8, HwaPorts, "HWA", [hand_wheel, column, drive]);
