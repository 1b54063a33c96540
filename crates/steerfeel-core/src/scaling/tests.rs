//! Unit tests of the prediction: the rigid-body limits the closed form is derived from
//! (Eqs. R1 to R3 of `predict_scaling`'s documentation), its failures, and the correction's evaluation.

use super::rigid::{PulseResponse, RigidDrive};
use super::*;
use crate::model::worm::WormContact;

fn rigid(eps: &EpsParams, rack: bool) -> RigidDrive {
    RigidDrive::new(
        &eps.steering_wheel,
        &eps.column,
        &eps.worm,
        &eps.motor,
        &eps.worm_drive,
        rack.then_some(&eps.rack),
    )
}

/// The default EPS without flank friction.
fn frictionless() -> EpsParams {
    let mut p = EpsParams::default();
    p.worm_drive.friction_max = 0.0;
    p
}

/// Eq. R3: without friction a rigid body settles at `N A tau / c`, whatever its inertia.
#[test]
fn rigid_body_settles_at_the_impulse_through_the_ratio_over_the_damping() {
    let p = frictionless();
    let n = WormContact::new(&p.worm_drive).ratio();
    let c = p.steering_wheel.damping + p.column.damping + n * n * p.motor.damping;
    let (a, tau) = (4.5, 0.125);
    let want = n * a * tau / c;
    let got = PulseResponse::new(&rigid(&p, false), a, tau).settled_angle();
    assert!((got / want - 1.0).abs() < 1e-12, "{got} vs {want}");
    let mut heavy = p;
    heavy.motor.inertia *= 3.0;
    heavy.steering_wheel.inertia *= 2.0;
    let got = PulseResponse::new(&rigid(&heavy, false), a, tau).settled_angle();
    assert!(
        (got / want - 1.0).abs() < 1e-12,
        "inertia changes the settled angle: {got} vs {want}"
    );
    // The EPS: the rack's damping r_p C_f c_r joins c.
    let r = &p.rack;
    let want = n * a * tau / (c + r.pinion_radius * r.c_factor * r.damping);
    let got = PulseResponse::new(&rigid(&p, true), a, tau).settled_angle();
    assert!((got / want - 1.0).abs() < 1e-12, "EPS {got} vs {want}");
}

/// Eq. R1 without friction: the rise under the pulse is the first-order one,
/// `theta = (N A / c) (t - (J / c) (1 - e^(-c t / J)))`, and the rate decays with J / c after it.
#[test]
fn rigid_body_rises_with_its_time_constant() {
    let p = frictionless();
    let d = rigid(&p, true);
    let (j, c, n, a, tau) = (d.inertia(), d.damping(), d.n, 4.5, 0.125);
    let response = PulseResponse::new(&d, a, tau);
    for t in [0.001, 0.01, 0.05, 0.1, 0.125] {
        let want = n * a / c * (t - j / c * (1.0 - libm::exp(-c * t / j)));
        let got = response.angle(t);
        assert!((got / want - 1.0).abs() < 1e-10, "t = {t}: {got} vs {want}");
    }
    let settled = response.settled_angle();
    let left = |t: f64| settled - response.angle(t);
    let ratio = left(1.125) / left(0.125);
    assert!((ratio / libm::exp(-c / j) - 1.0).abs() < 1e-9, "decay {ratio}");
}

/// Equal EPS and HWA parameters but no rack damping and no friction: the settled angles are
/// equal at equal amplitudes (Eq. R3: the rack's mass does not change where it settles), so the
/// settled-angle ratio is 1; with rack damping it is `c' / c`.
#[test]
fn equal_parameters_without_rack_damping_settle_at_a_ratio_of_one() {
    let mut eps = frictionless();
    eps.rack.damping = 0.0;
    let hwa_at = |p: &EpsParams, a: f64| PulseResponse::new(&rigid(p, false), a, 0.125);
    let settled = PulseResponse::new(&rigid(&eps, true), 4.5, 0.125).settled_angle();
    let s = minimise::settled_match(&|a| hwa_at(&eps, a), settled, 4.5).unwrap() / 4.5;
    assert!((s - 1.0).abs() < 1e-12, "{s}");
    let eps = frictionless();
    let settled = PulseResponse::new(&rigid(&eps, true), 4.5, 0.125).settled_angle();
    let s = minimise::settled_match(&|a| hwa_at(&eps, a), settled, 4.5).unwrap() / 4.5;
    let (c_hwa, c_eps) = (rigid(&eps, false).damping(), rigid(&eps, true).damping());
    assert!(
        (s / (c_hwa / c_eps) - 1.0).abs() < 1e-12,
        "{s} vs c'/c = {}",
        c_hwa / c_eps
    );
}

/// With nothing but the steering wheel, column and motor (no rack: identical systems), the
/// rigid closed form's Eq. 4.4 minimum is the reference amplitude itself, friction or not.
#[test]
fn identical_rigid_systems_give_a_scaling_coefficient_of_one() {
    let eps = EpsParams::default();
    let d = rigid(&eps, false);
    let reference = PulseResponse::new(&d, 4.5, 0.125);
    let hwa_at = |a: f64| PulseResponse::new(&d, a, 0.125);
    let tau0 = d.inertia() / d.damping();
    let (a, _) = minimise::rigid_minimiser(&reference, &hwa_at, 4.0, tau0, 1.0).unwrap();
    assert!((a / 4.5 - 1.0).abs() < 1e-9, "{a}");
}

/// The default set's prediction against its searched s* = 0.72507 (steerfeel's
/// `scaling_coefficient`): the reduced models alone within 0.3 % (measured +0.08 %), and the
/// rigid body's -10 % as `predict_scaling`'s documentation derives.
#[test]
fn default_set_prediction_matches_the_searched_coefficient() {
    let p = predict_scaling(&EpsParams::default(), &HwaParams::default(), &Excitation::default()).unwrap();
    let s_star = 0.72507;
    assert!((p.uncorrected / s_star - 1.0).abs() < 3e-3, "{p:?}");
    assert!((p.scaling_coefficient / s_star - 1.0).abs() < 3e-3, "{p:?}");
    assert!((p.rigid_body / s_star - 1.0 + 0.104).abs() < 0.01, "{p:?}");
    assert_eq!(p.ratios, [1.0; 9]);
    assert!(p.in_fit_range);
    assert!((p.amplitude - p.scaling_coefficient * 4.5).abs() < 1e-12);
    assert!((p.tau_hwa - 0.983).abs() < 0.02, "tau {}", p.tau_hwa);
    assert!(
        (p.hwa_torsion_frequency - 62.7).abs() < 0.5,
        "{}",
        p.hwa_torsion_frequency
    );
}

/// No damping anywhere: nothing settles. A pulse below the preload's Coulomb torque: nothing moves.
#[test]
fn predictions_that_cannot_exist_are_errors() {
    let mut eps = frictionless();
    eps.steering_wheel.damping = 0.0;
    eps.column.damping = 0.0;
    eps.motor.damping = 0.0;
    eps.rack.damping = 0.0;
    let hwa = HwaParams {
        steering_wheel: eps.steering_wheel,
        torsion_bar: eps.torsion_bar,
        column: eps.column,
        worm: eps.worm,
        motor: eps.motor,
        worm_drive: eps.worm_drive,
    };
    let e = predict_scaling(&eps, &hwa, &Excitation::default());
    assert_eq!(e, Err(PredictionError::NoSettling { system: "EPS" }));
    let weak = Excitation {
        reference_amplitude: 1e-4,
        ..Excitation::default()
    };
    let e = predict_scaling(&EpsParams::default(), &HwaParams::default(), &weak);
    assert!(
        matches!(e, Err(PredictionError::NoMotion { system: "EPS", amplitude, breakaway }) if amplitude == 1e-4 && breakaway > amplitude),
        "{e:?}"
    );
}

/// A damping of 1e300 is damping: the response leaves floating-point range, and the error says
/// so rather than "no damping".
#[test]
fn an_extreme_damping_is_out_of_range_not_undamped() {
    for system in ["EPS", "HWA"] {
        let (mut eps, mut hwa) = (EpsParams::default(), HwaParams::default());
        match system {
            "EPS" => eps.column.damping = 1e300,
            _ => hwa.column.damping = 1e300,
        }
        let e = predict_scaling(&eps, &hwa, &Excitation::default());
        assert_eq!(e, Err(PredictionError::OutOfRange { system }), "{system}");
    }
}

/// The correction's polynomial, its clamping and its range check.
#[test]
fn correction_evaluates_its_terms_with_the_ratios_clamped() {
    const TERMS: [CorrectionTerm; 3] = [
        CorrectionTerm {
            factors: [None, None],
            coefficient: 0.01,
        },
        CorrectionTerm {
            factors: [Some(6), None],
            coefficient: 0.5,
        },
        CorrectionTerm {
            factors: [Some(3), Some(5)],
            coefficient: -0.2,
        },
    ];
    let c = ScalingCorrection {
        version: 1,
        fit_range: [0.5, 2.0],
        clamp_range: [0.5, 2.0],
        points: 0,
        held_out_rms: 0.0,
        held_out_max: 0.0,
        terms: &TERMS,
    };
    let mut r = [1.0; 9];
    assert!((c.log_factor(&r) - 0.01).abs() < 1e-15);
    r[6] = 1.5;
    r[3] = 0.8;
    r[5] = 1.2;
    let want = 0.01 + 0.5 * libm::log(1.5) - 0.2 * libm::log(0.8) * libm::log(1.2);
    assert!((c.log_factor(&r) - want).abs() < 1e-15);
    assert!((c.factor(&r) - libm::exp(want)).abs() < 1e-15);
    assert!(c.covers(&r));
    r[6] = 8.0; // clamped to 2
    let want = 0.01 + 0.5 * libm::log(2.0) - 0.2 * libm::log(0.8) * libm::log(1.2);
    assert!((c.log_factor(&r) - want).abs() < 1e-15);
    assert!(!c.covers(&r));
    r[6] = 0.0; // clamped to 0.5
    let want = 0.01 + 0.5 * libm::log(0.5) - 0.2 * libm::log(0.8) * libm::log(1.2);
    assert!((c.log_factor(&r) - want).abs() < 1e-15);
}

/// The ratios of equal parameter sets are all 1, zeros included; others are HWA over EPS.
#[test]
fn ratios_are_hwa_over_eps() {
    let mut eps = EpsParams::default();
    eps.motor.shaft_damping = 0.0;
    let mut hwa = HwaParams::default();
    hwa.motor.shaft_damping = 0.0;
    hwa.steering_wheel.inertia = 2.0 * eps.steering_wheel.inertia;
    let r = scaling_ratios(&eps, &hwa);
    assert_eq!(r[3], 2.0);
    assert_eq!(r[7], 1.0);
    assert!(r.iter().enumerate().all(|(i, &v)| i == 3 || v == 1.0));
}

/// The compiled-in correction names only the nine ratios and was fitted on [0.5, 2].
#[test]
fn compiled_in_correction_is_well_formed() {
    let c = SCALING_CORRECTION;
    assert!(c
        .terms
        .iter()
        .flat_map(|t| t.factors.iter().flatten())
        .all(|&i| usize::from(i) < 9));
    assert!(c.fit_range[0] <= 1.0 && c.fit_range[1] >= 1.0);
    assert!(c.terms.iter().all(|t| t.coefficient.is_finite()));
}

/// Regression (issue 20, mutant 456 of seed 1): a motor damping 2e5 times the paper's holds the HWA's
/// flank load at its lift-off threshold when the pulse ends, and the rigid closed form switches
/// between the two regimes at that instant until it runs out of segments. That is said as such,
/// not as a number out of floating-point range.
#[test]
fn a_contact_switching_at_one_instant_is_named() {
    let mut eps = EpsParams::default();
    eps.motor.damping = 46.720_400_473_014_46;
    let mut hwa = HwaParams::default();
    hwa.motor.damping = eps.motor.damping;
    let e = predict_scaling(&eps, &hwa, &Excitation::default());
    assert!(
        matches!(e, Err(PredictionError::RegimeSwitching { system: "HWA", time }) if (time - 0.125).abs() < 1e-3),
        "{e:?}"
    );
}
