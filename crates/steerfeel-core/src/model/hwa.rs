//! The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9): hand wheel, column,
//! motor shaft, worm mesh; no rack (no mechanical link to the road).

use crate::model::parts::HandWheel;
use crate::model::steering_model;
use crate::params::HwaParams;
use crate::ports::HwaPorts;

steering_model! {
    /// The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9), with the friction
    /// law `F` at its worm contact ([`crate::TanhFriction`], Eq. 3.26, by default). Eq. 3.7 has
    /// no rack term: nothing but the damping and the contact joins the column.
    ///
    /// State: `[theta_sw, theta_ww, theta_wg, theta_em, omega_sw, omega_ww, omega_wg, omega_em]`,
    /// then the bristle deflection z [m] under [`crate::LuGreFriction`]; inputs: [`HwaPorts`]
    /// (T_em', T_dr).
    Hwa(HwaParams, HwaPorts, "HWA"),
    inertia: [steering_wheel.inertia, column.inertia, worm.inertia, motor.inertia],
    parts: {
        hand_wheel: HandWheel<0, 1, 4> = HandWheel { wheel: steering_wheel, bar: torsion_bar },
    },
    drive: (column 1, worm 2, motor 3),
    states: ["theta_sw", "theta_ww", "theta_wg", "theta_em", "omega_sw", "omega_ww", "omega_wg", "omega_em"],
    sizes: (8, 9),
    index: STEERING_WHEEL_ANGLE = 0 ("steering wheel angle theta_sw'"),
    torsion_bar: hand_wheel,
}
