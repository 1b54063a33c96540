//! The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5): hand wheel, rack, column, motor
//! shaft, worm mesh.

use crate::model::parts::{HandWheel, RackLink};
use crate::model::steering_model;
use crate::params::EpsParams;
use crate::ports::EpsPorts;

steering_model! {
    /// The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5), with the friction law `F` at its
    /// worm contact ([`crate::TanhFriction`], Eq. 3.26, by default).
    ///
    /// State: `[theta_sw, theta_ww, theta_wg, theta_em, x_r, omega_sw, omega_ww, omega_wg,
    /// omega_em, v_r]`, then the bristle deflection z [m] under [`crate::LuGreFriction`];
    /// inputs: [`EpsPorts`] (T_em, T_dr, F_r).
    Eps(EpsParams, EpsPorts, "EPS"),
    inertia: [steering_wheel.inertia, column.inertia, worm.inertia, motor.inertia, rack.mass],
    parts: {
        hand_wheel: HandWheel<0, 1, 5> = HandWheel { wheel: steering_wheel, bar: torsion_bar },
        rack: RackLink<1, 4, 5> = RackLink { rack: rack },
    },
    drive: (column 1, worm 2, motor 3),
    states: ["theta_sw", "theta_ww", "theta_wg", "theta_em", "x_r", "omega_sw", "omega_ww", "omega_wg", "omega_em", "v_r"],
    sizes: (10, 11),
    index: STEERING_WHEEL_ANGLE = 0 ("steering wheel angle theta_sw"),
    torsion_bar: hand_wheel,
}
