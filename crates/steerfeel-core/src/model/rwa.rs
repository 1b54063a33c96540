//! The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13): rack, column, motor
//! shaft, worm mesh; no steering wheel.

use crate::model::friction::{FrictionModel, TanhFriction};
use crate::model::parts::{reciprocals, ColumnDamping, MotorShaft, RackLink, WormMesh};
use crate::model::{steering_model, with_bristle_deflection};
use crate::params::RwaParams;
use crate::ports::RwaPorts;
use crate::LuGreFriction;

/// The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13), with the friction law
/// `F` at its worm contact ([`TanhFriction`], Eq. 3.26, by default).
///
/// State: `[theta_ww, theta_wg, theta_em, x_r, omega_ww, omega_wg, omega_em, v_r]`, then the
/// bristle deflection z [m] under [`LuGreFriction`]; inputs: [`RwaPorts`] (T_em'', F_r).
#[derive(Debug, Clone, PartialEq)]
pub struct Rwa<F = TanhFriction> {
    params: RwaParams,
    rack: RackLink<0, 3, 4>,
    column: ColumnDamping<0, 4>,
    shaft: MotorShaft<1, 2, 4>,
    mesh: WormMesh<0, 1, 4, F>,
    /// (J_ww'', J_wg'', J_em'', m_r'').
    inertia: [f64; 4],
    inv_inertia: [f64; 4],
}

impl Rwa {
    /// Number of state variables (with the tanh law).
    pub const N: usize = 8;
    /// Index of the rack position x_r'' in the state.
    pub const RACK_POSITION: usize = 3;
    /// Names of the state variables (with the tanh law).
    pub const STATE_NAMES: [&'static str; 8] = [
        "theta_ww", "theta_wg", "theta_em", "x_r", "omega_ww", "omega_wg", "omega_em", "v_r",
    ];
    /// Index of the bristle deflection z in the state of `Rwa<LuGreFriction>`.
    pub const BRISTLE_DEFLECTION: usize = 8;

    /// The RWA with its parameters and the paper's friction law.
    pub fn new(params: RwaParams) -> Self {
        Self::with_friction(params, TanhFriction)
    }
}

impl<F: FrictionModel> Rwa<F> {
    /// The RWA with its parameters and the friction law `friction` at its worm contact.
    pub fn with_friction(params: RwaParams, friction: F) -> Self {
        let inertia = [
            params.column.inertia,
            params.worm.inertia,
            params.motor.inertia,
            params.rack.mass,
        ];
        Self {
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
    Rwa, RwaParams, RwaPorts, [rack, column, shaft, mesh],
    TanhFriction: 8, "RWA", Rwa::STATE_NAMES;
    LuGreFriction: 9, "RWA (LuGre)", with_bristle_deflection(Rwa::STATE_NAMES);
);
