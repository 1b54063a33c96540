//! The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5): hand wheel, rack, column, motor
//! shaft, worm mesh.

use crate::model::friction::{FrictionModel, TanhFriction};
use crate::model::parts::{reciprocals, ColumnDamping, HandWheel, MotorShaft, RackLink, WormMesh};
use crate::model::{steering_model, with_bristle_deflection};
use crate::params::EpsParams;
use crate::ports::EpsPorts;
use crate::LuGreFriction;

/// The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5), with the friction law `F` at its
/// worm contact ([`TanhFriction`], Eq. 3.26, by default).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, x_r, omega_sw, omega_ww, omega_wg, omega_em,
/// v_r]`, then the bristle deflection z [m] under [`LuGreFriction`]; inputs: [`EpsPorts`]
/// (T_em, T_dr, F_r).
#[derive(Debug, Clone, PartialEq)]
pub struct Eps<F = TanhFriction> {
    params: EpsParams,
    hand_wheel: HandWheel<0, 1, 5>,
    rack: RackLink<1, 4, 5>,
    column: ColumnDamping<1, 5>,
    shaft: MotorShaft<2, 3, 5>,
    mesh: WormMesh<1, 2, 5, F>,
    /// (J_sw, J_ww, J_wg, J_em, m_r).
    inertia: [f64; 5],
    /// Their reciprocals (multiplying is cheaper than dividing in the right-hand side).
    inv_inertia: [f64; 5],
}

impl Eps {
    /// Number of state variables (with the tanh law).
    pub const N: usize = 10;
    /// Index of the steering wheel angle theta_sw in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Names of the state variables (with the tanh law).
    pub const STATE_NAMES: [&'static str; 10] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "x_r", "omega_sw", "omega_ww", "omega_wg", "omega_em", "v_r",
    ];
    /// Index of the bristle deflection z in the state of `Eps<LuGreFriction>`.
    pub const BRISTLE_DEFLECTION: usize = 10;

    /// The EPS with its parameters and the paper's friction law (the worm contact and the
    /// inertias' reciprocals are derived here, once).
    pub fn new(params: EpsParams) -> Self {
        Self::with_friction(params, TanhFriction)
    }
}

impl<F: FrictionModel> Eps<F> {
    /// The torsion bar torque `k_tb (theta_sw - theta_ww)` at the state `x` [N m] (Eqs. 3.1,
    /// 3.2): what the assist's torque sensor reads.
    #[inline(always)]
    pub fn torsion_bar_torque(&self, x: &[f64]) -> f64 {
        self.hand_wheel.torsion_bar_torque(x)
    }

    /// The EPS with its parameters and the friction law `friction` at its worm contact.
    pub fn with_friction(params: EpsParams, friction: F) -> Self {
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
            shaft: MotorShaft::new(params.motor),
            mesh: WormMesh::new(&params.worm_drive, friction),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
        }
    }
}

steering_model!(
    Eps, EpsParams, EpsPorts, [hand_wheel, rack, column, shaft, mesh],
    TanhFriction: 10, "EPS", Eps::STATE_NAMES;
    LuGreFriction: 11, "EPS (LuGre)", with_bristle_deflection(Eps::STATE_NAMES);
);
