//! The scaling coefficient s_EPS2HWA predicted without the search: Eq. 5.3 solved for s as a
//! function of the HWA/EPS ratios, the EPS reference pulse and the EPS rack
//! ([`predict_scaling`]). No allocation; about 5 ms on a host, against about 30 ms for the
//! searched s* (`steerfeel::scaling_coefficient`).
//!
//! The derivation (the rigid-body limit, Eq. 4.4 as a weighted median, the torsion-bar mode's
//! friction drag, the reduced models, the fitted correction) is [`predict_scaling`]'s
//! documentation; this module's files: `rigid.rs` (sections 1, 2: the closed form), `reduced.rs`
//! (section 4), `minimise.rs` (the Eq. 4.4 iterations), the correction's data in
//! `crates/steerfeel-core/data/scaling_correction.rs` (section 5).

mod minimise;
mod reduced;
mod rigid;

#[path = "../../data/scaling_correction.rs"]
mod correction_data;

use crate::math;
use crate::params::{EpsParams, Excitation, HwaParams};
use minimise::{reduced_minimiser, rigid_minimiser, settled_match};
use reduced::ReducedModel;
use rigid::{PulseResponse, RigidDrive};

/// One HWA/EPS ratio of Eq. 5.3: the parameter's symbol, its name and its HWA and EPS paths
/// (the one table of the nine ratios; the `steerfeel` study's `Ratio` reads it too).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScalingRatio {
    /// The paper's symbol of the parameter, e.g. `J_em`.
    pub symbol: &'static str,
    /// The snake_case name, e.g. `motor_inertia`.
    pub name: &'static str,
    /// The HWA parameter path, e.g. `hwa.motor.inertia`.
    pub hwa_path: &'static str,
    /// The EPS parameter path, e.g. `eps.motor.inertia`.
    pub eps_path: &'static str,
}

/// The nine ratios of Eq. 5.3, in the order of [`ScalingPrediction::ratios`] and of the
/// correction's factor indices.
pub const SCALING_RATIOS: [ScalingRatio; 9] = [
    ScalingRatio {
        symbol: "J_em",
        name: "motor_inertia",
        hwa_path: "hwa.motor.inertia",
        eps_path: "eps.motor.inertia",
    },
    ScalingRatio {
        symbol: "J_wg",
        name: "worm_inertia",
        hwa_path: "hwa.worm.inertia",
        eps_path: "eps.worm.inertia",
    },
    ScalingRatio {
        symbol: "J_ww",
        name: "column_inertia",
        hwa_path: "hwa.column.inertia",
        eps_path: "eps.column.inertia",
    },
    ScalingRatio {
        symbol: "J_sw",
        name: "steering_wheel_inertia",
        hwa_path: "hwa.steering_wheel.inertia",
        eps_path: "eps.steering_wheel.inertia",
    },
    ScalingRatio {
        symbol: "k_ms",
        name: "motor_shaft_stiffness",
        hwa_path: "hwa.motor.shaft_stiffness",
        eps_path: "eps.motor.shaft_stiffness",
    },
    ScalingRatio {
        symbol: "k_tb",
        name: "torsion_bar_stiffness",
        hwa_path: "hwa.torsion_bar.stiffness",
        eps_path: "eps.torsion_bar.stiffness",
    },
    ScalingRatio {
        symbol: "c_em",
        name: "motor_damping",
        hwa_path: "hwa.motor.damping",
        eps_path: "eps.motor.damping",
    },
    ScalingRatio {
        symbol: "c_ms",
        name: "motor_shaft_damping",
        hwa_path: "hwa.motor.shaft_damping",
        eps_path: "eps.motor.shaft_damping",
    },
    ScalingRatio {
        symbol: "c_sw",
        name: "steering_wheel_damping",
        hwa_path: "hwa.steering_wheel.damping",
        eps_path: "eps.steering_wheel.damping",
    },
];

/// The ratios HWA value / EPS value of Eq. 5.3, in [`SCALING_RATIOS`] order (1 where both
/// values are equal, zero included; +inf where only the EPS value is zero).
pub fn scaling_ratios(eps: &EpsParams, hwa: &HwaParams) -> [f64; 9] {
    [
        (eps.motor.inertia, hwa.motor.inertia),
        (eps.worm.inertia, hwa.worm.inertia),
        (eps.column.inertia, hwa.column.inertia),
        (eps.steering_wheel.inertia, hwa.steering_wheel.inertia),
        (eps.motor.shaft_stiffness, hwa.motor.shaft_stiffness),
        (eps.torsion_bar.stiffness, hwa.torsion_bar.stiffness),
        (eps.motor.damping, hwa.motor.damping),
        (eps.motor.shaft_damping, hwa.motor.shaft_damping),
        (eps.steering_wheel.damping, hwa.steering_wheel.damping),
    ]
    .map(|(e, h)| if e == h { 1.0 } else { h / e })
}

/// One term of the fitted correction: its coefficient times the product of the log-ratios
/// `ln(HWA / EPS)` it names (none: the constant; one: a first-order term; two: a second-order one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectionTerm {
    /// Indices into [`SCALING_RATIOS`] of the log-ratios multiplied.
    pub factors: [Option<u8>; 2],
    /// The term's coefficient in `ln(s* / s_0)`.
    pub coefficient: f64,
}

/// The fitted correction of the reduced models' value: `ln(s* / s_0) = sum of its terms`, a
/// low-order polynomial in the log-ratios (Eq. F1 of [`predict_scaling`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingCorrection {
    /// Version of the fitted data (raised by every refit that changes it).
    pub version: u32,
    /// The ratio range of the design it was fitted on, `[lower, upper]` for every ratio.
    pub fit_range: [f64; 2],
    /// The range each ratio is clamped to before the polynomial is evaluated.
    pub clamp_range: [f64; 2],
    /// Number of design points it was fitted on.
    pub points: usize,
    /// RMS of `|s_pred / s* - 1|` on the fit's held-out points inside the fit range.
    pub held_out_rms: f64,
    /// The largest `|s_pred / s* - 1|` on those points.
    pub held_out_max: f64,
    /// The terms.
    pub terms: &'static [CorrectionTerm],
}

impl ScalingCorrection {
    /// `ln(s* / s_0)` at the ratios (HWA / EPS, [`SCALING_RATIOS`] order), each clamped to
    /// [`ScalingCorrection::clamp_range`] first (a ratio of 0 or +inf to its ends).
    pub fn log_factor(&self, ratios: &[f64; 9]) -> f64 {
        let (lo, hi) = (math::ln(self.clamp_range[0]), math::ln(self.clamp_range[1]));
        let x = ratios.map(|r| if r > 0.0 { math::ln(r).clamp(lo, hi) } else { lo });
        self.terms
            .iter()
            .map(|t| {
                t.factors
                    .iter()
                    .flatten()
                    .fold(t.coefficient, |acc, &i| acc * x[usize::from(i)])
            })
            .sum()
    }

    /// The factor `s* / s_0` at the ratios.
    pub fn factor(&self, ratios: &[f64; 9]) -> f64 {
        math::exp(self.log_factor(ratios))
    }

    /// Whether every ratio lies inside the fit range.
    pub fn covers(&self, ratios: &[f64; 9]) -> bool {
        let (lo, hi) = (self.fit_range[0] * (1.0 - 1e-12), self.fit_range[1] * (1.0 + 1e-12));
        ratios.iter().all(|&r| r >= lo && r <= hi)
    }
}

/// The correction compiled in from `crates/steerfeel-core/data/scaling_correction.rs`.
pub const SCALING_CORRECTION: ScalingCorrection = correction_data::CORRECTION;

/// Fraction of the settled angle that defines tau_HWA in the prediction: 1 - 1/e (the
/// experiment's default).
pub const PREDICTION_TAU_FRACTION: f64 = 0.632_120_558_828_557_7;

/// Why the prediction has no answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PredictionError {
    /// The system does not settle after the pulse (no damping).
    #[error("the {system} does not settle after the pulse (no damping): no scaling coefficient")]
    NoSettling {
        /// `EPS` or `HWA`.
        system: &'static str,
    },
    /// The system does not move under the pulse (friction holds it).
    #[error("the {system} does not move under the pulse (friction holds it): no scaling coefficient")]
    NoMotion {
        /// `EPS` or `HWA`.
        system: &'static str,
    },
    /// An amplitude iteration did not settle in its rounds.
    #[error("the predicted amplitude did not settle (Eq. 4.4's minimum and tau_HWA)")]
    NotConverged,
}

/// The predicted scaling coefficient and what goes with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingPrediction {
    /// The prediction of s*_EPS2HWA = T_em'Amp / T_max (Eq. 5.1): the reduced models' value
    /// times the fitted correction.
    pub scaling_coefficient: f64,
    /// The predicted HWA pulse amplitude, `scaling_coefficient * T_max` [N m].
    pub amplitude: f64,
    /// s_0, the reduced models alone (section 4 of [`predict_scaling`]).
    pub uncorrected: f64,
    /// The fitted correction factor, `scaling_coefficient / uncorrected`.
    pub correction: f64,
    /// The rigid bodies' closed form: the amplitude ratio minimising Eq. 4.4 between the two
    /// rigid-body responses (sections 1 and 2 of [`predict_scaling`]).
    pub rigid_body: f64,
    /// The amplitude ratio at which the rigid HWA settles where the rigid EPS does (Eq. R3 with
    /// friction; `c' / c` without; [`predict_scaling`], section 1).
    pub settled_angle_ratio: f64,
    /// tau_HWA of the reduced HWA at the uncorrected amplitude [s].
    pub tau_hwa: f64,
    /// The rigid EPS's time constant `J / c` (Eq. R1) [s].
    pub eps_time_constant: f64,
    /// The rigid HWA's time constant `J' / c'` [s].
    pub hwa_time_constant: f64,
    /// The EPS's total viscous damping at the steering wheel, `c = c_sw + c_ww + N^2 c_em + r_p
    /// C_f c_r` [N m s/rad].
    pub eps_damping: f64,
    /// The HWA's, `c' = c_sw' + c_ww' + N'^2 c_em'` [N m s/rad].
    pub hwa_damping: f64,
    /// The HWA's torsion-bar mode, `omega_t` of Eq. T1 [rad/s].
    pub hwa_torsion_frequency: f64,
    /// How strongly the pulse excites it, `2 |sin(omega_t tau / 2)|` of Eq. T2 (0 to 2).
    pub hwa_torsion_excitation: f64,
    /// The nine ratios HWA / EPS of Eq. 5.3 ([`SCALING_RATIOS`] order).
    pub ratios: [f64; 9],
    /// Whether every ratio lies in the correction's fit range (outside it the correction is
    /// evaluated at the range's ends).
    pub in_fit_range: bool,
}

/// The predicted scaling coefficient s_EPS2HWA of the HWA `hwa` against the EPS `eps` under the
/// experiment's pulse `excitation` (amplitude T_max, duration tau): Eq. 4.4 minimised between
/// the reduced models (sections 2 and 4 below), times the fitted correction
/// [`SCALING_CORRECTION`] (section 5). No allocation; about 5 ms on a host.
///
/// # Derivation
///
/// Notation: the HWA's parameters are primed; N = r_ww / (r_wg tan gamma) is the worm ratio
/// ([`crate::WormContact::ratio`]); J_m = J_wg + J_em and c_m = c_em are the motor side's inertia
/// and damping, J_w = J_sw + J_ww and c_w = c_sw + c_ww the wheel side's; the pulse is
/// `T_em = A (1(t) - 1(t - tau))` (Eqs. 4.5, 4.6), `A = T_max` for the EPS.
///
/// ## 1. The rigid-body limit
///
/// Both systems are free (F_r = 0, T_dr = 0, no spring to ground). With the torsion bar, the
/// shaft and the mesh rigid (`theta_sw = theta_ww`, `theta_em = theta_wg = N theta_ww`), Eqs. 3.1
/// to 3.5 (3.6 to 3.9) add up to one body at the steering wheel:
///
/// ```text
/// (R1)  J theta'' = N T_em - c theta' - T_f
///       J = J_sw + J_ww + N^2 (J_wg + J_em)  [+ r_p C_f m_r]     (EPS: x_r = C_f theta, Eqs. 3.2, 3.5)
///       c = c_sw + c_ww + N^2 c_em           [+ r_p C_f c_r]
/// ```
///
/// k_tb, k_ms and c_ms drop out (nothing moves across them). The flank friction's generalised
/// force on theta is `T_f = mu(v) F_N r_ww / sin(gamma)` (Eqs. 3.24, 3.25, 3.27, 3.28 with the
/// mesh rigid; `v = r_ww theta' / sin(gamma)` the sliding velocity of Eq. 3.26).
///
/// Friction linearised about rest, `mu(v) = mu_kmax C v`, is a viscous damper
/// `mu_kmax C F_N0 (r_ww / sin gamma)^2` (F_N0 = F_0 / sin(beta), the preload's normal force,
/// Eqs. 3.16 to 3.19): 1.43 N m s/rad on the default set, ten times c itself (0.142 for the
/// HWA, 0.230 for the EPS), and it would predict `s = (c' + 1.43) / (c + 1.43) = 0.95`. But the
/// tanh saturates at `C v ~ 1`, `theta' ~ 0.05 rad/s`, while the pulse drives the wheel at
/// ~50 rad/s: friction must be kept Coulomb, `mu = mu_kmax sgn v`, for all but the last instant.
/// Its normal force is `F_N = max(|F_C|, F_N0)` (Eqs. 3.18, 3.19, 3.22, 3.23): under load one
/// flank lifts and the drive works with the efficiency `eta_f = (cos b - mu tan g) / (cos b + mu
/// cot g)` forward, `eta_b = (cos b - mu cot g) / (cos b + mu tan g)` backward; with both flanks
/// in contact the preload's Coulomb torque `T_c = mu_kmax F_N0 r_ww / sin(gamma)` (0.075 N m)
/// acts. Three regimes, each first order:
///
/// ```text
/// (R2)  forward  (F_C >= F_N0):   (J_w + eta_f N^2 J_m) theta'' = eta_f N T_em - (c_w + eta_f N^2 c_m) theta'
///       preload (|F_C| < F_N0):   J theta'' = N T_em - c theta' - T_c
///       backward (F_C <= -F_N0):  (eta_b J_w + N^2 J_m) theta'' = N T_em - (eta_b c_w + N^2 c_m) theta'
/// ```
///
/// the regime set by the load the mesh passes to the wheel side, `L = J_w theta'' + c_w theta'`,
/// against the lift-off thresholds `r_ww F_N0 (cos g cos b -+ mu sin g)`. Under the pulse every
/// piece is an exponential of time constant J_r / c_r, and the motion stops where the preload
/// regime's rate reaches zero: the response is a sum of closed-form segments (`rigid.rs`).
/// Without friction the settled angle is the impulse through the ratio over the damping,
///
/// ```text
/// (R3)  theta(inf) = N A tau / c        (independent of the inertia)
/// ```
///
/// so matching the settled angles alone gives `s = c' / c`: 0.615 on the default set (0.627 with
/// the friction of R2), against s* = 0.7251. The rise matters: the EPS, damped by its rack,
/// rises with `J / c = 0.82 s`, the HWA with `J' / c' = 1.25 s`, and Eq. 4.4 weighs every sample
/// of [0, 5 tau_HWA] by `1 / |theta_EPS|`.
///
/// ## 2. Eq. 4.4 between two model responses: a weighted median
///
/// With theta_k the EPS angle and theta'_k(A) the HWA's at the samples t_k, Eq. 4.4 is
/// `sum_k |theta'_k(A) - theta_k| / |theta_k|`. Linearised in A about a, `theta'_k(A) =
/// theta'_k(a) + (A - a) d_k`, it is `sum_k w_k |A - c_k|` with
///
/// ```text
/// (M1)  c_k = a - (theta'_k(a) - theta_k) / d_k,    w_k = |d_k / theta_k|
/// ```
///
/// minimised by the weighted median of the c_k (the argument of `steerfeel::scaling_coefficient`),
/// iterated to one fixed point with tau_HWA (the first time theta' reaches 1 - 1/e of its value
/// at 5 tau_HWA, the experiment's definition) and the window [0, 5 tau_HWA] it sets. For a
/// response proportional to A (no Coulomb term) this is `s = weighted median over t in
/// (0, 5 tau_HWA] of theta(t) / theta'_1(t), with weights theta'_1(t) / theta(t)` (theta'_1 the
/// HWA's response to a unit pulse). Between the rigid bodies of section 1 it gives
/// [`ScalingPrediction::rigid_body`]: 0.6495 on the default set (-10 %), and over the nine
/// ratios in [0.5, 2] it misses s* by 11 % RMS, 35 % at worst. The rigid body is not enough.
///
/// ## 3. What the rigid body misses: the torsion-bar mode drags through the friction
///
/// The pulse's two edges set the steering wheel swinging on the torsion bar against the rest,
///
/// ```text
/// (T1)  omega_t^2 = k_tb (1 / J_sw + 1 / (J_ww + N^2 J_m))      (63 rad/s: a 100 ms period, near tau = 125 ms)
/// (T2)  amplitude ~ |1 - e^(i omega_t tau)| = 2 |sin(omega_t tau / 2)|
/// ```
///
/// Its torque passes through the mesh to the motor side: ±800 N of flank force in the HWA after
/// the pulse, decaying over ~2.5 s (only c_sw and the reflected c_em damp it). The friction,
/// `mu F_N >= mu |F_C|`, does not damp that oscillation (its direction is the mean motion's) but
/// drags the mean motion: about 1 N m, thirteen times T_c, and the HWA settles 21 % short of
/// the rigid body. In the EPS the rack's damping ends the oscillation within ~0.5 s (4 % short).
/// This is why s* depends on k_tb and J_sw, and not monotonically (s* = 0.630 at k_tb' = 0.6 k_tb
/// and 0.767 at 1.67 k_tb, where the rigid body gives 0.649 for both).
///
/// ## 4. The reduced models
///
/// So the prediction keeps the torsion bar (and the EPS's rack spring) and makes only the mesh
/// and the shaft rigid (`reduced.rs`):
///
/// ```text
/// (P1)  q = (theta_sw, theta_ww [, x_r]),   M q'' + C q' + K q = e_ww (N T_em - D)
///       M = diag(J_sw, J_ww + N^2 J_m [, m_r]),   C = diag(c_sw, c_ww + N^2 c_em [, c_r])
///       K: k_tb between theta_sw and theta_ww (Eqs. 3.1, 3.2 / 3.6, 3.7);
///          r_p k_r (C_f theta_ww - x_r) on the column, k_r (C_f theta_ww - x_r) on the rack (Eqs. 3.2, 3.5)
/// (P2)  D = mu_kmax tanh(C v) F_N r_ww / sin(gamma),   v = r_ww theta_ww' / sin(gamma)   (Eq. 3.26)
///       F_N = max(|F_C|, F_N0),   r_wg (F_C sin g cos b + mu(v) F_N cos g) = T_em - N J_m theta_ww'' - N c_em theta_ww'
///                                                               (Eqs. 3.3, 3.4, 3.24, 3.27, shaft rigid)
/// ```
///
/// Linear but for D. The linear part is integrated exactly, `x_(k+1) = e^(A h) x_k + Gamma_T T +
/// Gamma_D D` (the matrix exponential, h <= 1 ms, the pulse's end on a step boundary), with D
/// held over each step and implicit in the column's rate (one monotone scalar equation per step,
/// stable however sharp the tanh). With the mesh and the shaft made stiff (k_c, k_ms x 100) the
/// full model follows the reduced one to 0.02 %; with the paper's values, to ~1 % (the flank
/// contact's own compliance is what is left). The weighted median of section 2 between the
/// reduced EPS and the reduced HWA (500 samples over [0, 5 tau_HWA], a forward difference for
/// d_k) is [`ScalingPrediction::uncorrected`], s_0.
///
/// ## 5. The fitted correction
///
/// What the reduced models leave out, mainly the flank contact's compliance, through which the
/// torsion oscillation's changes of flank excite the motor-against-wheel mode, is a small smooth
/// function of the ratios:
///
/// ```text
/// (F1)  s = s_0 exp(sum_j beta_j phi_j(ln r)),   phi: 1, the nine ln r_i, and the few products ln r_i ln r_j that matter
/// ```
///
/// fitted by least squares on ln(s* / s_0) over a Latin hypercube of the nine ratios in [0.5, 2]
/// by `crates/steerfeel/examples/fit_scaling.rs` ([`SCALING_CORRECTION`], compiled in from
/// `crates/steerfeel-core/data/scaling_correction.rs`, whose header gives its version, what it
/// was fitted on, its held-out accuracy and the command that refits it). Each ln r is clamped to
/// the fit range before the polynomial is evaluated. The correction is fitted on the embedded
/// EPS; for another EPS the physics of sections 1 to 4 carries the prediction and the correction
/// is a small bias term.
///
/// Accuracy of the version-1 fit on held-out points (`|s_pred / s* - 1|`; the data file has the
/// current numbers): over [0.5, 2], RMS 0.28 %, max 0.96 % (uncorrected 0.35 % / 1.26 %; rigid
/// body 11.5 % / 35 %); over [0.25, 4], RMS 0.86 %, max 5.6 % (uncorrected 0.82 % / 6.1 %). EPS
/// rack, pulse and friction changes at equal HWA/EPS ratios: within 0.35 %.
///
/// ## Which ratios matter
///
/// Shares of the variance of ln s* over the design (each ratio with its quadratic and
/// interaction terms), and one ratio at a time over [0.5, 2] with the others at 1:
///
/// * c_em' / c_em: 72 % (elasticity +0.51, the damping of section 1); s from 0.52 to 1.03.
/// * J_sw': 8 % and k_tb': 3 %, the torsion mode of section 3, not monotone: s between 0.636 and
///   0.726 over J_sw' (highest at the default), between 0.627 and 0.777 over k_tb'.
/// * c_sw': 6 % (s from 0.68 to 0.82); J_em': 3 % (the rise; 0.674 to 0.732, highest inside).
/// * J_wg', J_ww', k_ms', c_ms': 0.1 % or less (under 0.3 % one at a time).
///
/// A full quadratic in the log-ratios explains only 92 % of that variance (the torsion mode is
/// not quadratic); as a predictor without the models it misses s* by 6.9 % RMS, 24 % at worst, on
/// held-out points: the physics carries the prediction, the fitted correction trims it.
///
/// # Example
///
/// ```
/// use steerfeel_core::{predict_scaling, EpsParams, Excitation, HwaParams};
/// let p = predict_scaling(&EpsParams::default(), &HwaParams::default(), &Excitation::default()).unwrap();
/// assert!((p.scaling_coefficient - 0.7251).abs() < 0.005); // the searched s* of the default set
/// ```
pub fn predict_scaling(
    eps: &EpsParams,
    hwa: &HwaParams,
    excitation: &Excitation,
) -> Result<ScalingPrediction, PredictionError> {
    let (t_max, duration) = (excitation.reference_amplitude, excitation.duration);
    // Sections 1 and 2: the rigid bodies, also the starting point of section 4's iteration.
    let eps_rigid = RigidDrive::new(
        &eps.steering_wheel,
        &eps.column,
        &eps.worm,
        &eps.motor,
        &eps.worm_drive,
        Some(&eps.rack),
    );
    let hwa_rigid = RigidDrive::new(
        &hwa.steering_wheel,
        &hwa.column,
        &hwa.worm,
        &hwa.motor,
        &hwa.worm_drive,
        None,
    );
    let reference = PulseResponse::new(&eps_rigid, t_max, duration);
    let settled = reference.settled_angle();
    if !settled.is_finite() {
        return Err(PredictionError::NoSettling { system: "EPS" });
    }
    if settled == 0.0 {
        return Err(PredictionError::NoMotion { system: "EPS" });
    }
    let hwa_at = |a: f64| PulseResponse::new(&hwa_rigid, a, duration);
    if !hwa_at(t_max).settled_angle().is_finite() {
        return Err(PredictionError::NoSettling { system: "HWA" });
    }
    let settled_amplitude =
        settled_match(&hwa_at, settled, t_max).ok_or(PredictionError::NoMotion { system: "HWA" })?;
    let hwa_time_constant = hwa_rigid.inertia() / hwa_rigid.damping();
    let (rigid_amplitude, rigid_tau) = rigid_minimiser(&reference, &hwa_at, settled_amplitude, hwa_time_constant)?;
    // Section 4: the reduced models.
    let models = (ReducedModel::eps(eps), ReducedModel::hwa(hwa));
    let (amplitude, tau_hwa) = reduced_minimiser(&models, t_max, duration, rigid_amplitude, rigid_tau)?;
    // Section 5: the correction.
    let uncorrected = amplitude / t_max;
    let ratios = scaling_ratios(eps, hwa);
    let correction = SCALING_CORRECTION.factor(&ratios);
    let s = uncorrected * correction;
    let rest = hwa.column.inertia + hwa_rigid.n * hwa_rigid.n * hwa_rigid.j_motor;
    let omega_t = math::sqrt(hwa.torsion_bar.stiffness * (1.0 / hwa.steering_wheel.inertia + 1.0 / rest));
    Ok(ScalingPrediction {
        scaling_coefficient: s,
        amplitude: s * t_max,
        uncorrected,
        correction,
        rigid_body: rigid_amplitude / t_max,
        settled_angle_ratio: settled_amplitude / t_max,
        tau_hwa,
        eps_time_constant: eps_rigid.inertia() / eps_rigid.damping(),
        hwa_time_constant,
        eps_damping: eps_rigid.damping(),
        hwa_damping: hwa_rigid.damping(),
        hwa_torsion_frequency: omega_t,
        hwa_torsion_excitation: 2.0 * math::sin(0.5 * omega_t * duration).abs(),
        ratios,
        in_fit_range: SCALING_CORRECTION.covers(&ratios),
    })
}

#[cfg(test)]
mod tests;
