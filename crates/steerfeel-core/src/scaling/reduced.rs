//! The reduced models of the prediction: the EPS and the HWA with the worm mesh and the motor
//! shaft rigid (`theta_em = theta_wg = N theta_ww`). What is left is the steering wheel on the
//! torsion bar, the column with the worm and the motor reflected to it, and (EPS) the rack on
//! its spring. Linear but for the flank friction, which enters as a drag torque on the column;
//! see [`super::predict_scaling`] (section 4) for the equations and why this is the level of detail needed.
//!
//! The linear part is discretised exactly, `x_(k+1) = e^(A h) x_k + Gamma_T T + Gamma_D D`
//! (the matrix exponential [`crate::expm`]), on a fixed step with the pulse's end on a
//! step boundary; the drag is held over each step and implicit in the column's rate.

use crate::linalg::expm;
use crate::model::worm::{saturating_tanh, WormContact};
use crate::params::{EpsParams, HwaParams, Motor, Rack};

/// Most degrees of freedom (the EPS: steering wheel, column, rack).
const DOFS: usize = 3;
/// Most states (angles, then rates).
const STATES: usize = 2 * DOFS;
/// The augmented matrix of the discretisation: the states and the two inputs (a smaller model's
/// padded with zeros, which leaves its exponential's leading block bit for bit as it is).
const AUGMENTED: usize = STATES + 2;

/// A reduced model, `M q'' = -C q' - K q + b N T_em - e_ww D`, `q = (theta_sw, theta_ww[, x_r])`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ReducedModel {
    /// Degrees of freedom (2: HWA, 3: EPS).
    dofs: usize,
    /// The state matrix `[[0, I], [-M^-1 K, -M^-1 C]]` (its leading `2 dofs` block).
    a: [[f64; STATES]; STATES],
    /// `dx/dt` per N m of motor torque.
    b_torque: [f64; STATES],
    /// `dx/dt` per N m of drag on the column.
    b_drag: [f64; STATES],
    /// The worm ratio N = r_ww / (r_wg tan gamma).
    n: f64,
    /// Motor-side inertia J_em + J_wg [kg m^2].
    j_motor: f64,
    /// Motor damping c_em [N m s/rad].
    c_motor: f64,
    /// `r_wg sin(gamma) cos(beta)`: the worm's torque per N of flank force F_C [m].
    flank_lever: f64,
    /// `r_wg mu_kmax cos(gamma)`: the worm's friction torque per N of normal force, saturated [m].
    friction_lever: f64,
    /// F_N0 = F_0 / sin(beta), the normal force of the preload [N].
    preload_normal: f64,
    /// `mu_kmax r_ww / sin(gamma)`: the saturated drag at the column per N of normal force [m].
    drag_per_normal: f64,
    /// `C r_ww / sin(gamma)`: the tanh law's sharpness in the column rate [s/rad] (Eq. 3.26 with
    /// the rigid mesh's sliding velocity `v = r_ww omega_ww / sin(gamma)`).
    sharpness: f64,
}

/// The exact discretisation of a reduced model over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Discrete {
    /// `e^(A h)` (its leading `2 dofs` block; zero outside).
    phi: [[f64; STATES]; STATES],
    /// `int_0^h e^(A s) ds b_T`.
    g_torque: [f64; STATES],
    /// `int_0^h e^(A s) ds b_D`.
    g_drag: [f64; STATES],
}

/// The steering wheel's inertia and damping, or the column's.
type Body = [f64; 2];

impl ReducedModel {
    /// The HWA reduced (Eqs. 3.6 to 3.9 with the mesh and the shaft rigid).
    pub fn hwa(p: &HwaParams) -> Self {
        Self::with_rack(p, None)
    }

    /// The EPS reduced (Eqs. 3.1 to 3.5 with the mesh and the shaft rigid): the HWA's reduction
    /// of its parts above the rack, with the rack.
    pub fn eps(p: &EpsParams) -> Self {
        Self::with_rack(&p.above_rack(), Some(&p.rack))
    }

    /// The reduced model of an HWA-like set, with `rack` on its column where there is one.
    fn with_rack(p: &HwaParams, rack: Option<&Rack>) -> Self {
        Self::new(
            [p.steering_wheel.inertia, p.steering_wheel.damping],
            p.torsion_bar.stiffness,
            [p.column.inertia, p.column.damping],
            p.worm.inertia,
            &p.motor,
            &WormContact::new(&p.worm_drive),
            rack,
        )
    }

    fn new(
        wheel: Body,
        k_tb: f64,
        column: Body,
        j_worm: f64,
        motor: &Motor,
        contact: &WormContact,
        rack: Option<&Rack>,
    ) -> Self {
        let n = contact.ratio();
        let j_motor = motor.inertia + j_worm;
        let dofs = if rack.is_some() { 3 } else { 2 };
        // Eqs. 3.2 + N (3.3 + 3.4) with theta_em = theta_wg = N theta_ww: the column carries
        // N^2 J_m and N^2 c_em, the motor torque enters as N T_em.
        let j_col = column[0] + n * n * j_motor;
        let mut mass = [wheel[0], j_col, 1.0];
        let mut damping = [wheel[1], column[1] + n * n * motor.damping, 0.0];
        // Eqs. 3.1 / 3.6 and the torsion term of 3.2 / 3.7.
        let mut stiffness = [[0.0; DOFS]; DOFS];
        stiffness[0][0] = k_tb;
        stiffness[0][1] = -k_tb;
        stiffness[1][0] = -k_tb;
        stiffness[1][1] = k_tb;
        if let Some(r) = rack {
            // Eq. 3.2: - r_p k_r (C_f theta_ww - x_r); Eq. 3.5: k_r (C_f theta_ww - x_r) - c_r v_r.
            mass[2] = r.mass;
            damping[2] = r.damping;
            stiffness[1][1] += r.pinion_radius * r.stiffness * r.c_factor;
            stiffness[1][2] = -r.pinion_radius * r.stiffness;
            stiffness[2][1] = -r.stiffness * r.c_factor;
            stiffness[2][2] = r.stiffness;
        }
        let mut a = [[0.0; STATES]; STATES];
        for i in 0..dofs {
            a[i][dofs + i] = 1.0;
            for j in 0..dofs {
                a[dofs + i][j] = -stiffness[i][j] / mass[i];
            }
            a[dofs + i][dofs + i] = -damping[i] / mass[i];
        }
        let mut b_torque = [0.0; STATES];
        let mut b_drag = [0.0; STATES];
        b_torque[dofs + 1] = n / j_col;
        b_drag[dofs + 1] = -1.0 / j_col;
        let (sg, cg, cb) = (contact.sin_gamma(), contact.cos_gamma(), contact.cos_beta());
        let r_wg = contact.worm_radius();
        Self {
            dofs,
            a,
            b_torque,
            b_drag,
            n,
            j_motor,
            c_motor: motor.damping,
            flank_lever: r_wg * sg * cb,
            friction_lever: r_wg * contact.friction_max() * cg,
            preload_normal: contact.preload_normal_force(),
            drag_per_normal: contact.friction_max() * contact.wheel_radius() / sg,
            sharpness: contact.friction_sharpness() * contact.wheel_radius() / sg,
        }
    }

    /// The exact discretisation over a step of `h` seconds: the exponential of the augmented
    /// matrix `[[A h, b_T h, b_D h], [0, 0, 0]]`, whose last two columns are the input gains.
    pub fn discretise(&self, h: f64) -> Discrete {
        let s = 2 * self.dofs;
        let mut aug = [[0.0; AUGMENTED]; AUGMENTED];
        for (row, ((a, bt), bd)) in aug
            .iter_mut()
            .zip(self.a.iter().zip(&self.b_torque).zip(&self.b_drag))
            .take(s)
        {
            for (v, a) in row.iter_mut().zip(a).take(s) {
                *v = a * h;
            }
            row[s] = bt * h;
            row[s + 1] = bd * h;
        }
        let e = expm(&aug);
        let mut d = Discrete {
            phi: [[0.0; STATES]; STATES],
            g_torque: [0.0; STATES],
            g_drag: [0.0; STATES],
        };
        for (i, row) in e.iter().enumerate().take(s) {
            d.phi[i][..s].copy_from_slice(&row[..s]);
            d.g_torque[i] = row[s];
            d.g_drag[i] = row[s + 1];
        }
        d
    }

    /// The largest drag the flank friction can put on the column [N m], `mu_kmax F_N r_ww /
    /// sin(gamma)` (the generalised force of Eqs. 3.24, 3.25 on theta_ww with the mesh rigid),
    /// in state `x` under the motor torque `torque`, with the drag `drag` acting and the friction
    /// law at `tanh(C v) = slip`.
    ///
    /// F_C from the motor side's balance (Eqs. 3.3, 3.4 with the shaft rigid, Eq. 3.24 in 3.27):
    /// `r_wg (F_C sin(gamma) cos(beta) + mu(v) F_N cos(gamma)) = G`, with `G = T_em - N J_m
    /// omega_ww' - N c_em omega_ww` the torque the motor side passes into the mesh and `F_N =
    /// max(|F_C|, F_N0)` (Eqs. 3.18, 3.19, 3.22, 3.23): one flank carrying, or both.
    fn drag_capacity(&self, x: &[f64; STATES], torque: f64, drag: f64, slip: f64) -> f64 {
        let col = self.dofs + 1;
        let accel = self.a[col].iter().zip(x).map(|(a, x)| a * x).sum::<f64>()
            + self.b_torque[col] * torque
            + self.b_drag[col] * drag;
        let into_mesh = torque - self.n * (self.j_motor * accel + self.c_motor * x[col]);
        let (a, b, f0) = (self.flank_lever, self.friction_lever * slip, self.preload_normal);
        let flank = if into_mesh >= (a + b) * f0 {
            into_mesh / (a + b) // F_C >= F_N0: the driving flank alone
        } else if into_mesh <= -(a - b) * f0 {
            into_mesh / (a - b) // F_C <= -F_N0: the other flank alone
        } else {
            (into_mesh - b * f0) / a // both flanks, F_N = F_N0
        };
        self.drag_per_normal * flank.abs().max(f0)
    }
}

/// One run of a reduced model under a pulse, from rest, advanced step by step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ReducedRun {
    /// `(q, q')`.
    x: [f64; STATES],
    /// The drag over the last step [N m].
    drag: f64,
    /// `tanh(C v)` over the last step (the friction law's state, -1 to 1).
    slip: f64,
    /// The pulse amplitude [N m].
    amplitude: f64,
}

impl ReducedRun {
    /// At rest, under a pulse of `amplitude`.
    pub fn new(amplitude: f64) -> Self {
        Self {
            x: [0.0; STATES],
            drag: 0.0,
            slip: 0.0,
            amplitude,
        }
    }

    /// One step with its discretisation, the pulse on or off.
    ///
    /// The drag D is held over the step and implicit in the column's rate at its end:
    /// `D = D_max tanh(C' omega_end)` with `omega_end = omega_free - g D` (`omega_free` the rate
    /// without drag, `g` the rate one N m of drag takes off over the step), one monotone equation
    /// in D: it stays stable however sharp the tanh law, and lets friction hold the column.
    pub fn step(&mut self, model: &ReducedModel, d: &Discrete, pulse_on: bool) {
        let torque = if pulse_on { self.amplitude } else { 0.0 };
        let capacity = model.drag_capacity(&self.x, torque, self.drag, self.slip);
        let col = model.dofs + 1;
        // Fixed-size loops (the unused rows and columns are zero), which the compiler unrolls.
        let mut next = [0.0; STATES];
        for (v, (row, g)) in next.iter_mut().zip(d.phi.iter().zip(&d.g_torque)) {
            let mut acc = g * torque;
            for (p, x) in row.iter().zip(&self.x) {
                acc += p * x;
            }
            *v = acc;
        }
        let drag = implicit_drag(capacity, model.sharpness, next[col], -d.g_drag[col], self.drag);
        for (v, g) in next.iter_mut().zip(&d.g_drag) {
            *v += g * drag;
        }
        self.x = next;
        self.slip = if capacity > 0.0 { drag / capacity } else { 0.0 };
        self.drag = drag;
    }

    /// The steering wheel angle [rad].
    #[cfg(test)]
    pub fn angle(&self) -> f64 {
        self.x[0]
    }

    /// The steering wheel angle a fraction `u` of the way from this run's state to `after`, one
    /// step `h` later: the cubic Hermite interpolant of the angle and its rate.
    pub fn interpolate(&self, model: &ReducedModel, after: &ReducedRun, u: f64, h: f64) -> f64 {
        let rate = model.dofs; // omega_sw follows the angles
        let (p0, p1) = (self.x[0], after.x[0]);
        let (m0, m1) = (self.x[rate] * h, after.x[rate] * h);
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * p0 + (u3 - 2.0 * u2 + u) * m0 + (3.0 * u2 - 2.0 * u3) * p1 + (u3 - u2) * m1
    }
}

/// Where [`saturating_tanh`] is exactly +-1.
const SATURATED: f64 = 19.1;

/// The root D of `D - cap tanh(k (w - g D)) = 0` in `[-cap, cap]` (`g >= 0`, `k > 0`): the
/// function increases with D, so Newton's method kept inside a shrinking bracket converges.
fn implicit_drag(cap: f64, k: f64, w: f64, g: f64, guess: f64) -> f64 {
    if cap == 0.0 {
        return 0.0;
    }
    // Sliding on through the step (the tanh saturated even at the full drag): the full drag.
    if k * (w - g * cap) > SATURATED {
        return cap;
    }
    if k * (w + g * cap) < -SATURATED {
        return -cap;
    }
    let (mut lo, mut hi) = (-cap, cap);
    let mut d = guess.clamp(lo, hi);
    for _ in 0..60 {
        let th = saturating_tanh(k * (w - g * d));
        let value = d - cap * th;
        if value == 0.0 {
            return d;
        }
        if value > 0.0 {
            hi = d;
        } else {
            lo = d;
        }
        let slope = 1.0 + cap * k * g * (1.0 - th * th);
        let mut next = d - value / slope;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - d).abs() <= 1e-10 * cap {
            return next;
        }
        d = next;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{EpsParams, HwaParams};

    /// Runs `model` under a pulse of `amplitude` for `duration`, then free to `t_end`, on steps of
    /// 1 ms; the steering wheel angle at the end.
    fn run(model: &ReducedModel, amplitude: f64, duration: f64, t_end: f64) -> f64 {
        let h = 1e-3;
        let d = model.discretise(h);
        let mut r = ReducedRun::new(amplitude);
        let pulse = (duration / h).round() as usize;
        for k in 0..(t_end / h).round() as usize {
            r.step(model, &d, k < pulse);
        }
        r.angle()
    }

    /// Without friction the reduced models are linear and settle where the rigid body does: the
    /// impulse `A tau` through the ratio N over the total damping (Eq. R3 of `predict_scaling`'s documentation).
    #[test]
    fn frictionless_models_settle_at_n_a_tau_over_c() {
        let mut eps = EpsParams::default();
        eps.worm_drive.friction_max = 0.0;
        let mut hwa = HwaParams::default();
        hwa.worm_drive.friction_max = 0.0;
        let n = WormContact::new(&eps.worm_drive).ratio();
        let c_hwa = hwa.steering_wheel.damping + hwa.column.damping + n * n * hwa.motor.damping;
        let r = &eps.rack;
        let c_eps = c_hwa + r.pinion_radius * r.c_factor * r.damping;
        let (a, tau) = (4.5, 0.125);
        let got_hwa = run(&ReducedModel::hwa(&hwa), a, tau, 40.0);
        let got_eps = run(&ReducedModel::eps(&eps), a, tau, 40.0);
        assert!((got_hwa / (n * a * tau / c_hwa) - 1.0).abs() < 1e-9, "HWA {got_hwa}");
        assert!((got_eps / (n * a * tau / c_eps) - 1.0).abs() < 1e-9, "EPS {got_eps}");
    }

    /// The implicit drag solves its equation, saturates while sliding and holds at rest.
    #[test]
    fn implicit_drag_solves_its_equation() {
        for (w, g) in [(0.0, 0.01), (0.02, 0.01), (-0.05, 0.003), (3.0, 0.007), (-3.0, 0.007)] {
            let (cap, k) = (1.2, 19.0);
            let d = implicit_drag(cap, k, w, g, 0.0);
            let residual = d - cap * saturating_tanh(k * (w - g * d));
            assert!(residual.abs() < 1e-9, "w {w}: D {d}, residual {residual}");
            assert!(d.abs() <= cap);
        }
        assert_eq!(implicit_drag(1.2, 19.0, 3.0, 0.007, 0.0), 1.2);
        assert_eq!(implicit_drag(1.2, 19.0, 0.0, 0.007, 0.3), 0.0);
    }
}
