//! The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9): hand wheel, column,
//! drive; no rack (no mechanical link to the road).

use crate::model::parts::{reciprocals, ColumnDamping, Drive, HandWheel};
use crate::model::steering_model;
use crate::params::HwaParams;
use crate::ports::HwaPorts;

/// The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, omega_sw, omega_ww, omega_wg, omega_em]`;
/// inputs: [`HwaPorts`] (T_em', T_dr).
#[derive(Debug, Clone, PartialEq)]
pub struct Hwa {
    params: HwaParams,
    hand_wheel: HandWheel<0, 1, 4>,
    column: ColumnDamping<1, 4>,
    drive: Drive<1, 2, 3, 4>,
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
        let inertia = [
            params.steering_wheel.inertia,
            params.column.inertia,
            params.worm.inertia,
            params.motor.inertia,
        ];
        Self {
            hand_wheel: HandWheel::new(params.steering_wheel, params.torsion_bar),
            // Eq. 3.7 has no rack term: nothing but the damping and the contact joins the column.
            column: ColumnDamping::new(params.column),
            drive: Drive::new(params.motor, &params.worm_drive),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
        }
    }
}

steering_model!(Hwa, 8, HwaParams, HwaPorts, "HWA", [hand_wheel, column, drive]);
