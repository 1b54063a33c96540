//! The scaling coefficient s_EPS2HWA predicted without the search: Eq. 5.3 solved for s as a
//! function of the HWA/EPS ratios, the EPS reference pulse and the EPS rack
//! ([`predict_scaling`]). No allocation; about 5 ms on a host, against about 30 ms for the
//! searched s* (`steerfeel::scaling_coefficient`).
//!
//! The derivation (the rigid-body limit, Eq. 4.4 as a weighted median, the torsion-bar mode's
//! friction drag, the reduced models, the fitted correction) is the document
//! [`docs/scaling-prediction.md`](../../../../docs/scaling-prediction.md) at the repository's
//! root; its sections are the ones this module's docs cite. The files: `rigid.rs` (sections 1,
//! 2: the closed form), `reduced.rs` and `linalg.rs` (section 4), `minimise.rs` (the Eq. 4.4
//! iterations), the correction's data in `crates/steerfeel-core/data/scaling_correction.rs`
//! (section 5).

mod linalg;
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
/// low-order polynomial in the log-ratios (Eq. F1 of the derivation, [`predict_scaling`]).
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
    /// s_0, the reduced models alone (section 4 of the derivation, [`predict_scaling`]).
    pub uncorrected: f64,
    /// The fitted correction factor, `scaling_coefficient / uncorrected`.
    pub correction: f64,
    /// The rigid bodies' closed form: the amplitude ratio minimising Eq. 4.4 between the two
    /// rigid-body responses (sections 1 and 2 of the derivation, [`predict_scaling`]).
    pub rigid_body: f64,
    /// The amplitude ratio at which the rigid HWA settles where the rigid EPS does (Eq. R3 with
    /// friction; `c' / c` without; section 1 of the derivation, [`predict_scaling`]).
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
/// the reduced models (sections 2 and 4 of the derivation), times the fitted correction
/// [`SCALING_CORRECTION`] (section 5). No allocation; about 5 ms on a host.
///
/// The derivation, section by section (the rigid-body limit R1-R3, Eq. 4.4 as a weighted median
/// M1, the torsion-bar mode's friction drag T1-T2, the reduced models P1-P2, the fitted correction
/// F1, and which ratios matter), is the document [`docs/scaling-prediction.md`][derivation] at the
/// repository's root.
///
/// [derivation]: ../../../../docs/scaling-prediction.md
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
