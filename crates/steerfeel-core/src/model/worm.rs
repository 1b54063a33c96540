//! The worm drive contact (Eqs. 3.16 to 3.28): preload, two one-sided flank contacts, friction.
//!
//! Two clarifications of the paper are built in (see ARCHITECTURE.md):
//!
//! * `dh` of Eq. 3.17 is the *total* relative displacement from the preloaded rest position,
//!   `dh = r_wg theta_wg sin(gamma) - r_ww theta_ww cos(gamma)`, not an increment per step (an
//!   increment would make the contact force vanish whenever the gear stops).
//! * The sliding velocity of the friction law (Eq. 3.26) is the relative velocity along the
//!   thread, `v = r_wg omega_wg cos(gamma) + r_ww omega_ww sin(gamma)`. With it the friction power
//!   is `-mu(v) F_N v <= 0` at every instant: friction only dissipates.

use crate::math;
use crate::params::WormDrive;

/// The worm drive contact with its derived constants, ready for the right-hand side (built by
/// [`WormContact::new`]; its constants are read through accessors, so they stay consistent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WormContact {
    /// Worm pitch radius r_wg [m].
    worm_radius: f64,
    /// Wheel pitch radius r_ww [m].
    wheel_radius: f64,
    sin_gamma: f64,
    cos_gamma: f64,
    cos_beta: f64,
    /// Flank contact stiffness k_c [N/m].
    contact_stiffness: f64,
    /// Preload compression h0 [m] (Eq. 3.16).
    preload_compression: f64,
    /// Maximum kinetic friction coefficient mu_kmax [-].
    friction_max: f64,
    /// tanh sharpness C [s/m].
    friction_sharpness: f64,
}

/// The contact's reaction torques on the worm and on the wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactTorques {
    /// T_cwg = r_wg F^x_cwg, on the worm [N m] (Eq. 3.27).
    pub on_worm: f64,
    /// T_cww = r_ww F^y_cww, on the worm wheel [N m] (Eq. 3.28).
    pub on_wheel: f64,
}

/// Partial derivatives of the contact torques, each ordered
/// `[d/d theta_wg, d/d theta_ww, d/d omega_wg, d/d omega_ww]` (units N m/rad, N m s/rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactJacobian {
    /// Derivatives of T_cwg (Eq. 3.27).
    pub on_worm: [f64; 4],
    /// Derivatives of T_cww (Eq. 3.28).
    pub on_wheel: [f64; 4],
}

impl WormContact {
    /// Derives the contact constants from the `[*.worm_drive]` parameters.
    pub fn new(p: &WormDrive) -> Self {
        let gamma = p.lead_angle_deg.to_radians();
        let beta = p.pressure_angle_deg.to_radians();
        Self {
            worm_radius: p.worm_radius,
            wheel_radius: p.wheel_radius,
            sin_gamma: math::sin(gamma),
            cos_gamma: math::cos(gamma),
            cos_beta: math::cos(beta),
            contact_stiffness: p.contact_stiffness,
            // Eq. 3.16: h0 = F0 / (2 k_c sin beta)
            preload_compression: p.preload / (2.0 * p.contact_stiffness * math::sin(beta)),
            friction_max: p.friction_max,
            friction_sharpness: p.friction_sharpness,
        }
    }

    /// Worm pitch radius r_wg [m].
    pub fn worm_radius(&self) -> f64 {
        self.worm_radius
    }

    /// Wheel pitch radius r_ww [m].
    pub fn wheel_radius(&self) -> f64 {
        self.wheel_radius
    }

    /// Flank contact stiffness k_c [N/m].
    pub fn contact_stiffness(&self) -> f64 {
        self.contact_stiffness
    }

    /// Preload compression h0 [m] (Eq. 3.16).
    pub fn preload_compression(&self) -> f64 {
        self.preload_compression
    }

    /// Maximum kinetic friction coefficient mu_kmax [-].
    pub fn friction_max(&self) -> f64 {
        self.friction_max
    }

    /// tanh sharpness C [s/m].
    pub fn friction_sharpness(&self) -> f64 {
        self.friction_sharpness
    }

    /// sin(gamma) of the lead angle [-].
    pub fn sin_gamma(&self) -> f64 {
        self.sin_gamma
    }

    /// cos(gamma) of the lead angle [-].
    pub fn cos_gamma(&self) -> f64 {
        self.cos_gamma
    }

    /// cos(beta) of the normal pressure angle [-].
    pub fn cos_beta(&self) -> f64 {
        self.cos_beta
    }

    /// The normal force F_N = N1 + N2 at the preloaded rest, `2 k_c h0 = F_0 / sin(beta)` [N]
    /// (Eqs. 3.16, 3.18, 3.19, 3.23 at dh = 0).
    pub fn preload_normal_force(&self) -> f64 {
        2.0 * self.contact_stiffness * self.preload_compression
    }

    /// The same contact with friction switched off (mu_kmax = 0), for reference problems.
    pub fn without_friction(mut self) -> Self {
        self.friction_max = 0.0;
        self
    }

    /// Relative flank displacement from the preloaded rest (Eq. 3.17, total form) [m].
    #[inline(always)]
    pub fn displacement(&self, worm_angle: f64, wheel_angle: f64) -> f64 {
        self.worm_radius * worm_angle * self.sin_gamma - self.wheel_radius * wheel_angle * self.cos_gamma
    }

    /// Sliding velocity along the thread [m/s] (the velocity of Eq. 3.26, see the module doc).
    #[inline(always)]
    pub fn sliding_velocity(&self, worm_rate: f64, wheel_rate: f64) -> f64 {
        self.worm_radius * worm_rate * self.cos_gamma + self.wheel_radius * wheel_rate * self.sin_gamma
    }

    /// The normal forces (N1, N2) of the two one-sided contacts [N] (Eqs. 3.18, 3.19).
    #[inline(always)]
    pub fn normal_forces(&self, dh: f64) -> (f64, f64) {
        let h0 = self.preload_compression;
        let n1 = self.contact_stiffness * (h0 + dh).max(0.0); // Eq. 3.19
        let n2 = self.contact_stiffness * (h0 - dh).max(0.0); // Eq. 3.18
        (n1, n2)
    }

    /// Signed friction coefficient sgn(v) mu_kmax tanh(C |v|) = mu_kmax tanh(C v) (Eq. 3.26).
    #[inline(always)]
    pub fn friction_coefficient(&self, v: f64) -> f64 {
        self.friction_max * saturating_tanh(self.friction_sharpness * v)
    }

    /// Reaction torques on worm and wheel (Eqs. 3.22 to 3.28) with the tanh friction law of
    /// Eq. 3.26.
    #[inline(always)]
    pub fn torques(&self, worm_angle: f64, wheel_angle: f64, worm_rate: f64, wheel_rate: f64) -> ContactTorques {
        let v = self.sliding_velocity(worm_rate, wheel_rate);
        let mu = if self.friction_max == 0.0 {
            0.0
        } else {
            self.friction_coefficient(v) // sgn(v) mu, Eq. 3.26
        };
        self.torques_with_friction(worm_angle, wheel_angle, mu)
    }

    /// Reaction torques on worm and wheel (Eqs. 3.22 to 3.28) under the signed friction
    /// coefficient `mu` (the `sgn(v) mu` of Eqs. 3.20, 3.21, 3.24, 3.25) given by a friction law
    /// outside the contact: the tanh law of Eq. 3.26 ([`WormContact::torques`]) or LuGre
    /// ([`crate::LuGreFriction`]).
    #[inline(always)]
    pub fn torques_with_friction(&self, worm_angle: f64, wheel_angle: f64, mu: f64) -> ContactTorques {
        let dh = self.displacement(worm_angle, wheel_angle);
        let (n1, n2) = self.normal_forces(dh);
        let f_c = n1 - n2; // Eq. 3.22
        let f_n = n1 + n2; // Eq. 3.23
        let mu_f_n = mu * f_n; // sgn(v) mu F_N, Eqs. 3.20, 3.21
                               // Eq. 3.24: F^x_cwg = -F_C sin(gamma) cos(beta) - sgn(v) mu F_N cos(gamma)
        let f_x = -f_c * self.sin_gamma * self.cos_beta - mu_f_n * self.cos_gamma;
        // Eq. 3.25: F^y_cww = F_C cos(gamma) cos(beta) - sgn(v) mu F_N sin(gamma)
        let f_y = f_c * self.cos_gamma * self.cos_beta - mu_f_n * self.sin_gamma;
        ContactTorques {
            on_worm: self.worm_radius * f_x,   // Eq. 3.27
            on_wheel: self.wheel_radius * f_y, // Eq. 3.28
        }
    }

    /// The reaction torques and their partial derivatives with respect to
    /// `(worm_angle, wheel_angle, worm_rate, wheel_rate)` (the Jacobian of Eqs. 3.17 to 3.28).
    ///
    /// The one-sided contacts of Eqs. 3.18 and 3.19 are differentiated as `d max(x, 0)/dx = 1`
    /// for `x > 0`, else 0 (a flank that has lifted off contributes nothing); the tanh friction
    /// law of Eq. 3.26 as `mu_kmax C (1 - tanh^2(C v))`.
    #[inline(always)]
    pub fn torques_with_jacobian(
        &self,
        worm_angle: f64,
        wheel_angle: f64,
        worm_rate: f64,
        wheel_rate: f64,
    ) -> (ContactTorques, ContactJacobian) {
        let (sg, cg, cb) = (self.sin_gamma, self.cos_gamma, self.cos_beta);
        let dh = self.displacement(worm_angle, wheel_angle); // Eq. 3.17
        let h0 = self.preload_compression;
        let k = self.contact_stiffness;
        let (n1, n2) = self.normal_forces(dh); // Eqs. 3.18, 3.19
        let dn1 = if h0 + dh > 0.0 { k } else { 0.0 };
        let dn2 = if h0 - dh > 0.0 { -k } else { 0.0 };
        let f_c = n1 - n2; // Eq. 3.22
        let f_n = n1 + n2; // Eq. 3.23
        let dfc = dn1 - dn2;
        let dfn = dn1 + dn2;
        let v = self.sliding_velocity(worm_rate, wheel_rate);
        let (mu, dmu) = if self.friction_max == 0.0 {
            (0.0, 0.0)
        } else {
            let th = saturating_tanh(self.friction_sharpness * v); // Eq. 3.26
            (
                self.friction_max * th,
                self.friction_max * self.friction_sharpness * (1.0 - th * th),
            )
        };
        let mu_f_n = mu * f_n;
        // Eqs. 3.24, 3.25 and their derivatives by dh and by v.
        let f_x = -f_c * sg * cb - mu_f_n * cg;
        let f_y = f_c * cg * cb - mu_f_n * sg;
        let dfx_dh = -dfc * sg * cb - mu * dfn * cg;
        let dfy_dh = dfc * cg * cb - mu * dfn * sg;
        let dfx_dv = -dmu * f_n * cg;
        let dfy_dv = -dmu * f_n * sg;
        // dh = a theta_wg - b theta_ww (Eq. 3.17), v = p omega_wg + q omega_ww.
        let (a, b) = (self.worm_radius * sg, self.wheel_radius * cg);
        let (pw, qw) = (self.worm_radius * cg, self.wheel_radius * sg);
        let (rw, rv) = (self.worm_radius, self.wheel_radius);
        let jac = ContactJacobian {
            on_worm: [rw * dfx_dh * a, -rw * dfx_dh * b, rw * dfx_dv * pw, rw * dfx_dv * qw], // Eq. 3.27
            on_wheel: [rv * dfy_dh * a, -rv * dfy_dh * b, rv * dfy_dv * pw, rv * dfy_dv * qw], // Eq. 3.28
        };
        (
            ContactTorques {
                on_worm: rw * f_x,
                on_wheel: rv * f_y,
            },
            jac,
        )
    }

    /// [`WormContact::torques_with_friction`] and its partial derivatives: by
    /// `(worm_angle, wheel_angle)` at fixed `mu` (a [`ContactJacobian`] whose rate entries are
    /// zero), and by `mu` (`d T_cwg / d mu`, `d T_cww / d mu` [N m], as a [`ContactTorques`]).
    /// The one-sided contacts are differentiated as in [`WormContact::torques_with_jacobian`].
    #[inline(always)]
    pub fn torques_with_friction_jacobian(
        &self,
        worm_angle: f64,
        wheel_angle: f64,
        mu: f64,
    ) -> (ContactTorques, ContactJacobian, ContactTorques) {
        let (sg, cg, cb) = (self.sin_gamma, self.cos_gamma, self.cos_beta);
        let dh = self.displacement(worm_angle, wheel_angle); // Eq. 3.17
        let h0 = self.preload_compression;
        let k = self.contact_stiffness;
        let (n1, n2) = self.normal_forces(dh); // Eqs. 3.18, 3.19
        let dn1 = if h0 + dh > 0.0 { k } else { 0.0 };
        let dn2 = if h0 - dh > 0.0 { -k } else { 0.0 };
        let f_c = n1 - n2; // Eq. 3.22
        let f_n = n1 + n2; // Eq. 3.23
        let dfc = dn1 - dn2;
        let dfn = dn1 + dn2;
        let mu_f_n = mu * f_n;
        // Eqs. 3.24, 3.25 and their derivatives by dh and by mu.
        let f_x = -f_c * sg * cb - mu_f_n * cg;
        let f_y = f_c * cg * cb - mu_f_n * sg;
        let dfx_dh = -dfc * sg * cb - mu * dfn * cg;
        let dfy_dh = dfc * cg * cb - mu * dfn * sg;
        let (a, b) = (self.worm_radius * sg, self.wheel_radius * cg);
        let (rw, rv) = (self.worm_radius, self.wheel_radius);
        (
            ContactTorques {
                on_worm: rw * f_x,  // Eq. 3.27
                on_wheel: rv * f_y, // Eq. 3.28
            },
            ContactJacobian {
                on_worm: [rw * dfx_dh * a, -rw * dfx_dh * b, 0.0, 0.0],
                on_wheel: [rv * dfy_dh * a, -rv * dfy_dh * b, 0.0, 0.0],
            },
            ContactTorques {
                on_worm: -rw * f_n * cg,
                on_wheel: -rv * f_n * sg,
            },
        )
    }

    /// Power the flank friction takes from the mechanics under the signed friction coefficient
    /// `mu`, `mu F_N v` [W] (for the tanh law, [`WormContact::friction_power`]).
    pub fn friction_power_with(&self, worm_angle: f64, wheel_angle: f64, sliding_velocity: f64, mu: f64) -> f64 {
        let dh = self.displacement(worm_angle, wheel_angle);
        let (n1, n2) = self.normal_forces(dh);
        mu * (n1 + n2) * sliding_velocity
    }

    /// Elastic energy stored in the flanks relative to the preloaded rest [J]:
    /// `cos(beta) k_c / 2 (max(h0 + dh, 0)^2 + max(h0 - dh, 0)^2) - cos(beta) k_c h0^2`.
    ///
    /// Its negative gradient is the conservative part of Eqs. 3.24 and 3.25 (the `cos(beta)` is
    /// part of it).
    pub fn stored_energy(&self, worm_angle: f64, wheel_angle: f64) -> f64 {
        let dh = self.displacement(worm_angle, wheel_angle);
        let h0 = self.preload_compression;
        let a = (h0 + dh).max(0.0);
        let b = (h0 - dh).max(0.0);
        0.5 * self.cos_beta * self.contact_stiffness * (a * a + b * b - 2.0 * h0 * h0)
    }

    /// Power dissipated by flank friction, `mu(v) F_N v >= 0` [W].
    pub fn friction_power(&self, worm_angle: f64, wheel_angle: f64, worm_rate: f64, wheel_rate: f64) -> f64 {
        let dh = self.displacement(worm_angle, wheel_angle);
        let (n1, n2) = self.normal_forces(dh);
        let v = self.sliding_velocity(worm_rate, wheel_rate);
        self.friction_coefficient(v) * (n1 + n2) * v
    }

    /// Static reduction ratio worm turns per wheel turn, r_ww / (r_wg tan gamma).
    pub fn ratio(&self) -> f64 {
        self.wheel_radius * self.cos_gamma / (self.worm_radius * self.sin_gamma)
    }

    /// Linearised torsional stiffness of the preloaded mesh seen at the worm [N m/rad]
    /// (both flanks in contact): `2 k_c cos(beta) (r_wg sin gamma)^2`.
    pub fn worm_side_stiffness(&self) -> f64 {
        let a = self.worm_radius * self.sin_gamma;
        2.0 * self.contact_stiffness * self.cos_beta * a * a
    }
}

/// `tanh(x)` within 2 ulp of `f64::tanh`, faster: exactly +-1 where `tanh` rounds to it, and
/// `(1 - e) / (1 + e)` with `e = exp(-2 |x|)` (one `exp`, instead of libm's `expm1`) for
/// `0.55 < |x| <= 19.1`, where `e <= 1/3` keeps the cancellation in `1 - e` below one ulp.
///
/// In double precision `tanh(x) = 1 - 2 / (e^(2x) + 1)` rounds to exactly 1 once
/// `2 e^(-2x) < 2^-53`, i.e. for `x > 18.72`. The friction law (Eq. 3.26) spends most of a run
/// in `0.55 < C |v| < 19`, where libm's `tanh` was a quarter of a Dopri5 run's time.
#[inline(always)]
pub fn saturating_tanh(x: f64) -> f64 {
    let a = x.abs();
    if a > 19.1 {
        1.0f64.copysign(x)
    } else if a > 0.55 {
        let e = math::exp(-2.0 * a);
        ((1.0 - e) / (1.0 + e)).copysign(x)
    } else {
        math::tanh(x)
    }
}

/// Closed-form steady sliding efficiency driving from the worm,
/// `(cos beta - mu tan gamma) / (cos beta + mu cot gamma)`.
pub fn forward_efficiency(p: &WormDrive, mu: f64) -> f64 {
    let (cos_b, tan_g) = flank_angles(p);
    (cos_b - mu * tan_g) / (cos_b + mu / tan_g)
}

/// Closed-form steady efficiency back-driven from the wheel,
/// `(cos beta - mu cot gamma) / (cos beta + mu tan gamma)`.
pub fn backward_efficiency(p: &WormDrive, mu: f64) -> f64 {
    let (cos_b, tan_g) = flank_angles(p);
    (cos_b - mu / tan_g) / (cos_b + mu * tan_g)
}

/// `(cos beta, tan gamma)` of the `_deg` keys (the one other place degrees become radians).
fn flank_angles(p: &WormDrive) -> (f64, f64) {
    (
        math::cos(p.pressure_angle_deg.to_radians()),
        math::tan(p.lead_angle_deg.to_radians()),
    )
}
