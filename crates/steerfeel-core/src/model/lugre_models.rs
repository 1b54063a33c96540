//! The three steering models with LuGre friction at the worm contact: the paper's mechanics
//! (Eqs. 3.1 to 3.13, the contact of Eqs. 3.16 to 3.25, 3.27, 3.28) with the LuGre law
//! (Canudas de Wit, Olsson, Astrom, Lischinsky 1995, IEEE TAC 40(3)) in place of the tanh law of
//! Eq. 3.26, each with the bristle deflection z [m] as its last state.
//!
//! They are made of the same parts as [`crate::Eps`], [`crate::Hwa`] and [`crate::Rwa`], whose
//! state layouts stay as they are; only the drive differs ([`super::lugre`]).

use crate::model::lugre::{LuGreDrive, LuGreFriction};
use crate::model::parts::{reciprocals, ColumnDamping, HandWheel, RackLink};
use crate::model::steering_model;
use crate::params::{EpsParams, HwaParams, LuGre, RwaParams};
use crate::ports::{EpsPorts, HwaPorts, RwaPorts};

/// The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5), with LuGre friction at the worm.
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, x_r, omega_sw, omega_ww, omega_wg, omega_em,
/// v_r, z]` (the [`crate::Eps`] state, then the bristle deflection z [m]); inputs: [`EpsPorts`].
#[derive(Debug, Clone, PartialEq)]
pub struct EpsLuGre {
    params: EpsParams,
    lugre: LuGre,
    hand_wheel: HandWheel<0, 1, 5>,
    rack: RackLink<1, 4, 5>,
    column: ColumnDamping<1, 5>,
    drive: LuGreDrive<1, 2, 3, 5, 10>,
    /// (J_sw, J_ww, J_wg, J_em, m_r).
    inertia: [f64; 5],
    inv_inertia: [f64; 5],
}

impl EpsLuGre {
    /// Number of state variables.
    pub const N: usize = 11;
    /// Index of the steering wheel angle theta_sw in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Index of the bristle deflection z in the state.
    pub const BRISTLE_DEFLECTION: usize = 10;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 11] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "x_r", "omega_sw", "omega_ww", "omega_wg", "omega_em", "v_r",
        "z",
    ];

    /// The EPS with its parameters and the LuGre law of its worm contact.
    pub fn new(params: EpsParams, lugre: LuGre) -> Self {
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
            drive: LuGreDrive::new(params.motor, &params.worm_drive, &lugre),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
            lugre,
        }
    }

    /// The LuGre parameters the model was built with.
    pub fn lugre(&self) -> &LuGre {
        &self.lugre
    }

    /// The LuGre law derived from them.
    pub fn friction(&self) -> &LuGreFriction {
        &self.drive.friction
    }
}

steering_model!(
    EpsLuGre,
    11,
    EpsParams,
    EpsPorts,
    "EPS (LuGre)",
    [hand_wheel, rack, column, drive]
);

/// The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9), with LuGre friction at
/// the worm.
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, omega_sw, omega_ww, omega_wg, omega_em, z]`
/// (the [`crate::Hwa`] state, then the bristle deflection z [m]); inputs: [`HwaPorts`].
#[derive(Debug, Clone, PartialEq)]
pub struct HwaLuGre {
    params: HwaParams,
    lugre: LuGre,
    hand_wheel: HandWheel<0, 1, 4>,
    column: ColumnDamping<1, 4>,
    drive: LuGreDrive<1, 2, 3, 4, 8>,
    /// (J_sw', J_ww', J_wg', J_em').
    inertia: [f64; 4],
    inv_inertia: [f64; 4],
}

impl HwaLuGre {
    /// Number of state variables.
    pub const N: usize = 9;
    /// Index of the steering wheel angle theta_sw' in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Index of the bristle deflection z in the state.
    pub const BRISTLE_DEFLECTION: usize = 8;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 9] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "omega_sw", "omega_ww", "omega_wg", "omega_em", "z",
    ];

    /// The HWA with its parameters and the LuGre law of its worm contact.
    pub fn new(params: HwaParams, lugre: LuGre) -> Self {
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
            drive: LuGreDrive::new(params.motor, &params.worm_drive, &lugre),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
            lugre,
        }
    }

    /// The LuGre parameters the model was built with.
    pub fn lugre(&self) -> &LuGre {
        &self.lugre
    }

    /// The LuGre law derived from them.
    pub fn friction(&self) -> &LuGreFriction {
        &self.drive.friction
    }
}

steering_model!(
    HwaLuGre,
    9,
    HwaParams,
    HwaPorts,
    "HWA (LuGre)",
    [hand_wheel, column, drive]
);

/// The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13), with LuGre friction at
/// the worm.
///
/// State: `[theta_ww, theta_wg, theta_em, x_r, omega_ww, omega_wg, omega_em, v_r, z]` (the
/// [`crate::Rwa`] state, then the bristle deflection z [m]); inputs: [`RwaPorts`].
#[derive(Debug, Clone, PartialEq)]
pub struct RwaLuGre {
    params: RwaParams,
    lugre: LuGre,
    rack: RackLink<0, 3, 4>,
    column: ColumnDamping<0, 4>,
    drive: LuGreDrive<0, 1, 2, 4, 8>,
    /// (J_ww'', J_wg'', J_em'', m_r'').
    inertia: [f64; 4],
    inv_inertia: [f64; 4],
}

impl RwaLuGre {
    /// Number of state variables.
    pub const N: usize = 9;
    /// Index of the rack position x_r'' in the state.
    pub const RACK_POSITION: usize = 3;
    /// Index of the bristle deflection z in the state.
    pub const BRISTLE_DEFLECTION: usize = 8;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 9] = [
        "theta_ww", "theta_wg", "theta_em", "x_r", "omega_ww", "omega_wg", "omega_em", "v_r", "z",
    ];

    /// The RWA with its parameters and the LuGre law of its worm contact.
    pub fn new(params: RwaParams, lugre: LuGre) -> Self {
        let inertia = [
            params.column.inertia,
            params.worm.inertia,
            params.motor.inertia,
            params.rack.mass,
        ];
        Self {
            rack: RackLink::new(params.rack),
            column: ColumnDamping::new(params.column),
            drive: LuGreDrive::new(params.motor, &params.worm_drive, &lugre),
            inertia,
            inv_inertia: reciprocals(inertia),
            params,
            lugre,
        }
    }

    /// The LuGre parameters the model was built with.
    pub fn lugre(&self) -> &LuGre {
        &self.lugre
    }

    /// The LuGre law derived from them.
    pub fn friction(&self) -> &LuGreFriction {
        &self.drive.friction
    }
}

steering_model!(RwaLuGre, 9, RwaParams, RwaPorts, "RWA (LuGre)", [rack, column, drive]);
