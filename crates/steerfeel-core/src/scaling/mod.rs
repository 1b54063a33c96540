//! The scaling coefficient s_EPS2HWA predicted without the search: Eq. 5.3 solved for s as a
//! function of the HWA/EPS ratios, the EPS reference pulse and the EPS rack
//! ([`predict_scaling`]). No allocation; about 5 ms on a host, against about 30 ms for the
//! searched s* (`steerfeel::scaling_coefficient`).
//!
//! The derivation (the rigid-body limit, Eq. 4.4 as a weighted median, the torsion-bar mode's
//! friction drag, the reduced models, the fitted correction) is the document
//! [`docs/scaling-prediction.md`](../../../../docs/scaling-prediction.md) at the repository's
//! root; its sections are the ones this module's docs cite. The files: `rigid.rs` (sections 1,
//! 2: the closed form), `reduced.rs` (section 4; its matrix exponential is the crate's `expm`), `minimise.rs` (the Eq. 4.4
//! iterations), the correction's data in `crates/steerfeel-core/data/scaling_correction.rs`
//! (section 5).

mod minimise;
mod reduced;
mod rigid;

#[path = "../../data/scaling_correction.rs"]
mod correction_data;

use crate::error::Num;
use crate::math;
use crate::params::{EpsParams, Excitation, HwaParams};
use minimise::{reduced_minimiser, rigid_minimiser, settled_match, ReducedProblem};
use reduced::ReducedModel;
use rigid::{PulseResponse, RigidDrive};

/// Declares [`ScalingRatio`] from one table (variant, the paper's symbol, the field it is of), so
/// its names, its order and its field accessors cannot disagree.
macro_rules! scaling_ratios {
    ($($(#[doc = $doc:literal])* $variant:ident = $symbol:literal, $section:ident . $key:ident;)*) => {
        /// One of the nine HWA/EPS parameter ratios of Eq. 5.3 (HWA value over EPS value): a
        /// typed key of the field it is of, in [`EpsParams`] and [`HwaParams`] alike (both
        /// systems have the section). The TOML path (`hwa.motor.inertia`) is the front ends' to
        /// form, from [`ScalingRatio::section`] and [`ScalingRatio::key`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum ScalingRatio {
            $($(#[doc = $doc])* $variant,)*
        }

        impl ScalingRatio {
            /// The nine ratios in the order of Eq. 5.3 (of [`ScalingPrediction::ratios`] and of the
            /// correction's factor indices).
            pub const ALL: [ScalingRatio; 9] = [$(ScalingRatio::$variant),*];

            /// The paper's symbol of the parameter, e.g. `J_em` (the ratio is `J_em'/J_em`).
            pub const fn symbol(self) -> &'static str {
                match self {
                    $(ScalingRatio::$variant => $symbol,)*
                }
            }

            /// The snake_case name, the section's and the key's, e.g. `motor_inertia`.
            pub const fn name(self) -> &'static str {
                match self {
                    $(ScalingRatio::$variant => concat!(stringify!($section), "_", stringify!($key)),)*
                }
            }

            /// The section (TOML table within the system) of the parameter, e.g. `motor`.
            pub const fn section(self) -> &'static str {
                match self {
                    $(ScalingRatio::$variant => stringify!($section),)*
                }
            }

            /// The parameter's key within its section, e.g. `inertia`.
            pub const fn key(self) -> &'static str {
                match self {
                    $(ScalingRatio::$variant => stringify!($key),)*
                }
            }

            /// The EPS value of the parameter.
            pub const fn eps(self, eps: &EpsParams) -> f64 {
                match self {
                    $(ScalingRatio::$variant => eps.$section.$key,)*
                }
            }

            /// The HWA value of the parameter.
            pub const fn hwa(self, hwa: &HwaParams) -> f64 {
                match self {
                    $(ScalingRatio::$variant => hwa.$section.$key,)*
                }
            }

            /// The HWA value of the parameter, to set.
            pub fn hwa_mut(self, hwa: &mut HwaParams) -> &mut f64 {
                match self {
                    $(ScalingRatio::$variant => &mut hwa.$section.$key,)*
                }
            }
        }
    };
}

scaling_ratios! {
    /// J_em'/J_em, the motor rotor inertia.
    MotorInertia = "J_em", motor.inertia;
    /// J_wg'/J_wg, the worm inertia.
    WormInertia = "J_wg", worm.inertia;
    /// J_ww'/J_ww, the column and worm wheel inertia.
    ColumnInertia = "J_ww", column.inertia;
    /// J_sw'/J_sw, the steering wheel inertia.
    SteeringWheelInertia = "J_sw", steering_wheel.inertia;
    /// k_ms'/k_ms, the motor shaft stiffness.
    MotorShaftStiffness = "k_ms", motor.shaft_stiffness;
    /// k_tb'/k_tb, the torsion bar stiffness.
    TorsionBarStiffness = "k_tb", torsion_bar.stiffness;
    /// c_em'/c_em, the motor damping.
    MotorDamping = "c_em", motor.damping;
    /// c_ms'/c_ms, the motor shaft damping.
    MotorShaftDamping = "c_ms", motor.shaft_damping;
    /// c_sw'/c_sw, the steering wheel damping.
    SteeringWheelDamping = "c_sw", steering_wheel.damping;
}

/// The ratios HWA value / EPS value of Eq. 5.3, in [`ScalingRatio::ALL`] order (1 where both
/// values are equal, zero included; +inf where only the EPS value is zero).
pub fn scaling_ratios(eps: &EpsParams, hwa: &HwaParams) -> [f64; 9] {
    ScalingRatio::ALL.map(|r| {
        let (e, h) = (r.eps(eps), r.hwa(hwa));
        if e == h {
            1.0
        } else {
            h / e
        }
    })
}

/// One term of the fitted correction: its coefficient times the product of the log-ratios
/// `ln(HWA / EPS)` it names (none: the constant; one: a first-order term; two: a second-order one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectionTerm {
    /// Indices into [`ScalingRatio::ALL`] of the log-ratios multiplied.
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
    /// `ln(s* / s_0)` at the ratios (HWA / EPS, [`ScalingRatio::ALL`] order), each clamped to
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
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PredictionError {
    /// The system does not settle after the pulse (no damping).
    #[error("the {system} does not settle after the pulse (no damping): no scaling coefficient")]
    NoSettling {
        /// `EPS` or `HWA`.
        system: &'static str,
    },
    /// The reduced model of the system does not move under the pulse: its friction, taken as
    /// Coulomb's above breakaway, holds it. The full models' tanh friction (Eq. 3.26) is 0 at
    /// rest and lets them creep below breakaway, so the search on them may still find s*.
    #[error(
        "the {system} does not move under a pulse of {} N m in the prediction's reduced model, which takes \
         the friction of Eq. 3.26 as Coulomb's above a breakaway of {} N m at the motor; the full models' tanh \
         friction lets it creep below breakaway, so the search on them may still find s*, but the prediction \
         has no answer",
        Num(*amplitude),
        Num(*breakaway)
    )]
    NoMotion {
        /// `EPS` or `HWA`.
        system: &'static str,
        /// The pulse amplitude at the motor [N m] (the EPS's T_max, or the HWA's amplitude the
        /// prediction had reached).
        amplitude: f64,
        /// The reduced model's breakaway torque at the motor, `mu_kmax F_N0 r_ww / (N sin gamma)`
        /// [N m].
        breakaway: f64,
    },
    /// The system's pulse response leaves floating-point range (a damping or inertia of many
    /// orders of magnitude, `1e300`): it is damped, but its numbers cannot be formed.
    #[error(
        "the {system}'s pulse response is out of floating-point range (its damping or inertia is extreme, e.g. \
         1e300): no scaling coefficient"
    )]
    OutOfRange {
        /// `EPS` or `HWA`.
        system: &'static str,
    },
    /// The rigid response's contact switches between two regimes at one instant more often
    /// than its closed form follows (a flank load held at its lift-off threshold).
    #[error(
        "the {system}'s rigid-body response under the pulse switches back and forth between two worm contact \
         regimes at t = {} s (a flank load held at its lift-off threshold), which the prediction's closed form \
         cannot follow: no scaling coefficient (the search on the full models may still find s*)",
        Num(*time)
    )]
    RegimeSwitching {
        /// `EPS` or `HWA`.
        system: &'static str,
        /// When the switching starts [s].
        time: f64,
    },
    /// An amplitude iteration did not settle in its rounds.
    #[error(
        "the predicted amplitude did not settle in {rounds} rounds (Eq. 4.4's minimum and tau_HWA): the \
         prediction has no answer (the search on the full models may still find s*)"
    )]
    NotConverged {
        /// The rounds taken.
        rounds: usize,
    },
    /// The search over the amplitude that takes over from the fixed point reached its bound of
    /// work before a minimum (a set whose HWA settles over a long window).
    #[error(
        "the prediction's search over the amplitude stopped at its bound of work ({} reduced-model steps over \
         {evaluations} amplitudes: the HWA settles over a long window here): the prediction has no answer (the \
         search on the full models may still find s*)",
        Num(*steps)
    )]
    WorkBound {
        /// The amplitudes evaluated.
        evaluations: usize,
        /// The reduced-model steps taken.
        steps: f64,
    },
}

/// Why the rigid `drive`'s pulse `response` does not settle: its contact switching faster than
/// the closed form follows, no damping (a total damping of 0), or numbers out of range (a damping
/// or inertia so large or small that the response overflows).
fn unsettled(drive: &RigidDrive, response: &PulseResponse, system: &'static str) -> PredictionError {
    if let Some(time) = response.switching_stalled() {
        PredictionError::RegimeSwitching { system, time }
    } else if drive.damping() == 0.0 {
        PredictionError::NoSettling { system }
    } else {
        PredictionError::OutOfRange { system }
    }
}

/// The smallest settled angle the prediction resolves [rad]: below it a response is out of
/// floating-point range for the amplitude search (a damping of 1e300).
const RESOLVED_ANGLE: f64 = 1e-200;

/// Why the rigid `drive` does not move under a pulse of `amplitude` [N m] for `duration` [s]:
/// friction holds it, or its damping is so large that even without friction its angle,
/// `amplitude duration / c`, is below [`RESOLVED_ANGLE`].
fn unmoved(drive: &RigidDrive, amplitude: f64, duration: f64, system: &'static str) -> PredictionError {
    if (amplitude * duration).abs() / drive.damping() < RESOLVED_ANGLE {
        PredictionError::OutOfRange { system }
    } else {
        PredictionError::NoMotion {
            system,
            amplitude,
            breakaway: drive.breakaway(),
        }
    }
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
    /// The nine ratios HWA / EPS of Eq. 5.3 ([`ScalingRatio::ALL`] order).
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
        return Err(unsettled(&eps_rigid, &reference, "EPS"));
    }
    if settled == 0.0 {
        return Err(unmoved(&eps_rigid, t_max, duration, "EPS"));
    }
    let hwa_at = |a: f64| PulseResponse::new(&hwa_rigid, a, duration);
    let hwa_at_t_max = hwa_at(t_max);
    if !hwa_at_t_max.settled_angle().is_finite() {
        return Err(unsettled(&hwa_rigid, &hwa_at_t_max, "HWA"));
    }
    if settled.abs() < RESOLVED_ANGLE {
        return Err(PredictionError::OutOfRange { system: "EPS" }); // the angle the HWA is to reach
    }
    // The amplitude that settles the rigid HWA where the rigid EPS settles; where the secant
    // finds none (a settled angle flat in the amplitude: a preload near 0, a rack of tonnes),
    // the viscous estimate c' / c of section 1 starts the minimiser instead.
    let settled_amplitude = match settled_match(&hwa_at, settled, t_max) {
        Some(a) => a,
        None => match unmoved(&hwa_rigid, t_max, duration, "HWA") {
            out_of_range @ PredictionError::OutOfRange { .. } => return Err(out_of_range),
            _ => t_max * hwa_rigid.damping() / eps_rigid.damping(),
        },
    };
    let hwa_time_constant = hwa_rigid.inertia() / hwa_rigid.damping();
    let (rigid_amplitude, rigid_tau) = rigid_minimiser(
        &reference,
        &hwa_at,
        settled_amplitude,
        hwa_time_constant,
        hwa_rigid.breakaway(),
    )?;
    // Section 4: the reduced models.
    let models = (ReducedModel::eps(eps), ReducedModel::hwa(hwa));
    let problem = ReducedProblem {
        models: &models,
        t_max,
        duration,
        breakaway: hwa_rigid.breakaway(),
    };
    let (amplitude, tau_hwa) = reduced_minimiser(&problem, rigid_amplitude, rigid_tau)?;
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
