//! The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5): hand wheel, rack, column, drive.

use crate::model::parts::{reciprocals, ColumnDamping, Drive, HandWheel, RackLink};
use crate::model::steering_model;
use crate::model::worm::WormContact;
use crate::params::EpsParams;
use crate::ports::EpsPorts;

/// The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, x_r, omega_sw, omega_ww, omega_wg, omega_em, v_r]`;
/// inputs: [`EpsPorts`] (T_em, T_dr, F_r).
#[derive(Debug, Clone, PartialEq)]
pub struct Eps {
    params: EpsParams,
    hand_wheel: HandWheel,
    rack: RackLink,
    column: ColumnDamping,
    drive: Drive,
    /// (J_sw, J_ww, J_wg, J_em, m_r).
    inertia: [f64; 5],
    /// Their reciprocals (multiplying is cheaper than dividing in the right-hand side).
    inv_inertia: [f64; 5],
}

impl Eps {
    /// Number of state variables.
    pub const N: usize = 10;
    /// Index of the steering wheel angle theta_sw in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 10] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "x_r", "omega_sw", "omega_ww", "omega_wg", "omega_em", "v_r",
    ];

    /// The EPS with its parameters (the worm contact and the inertias' reciprocals are derived
    /// here, once).
    pub fn new(params: EpsParams) -> Self {
        let rate = 5;
        let inertia = [
            params.steering_wheel.inertia,
            params.column.inertia,
            params.worm.inertia,
            params.motor.inertia,
            params.rack.mass,
        ];
        Self {
            hand_wheel: HandWheel {
                steering_wheel: 0,
                column: 1,
                rate,
                wheel: params.steering_wheel,
                bar: params.torsion_bar,
            },
            rack: RackLink {
                column: 1,
                position: 4,
                rate,
                rack: params.rack,
            },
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
    pub fn params(&self) -> &EpsParams {
        &self.params
    }

    /// The worm drive contact derived from `params().worm_drive`.
    pub fn contact(&self) -> &WormContact {
        &self.drive.contact
    }
}

steering_model!(Eps, 10, EpsPorts, "EPS", [hand_wheel, rack, column, drive]);
