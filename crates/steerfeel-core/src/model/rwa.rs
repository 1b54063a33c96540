//! The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13): rack, column, motor
//! shaft, worm mesh; no steering wheel.

use crate::model::parts::RackLink;
use crate::model::steering_model;
use crate::params::RwaParams;
use crate::ports::RwaPorts;

steering_model! {
    /// The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13), with the friction
    /// law `F` at its worm contact ([`crate::TanhFriction`], Eq. 3.26, by default).
    ///
    /// State: `[theta_ww, theta_wg, theta_em, x_r, omega_ww, omega_wg, omega_em, v_r]`, then the
    /// bristle deflection z [m] under [`crate::LuGreFriction`]; inputs: [`RwaPorts`] (T_em'', F_r).
    Rwa(RwaParams, RwaPorts, "RWA"),
    inertia: [column.inertia, worm.inertia, motor.inertia, rack.mass],
    parts: {
        rack: RackLink<0, 3, 4> = RackLink { rack: rack },
    },
    drive: (column 0, worm 1, motor 2),
    states: ["theta_ww", "theta_wg", "theta_em", "x_r", "omega_ww", "omega_wg", "omega_em", "v_r"],
    sizes: (8, 9),
    index: RACK_POSITION = 3 ("rack position x_r''"),
}
