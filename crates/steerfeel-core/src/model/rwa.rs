//! The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13): rack, column, drive;
//! no steering wheel.

use crate::model::parts::{reciprocals, ColumnDamping, Drive, RackLink};
use crate::model::steering_model;
use crate::params::RwaParams;
use crate::ports::RwaPorts;

/// The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13).
///
/// State: `[theta_ww, theta_wg, theta_em, x_r, omega_ww, omega_wg, omega_em, v_r]`;
/// inputs: [`RwaPorts`] (T_em'', F_r).
#[derive(Debug, Clone, PartialEq)]
pub struct Rwa {
    params: RwaParams,
    rack: RackLink<0, 3, 4>,
    column: ColumnDamping<0, 4>,
    drive: Drive<0, 1, 2, 4>,
    /// (J_ww'', J_wg'', J_em'', m_r'').
    inertia: [f64; 4],
    inv_inertia: [f64; 4],
}

impl Rwa {
    /// Number of state variables.
    pub const N: usize = 8;
    /// Index of the rack position x_r'' in the state.
    pub const RACK_POSITION: usize = 3;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 8] = [
        "theta_ww", "theta_wg", "theta_em", "x_r", "omega_ww", "omega_wg", "omega_em", "v_r",
    ];

    /// The RWA with its parameters.
    pub fn new(params: RwaParams) -> Self {
        let inertia = [
            params.column.inertia,
            params.worm.inertia,
            params.motor.inertia,
            params.rack.mass,
        ];
        Self {
            rack: RackLink::new(params.rack),
            column: ColumnDamping::new(params.column),
            drive: Drive::new(params.motor, &params.worm_drive),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
        }
    }
}

steering_model!(Rwa, 8, RwaParams, RwaPorts, "RWA", [rack, column, drive]);
