//! The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5): hand wheel, rack, column, drive.

use crate::model::parts::{reciprocals, ColumnDamping, Drive, HandWheel, RackLink};
use crate::model::steering_model;
use crate::params::EpsParams;
use crate::ports::EpsPorts;

/// The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, x_r, omega_sw, omega_ww, omega_wg, omega_em, v_r]`;
/// inputs: [`EpsPorts`] (T_em, T_dr, F_r).
#[derive(Debug, Clone, PartialEq)]
pub struct Eps {
    params: EpsParams,
    hand_wheel: HandWheel<0, 1, 5>,
    rack: RackLink<1, 4, 5>,
    column: ColumnDamping<1, 5>,
    drive: Drive<1, 2, 3, 5>,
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
        let inertia = [
            params.steering_wheel.inertia,
            params.column.inertia,
            params.worm.inertia,
            params.motor.inertia,
            params.rack.mass,
        ];
        Self {
            hand_wheel: HandWheel::new(params.steering_wheel, params.torsion_bar),
            rack: RackLink::new(params.rack),
            column: ColumnDamping::new(params.column),
            drive: Drive::new(params.motor, &params.worm_drive),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
        }
    }
}

steering_model!(Eps, 10, EpsParams, EpsPorts, "EPS", [hand_wheel, rack, column, drive]);
