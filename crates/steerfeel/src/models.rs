//! The three steering models of the paper's section 3 as [`System`]s: the column EPS (Eqs. 3.1 to
//! 3.5), the SBW hand wheel actuator (Eqs. 3.6 to 3.9) and road wheel actuator (Eqs. 3.10 to 3.13),
//! each with the worm drive contact of Eqs. 3.16 to 3.28.
//!
//! States are positions first, then velocities, in SI units (rad, m, rad/s, m/s).

use crate::params::{EpsParams, HwaParams, Motor, RwaParams};
use crate::signal::Signal;
use crate::system::{EnergyAudit, Jacobian, System};
use crate::worm::{ContactJacobian, WormContact};

/// The external inputs of a model. Defaults: all zero (the paper's T_dr = 0, F_r = 0).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Inputs {
    /// Motor driving torque T_em(t) [N m].
    pub motor_torque: Signal,
    /// Driver's torque on the steering wheel T_dr(t) [N m] (EPS, HWA).
    pub driver_torque: Signal,
    /// Rack force on the tie rods F_r(t) [N] (EPS, RWA).
    pub rack_force: Signal,
}

impl Inputs {
    /// Only a motor torque; T_dr = 0, F_r = 0.
    pub fn motor(motor_torque: Signal) -> Self {
        Self {
            motor_torque,
            ..Self::default()
        }
    }

    /// All inputs multiplied by `k` (`-1` gives the mirror image).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            motor_torque: self.motor_torque.scaled(k),
            driver_torque: self.driver_torque.scaled(k),
            rack_force: self.rack_force.scaled(k),
        }
    }

    fn switch_times(&self) -> Vec<f64> {
        let mut v: Vec<f64> = [&self.motor_torque, &self.driver_torque, &self.rack_force]
            .iter()
            .flat_map(|s| s.breakpoints())
            .collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }
}

/// The worm gear and motor rows that the three models share (Eqs. 3.3-3.4 of the EPS, 3.8-3.9 of
/// the HWA, 3.11-3.12 of the RWA), written once for any state layout.
///
/// `wheel`, `worm` and `motor` are the indices of theta_ww, theta_wg and theta_em in the state;
/// each velocity sits `velocity_offset` after its angle.
#[derive(Debug, Clone, Copy)]
struct DriveLayout {
    wheel: usize,
    worm: usize,
    motor: usize,
    velocity_offset: usize,
}

impl DriveLayout {
    /// The motor shaft torque `k_ms (theta_em - theta_wg) + c_ms (omega_em - omega_wg)`.
    #[inline(always)]
    fn shaft_torque<const N: usize>(&self, motor: &Motor, s: &[f64; N]) -> f64 {
        let v = self.velocity_offset;
        motor.shaft_stiffness * (s[self.motor] - s[self.worm])
            + motor.shaft_damping * (s[self.motor + v] - s[self.worm + v])
    }

    /// The worm gear and motor accelerations: `(shaft + T_cwg) / J_wg` (Eq. 3.3, 3.8, 3.11) and
    /// `(T_em - shaft - c_em omega_em) / J_em` (Eq. 3.4, 3.9, 3.12), with `inv_*` the reciprocal
    /// inertias.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn accelerations<const N: usize>(
        &self,
        motor: &Motor,
        s: &[f64; N],
        shaft: f64,
        contact_on_worm: f64,
        motor_torque: f64,
        inv_worm: f64,
        inv_motor: f64,
        ds: &mut [f64; N],
    ) {
        let v = self.velocity_offset;
        ds[self.worm + v] = (shaft + contact_on_worm) * inv_worm;
        ds[self.motor + v] = (motor_torque - shaft - motor.damping * s[self.motor + v]) * inv_motor;
    }

    /// The Jacobian of those two rows, and the contact's terms of the wheel's row (the rest of
    /// that row is the model's). `cj` is the contact's Jacobian at the state.
    fn jacobian_rows<const N: usize>(
        &self,
        motor: &Motor,
        (wheel_inertia, worm_inertia): (f64, f64),
        cj: &ContactJacobian,
        jac: &mut [[f64; N]; N],
    ) {
        let v = self.velocity_offset;
        let (ww, wg, em) = (self.wheel, self.worm, self.motor);
        let [wg_a, ww_a, wg_r, ww_r] = cj.on_worm; // d T_cwg / d(theta_wg, theta_ww, omega_wg, omega_ww)
        let [wg_b, ww_b, wg_s, ww_s] = cj.on_wheel; // d T_cww / d(...)
        let (kms, cms) = (motor.shaft_stiffness, motor.shaft_damping);
        // The contact torque on the wheel (Eqs. 3.2, 3.7, 3.10).
        let jww = wheel_inertia;
        jac[ww + v][ww] += ww_b / jww;
        jac[ww + v][wg] += wg_b / jww;
        jac[ww + v][ww + v] += ww_s / jww;
        jac[ww + v][wg + v] += wg_s / jww;
        // Eqs. 3.3, 3.8, 3.11
        let jwg = worm_inertia;
        jac[wg + v][ww] = ww_a / jwg;
        jac[wg + v][wg] = (-kms + wg_a) / jwg;
        jac[wg + v][em] = kms / jwg;
        jac[wg + v][ww + v] = ww_r / jwg;
        jac[wg + v][wg + v] = (-cms + wg_r) / jwg;
        jac[wg + v][em + v] = cms / jwg;
        // Eqs. 3.4, 3.9, 3.12
        let jem = motor.inertia;
        jac[em + v][wg] = kms / jem;
        jac[em + v][em] = -kms / jem;
        jac[em + v][wg + v] = cms / jem;
        jac[em + v][em + v] = (-cms - motor.damping) / jem;
    }
}

/// The column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, x_r, omega_sw, omega_ww, omega_wg, omega_em, v_r]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Eps {
    /// The parameters. Build with `new`: the contact and the cached reciprocals of the
    /// inertias are derived from them there, so changing them afterwards needs a new model.
    pub params: EpsParams,
    /// The worm drive contact derived from `params.worm_drive`.
    pub contact: WormContact,
    /// The inputs T_em, T_dr, F_r.
    pub inputs: Inputs,
    /// 1 / (J_sw, J_ww, J_wg, J_em, m_r), from `params` at construction (multiplying is cheaper
    /// than dividing in the right-hand side).
    inv_mass: [f64; 5],
}

impl Eps {
    const DRIVE: DriveLayout = DriveLayout {
        wheel: 1,
        worm: 2,
        motor: 3,
        velocity_offset: 5,
    };
    /// Number of state variables.
    pub const N: usize = 10;
    /// Index of the steering wheel angle theta_sw in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 10] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "x_r", "omega_sw", "omega_ww", "omega_wg", "omega_em", "v_r",
    ];

    /// The EPS with its parameters and inputs.
    pub fn new(params: EpsParams, inputs: Inputs) -> Self {
        let inv_mass = [
            1.0 / params.steering_wheel.inertia,
            1.0 / params.column.inertia,
            1.0 / params.worm.inertia,
            1.0 / params.motor.inertia,
            1.0 / params.rack.mass,
        ];
        Self {
            contact: WormContact::new(&params.worm_drive),
            params,
            inputs,
            inv_mass,
        }
    }
}

impl System<10> for Eps {
    fn state_names(&self) -> [&'static str; 10] {
        Self::STATE_NAMES
    }

    #[inline(always)]
    fn rhs(&self, t: f64, s: &[f64; 10], ds: &mut [f64; 10]) {
        let p = &self.params;
        let [th_sw, th_ww, th_wg, _, x_r, w_sw, w_ww, w_wg, w_em, v_r] = *s;
        let t_em = self.inputs.motor_torque.value(t);
        let t_dr = self.inputs.driver_torque.value(t);
        let f_r = self.inputs.rack_force.value(t);
        let tc = self.contact.torques(th_wg, th_ww, w_wg, w_ww);
        let torsion = p.torsion_bar.stiffness * (th_sw - th_ww);
        let shaft = Self::DRIVE.shaft_torque(&p.motor, s);
        let rack_stretch = p.rack.c_factor * th_ww - x_r; // C_f theta_ww - x_r
        ds[0] = w_sw;
        ds[1] = w_ww;
        ds[2] = w_wg;
        ds[3] = w_em;
        ds[4] = v_r;
        let inv = &self.inv_mass;
        // Eq. 3.1
        ds[5] = (-torsion - p.steering_wheel.damping * w_sw + t_dr) * inv[0];
        // Eq. 3.2: r_p C_f k_r (theta_ww - x_r / C_f) = r_p k_r (C_f theta_ww - x_r)
        ds[6] = (torsion - p.rack.pinion_radius * p.rack.stiffness * rack_stretch - p.column.damping * w_ww
            + tc.on_wheel)
            * inv[1];
        // Eqs. 3.3, 3.4
        Self::DRIVE.accelerations(&p.motor, s, shaft, tc.on_worm, t_em, inv[2], inv[3], ds);
        // Eq. 3.5
        ds[9] = (p.rack.stiffness * rack_stretch - p.rack.damping * v_r - f_r) * inv[4];
    }

    fn switch_times(&self) -> Vec<f64> {
        self.inputs.switch_times()
    }
}

impl Jacobian<10> for Eps {
    /// The derivatives of Eqs. 3.1 to 3.5 (the contact terms from [`WormContact::torques_with_jacobian`]).
    fn jacobian(&self, _t: f64, s: &[f64; 10], jac: &mut [[f64; 10]; 10]) {
        let p = &self.params;
        let (_, cj) = self.contact.torques_with_jacobian(s[2], s[1], s[7], s[6]);
        let ktb = p.torsion_bar.stiffness;
        let (kr, cf, rp) = (p.rack.stiffness, p.rack.c_factor, p.rack.pinion_radius);
        *jac = [[0.0; 10]; 10];
        for i in 0..5 {
            jac[i][i + 5] = 1.0; // d theta / dt = omega
        }
        // Eq. 3.1
        let jsw = p.steering_wheel.inertia;
        jac[5][0] = -ktb / jsw;
        jac[5][1] = ktb / jsw;
        jac[5][5] = -p.steering_wheel.damping / jsw;
        // Eq. 3.2 (the contact's terms are added below)
        let jww = p.column.inertia;
        jac[6][0] = ktb / jww;
        jac[6][1] = (-ktb - rp * kr * cf) / jww;
        jac[6][4] = rp * kr / jww;
        jac[6][6] = -p.column.damping / jww;
        // Eqs. 3.3, 3.4 and the contact's terms of Eq. 3.2
        Self::DRIVE.jacobian_rows(&p.motor, (jww, p.worm.inertia), &cj, jac);
        // Eq. 3.5
        let m = p.rack.mass;
        jac[9][1] = kr * cf / m;
        jac[9][4] = -kr / m;
        jac[9][9] = -p.rack.damping / m;
    }

    fn time_derivative(&self, t: f64, _s: &[f64; 10], dfdt: &mut [f64; 10]) {
        let p = &self.params;
        *dfdt = [0.0; 10];
        dfdt[5] = self.inputs.driver_torque.derivative(t) / p.steering_wheel.inertia; // Eq. 3.1
        dfdt[8] = self.inputs.motor_torque.derivative(t) / p.motor.inertia; // Eq. 3.4
        dfdt[9] = -self.inputs.rack_force.derivative(t) / p.rack.mass; // Eq. 3.5
    }
}

impl EnergyAudit<10> for Eps {
    fn stored_energy(&self, s: &[f64; 10]) -> f64 {
        let p = &self.params;
        let [th_sw, th_ww, th_wg, th_em, x_r, w_sw, w_ww, w_wg, w_em, v_r] = *s;
        let kinetic = 0.5
            * (p.steering_wheel.inertia * w_sw * w_sw
                + p.column.inertia * w_ww * w_ww
                + p.worm.inertia * w_wg * w_wg
                + p.motor.inertia * w_em * w_em
                + p.rack.mass * v_r * v_r);
        let stretch = p.rack.c_factor * th_ww - x_r;
        let potential = 0.5 * p.torsion_bar.stiffness * (th_sw - th_ww).powi(2)
            + 0.5 * p.motor.shaft_stiffness * (th_em - th_wg).powi(2)
            + 0.5 * p.rack.stiffness * stretch * stretch
            + self.contact.stored_energy(th_wg, th_ww);
        kinetic + potential
    }

    fn input_power(&self, t: f64, s: &[f64; 10]) -> f64 {
        self.inputs.motor_torque.value(t) * s[8] + self.inputs.driver_torque.value(t) * s[5]
            - self.inputs.rack_force.value(t) * s[9]
    }

    fn dissipated_power(&self, s: &[f64; 10]) -> f64 {
        let p = &self.params;
        let [_, th_ww, th_wg, _, _, w_sw, w_ww, w_wg, w_em, v_r] = *s;
        p.steering_wheel.damping * w_sw * w_sw
            + p.column.damping * w_ww * w_ww
            + p.motor.shaft_damping * (w_em - w_wg).powi(2)
            + p.motor.damping * w_em * w_em
            + p.rack.damping * v_r * v_r
            + self.contact.friction_power(th_wg, th_ww, w_wg, w_ww)
    }

    fn coupling_power(&self, s: &[f64; 10]) -> f64 {
        // Eq. 3.2 uses r_p where energy conservation needs C_f: the difference does work.
        let p = &self.params;
        (p.rack.c_factor - p.rack.pinion_radius) * p.rack.stiffness * (p.rack.c_factor * s[1] - s[4]) * s[6]
    }
}

/// The SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9).
///
/// State: `[theta_sw, theta_ww, theta_wg, theta_em, omega_sw, omega_ww, omega_wg, omega_em]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Hwa {
    /// The parameters. Build with `new`: the contact and the cached reciprocals of the
    /// inertias are derived from them there, so changing them afterwards needs a new model.
    pub params: HwaParams,
    /// The worm drive contact derived from `params.worm_drive`.
    pub contact: WormContact,
    /// The inputs T_em' and T_dr (F_r does not act on the HWA).
    pub inputs: Inputs,
    /// 1 / (J_sw, J_ww, J_wg, J_em), from `params` at construction.
    inv_mass: [f64; 4],
}

impl Hwa {
    const DRIVE: DriveLayout = DriveLayout {
        wheel: 1,
        worm: 2,
        motor: 3,
        velocity_offset: 4,
    };
    /// Number of state variables.
    pub const N: usize = 8;
    /// Index of the steering wheel angle theta_sw' in the state.
    pub const STEERING_WHEEL_ANGLE: usize = 0;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 8] = [
        "theta_sw", "theta_ww", "theta_wg", "theta_em", "omega_sw", "omega_ww", "omega_wg", "omega_em",
    ];

    /// The HWA with its parameters and inputs.
    pub fn new(params: HwaParams, inputs: Inputs) -> Self {
        let inv_mass = [
            1.0 / params.steering_wheel.inertia,
            1.0 / params.column.inertia,
            1.0 / params.worm.inertia,
            1.0 / params.motor.inertia,
        ];
        Self {
            contact: WormContact::new(&params.worm_drive),
            params,
            inputs,
            inv_mass,
        }
    }
}

impl System<8> for Hwa {
    fn state_names(&self) -> [&'static str; 8] {
        Self::STATE_NAMES
    }

    #[inline(always)]
    fn rhs(&self, t: f64, s: &[f64; 8], ds: &mut [f64; 8]) {
        let p = &self.params;
        let [th_sw, th_ww, th_wg, _, w_sw, w_ww, w_wg, w_em] = *s;
        let t_em = self.inputs.motor_torque.value(t);
        let t_dr = self.inputs.driver_torque.value(t);
        let tc = self.contact.torques(th_wg, th_ww, w_wg, w_ww);
        let torsion = p.torsion_bar.stiffness * (th_sw - th_ww);
        let shaft = Self::DRIVE.shaft_torque(&p.motor, s);
        ds[0] = w_sw;
        ds[1] = w_ww;
        ds[2] = w_wg;
        ds[3] = w_em;
        let inv = &self.inv_mass;
        // Eq. 3.6
        ds[4] = (-torsion - p.steering_wheel.damping * w_sw + t_dr) * inv[0];
        // Eq. 3.7 (no rack coupling: no mechanical link to the road)
        ds[5] = (torsion - p.column.damping * w_ww + tc.on_wheel) * inv[1];
        // Eqs. 3.8, 3.9
        Self::DRIVE.accelerations(&p.motor, s, shaft, tc.on_worm, t_em, inv[2], inv[3], ds);
    }

    fn switch_times(&self) -> Vec<f64> {
        self.inputs.switch_times()
    }
}

impl Jacobian<8> for Hwa {
    /// The derivatives of Eqs. 3.6 to 3.9.
    fn jacobian(&self, _t: f64, s: &[f64; 8], jac: &mut [[f64; 8]; 8]) {
        let p = &self.params;
        let (_, cj) = self.contact.torques_with_jacobian(s[2], s[1], s[6], s[5]);
        let ktb = p.torsion_bar.stiffness;
        *jac = [[0.0; 8]; 8];
        for i in 0..4 {
            jac[i][i + 4] = 1.0;
        }
        // Eq. 3.6
        let jsw = p.steering_wheel.inertia;
        jac[4][0] = -ktb / jsw;
        jac[4][1] = ktb / jsw;
        jac[4][4] = -p.steering_wheel.damping / jsw;
        // Eq. 3.7 (the contact's terms are added below)
        let jww = p.column.inertia;
        jac[5][0] = ktb / jww;
        jac[5][1] = -ktb / jww;
        jac[5][5] = -p.column.damping / jww;
        // Eqs. 3.8, 3.9 and the contact's terms of Eq. 3.7
        Self::DRIVE.jacobian_rows(&p.motor, (jww, p.worm.inertia), &cj, jac);
    }

    fn time_derivative(&self, t: f64, _s: &[f64; 8], dfdt: &mut [f64; 8]) {
        let p = &self.params;
        *dfdt = [0.0; 8];
        dfdt[4] = self.inputs.driver_torque.derivative(t) / p.steering_wheel.inertia; // Eq. 3.6
        dfdt[7] = self.inputs.motor_torque.derivative(t) / p.motor.inertia; // Eq. 3.9
    }
}

impl EnergyAudit<8> for Hwa {
    fn stored_energy(&self, s: &[f64; 8]) -> f64 {
        let p = &self.params;
        let [th_sw, th_ww, th_wg, th_em, w_sw, w_ww, w_wg, w_em] = *s;
        0.5 * (p.steering_wheel.inertia * w_sw * w_sw
            + p.column.inertia * w_ww * w_ww
            + p.worm.inertia * w_wg * w_wg
            + p.motor.inertia * w_em * w_em)
            + 0.5 * p.torsion_bar.stiffness * (th_sw - th_ww).powi(2)
            + 0.5 * p.motor.shaft_stiffness * (th_em - th_wg).powi(2)
            + self.contact.stored_energy(th_wg, th_ww)
    }

    fn input_power(&self, t: f64, s: &[f64; 8]) -> f64 {
        self.inputs.motor_torque.value(t) * s[7] + self.inputs.driver_torque.value(t) * s[4]
    }

    fn dissipated_power(&self, s: &[f64; 8]) -> f64 {
        let p = &self.params;
        let [_, th_ww, th_wg, _, w_sw, w_ww, w_wg, w_em] = *s;
        p.steering_wheel.damping * w_sw * w_sw
            + p.column.damping * w_ww * w_ww
            + p.motor.shaft_damping * (w_em - w_wg).powi(2)
            + p.motor.damping * w_em * w_em
            + self.contact.friction_power(th_wg, th_ww, w_wg, w_ww)
    }
}

/// The SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13).
///
/// State: `[theta_ww, theta_wg, theta_em, x_r, omega_ww, omega_wg, omega_em, v_r]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rwa {
    /// The parameters. Build with `new`: the contact and the cached reciprocals of the
    /// inertias are derived from them there, so changing them afterwards needs a new model.
    pub params: RwaParams,
    /// The worm drive contact derived from `params.worm_drive`.
    pub contact: WormContact,
    /// The inputs T_em'' and F_r (T_dr does not act on the RWA).
    pub inputs: Inputs,
    /// 1 / (J_ww, J_wg, J_em, m_r), from `params` at construction.
    inv_mass: [f64; 4],
}

impl Rwa {
    const DRIVE: DriveLayout = DriveLayout {
        wheel: 0,
        worm: 1,
        motor: 2,
        velocity_offset: 4,
    };
    /// Number of state variables.
    pub const N: usize = 8;
    /// Names of the state variables.
    pub const STATE_NAMES: [&'static str; 8] = [
        "theta_ww", "theta_wg", "theta_em", "x_r", "omega_ww", "omega_wg", "omega_em", "v_r",
    ];

    /// The RWA with its parameters and inputs.
    pub fn new(params: RwaParams, inputs: Inputs) -> Self {
        let inv_mass = [
            1.0 / params.column.inertia,
            1.0 / params.worm.inertia,
            1.0 / params.motor.inertia,
            1.0 / params.rack.mass,
        ];
        Self {
            contact: WormContact::new(&params.worm_drive),
            params,
            inputs,
            inv_mass,
        }
    }
}

impl System<8> for Rwa {
    fn state_names(&self) -> [&'static str; 8] {
        Self::STATE_NAMES
    }

    #[inline(always)]
    fn rhs(&self, t: f64, s: &[f64; 8], ds: &mut [f64; 8]) {
        let p = &self.params;
        let [th_ww, th_wg, _, x_r, w_ww, w_wg, w_em, v_r] = *s;
        let t_em = self.inputs.motor_torque.value(t);
        let f_r = self.inputs.rack_force.value(t);
        let tc = self.contact.torques(th_wg, th_ww, w_wg, w_ww);
        let shaft = Self::DRIVE.shaft_torque(&p.motor, s);
        let rack_stretch = p.rack.c_factor * th_ww - x_r;
        ds[0] = w_ww;
        ds[1] = w_wg;
        ds[2] = w_em;
        ds[3] = v_r;
        let inv = &self.inv_mass;
        // Eq. 3.10
        ds[4] =
            (-p.rack.pinion_radius * p.rack.stiffness * rack_stretch - p.column.damping * w_ww + tc.on_wheel) * inv[0];
        // Eqs. 3.11, 3.12
        Self::DRIVE.accelerations(&p.motor, s, shaft, tc.on_worm, t_em, inv[1], inv[2], ds);
        // Eq. 3.13
        ds[7] = (p.rack.stiffness * rack_stretch - p.rack.damping * v_r - f_r) * inv[3];
    }

    fn switch_times(&self) -> Vec<f64> {
        self.inputs.switch_times()
    }
}

impl Jacobian<8> for Rwa {
    /// The derivatives of Eqs. 3.10 to 3.13.
    fn jacobian(&self, _t: f64, s: &[f64; 8], jac: &mut [[f64; 8]; 8]) {
        let p = &self.params;
        let (_, cj) = self.contact.torques_with_jacobian(s[1], s[0], s[5], s[4]);
        let (kr, cf, rp) = (p.rack.stiffness, p.rack.c_factor, p.rack.pinion_radius);
        *jac = [[0.0; 8]; 8];
        for i in 0..4 {
            jac[i][i + 4] = 1.0;
        }
        // Eq. 3.10 (the contact's terms are added below)
        let jww = p.column.inertia;
        jac[4][0] = -rp * kr * cf / jww;
        jac[4][3] = rp * kr / jww;
        jac[4][4] = -p.column.damping / jww;
        // Eqs. 3.11, 3.12 and the contact's terms of Eq. 3.10
        Self::DRIVE.jacobian_rows(&p.motor, (jww, p.worm.inertia), &cj, jac);
        // Eq. 3.13
        let m = p.rack.mass;
        jac[7][0] = kr * cf / m;
        jac[7][3] = -kr / m;
        jac[7][7] = -p.rack.damping / m;
    }

    fn time_derivative(&self, t: f64, _s: &[f64; 8], dfdt: &mut [f64; 8]) {
        let p = &self.params;
        *dfdt = [0.0; 8];
        dfdt[6] = self.inputs.motor_torque.derivative(t) / p.motor.inertia; // Eq. 3.12
        dfdt[7] = -self.inputs.rack_force.derivative(t) / p.rack.mass; // Eq. 3.13
    }
}

impl EnergyAudit<8> for Rwa {
    fn stored_energy(&self, s: &[f64; 8]) -> f64 {
        let p = &self.params;
        let [th_ww, th_wg, th_em, x_r, w_ww, w_wg, w_em, v_r] = *s;
        let stretch = p.rack.c_factor * th_ww - x_r;
        0.5 * (p.column.inertia * w_ww * w_ww
            + p.worm.inertia * w_wg * w_wg
            + p.motor.inertia * w_em * w_em
            + p.rack.mass * v_r * v_r)
            + 0.5 * p.motor.shaft_stiffness * (th_em - th_wg).powi(2)
            + 0.5 * p.rack.stiffness * stretch * stretch
            + self.contact.stored_energy(th_wg, th_ww)
    }

    fn input_power(&self, t: f64, s: &[f64; 8]) -> f64 {
        self.inputs.motor_torque.value(t) * s[6] - self.inputs.rack_force.value(t) * s[7]
    }

    fn dissipated_power(&self, s: &[f64; 8]) -> f64 {
        let p = &self.params;
        let [th_ww, th_wg, _, _, w_ww, w_wg, w_em, v_r] = *s;
        p.column.damping * w_ww * w_ww
            + p.motor.shaft_damping * (w_em - w_wg).powi(2)
            + p.motor.damping * w_em * w_em
            + p.rack.damping * v_r * v_r
            + self.contact.friction_power(th_wg, th_ww, w_wg, w_ww)
    }

    fn coupling_power(&self, s: &[f64; 8]) -> f64 {
        let p = &self.params;
        (p.rack.c_factor - p.rack.pinion_radius) * p.rack.stiffness * (p.rack.c_factor * s[0] - s[3]) * s[4]
    }
}
