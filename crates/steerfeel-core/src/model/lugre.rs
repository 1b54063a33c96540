//! The LuGre friction law of the worm contact (Canudas de Wit, Olsson, Astrom, Lischinsky 1995,
//! "A new model for control of systems with friction", IEEE TAC 40(3)) and the worm mesh with it
//! in place of the tanh law of Eq. 3.26.
//!
//! Normalised by the normal force F_N of Eq. 3.23, the law gives the signed friction coefficient
//! of Eqs. 3.20 to 3.25 from the sliding velocity v along the thread (the velocity of the tanh
//! law, see [`crate::WormContact::sliding_velocity`]) and the bristle deflection z [m]:
//!
//! ```text
//! g(v)  = mu_c + (mu_s - mu_c) exp(-(v / v_s)^2)          (the Stribeck curve)
//! dz/dt = v - sigma_0 |v| z / g(v)
//! mu    = sigma_0 z + sigma_1 dz/dt + sigma_2 v
//! ```
//!
//! In steady sliding z settles at `sgn(v) g(v) / sigma_0` and `mu = sgn(v) g(v) + sigma_2 v`;
//! a force below `mu_s F_N` deflects the bristles (presliding, `|z| <= mu_s / sigma_0` from
//! rest) but does not make the contact slide.
//!
//! The law is a [`super::friction::FrictionModel`]: `Eps<LuGreFriction>` (and the HWA's, the
//! RWA's) are the tanh models' parts with this mesh, z their last state.

use crate::math;
use crate::model::parts::{Part, WormMesh};
use crate::params::LuGre;
use crate::ports::PortValues;

/// The LuGre law with its parameters ([`LuGre`]), ready for the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreFriction {
    static_friction: f64,
    coulomb_friction: f64,
    /// 1 / v_s [s/m].
    inv_stribeck_speed: f64,
    bristle_stiffness: f64,
    bristle_damping: f64,
    viscous_friction: f64,
}

/// The law at one `(v, z)`: the bristles' rate and the friction coefficient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreOutput {
    /// dz/dt [m/s].
    pub deflection_rate: f64,
    /// The signed friction coefficient `sigma_0 z + sigma_1 dz/dt + sigma_2 v` [-].
    pub coefficient: f64,
}

/// Partial derivatives of [`LuGreOutput`] by the sliding velocity v and the deflection z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGrePartials {
    /// d(dz/dt)/dv [-].
    pub rate_by_velocity: f64,
    /// d(dz/dt)/dz [1/s].
    pub rate_by_deflection: f64,
    /// d mu / dv [s/m].
    pub coefficient_by_velocity: f64,
    /// d mu / dz [1/m].
    pub coefficient_by_deflection: f64,
}

impl LuGreFriction {
    /// The law of the `[*.lugre]` parameters.
    pub fn new(p: &LuGre) -> Self {
        Self {
            static_friction: p.static_friction,
            coulomb_friction: p.coulomb_friction,
            inv_stribeck_speed: 1.0 / p.stribeck_speed,
            bristle_stiffness: p.bristle_stiffness,
            bristle_damping: p.bristle_damping,
            viscous_friction: p.viscous_friction,
        }
    }

    /// The Stribeck curve `g(v) = mu_c + (mu_s - mu_c) exp(-(v / v_s)^2)` [-]: the friction
    /// coefficient of steady sliding at v, without the viscous term.
    #[inline(always)]
    pub fn stribeck(&self, v: f64) -> f64 {
        let r = v * self.inv_stribeck_speed;
        self.coulomb_friction + (self.static_friction - self.coulomb_friction) * math::exp(-(r * r))
    }

    /// The bristles' rate and the friction coefficient at sliding velocity `v` [m/s] and
    /// deflection `z` [m].
    ///
    /// Where g(v) = 0 (mu_s = mu_c = 0: no Coulomb or static friction) the bristles carry no
    /// load: z is held (dz/dt = 0) and mu = sigma_2 v.
    #[inline(always)]
    pub fn evaluate(&self, v: f64, z: f64) -> LuGreOutput {
        let g = self.stribeck(v);
        if g > 0.0 {
            let rate = v - self.bristle_stiffness * v.abs() * z / g;
            LuGreOutput {
                deflection_rate: rate,
                coefficient: self.bristle_stiffness * z + self.bristle_damping * rate + self.viscous_friction * v,
            }
        } else {
            LuGreOutput {
                deflection_rate: 0.0,
                coefficient: self.viscous_friction * v,
            }
        }
    }

    /// [`LuGreFriction::evaluate`] and its partial derivatives (`d|v|/dv` taken as 0 at v = 0).
    #[inline(always)]
    pub fn evaluate_with_partials(&self, v: f64, z: f64) -> (LuGreOutput, LuGrePartials) {
        let out = self.evaluate(v, z);
        let g = self.stribeck(v);
        let partials = if g > 0.0 {
            let r = v * self.inv_stribeck_speed;
            // g'(v) = (mu_s - mu_c) exp(-r^2) (-2 r / v_s)
            let dg = (self.static_friction - self.coulomb_friction)
                * math::exp(-(r * r))
                * (-2.0 * r * self.inv_stribeck_speed);
            let sign = if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            };
            let s0 = self.bristle_stiffness;
            // d(|v| / g)/dv = (sgn(v) g - |v| g') / g^2
            let rate_by_velocity = 1.0 - s0 * z * (sign * g - v.abs() * dg) / (g * g);
            let rate_by_deflection = -s0 * v.abs() / g;
            LuGrePartials {
                rate_by_velocity,
                rate_by_deflection,
                coefficient_by_velocity: self.bristle_damping * rate_by_velocity + self.viscous_friction,
                coefficient_by_deflection: s0 + self.bristle_damping * rate_by_deflection,
            }
        } else {
            LuGrePartials {
                rate_by_velocity: 0.0,
                rate_by_deflection: 0.0,
                coefficient_by_velocity: self.viscous_friction,
                coefficient_by_deflection: 0.0,
            }
        };
        (out, partials)
    }

    /// Static (breakaway) friction coefficient mu_s [-].
    pub fn static_friction(&self) -> f64 {
        self.static_friction
    }

    /// Coulomb friction coefficient mu_c [-].
    pub fn coulomb_friction(&self) -> f64 {
        self.coulomb_friction
    }

    /// Bristle stiffness sigma_0 [1/m].
    pub fn bristle_stiffness(&self) -> f64 {
        self.bristle_stiffness
    }
}

/// The worm mesh with the LuGre law in place of Eq. 3.26 (Eqs. 3.16 to 3.25, 3.27, 3.28 under
/// the LuGre coefficient), its bristle deflection z the model's last state (index `N - 1`).
impl<const N: usize, U: PortValues, const WW: usize, const WG: usize, const V: usize> Part<N, U>
    for WormMesh<WW, WG, V, LuGreFriction>
{
    #[inline(always)]
    fn forces(&self, x: &[f64; N], _u: &U, f: &mut [f64; N]) {
        let (ww, wg) = (WW, WG);
        let lugre = self.friction.evaluate(self.sliding_velocity(x), x[N - 1]);
        // Eqs. 3.22 to 3.28 with the LuGre coefficient in place of sgn(v) mu of Eq. 3.26.
        let tc = self.contact.torques_with_friction(x[wg], x[ww], lugre.coefficient);
        // Eq. 3.2 / 3.7 / 3.10: + T_cww
        f[ww] += tc.on_wheel;
        // Eq. 3.3 / 3.8 / 3.11: + T_cwg
        f[wg] += tc.on_worm;
    }

    fn force_jacobian(&self, x: &[f64; N], jf: &mut [[f64; N]; N]) {
        let (ww, wg, v, z) = (WW, WG, V, N - 1);
        let (lugre, d) = self.friction.evaluate_with_partials(self.sliding_velocity(x), x[z]);
        let (_, cj, by_mu) = self
            .contact
            .torques_with_friction_jacobian(x[wg], x[ww], lugre.coefficient);
        // v = p omega_wg + q omega_ww (the sliding velocity); mu = mu(v, z).
        let (p, q) = self.velocity_levers();
        let [wg_a, ww_a, _, _] = cj.on_worm; // d T_cwg / d(theta_wg, theta_ww) at fixed mu
        let [wg_b, ww_b, _, _] = cj.on_wheel; // d T_cww / d(theta_wg, theta_ww)
        let (worm_v, wheel_v) = (
            by_mu.on_worm * d.coefficient_by_velocity,
            by_mu.on_wheel * d.coefficient_by_velocity,
        );
        // T_cww on the column (Eqs. 3.2, 3.7, 3.10)
        jf[ww][ww] += ww_b;
        jf[ww][wg] += wg_b;
        jf[ww][ww + v] += wheel_v * q;
        jf[ww][wg + v] += wheel_v * p;
        jf[ww][z] += by_mu.on_wheel * d.coefficient_by_deflection;
        // T_cwg on the worm (Eqs. 3.3, 3.8, 3.11)
        jf[wg][ww] += ww_a;
        jf[wg][wg] += wg_a;
        jf[wg][ww + v] += worm_v * q;
        jf[wg][wg + v] += worm_v * p;
        jf[wg][z] += by_mu.on_worm * d.coefficient_by_deflection;
    }

    fn potential_energy(&self, x: &[f64; N]) -> f64 {
        self.contact.stored_energy(x[WG], x[WW])
    }

    /// The power the LuGre friction takes from the mechanics, `mu F_N v`: the bristles give
    /// back, in presliding, part of what they took, so unlike the tanh law's this term can be
    /// briefly negative.
    fn dissipated_power(&self, x: &[f64; N]) -> f64 {
        let sliding = self.sliding_velocity(x);
        let mu = self.friction.evaluate(sliding, x[N - 1]).coefficient;
        self.contact.friction_power_with(x[WG], x[WW], sliding, mu)
    }

    #[inline(always)]
    fn internal_rates(&self, x: &[f64; N], dx: &mut [f64; N]) {
        dx[N - 1] = self
            .friction
            .evaluate(self.sliding_velocity(x), x[N - 1])
            .deflection_rate;
    }

    fn internal_jacobian(&self, x: &[f64; N], jac: &mut [[f64; N]; N]) {
        let (ww, wg, v, z) = (WW, WG, V, N - 1);
        let (_, d) = self.friction.evaluate_with_partials(self.sliding_velocity(x), x[z]);
        let (p, q) = self.velocity_levers();
        jac[z] = [0.0; N];
        jac[z][wg + v] = d.rate_by_velocity * p;
        jac[z][ww + v] = d.rate_by_velocity * q;
        jac[z][z] = d.rate_by_deflection;
    }
}

impl<const WW: usize, const WG: usize, const V: usize> WormMesh<WW, WG, V, LuGreFriction> {
    /// `(r_wg cos(gamma), r_ww sin(gamma))`: the sliding velocity per worm and per wheel rate.
    #[inline(always)]
    fn velocity_levers(&self) -> (f64, f64) {
        (
            self.contact.worm_radius() * self.contact.cos_gamma(),
            self.contact.wheel_radius() * self.contact.sin_gamma(),
        )
    }
}
