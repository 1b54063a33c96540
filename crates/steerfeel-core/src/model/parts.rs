//! The physical parts the three models are made of, each placing its rows ([`super::rows`], the
//! one definition of each equation's terms) on its degrees of freedom of a host model's state,
//! with their Jacobian, its stored energy, the power it dissipates and the power its input port
//! delivers.
//!
//! A model (see [`super`]) adds its parts' forces into one array `f` indexed by degree of freedom
//! (the index of its angle or position in the state), then divides by the inertias:
//! `d(rate_i)/dt = f_i / J_i`. Parts are added in a fixed order (hand wheel, rack, column damping,
//! drive), so each sum is formed as the paper writes it.

use crate::model::friction::TanhFriction;
use crate::model::rows::{ColumnRows, HandWheelRows, MotorShaftRows, RackRows};
use crate::model::worm::WormContact;
use crate::params::{Column, Motor, Rack, SteeringWheel, TorsionBar, WormDrive};
use crate::ports::{Port, PortValues};

/// One physical part: its rows of a model of `N` states with inputs `U`.
pub(crate) trait Part<const N: usize, U: PortValues> {
    /// Adds the part's generalised forces [N m or N] into `f` (indexed by degree of freedom).
    fn forces(&self, x: &[f64; N], u: &U, f: &mut [f64; N]);
    /// Adds `d f_i / d x_j` of those forces into `jf` (row: degree of freedom, column: state).
    fn force_jacobian(&self, x: &[f64; N], jf: &mut [[f64; N]; N]);
    /// Adds `d f_i / du du/dt` for the inputs' slopes `du` into `f`.
    fn input_rate(&self, _du: &U, _f: &mut [f64; N]) {}
    /// Potential energy stored in the part's springs and contacts [J] (0 at the preloaded rest).
    fn potential_energy(&self, x: &[f64; N]) -> f64;
    /// Power dissipated by the part's dampers and friction (>= 0) [W].
    fn dissipated_power(&self, x: &[f64; N]) -> f64;
    /// Power delivered by the part's input port [W].
    fn input_power(&self, _x: &[f64; N], _u: &U) -> f64 {
        0.0
    }
    /// Power of its non-conservative couplings that are not dissipation [W].
    fn coupling_power(&self, _x: &[f64; N]) -> f64 {
        0.0
    }
    /// Writes the rates of the part's internal states (states after the positions and rates,
    /// such as the LuGre bristle deflection) into `dx`; a part without any writes nothing.
    #[inline(always)]
    fn internal_rates(&self, _x: &[f64; N], _dx: &mut [f64; N]) {}
    /// Writes the Jacobian rows of those internal states into `jac`.
    fn internal_jacobian(&self, _x: &[f64; N], _jac: &mut [[f64; N]; N]) {}
}

/// The value at `port` (0 where a model has no such port; a part is only built into models that
/// have the ports it reads).
#[inline(always)]
pub(crate) fn port<U: PortValues>(u: &U, port: Port) -> f64 {
    u.get(port).unwrap_or(0.0)
}

/// The steering wheel and the torsion bar: Eq. 3.1 / 3.6, and the torsion bar torque
/// `k_tb (theta_sw - theta_ww)` on the column in Eqs. 3.2 / 3.7.
///
/// `SW` and `WW` are the state indices of theta_sw and theta_ww, `V` the offset from an angle to
/// its rate: constants, so every index is known when the model is compiled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HandWheel<const SW: usize, const WW: usize, const V: usize> {
    pub wheel: SteeringWheel,
    pub bar: TorsionBar,
}

impl<const SW: usize, const WW: usize, const V: usize> HandWheel<SW, WW, V> {
    /// The torsion bar torque `k_tb (theta_sw - theta_ww)` at the state `x` [N m].
    #[inline(always)]
    pub fn torsion_bar_torque(&self, x: &[f64]) -> f64 {
        HandWheelRows::new(&self.wheel, &self.bar).torsion_bar_torque(x[SW] - x[WW])
    }
}

impl<const N: usize, U: PortValues, const SW: usize, const WW: usize, const V: usize> Part<N, U>
    for HandWheel<SW, WW, V>
{
    #[inline(always)]
    fn forces(&self, x: &[f64; N], u: &U, f: &mut [f64; N]) {
        let (sw, ww) = (SW, WW);
        let t =
            HandWheelRows::new(&self.wheel, &self.bar).torques(x[sw] - x[ww], x[sw + V], port(u, Port::DriverTorque));
        f[sw] = t.on_wheel; // Eq. 3.1 / 3.6
        f[ww] += t.on_column; // Eq. 3.2 / 3.7
    }

    fn force_jacobian(&self, _x: &[f64; N], jf: &mut [[f64; N]; N]) {
        let (sw, ww, k) = (SW, WW, self.bar.stiffness);
        jf[sw][sw] -= k;
        jf[sw][ww] += k;
        jf[sw][sw + V] -= self.wheel.damping;
        jf[ww][sw] += k;
        jf[ww][ww] -= k;
    }

    fn input_rate(&self, du: &U, f: &mut [f64; N]) {
        f[SW] += port(du, Port::DriverTorque);
    }

    fn potential_energy(&self, x: &[f64; N]) -> f64 {
        spring_energy(self.bar.stiffness, x[SW] - x[WW])
    }

    fn dissipated_power(&self, x: &[f64; N]) -> f64 {
        let w = x[SW + V];
        self.wheel.damping * w * w
    }

    fn input_power(&self, x: &[f64; N], u: &U) -> f64 {
        port(u, Port::DriverTorque) * x[SW + V]
    }
}

/// The rack and pinion: Eq. 3.5 / 3.13 on the rack, and the rack's torque
/// `r_p C_f k_r (theta_ww - x_r / C_f) = r_p k_r (C_f theta_ww - x_r)` on the column in
/// Eqs. 3.2 / 3.10.
///
/// `WW` and `XR` are the state indices of theta_ww and x_r, `V` the offset to their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RackLink<const WW: usize, const XR: usize, const V: usize> {
    pub rack: Rack,
}

impl<const WW: usize, const XR: usize, const V: usize> RackLink<WW, XR, V> {
    /// The rack's stretch `C_f theta_ww - x_r` [m].
    #[inline(always)]
    fn stretch<const N: usize>(&self, x: &[f64; N]) -> f64 {
        self.rack.c_factor * x[WW] - x[XR]
    }
}

impl<const N: usize, U: PortValues, const WW: usize, const XR: usize, const V: usize> Part<N, U>
    for RackLink<WW, XR, V>
{
    #[inline(always)]
    fn forces(&self, x: &[f64; N], u: &U, f: &mut [f64; N]) {
        let r = RackRows::new(&self.rack).forces(self.stretch(x), x[XR + V], port(u, Port::RackForce));
        f[WW] += r.on_column; // Eq. 3.2 / 3.10
        f[XR] = r.on_rack; // Eq. 3.5 / 3.13
    }

    fn force_jacobian(&self, _x: &[f64; N], jf: &mut [[f64; N]; N]) {
        let (ww, xr, r) = (WW, XR, &self.rack);
        jf[ww][ww] -= r.pinion_radius * r.stiffness * r.c_factor;
        jf[ww][xr] += r.pinion_radius * r.stiffness;
        jf[xr][ww] += r.stiffness * r.c_factor;
        jf[xr][xr] -= r.stiffness;
        jf[xr][xr + V] -= r.damping;
    }

    fn input_rate(&self, du: &U, f: &mut [f64; N]) {
        f[XR] -= port(du, Port::RackForce);
    }

    fn potential_energy(&self, x: &[f64; N]) -> f64 {
        spring_energy(self.rack.stiffness, self.stretch(x))
    }

    fn dissipated_power(&self, x: &[f64; N]) -> f64 {
        let v = x[XR + V];
        self.rack.damping * v * v
    }

    fn input_power(&self, x: &[f64; N], u: &U) -> f64 {
        -port(u, Port::RackForce) * x[XR + V]
    }

    fn coupling_power(&self, x: &[f64; N]) -> f64 {
        // Eq. 3.2 uses r_p where energy conservation needs C_f: the difference does work.
        let r = &self.rack;
        (r.c_factor - r.pinion_radius) * r.stiffness * self.stretch(x) * x[WW + V]
    }
}

/// The column's viscous damping `- c_ww omega_ww` in Eqs. 3.2, 3.7 and 3.10.
///
/// `WW` is the state index of theta_ww, `V` the offset to its rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ColumnDamping<const WW: usize, const V: usize> {
    pub params: Column,
}

impl<const N: usize, U: PortValues, const WW: usize, const V: usize> Part<N, U> for ColumnDamping<WW, V> {
    #[inline(always)]
    fn forces(&self, x: &[f64; N], _u: &U, f: &mut [f64; N]) {
        // Eqs. 3.2, 3.7, 3.10: - c_ww omega_ww
        f[WW] += ColumnRows::new(&self.params).torque(x[WW + V]);
    }

    fn force_jacobian(&self, _x: &[f64; N], jf: &mut [[f64; N]; N]) {
        jf[WW][WW + V] -= self.params.damping;
    }

    fn potential_energy(&self, _x: &[f64; N]) -> f64 {
        0.0
    }

    fn dissipated_power(&self, x: &[f64; N]) -> f64 {
        let w = x[WW + V];
        self.params.damping * w * w
    }
}

/// The motor and its shaft onto the worm: Eq. 3.4 / 3.9 / 3.12 on the motor and the shaft
/// torque `k_ms (theta_em - theta_wg) + c_ms (omega_em - omega_wg)` of Eq. 3.3 / 3.8 / 3.11 on
/// the worm. The worm's other torque, the contact's, is [`WormMesh`]'s.
///
/// `WG` and `EM` are the state indices of theta_wg and theta_em, `V` the offset to their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MotorShaft<const WG: usize, const EM: usize, const V: usize> {
    pub motor: Motor,
}

impl<const N: usize, U: PortValues, const WG: usize, const EM: usize, const V: usize> Part<N, U>
    for MotorShaft<WG, EM, V>
{
    #[inline(always)]
    fn forces(&self, x: &[f64; N], u: &U, f: &mut [f64; N]) {
        let (wg, em, v) = (WG, EM, V);
        let t = MotorShaftRows::new(&self.motor).torques(
            x[em] - x[wg],
            x[em + v] - x[wg + v],
            x[em + v],
            port(u, Port::MotorTorque),
        );
        f[wg] = t.on_worm; // Eq. 3.3 / 3.8 / 3.11 (the contact's torque is added after)
        f[em] = t.on_motor; // Eq. 3.4 / 3.9 / 3.12
    }

    fn force_jacobian(&self, _x: &[f64; N], jf: &mut [[f64; N]; N]) {
        let (wg, em, v) = (WG, EM, V);
        let (kms, cms) = (self.motor.shaft_stiffness, self.motor.shaft_damping);
        // Eqs. 3.3, 3.8, 3.11
        jf[wg][wg] += -kms;
        jf[wg][em] += kms;
        jf[wg][wg + v] += -cms;
        jf[wg][em + v] += cms;
        // Eqs. 3.4, 3.9, 3.12
        jf[em][wg] += kms;
        jf[em][em] -= kms;
        jf[em][wg + v] += cms;
        jf[em][em + v] += -cms - self.motor.damping;
    }

    fn input_rate(&self, du: &U, f: &mut [f64; N]) {
        f[EM] += port(du, Port::MotorTorque);
    }

    fn potential_energy(&self, x: &[f64; N]) -> f64 {
        spring_energy(self.motor.shaft_stiffness, x[EM] - x[WG])
    }

    fn dissipated_power(&self, x: &[f64; N]) -> f64 {
        let (w_wg, w_em) = (x[WG + V], x[EM + V]);
        let slip = w_em - w_wg;
        self.motor.shaft_damping * slip * slip + self.motor.damping * w_em * w_em
    }

    fn input_power(&self, x: &[f64; N], u: &U) -> f64 {
        port(u, Port::MotorTorque) * x[EM + V]
    }
}

/// The worm drive contact between the worm and the worm wheel (Eqs. 3.16 to 3.28): T_cwg on the
/// worm in Eq. 3.3 / 3.8 / 3.11 and T_cww on the column in Eq. 3.2 / 3.7 / 3.10, with the
/// friction law `F`: [`TanhFriction`] (Eq. 3.26, the paper's) or [`crate::LuGreFriction`] (its
/// bristle deflection the model's last state).
///
/// `WW` and `WG` are the state indices of theta_ww and theta_wg, `V` the offset to their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WormMesh<const WW: usize, const WG: usize, const V: usize, F> {
    pub contact: WormContact,
    pub friction: F,
}

impl<const WW: usize, const WG: usize, const V: usize, F> WormMesh<WW, WG, V, F> {
    /// The part with its parameters; the contact is derived from `worm_drive` here, once.
    pub fn new(worm_drive: &WormDrive, friction: F) -> Self {
        Self {
            contact: WormContact::new(worm_drive),
            friction,
        }
    }

    /// The sliding velocity along the thread at `x` [m/s] (the velocity of Eq. 3.26).
    #[inline(always)]
    pub(crate) fn sliding_velocity<const N: usize>(&self, x: &[f64; N]) -> f64 {
        self.contact.sliding_velocity(x[WG + V], x[WW + V])
    }
}

impl<const N: usize, U: PortValues, const WW: usize, const WG: usize, const V: usize> Part<N, U>
    for WormMesh<WW, WG, V, TanhFriction>
{
    #[inline(always)]
    fn forces(&self, x: &[f64; N], _u: &U, f: &mut [f64; N]) {
        let (ww, wg, v) = (WW, WG, V);
        let tc = self.contact.torques(x[wg], x[ww], x[wg + v], x[ww + v]);
        // Eq. 3.2 / 3.7 / 3.10: + T_cww
        f[ww] += tc.on_wheel;
        // Eq. 3.3 / 3.8 / 3.11: + T_cwg
        f[wg] += tc.on_worm;
    }

    fn force_jacobian(&self, x: &[f64; N], jf: &mut [[f64; N]; N]) {
        let (ww, wg, v) = (WW, WG, V);
        let (_, cj) = self.contact.torques_with_jacobian(x[wg], x[ww], x[wg + v], x[ww + v]);
        let [wg_a, ww_a, wg_r, ww_r] = cj.on_worm; // d T_cwg / d(theta_wg, theta_ww, omega_wg, omega_ww)
        let [wg_b, ww_b, wg_s, ww_s] = cj.on_wheel; // d T_cww / d(...)
                                                    // T_cww on the column (Eqs. 3.2, 3.7, 3.10)
        jf[ww][ww] += ww_b;
        jf[ww][wg] += wg_b;
        jf[ww][ww + v] += ww_s;
        jf[ww][wg + v] += wg_s;
        // T_cwg on the worm (Eqs. 3.3, 3.8, 3.11)
        jf[wg][ww] += ww_a;
        jf[wg][wg] += wg_a;
        jf[wg][ww + v] += ww_r;
        jf[wg][wg + v] += wg_r;
    }

    fn potential_energy(&self, x: &[f64; N]) -> f64 {
        self.contact.stored_energy(x[WG], x[WW])
    }

    fn dissipated_power(&self, x: &[f64; N]) -> f64 {
        self.contact.friction_power(x[WG], x[WW], x[WG + V], x[WW + V])
    }
}

/// The energy `k d^2 / 2` of a linear spring of stiffness `k` at deflection `d` [J].
#[inline(always)]
fn spring_energy(stiffness: f64, deflection: f64) -> f64 {
    0.5 * stiffness * deflection * deflection
}

/// `dx/dt` from the summed forces: each angle or position moves with its rate, each rate with
/// its force over its inertia (`inv_inertia[i] = 1 / J_i`, one entry per degree of freedom).
#[inline(always)]
pub(crate) fn accelerations<const N: usize>(x: &[f64; N], f: &[f64; N], inv_inertia: &[f64], dx: &mut [f64; N]) {
    let dofs = inv_inertia.len();
    for i in 0..dofs {
        dx[i] = x[i + dofs];
        dx[i + dofs] = f[i] * inv_inertia[i];
    }
}

/// The state Jacobian from the forces' Jacobian `jf`: identity blocks for the kinematic rows,
/// `jf / J` for the dynamic ones.
pub(crate) fn jacobian_from_forces<const N: usize>(jf: &[[f64; N]; N], inv_inertia: &[f64], jac: &mut [[f64; N]; N]) {
    let dofs = inv_inertia.len();
    *jac = [[0.0; N]; N];
    for i in 0..dofs {
        jac[i][i + dofs] = 1.0; // d theta / dt = omega
        for j in 0..N {
            jac[i + dofs][j] = jf[i][j] * inv_inertia[i];
        }
    }
}

/// Kinetic energy `sum J_i rate_i^2 / 2` [J].
pub(crate) fn kinetic_energy<const N: usize>(x: &[f64; N], inertia: &[f64]) -> f64 {
    let dofs = inertia.len();
    0.5 * (0..dofs).map(|i| inertia[i] * x[i + dofs] * x[i + dofs]).sum::<f64>()
}

/// `1 / J_i` of each inertia.
pub(crate) fn reciprocals<const D: usize>(inertia: [f64; D]) -> [f64; D] {
    inertia.map(|j| 1.0 / j)
}
