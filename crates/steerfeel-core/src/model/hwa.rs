//! The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9): hand wheel, column,
//! motor shaft, worm mesh; no rack (no mechanical link to the road).

use crate::model::friction::{FrictionModel, TanhFriction};
use crate::model::parts::{reciprocals, ColumnDamping, HandWheel, MotorShaft, WormMesh};
use crate::model::{steering_model, with_bristle_deflection};
use crate::params::HwaParams;
use crate::ports::HwaPorts;
use crate::LuGreFriction;

/// The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9), with the friction law
/// `F` at its worm contact ([`TanhFriction`], Eq. 3.26, by default).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, omega_sw, omega_ww, omega_wg, omega_em]`,
/// then the bristle deflection z [m] under [`LuGreFriction`]; inputs: [`HwaPorts`] (T_em', T_dr).
#[derive(Debug, Clone, PartialEq)]
pub struct Hwa<F = TanhFriction> {
    params: HwaParams,
    hand_wheel: HandWheel<0, 1, 4>,
    column: ColumnDamping<1, 4>,
    shaft: MotorShaft<2, 3, 4>,
    mesh: WormMesh<1, 2, 4, F>,
    /// (J_sw', J_ww', J_wg', J_em').
    inertia: [f64; 4],
    inv_inertia: [f64; 4],
}

impl Hwa {
    /// Number of state variables (with the tanh law).
    pub const N: usize = 8;
    /// Index of the steering wheel angle theta_sw' in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Names of the state variables (with the tanh law).
    pub const STATE_NAMES: [&'static str; 8] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "omega_sw", "omega_ww", "omega_wg", "omega_em",
    ];
    /// Index of the bristle deflection z in the state of `Hwa<LuGreFriction>`.
    pub const BRISTLE_DEFLECTION: usize = 8;

    /// The HWA with its parameters and the paper's friction law.
    pub fn new(params: HwaParams) -> Self {
        Self::with_friction(params, TanhFriction)
    }
}

impl<F: FrictionModel> Hwa<F> {
    /// The torsion bar torque `k_tb' (theta_sw' - theta_ww')` at the state `x` [N m] (Eqs. 3.6,
    /// 3.7): what the HWA's torque sensor reads.
    #[inline(always)]
    pub fn torsion_bar_torque(&self, x: &[f64]) -> f64 {
        self.hand_wheel.torsion_bar_torque(x)
    }

    /// The HWA with its parameters and the friction law `friction` at its worm contact.
    pub fn with_friction(params: HwaParams, friction: F) -> Self {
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
            shaft: MotorShaft::new(params.motor),
            mesh: WormMesh::new(&params.worm_drive, friction),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
        }
    }
}

steering_model!(
    Hwa, HwaParams, HwaPorts, [hand_wheel, column, shaft, mesh],
    TanhFriction: 8, "HWA", Hwa::STATE_NAMES;
    LuGreFriction: 9, "HWA (LuGre)", with_bristle_deflection(Hwa::STATE_NAMES);
);
