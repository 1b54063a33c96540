//! The EPS car: the column EPS (Eqs. 3.1 to 3.5) with its ECU's torque law on the motor (the
//! boost curve and the controller, [`EpsEcu`]), a driver on the steering wheel and the road on
//! the rack, one [`System`] of 14 states (15 with the LuGre law at the worm contact).

use crate::car::assist::{driver_torque, EpsEcu, EpsMeasurement};
use crate::car::params::Driver;
use crate::car::road::{Road, RoadOutputs};
use crate::model::{Eps, FrictionModel, HandWheelRows};
use crate::params::EpsParams;
use crate::ports::{CarPorts, EpsPorts};
use crate::system::System;

/// The EPS car, with the friction law `F` at its worm contact ([`crate::TanhFriction`], Eq.
/// 3.26, by default; [`crate::LuGreFriction`] adds the bristle deflection to the state).
///
/// State: the EPS's ten (`theta_sw ... v_r`, see [`Eps`]), the lagged assist torque `T_a`, the
/// road's three ([`Road`]: `v_y`, `r`, `z`) and, under LuGre, the contact's bristle deflection
/// `z_worm` [m] last; inputs: [`CarPorts`] (a motor torque added to the assist, the driver's
/// torque and target angle).
#[derive(Debug, Clone, PartialEq)]
pub struct EpsCar<F = crate::TanhFriction> {
    eps: Eps<F>,
    /// The steering wheel and torsion bar's rows: the torque sensor's rate.
    hand_wheel: HandWheelRows,
    ecu: EpsEcu,
    driver: Driver,
    road: Road,
    speed: f64,
}

/// What the driver and an engineer read off a car at one instant (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarOutputs {
    /// Steering wheel angle theta_sw [rad].
    pub steering_wheel_angle: f64,
    /// The driver's torque on the steering wheel T_dr [N m] (the steering wheel torque).
    pub steering_wheel_torque: f64,
    /// Torsion bar torque `k_tb (theta_sw - theta_ww)` [N m].
    pub torsion_bar_torque: f64,
    /// Motor torque T_em [N m]: the assist (EPS) or the HWA's command (SBW).
    pub motor_torque: f64,
    /// Rack position x_r [m].
    pub rack_position: f64,
    /// The road's and end stops' force on the rack F_r [N] (Eq. 3.5's sign: it resists).
    pub rack_force: f64,
    /// The road's outputs (lateral acceleration, yaw rate, end-stop force, ...).
    pub road: RoadOutputs,
}

impl EpsCar {
    /// Number of state variables (with the tanh law; one more under LuGre, its
    /// [`Self::BRISTLE_DEFLECTION`]).
    pub const N: usize = 14;
    /// Index of the worm contact's bristle deflection z in the state of the car with
    /// [`crate::LuGreFriction`] (after the tanh car's states).
    pub const BRISTLE_DEFLECTION: usize = 14;
    /// Index of the lagged assist torque in the state.
    pub const ASSIST_TORQUE: usize = 10;
    /// Index of the road's first state.
    pub const ROAD: usize = 11;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 14] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "x_r", "omega_sw", "omega_ww", "omega_wg", "omega_em", "v_r",
        "T_a", "v_y", "r", "z",
    ];

    /// The EPS car at the road's speed with the paper's friction law, its motor torque the
    /// ECU's law `ecu` (an [`EpsEcu`], or an [`crate::car::Assist`] alone: the boost curve
    /// without the controller).
    pub fn new(eps: &EpsParams, ecu: impl Into<EpsEcu>, driver: Driver, road: Road) -> Self {
        Self::with_friction(eps, crate::TanhFriction, ecu, driver, road)
    }
}

impl<F: FrictionModel> EpsCar<F> {
    /// The EPS car of [`EpsCar::new`] with the friction law `friction` at its worm contact.
    pub fn with_friction(eps: &EpsParams, friction: F, ecu: impl Into<EpsEcu>, driver: Driver, road: Road) -> Self {
        Self {
            eps: Eps::with_friction(*eps, friction),
            hand_wheel: HandWheelRows::new(&eps.steering_wheel, &eps.torsion_bar),
            ecu: ecu.into(),
            driver,
            speed: road.speed(),
            road,
        }
    }

    /// The EPS model inside.
    pub fn eps(&self) -> &Eps<F> {
        &self.eps
    }

    /// The road inside.
    pub fn road(&self) -> &Road {
        &self.road
    }

    /// The car's derivatives and what it shows at `(x, u)`: `N` the car's states, `M` the EPS
    /// model's (its ten, and under LuGre the bristle deflection, the car's last state).
    #[inline(always)]
    fn evaluate<const N: usize, const M: usize>(
        &self,
        t: f64,
        x: &[f64; N],
        u: &CarPorts,
        dx: &mut [f64; N],
    ) -> CarOutputs
    where
        Eps<F>: System<M, Input = EpsPorts>,
    {
        let mut e = [0.0; M];
        e[..10].copy_from_slice(&x[..10]);
        if M > 10 {
            e[10] = x[N - 1];
        }
        let (theta_sw, omega_sw) = (e[0], e[5]);
        // Eqs. 3.1, 3.2: the torsion bar torque the assist's sensor reads.
        let torsion_bar_torque = self.eps.torsion_bar_torque(&e);
        let measured = EpsMeasurement {
            torsion_bar_torque,
            torsion_bar_torque_rate: self.hand_wheel.torsion_bar_torque(omega_sw - e[6]),
            column_angle: e[1],
            motor_rate: e[8],
        };
        let target = self.ecu.target(&measured, self.speed);
        let assist = self.ecu.assist.applied(x[<EpsCar>::ASSIST_TORQUE], target);
        let steering_wheel_torque = driver_torque(
            &self.driver,
            u.driver_torque,
            u.steering_wheel_target,
            u.driver_release,
            theta_sw,
            omega_sw,
        );
        let mut road_state = [0.0; 3];
        road_state.copy_from_slice(&x[<EpsCar>::ROAD..<EpsCar>::ROAD + 3]);
        let mut d_road = [0.0; 3];
        let road = self.road.rates(&road_state, e[4], e[9], &mut d_road);
        let ports = EpsPorts {
            motor_torque: u.motor_torque + assist,
            driver_torque: steering_wheel_torque,
            rack_force: road.rack_force,
        };
        let mut de = [0.0; M];
        self.eps.rhs(t, &e, &ports, &mut de); // Eqs. 3.1 to 3.5 (and the bristles' rate)
        dx[..10].copy_from_slice(&de[..10]);
        dx[<EpsCar>::ASSIST_TORQUE] = self.ecu.assist.lag_rate(x[<EpsCar>::ASSIST_TORQUE], target);
        dx[<EpsCar>::ROAD..<EpsCar>::ROAD + 3].copy_from_slice(&d_road);
        if M > 10 {
            dx[N - 1] = de[10];
        }
        CarOutputs {
            steering_wheel_angle: theta_sw,
            steering_wheel_torque,
            torsion_bar_torque,
            motor_torque: ports.motor_torque,
            rack_position: e[4],
            rack_force: road.rack_force,
            road,
        }
    }
}

/// The LuGre car's state names: the tanh car's, then the contact's bristle deflection.
const LUGRE_NAMES: [&str; 15] = crate::car::appended(<EpsCar>::STATE_NAMES, ["z_worm"]);

evaluated_system! { EpsCar, 14, [10], CarPorts, CarOutputs, "EPS car", <EpsCar>::STATE_NAMES }
evaluated_system! { EpsCar<crate::LuGreFriction>, 15, [11], CarPorts, CarOutputs, "EPS car (LuGre)", LUGRE_NAMES }
