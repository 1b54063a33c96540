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
use crate::real::Real;

/// The worm gear's geometry and its friction law of Eq. 3.26: what the contact's torques
/// (Eqs. 3.24, 3.25, 3.27, 3.28), its sliding velocity and its friction coefficient need, in the
/// number type `R` (`f64` on the host; `f32` or a counting type in the ECU form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WormGeometry<R = f64> {
    /// Worm pitch radius r_wg [m].
    pub worm_radius: R,
    /// Wheel pitch radius r_ww [m].
    pub wheel_radius: R,
    /// sin(gamma) of the lead angle [-].
    pub sin_gamma: R,
    /// cos(gamma) of the lead angle [-].
    pub cos_gamma: R,
    /// cos(beta) of the normal pressure angle [-].
    pub cos_beta: R,
    /// Maximum kinetic friction coefficient mu_kmax [-] (Eq. 3.26).
    pub friction_max: R,
    /// tanh sharpness C [s/m] (Eq. 3.26).
    pub friction_sharpness: R,
}

impl<R: Real> WormGeometry<R> {
    /// The same geometry in another number type (each constant rounded once).
    pub fn cast<S: Real>(&self) -> WormGeometry<S> {
        let c = |x: R| S::from_f64(x.to_f64());
        WormGeometry {
            worm_radius: c(self.worm_radius),
            wheel_radius: c(self.wheel_radius),
            sin_gamma: c(self.sin_gamma),
            cos_gamma: c(self.cos_gamma),
            cos_beta: c(self.cos_beta),
            friction_max: c(self.friction_max),
            friction_sharpness: c(self.friction_sharpness),
        }
    }

    /// Relative flank displacement from the preloaded rest (Eq. 3.17, total form) [m].
    #[inline(always)]
    pub fn displacement(&self, worm_angle: R, wheel_angle: R) -> R {
        self.worm_radius * worm_angle * self.sin_gamma - self.wheel_radius * wheel_angle * self.cos_gamma
    }

    /// Sliding velocity along the thread [m/s] (the velocity of Eq. 3.26, see the module doc).
    #[inline(always)]
    pub fn sliding_velocity(&self, worm_rate: R, wheel_rate: R) -> R {
        self.worm_radius * worm_rate * self.cos_gamma + self.wheel_radius * wheel_rate * self.sin_gamma
    }

    /// Signed friction coefficient sgn(v) mu_kmax tanh(C |v|) = mu_kmax tanh(C v) (Eq. 3.26).
    #[inline(always)]
    pub fn friction_coefficient(&self, v: R) -> R {
        self.friction_max * saturating_tanh(self.friction_sharpness * v)
    }

    /// Reaction torques on worm and wheel from the flank force F_C (Eq. 3.22), the normal force
    /// F_N (Eq. 3.23) and the signed friction coefficient `mu` (the `sgn(v) mu` of Eqs. 3.20,
    /// 3.21): Eqs. 3.24, 3.25, 3.27, 3.28.
    #[inline(always)]
    pub fn torques(&self, f_c: R, f_n: R, mu: R) -> ContactTorques<R> {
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
}

/// The worm drive contact with its derived constants, ready for the right-hand side (built by
/// [`WormContact::new`]; its constants are read through accessors, so they stay consistent), in
/// the number type `R` (`f64` on the host).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WormContact<R = f64> {
    geometry: WormGeometry<R>,
    /// Flank contact stiffness k_c [N/m].
    contact_stiffness: R,
    /// Preload compression h0 [m] (Eq. 3.16).
    preload_compression: R,
}

/// The contact's reaction torques on the worm and on the wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactTorques<R = f64> {
    /// T_cwg = r_wg F^x_cwg, on the worm [N m] (Eq. 3.27).
    pub on_worm: R,
    /// T_cww = r_ww F^y_cww, on the worm wheel [N m] (Eq. 3.28).
    pub on_wheel: R,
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
            geometry: WormGeometry {
                worm_radius: p.worm_radius,
                wheel_radius: p.wheel_radius,
                sin_gamma: math::sin(gamma),
                cos_gamma: math::cos(gamma),
                cos_beta: math::cos(beta),
                friction_max: p.friction_max,
                friction_sharpness: p.friction_sharpness,
            },
            contact_stiffness: p.contact_stiffness,
            // Eq. 3.16: h0 = F0 / (2 k_c sin beta)
            preload_compression: p.preload / (2.0 * p.contact_stiffness * math::sin(beta)),
        }
    }
}

impl<R: Real> WormContact<R> {
    /// The contact of a geometry, a flank stiffness k_c [N/m] and a preload compression h0 [m]
    /// (Eq. 3.16), as the ECU's data holds them.
    pub fn from_constants(geometry: WormGeometry<R>, contact_stiffness: R, preload_compression: R) -> Self {
        Self {
            geometry,
            contact_stiffness,
            preload_compression,
        }
    }

    /// The same contact in another number type (each constant rounded once).
    pub fn cast<S: Real>(&self) -> WormContact<S> {
        WormContact {
            geometry: self.geometry.cast(),
            contact_stiffness: S::from_f64(self.contact_stiffness.to_f64()),
            preload_compression: S::from_f64(self.preload_compression.to_f64()),
        }
    }

    /// Worm pitch radius r_wg [m].
    pub fn worm_radius(&self) -> R {
        self.geometry.worm_radius
    }

    /// Wheel pitch radius r_ww [m].
    pub fn wheel_radius(&self) -> R {
        self.geometry.wheel_radius
    }

    /// Flank contact stiffness k_c [N/m].
    pub fn contact_stiffness(&self) -> R {
        self.contact_stiffness
    }

    /// Preload compression h0 [m] (Eq. 3.16).
    pub fn preload_compression(&self) -> R {
        self.preload_compression
    }

    /// Maximum kinetic friction coefficient mu_kmax [-].
    pub fn friction_max(&self) -> R {
        self.geometry.friction_max
    }

    /// tanh sharpness C [s/m].
    pub fn friction_sharpness(&self) -> R {
        self.geometry.friction_sharpness
    }

    /// sin(gamma) of the lead angle [-].
    pub fn sin_gamma(&self) -> R {
        self.geometry.sin_gamma
    }

    /// cos(gamma) of the lead angle [-].
    pub fn cos_gamma(&self) -> R {
        self.geometry.cos_gamma
    }

    /// cos(beta) of the normal pressure angle [-].
    pub fn cos_beta(&self) -> R {
        self.geometry.cos_beta
    }

    /// The normal force F_N = N1 + N2 at the preloaded rest, `2 k_c h0 = F_0 / sin(beta)` [N]
    /// (Eqs. 3.16, 3.18, 3.19, 3.23 at dh = 0).
    pub fn preload_normal_force(&self) -> R {
        R::from_f64(2.0) * self.contact_stiffness * self.preload_compression
    }

    /// The same contact with friction switched off (mu_kmax = 0), for reference problems.
    pub fn without_friction(mut self) -> Self {
        self.geometry.friction_max = R::zero();
        self
    }

    /// Relative flank displacement from the preloaded rest (Eq. 3.17, total form) [m].
    #[inline(always)]
    pub fn displacement(&self, worm_angle: R, wheel_angle: R) -> R {
        self.geometry.displacement(worm_angle, wheel_angle)
    }

    /// Sliding velocity along the thread [m/s] (the velocity of Eq. 3.26, see the module doc).
    #[inline(always)]
    pub fn sliding_velocity(&self, worm_rate: R, wheel_rate: R) -> R {
        self.geometry.sliding_velocity(worm_rate, wheel_rate)
    }

    /// The normal forces (N1, N2) of the two one-sided contacts [N] (Eqs. 3.18, 3.19).
    #[inline(always)]
    pub fn normal_forces(&self, dh: R) -> (R, R) {
        let h0 = self.preload_compression;
        let n1 = self.contact_stiffness * (h0 + dh).max(R::zero()); // Eq. 3.19
        let n2 = self.contact_stiffness * (h0 - dh).max(R::zero()); // Eq. 3.18
        (n1, n2)
    }

    /// Signed friction coefficient sgn(v) mu_kmax tanh(C |v|) = mu_kmax tanh(C v) (Eq. 3.26).
    #[inline(always)]
    pub fn friction_coefficient(&self, v: R) -> R {
        self.geometry.friction_coefficient(v)
    }

    /// The tanh law's coefficient at sliding velocity `v`, exactly 0 where mu_kmax is.
    #[inline(always)]
    fn tanh_coefficient(&self, v: R) -> R {
        if self.geometry.friction_max == R::zero() {
            R::zero()
        } else {
            self.friction_coefficient(v) // sgn(v) mu, Eq. 3.26
        }
    }

    /// Reaction torques on worm and wheel (Eqs. 3.22 to 3.28) at the flank displacement `dh`
    /// [m] (Eq. 3.17) and the sliding velocity `v` [m/s], with the tanh friction law of
    /// Eq. 3.26: the contact's rows in the form of its deflection, for any coordinates.
    #[inline(always)]
    pub fn torques_at(&self, dh: R, v: R) -> ContactTorques<R> {
        self.torques_with_friction_at(dh, self.tanh_coefficient(v))
    }

    /// Reaction torques on worm and wheel (Eqs. 3.22 to 3.28) at the flank displacement `dh`
    /// [m] under the signed friction coefficient `mu` given by a friction law outside the
    /// contact.
    #[inline(always)]
    pub fn torques_with_friction_at(&self, dh: R, mu: R) -> ContactTorques<R> {
        let (n1, n2) = self.normal_forces(dh);
        let f_c = n1 - n2; // Eq. 3.22
        let f_n = n1 + n2; // Eq. 3.23
        self.geometry.torques(f_c, f_n, mu)
    }

    /// Reaction torques on worm and wheel (Eqs. 3.22 to 3.28) with the tanh friction law of
    /// Eq. 3.26, at the worm's and the wheel's angles and rates.
    #[inline(always)]
    pub fn torques(&self, worm_angle: R, wheel_angle: R, worm_rate: R, wheel_rate: R) -> ContactTorques<R> {
        self.torques_at(
            self.displacement(worm_angle, wheel_angle),
            self.sliding_velocity(worm_rate, wheel_rate),
        )
    }

    /// Reaction torques on worm and wheel (Eqs. 3.22 to 3.28) under the signed friction
    /// coefficient `mu` (the `sgn(v) mu` of Eqs. 3.20, 3.21, 3.24, 3.25) given by a friction law
    /// outside the contact: the tanh law of Eq. 3.26 ([`WormContact::torques`]) or LuGre
    /// ([`crate::LuGreFriction`]).
    #[inline(always)]
    pub fn torques_with_friction(&self, worm_angle: R, wheel_angle: R, mu: R) -> ContactTorques<R> {
        self.torques_with_friction_at(self.displacement(worm_angle, wheel_angle), mu)
    }
}

impl WormContact {
    /// `[F_C, F_N, dF_C/d dh, dF_N/d dh]` at the flank displacement `dh` (Eqs. 3.18 to 3.23);
    /// the one-sided contacts differentiated as `d max(x, 0)/dx = 1` for `x > 0`, else 0.
    #[inline(always)]
    fn flank_forces_with_slopes(&self, dh: f64) -> [f64; 4] {
        let h0 = self.preload_compression;
        let k = self.contact_stiffness;
        let (n1, n2) = self.normal_forces(dh); // Eqs. 3.18, 3.19
        let dn1 = if h0 + dh > 0.0 { k } else { 0.0 };
        let dn2 = if h0 - dh > 0.0 { -k } else { 0.0 };
        [n1 - n2, n1 + n2, dn1 - dn2, dn1 + dn2] // Eqs. 3.22, 3.23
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
        let (sg, cg, cb) = (self.geometry.sin_gamma, self.geometry.cos_gamma, self.geometry.cos_beta);
        let [f_c, f_n, dfc, dfn] = self.flank_forces_with_slopes(self.displacement(worm_angle, wheel_angle));
        let v = self.sliding_velocity(worm_rate, wheel_rate);
        let (mu, dmu) = if self.geometry.friction_max == 0.0 {
            (0.0, 0.0)
        } else {
            let th = saturating_tanh(self.geometry.friction_sharpness * v); // Eq. 3.26
            (
                self.geometry.friction_max * th,
                self.geometry.friction_max * self.geometry.friction_sharpness * (1.0 - th * th),
            )
        };
        // Eqs. 3.24, 3.25 and their derivatives by dh and by v.
        let [f_x, f_y, dfx_dh, dfy_dh] = flank_components_with_slopes([sg, cg, cb], [f_c, f_n, dfc, dfn], mu);
        let dfx_dv = -dmu * f_n * cg;
        let dfy_dv = -dmu * f_n * sg;
        // dh = a theta_wg - b theta_ww (Eq. 3.17), v = p omega_wg + q omega_ww.
        let (a, b) = (self.geometry.worm_radius * sg, self.geometry.wheel_radius * cg);
        let (pw, qw) = (self.geometry.worm_radius * cg, self.geometry.wheel_radius * sg);
        let (rw, rv) = (self.geometry.worm_radius, self.geometry.wheel_radius);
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
        let (sg, cg, cb) = (self.geometry.sin_gamma, self.geometry.cos_gamma, self.geometry.cos_beta);
        let [f_c, f_n, dfc, dfn] = self.flank_forces_with_slopes(self.displacement(worm_angle, wheel_angle));
        // Eqs. 3.24, 3.25 and their derivatives by dh (and, below, by mu).
        let [f_x, f_y, dfx_dh, dfy_dh] = flank_components_with_slopes([sg, cg, cb], [f_c, f_n, dfc, dfn], mu);
        let (a, b) = (self.geometry.worm_radius * sg, self.geometry.wheel_radius * cg);
        let (rw, rv) = (self.geometry.worm_radius, self.geometry.wheel_radius);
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
        0.5 * self.geometry.cos_beta * self.contact_stiffness * (a * a + b * b - 2.0 * h0 * h0)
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
        self.geometry.wheel_radius * self.geometry.cos_gamma / (self.geometry.worm_radius * self.geometry.sin_gamma)
    }

    /// Linearised torsional stiffness of the preloaded mesh seen at the worm [N m/rad]
    /// (both flanks in contact): `2 k_c cos(beta) (r_wg sin gamma)^2`.
    pub fn worm_side_stiffness(&self) -> f64 {
        let a = self.geometry.worm_radius * self.geometry.sin_gamma;
        2.0 * self.contact_stiffness * self.geometry.cos_beta * a * a
    }
}

/// `[F^x_cwg, F^y_cww, dF^x_cwg/d dh, dF^y_cww/d dh]` (Eqs. 3.24, 3.25) from
/// `[sin(gamma), cos(gamma), cos(beta)]`, `[F_C, F_N]` with their slopes by dh, and the signed
/// friction coefficient `mu` held fixed.
#[inline(always)]
fn flank_components_with_slopes([sg, cg, cb]: [f64; 3], [f_c, f_n, dfc, dfn]: [f64; 4], mu: f64) -> [f64; 4] {
    let mu_f_n = mu * f_n;
    [
        -f_c * sg * cb - mu_f_n * cg,
        f_c * cg * cb - mu_f_n * sg,
        -dfc * sg * cb - mu * dfn * cg,
        dfc * cg * cb - mu * dfn * sg,
    ]
}

/// `tanh(x)` within 2 ulp of `f64::tanh`, faster: exactly +-1 where `tanh` rounds to it, and
/// `(1 - e) / (1 + e)` with `e = exp(-2 |x|)` (one `exp`, instead of libm's `expm1`) for
/// `0.55 < |x| <= 19.1`, where `e <= 1/3` keeps the cancellation in `1 - e` below one ulp.
///
/// In double precision `tanh(x) = 1 - 2 / (e^(2x) + 1)` rounds to exactly 1 once
/// `2 e^(-2x) < 2^-53`, i.e. for `x > 18.72`. The friction law (Eq. 3.26) spends most of a run
/// in `0.55 < C |v| < 19`, where libm's `tanh` was a quarter of a Dopri5 run's time.
#[inline(always)]
pub fn saturating_tanh<R: Real>(x: R) -> R {
    let a = x.abs();
    let one = R::from_f64(1.0);
    if a > R::from_f64(19.1) {
        one.copysign(x)
    } else if a > R::from_f64(0.55) {
        let e = (R::from_f64(-2.0) * a).exp();
        ((one - e) / (one + e)).copysign(x)
    } else {
        x.tanh()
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
