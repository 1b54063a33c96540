//! The SBW car's mechanics: the HWA (Eqs. 3.6 to 3.9) under the driver, and the RWA (Eqs. 3.10
//! to 3.13) on the road, one [`System`] of 19 states (and one more for each LuGre worm contact)
//! whose two motor torques are inputs (held by their controllers, see [`crate::SbwLoop`]).

use crate::car::assist::driver_torque;
use crate::car::eps_car::CarOutputs;
use crate::car::params::Driver;
use crate::car::road::Road;
use crate::error::CoreError;
use crate::model::{FrictionModel, Hwa, Rwa};
use crate::params::{HwaParams, RwaParams};
use crate::ports::{HwaPorts, RwaPorts, SbwPorts};
use crate::system::System;

/// The SBW plant: HWA and RWA with nothing between them but what the controllers send, with
/// the friction laws `FH` at the HWA's worm contact and `FR` at the RWA's
/// ([`crate::TanhFriction`], Eq. 3.26, by default).
///
/// State: the HWA's eight ([`Hwa`]), the RWA's eight ([`Rwa`]), the road's three, then the
/// bristle deflection of each LuGre contact [m] (`z_worm` of the HWA, then `rwa_z_worm`); inputs:
/// [`SbwPorts`] (both motor torques, the driver's torque and target angle).
#[derive(Debug, Clone, PartialEq)]
pub struct SbwPlant<FH = crate::TanhFriction, FR = crate::TanhFriction> {
    hwa: Hwa<FH>,
    rwa: Rwa<FR>,
    driver: Driver,
    road: Road,
}

/// What the SBW car shows at one instant, beside the [`CarOutputs`] of its HWA (steering wheel)
/// and RWA (rack) sides.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SbwOutputs {
    /// The driver's side and the road's, as for the EPS car (`motor_torque` is the HWA's).
    pub car: CarOutputs,
    /// RWA motor torque T_em'' [N m].
    pub rwa_motor_torque: f64,
    /// RWA rack velocity v_r'' [m/s].
    pub rack_velocity: f64,
    /// RWA rack acceleration [m/s^2] (what an ideal sensor reads).
    pub rack_acceleration: f64,
    /// RWA pinion (column) angle theta_ww'' [rad].
    pub pinion_angle: f64,
}

impl SbwPlant {
    /// Number of state variables (with the tanh law at both contacts; one more for each LuGre
    /// contact).
    pub const N: usize = 19;
    /// Index of the RWA's first state.
    pub const RWA: usize = 8;
    /// Index of the road's first state.
    pub const ROAD: usize = 16;
    /// Names of the state variables (the RWA's with a `rwa_` prefix).
    pub const STATE_NAMES: [&'static str; 19] = [
        "theta_sw",
        "theta_ww",
        "theta_wg",
        "theta_em",
        "omega_sw",
        "omega_ww",
        "omega_wg",
        "omega_em",
        "rwa_theta_ww",
        "rwa_theta_wg",
        "rwa_theta_em",
        "rwa_x_r",
        "rwa_omega_ww",
        "rwa_omega_wg",
        "rwa_omega_em",
        "rwa_v_r",
        "v_y",
        "r",
        "z",
    ];

    /// The plant with the paper's friction law at both worm contacts.
    pub fn new(hwa: &HwaParams, rwa: &RwaParams, driver: Driver, road: Road) -> Self {
        Self::with_friction((hwa, crate::TanhFriction), (rwa, crate::TanhFriction), driver, road)
    }
}

impl<FH: FrictionModel, FR: FrictionModel> SbwPlant<FH, FR> {
    /// The plant with the friction law given beside each system's parameters.
    pub fn with_friction(hwa: (&HwaParams, FH), rwa: (&RwaParams, FR), driver: Driver, road: Road) -> Self {
        Self {
            hwa: Hwa::with_friction(*hwa.0, hwa.1),
            rwa: Rwa::with_friction(*rwa.0, rwa.1),
            driver,
            road,
        }
    }

    /// The HWA model inside.
    pub fn hwa(&self) -> &Hwa<FH> {
        &self.hwa
    }

    /// The RWA model inside.
    pub fn rwa(&self) -> &Rwa<FR> {
        &self.rwa
    }

    /// Changes the road's forward speed ([`Road::set_speed`]).
    pub fn set_speed(&mut self, speed: f64) -> Result<(), CoreError> {
        self.road.set_speed(speed)
    }

    /// The road inside.
    pub fn road(&self) -> &Road {
        &self.road
    }

    /// The plant's derivatives and what it shows at `(x, u)`: `N` the plant's states, `MH` and
    /// `MR` the HWA's and RWA's (eight, and under LuGre the bristle deflection, which the plant
    /// keeps after the road's states: the HWA's first).
    #[inline(always)]
    fn evaluate<const N: usize, const MH: usize, const MR: usize>(
        &self,
        t: f64,
        x: &[f64; N],
        u: &SbwPorts,
        dx: &mut [f64; N],
    ) -> SbwOutputs
    where
        Hwa<FH>: System<MH, Input = HwaPorts>,
        Rwa<FR>: System<MR, Input = RwaPorts>,
    {
        const RWA: usize = SbwPlant::RWA;
        const ROAD: usize = SbwPlant::ROAD;
        // Where each LuGre contact's bristle deflection sits in the plant's state.
        let (z_hwa, z_rwa) = (SbwPlant::N, SbwPlant::N + MH - 8);
        let (mut h, mut r, mut q) = ([0.0; MH], [0.0; MR], [0.0; 3]);
        h[..8].copy_from_slice(&x[..8]);
        r[..8].copy_from_slice(&x[RWA..ROAD]);
        q.copy_from_slice(&x[ROAD..ROAD + 3]);
        if MH > 8 {
            h[8] = x[z_hwa];
        }
        if MR > 8 {
            r[8] = x[z_rwa];
        }
        let steering_wheel_torque = driver_torque(
            &self.driver,
            u.driver_torque,
            u.steering_wheel_target,
            u.driver_release,
            h[0],
            h[4],
        );
        let mut dq = [0.0; 3];
        let road = self.road.rates(&q, r[Rwa::RACK_POSITION], r[7], &mut dq);
        let (mut dh, mut dr) = ([0.0; MH], [0.0; MR]);
        let hwa_in = HwaPorts {
            motor_torque: u.hwa_motor_torque,
            driver_torque: steering_wheel_torque,
        };
        self.hwa.rhs(t, &h, &hwa_in, &mut dh); // Eqs. 3.6 to 3.9
        let rwa_in = RwaPorts {
            motor_torque: u.rwa_motor_torque,
            rack_force: road.rack_force,
        };
        self.rwa.rhs(t, &r, &rwa_in, &mut dr); // Eqs. 3.10 to 3.13
        dx[..8].copy_from_slice(&dh[..8]);
        dx[RWA..ROAD].copy_from_slice(&dr[..8]);
        dx[ROAD..ROAD + 3].copy_from_slice(&dq);
        if MH > 8 {
            dx[z_hwa] = dh[8];
        }
        if MR > 8 {
            dx[z_rwa] = dr[8];
        }
        SbwOutputs {
            car: CarOutputs {
                steering_wheel_angle: h[0],
                steering_wheel_torque,
                torsion_bar_torque: self.hwa.torsion_bar_torque(&h),
                motor_torque: u.hwa_motor_torque,
                rack_position: r[Rwa::RACK_POSITION],
                rack_force: road.rack_force,
                road,
            },
            rwa_motor_torque: u.rwa_motor_torque,
            rack_velocity: r[7],
            rack_acceleration: dr[7],
            pinion_angle: r[0],
        }
    }
}

/// The plants with a LuGre contact, by where it is.
type LuGreHwaPlant = SbwPlant<crate::LuGreFriction, crate::TanhFriction>;
type LuGreRwaPlant = SbwPlant<crate::TanhFriction, crate::LuGreFriction>;
type LuGrePlant = SbwPlant<crate::LuGreFriction, crate::LuGreFriction>;
/// Their state names: the tanh plant's, then each LuGre contact's bristle deflection.
const LUGRE_HWA_NAMES: [&str; 20] = crate::car::appended(<SbwPlant>::STATE_NAMES, ["z_worm"]);
const LUGRE_RWA_NAMES: [&str; 20] = crate::car::appended(<SbwPlant>::STATE_NAMES, ["rwa_z_worm"]);
const LUGRE_NAMES: [&str; 21] = crate::car::appended(<SbwPlant>::STATE_NAMES, ["z_worm", "rwa_z_worm"]);
const TANH_NAMES: [&str; 19] = <SbwPlant>::STATE_NAMES;

evaluated_system! { SbwPlant, 19, [8, 8], SbwPorts, SbwOutputs, "SBW car", TANH_NAMES }
evaluated_system! { LuGreHwaPlant, 20, [9, 8], SbwPorts, SbwOutputs, "SBW car (LuGre HWA)", LUGRE_HWA_NAMES }
evaluated_system! { LuGreRwaPlant, 20, [8, 9], SbwPorts, SbwOutputs, "SBW car (LuGre RWA)", LUGRE_RWA_NAMES }
evaluated_system! { LuGrePlant, 21, [9, 9], SbwPorts, SbwOutputs, "SBW car (LuGre)", LUGRE_NAMES }
