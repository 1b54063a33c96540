//! The tracking strategy (the emulation's inverse fed forward, a PD on the HWA's motor encoder)
//! against its targets: on the default set and other references, re-simulated by another
//! integrator; over a fixed random design of HWAs, exact and with the ECU's model off; its ECU
//! form (f64 bit for bit from its own log, f32 within a stated bound, its cost); and the bad
//! options of the study.

mod common;

use common::{check, other_references, recheck, Expect, CHECK_SOLVER};
use steerfeel::ecu::Tracking;
use steerfeel::matching::closed_loop::{self, Sensors};
use steerfeel::matching::reference::{ramps_to_table, sample_reference_ramps};
use steerfeel::matching::study::{run_match_study, MatchStudyConfig, StrategyOutcome};
use steerfeel::matching::{self, MatchConfig, Matching, Status, Strategy};
use steerfeel::{simulate, Error, FrictionLaw, Hwa, Inputs, NoProgress, Parameters, Sampling, Signal, SystemKind};

fn tracking(params: &Parameters, reference: &Signal) -> Matching {
    matching::match_eps(params, reference, &[Strategy::Tracking], &MatchConfig::default()).expect("runs")
}

#[test]
fn tracking_is_the_default_and_meets_the_default_set_targets_in_another_integrator() {
    assert_eq!(Strategy::DEFAULT, Strategy::Tracking);
    let p = Parameters::embedded();
    let m = tracking(&p, &Signal::pulse(4.5, 0.125));
    let e = recheck(&p, &m, Strategy::Tracking);
    // The targets on the default set: <= 2 % in [0, tau], <= 1 % over [0, 5 tau_HWA]
    // (measured 0.068 % and 0.002 %: the inverse's feedforward is exact here, and the PD holds
    // the drift the open-loop emulation has, 0.170 % and 0.154 %).
    assert!(e.window_pct <= 2.0 && e.whole_window_pct <= 1.0, "{e:?}");
    assert!(e.window_pct < 0.15 && e.whole_window_pct < 0.05, "{e:?}");
    let r = m.result(Strategy::Tracking).unwrap();
    for (got, want, name) in [
        (e.window_pct, r.errors.window_pct, "window"),
        (e.whole_window_pct, r.errors.whole_window_pct, "whole window"),
    ] {
        check(
            got,
            &Expect {
                name,
                want,
                tol: 0.01,
                why: "the written torque replayed by RK4 at 20 us vs the closed loop on Dopri5 at rtol 1e-6",
            },
        );
    }
    // Its ECU cost is within the budget of 5 000 multiply-adds per 1 kHz sample.
    assert!(r.cost.multiply_adds <= 5000, "{:?}", r.cost);
}

#[test]
fn tracking_holds_for_other_references() {
    let p = Parameters::embedded();
    let references = other_references();
    for (name, reference) in references {
        let m = tracking(&p, &reference);
        let e = recheck(&p, &m, Strategy::Tracking);
        // The default set's targets for every reference.
        assert!(e.window_pct <= 2.0 && e.whole_window_pct <= 1.0, "{name}: {e:?}");
        assert_eq!(m.result(Strategy::Tracking).unwrap().status, Status::Meets, "{name}");
    }
}

/// A fixed design of 32 HWAs (every Eq. 5.3 ratio log-uniform in [0.5, 2], seed 0), the ECU's
/// model exact or off by `model_error`: (tracking meets, emulation meets, tracking's worst
/// whole-window error [%]).
fn design_counts(model_error: f64) -> (usize, usize, f64) {
    let config = MatchStudyConfig {
        points: 32,
        model_error,
        strategies: vec![Strategy::Emulation, Strategy::Tracking],
        ..MatchStudyConfig::default()
    };
    let e = Parameters::embedded();
    let study = run_match_study(&e, &Signal::pulse(4.5, 0.125), &config, &NoProgress).unwrap();
    let worst = study
        .points
        .iter()
        .filter_map(|p| match &p.outcomes[1] {
            StrategyOutcome::Judged { errors, .. } => Some(errors.whole_window_pct),
            StrategyOutcome::Failed(_) => None,
        })
        .fold(0.0, f64::max);
    (study.summaries[1].meets, study.summaries[0].meets, worst)
}

#[test]
fn tracking_meets_more_random_hwas_than_the_open_loop_inverse() {
    // Exact model: measured tracking 32/32 (the target: 99 % of a 256-point design),
    // emulation 27/32 (the open loop drifts over 5 tau_HWA where the drives differ); tracking's
    // worst whole-window error 0.14 %.
    let (t, e, worst) = design_counts(0.0);
    assert!(t > e, "exact model: tracking {t}, emulation {e}");
    assert_eq!(t, 32, "exact model: tracking meets {t} of 32");
    assert!(worst <= 0.5, "exact model: worst whole-window error {worst} %");
    // The ECU's model of the HWA off by up to 10 % per parameter: the PD holds every whole-window
    // error well within the 2 % target (measured worst 0.49 %); the window target is missed where
    // the wheel's own inertia, damping or torsion bar is off (the column target of Eq. 3.6 is the
    // model's; with only the drive's parameters off, 59 of 60 meet): measured tracking 21/32,
    // emulation 4/32. The target (95 %) is not met: see the README's matching section.
    let (t, e, worst) = design_counts(0.1);
    assert!(t >= 4 * e.max(1), "10 % model error: tracking {t}, emulation {e}");
    assert!(t >= 19, "10 % model error: tracking meets {t} of 32");
    assert!(worst <= 1.0, "10 % model error: worst whole-window error {worst} %");
}

#[test]
fn the_ecu_step_replays_its_log_bit_for_bit_in_f64_and_meets_the_same_errors_in_f32() {
    let p = Parameters::embedded();
    let m = tracking(&p, &Signal::pulse(4.5, 0.125));
    let log = m.result(Strategy::Tracking).unwrap().ecu_log.as_ref().unwrap();
    let data = matching::tracking_data(&p, 1000.0).unwrap();
    // f64: the ECU form, fed the logged inputs, commands the logged torques exactly (what a rig
    // or the C library is checked against).
    let mut ecu = Tracking::<f64>::new(&data);
    for row in log {
        let got = ecu.step(row.reference.0, row.reference.1, &row.measured);
        assert_eq!(
            (got.0.to_bits(), got.1.to_bits()),
            (row.command.0.to_bits(), row.command.1.to_bits()),
            "t = {}",
            row.time
        );
    }
    // f32: the same ECU in closed loop on the same HWA. Replaying the f64 log's inputs would
    // not tell (the emulated EPS's absolute angles, tens of radians, drift by f32 rounding over
    // thousands of RK4 substeps, and the PD then pulls the replayed command away from a plant
    // that never followed it); in closed loop the HWA follows the f32 emulation, and its errors
    // against the EPS stay those of f64 within 0.05 points (measured: thousandths of a point).
    let ramps = sample_reference_ramps(&Signal::pulse(4.5, 0.125), 1e-3, log.len());
    let run32 = closed_loop::run_tracking::<f32>(&p, &data, &ramps, &Sensors::default(), MatchConfig::default().solver)
        .unwrap();
    let table = ramps_to_table(&run32.ramps, 1e-3).unwrap();
    let sampling = Sampling {
        t_end: m.window_end,
        interval: m.config.sample_interval,
    };
    let hwa = simulate(
        &Hwa::new(*p.hwa()),
        &Inputs::motor(Signal::Table(table)),
        CHECK_SOLVER,
        sampling,
    )
    .unwrap();
    let angle = hwa.column(Hwa::STEERING_WHEEL_ANGLE);
    let e32 = matching::errors(&m.eps_angle, &angle, m.excitation_samples, m.config.sample_interval).unwrap();
    let e64 = recheck(&p, &m, Strategy::Tracking);
    assert!(
        (e32.window_pct - e64.window_pct).abs() <= 0.05 && (e32.whole_window_pct - e64.whole_window_pct).abs() <= 0.05,
        "f32 {e32:?} vs f64 {e64:?}"
    );
}

#[test]
fn a_lugre_plant_under_a_tanh_model_is_a_mismatch_not_an_error() {
    // The ECU's model has the tanh law (its inverse needs it); the true HWA may have LuGre
    // friction: the strategies run against it and are judged.
    let model = Parameters::embedded();
    let mut plant = model.clone();
    plant.set_friction_law(SystemKind::Hwa, FrictionLaw::LuGre);
    let m = matching::match_eps_with_model(
        &plant,
        &model,
        &Signal::pulse(4.5, 0.125),
        &[Strategy::Tracking],
        &MatchConfig::default(),
    )
    .unwrap();
    assert!(!m.model_is_plant);
    let r = m.result(Strategy::Tracking).unwrap();
    assert!(r.errors.whole_window_pct.is_finite());
    // A LuGre *model* is refused: its inverse needs the unmeasured bristle state.
    let err = matching::match_eps_with_model(
        &model,
        &plant,
        &Signal::pulse(4.5, 0.125),
        &[Strategy::Tracking],
        &MatchConfig::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::InvalidSetting { .. }), "{err}");
}

#[test]
fn bad_study_settings_are_refused_before_any_run() {
    let base = Parameters::embedded();
    for (config, what) in [
        (
            MatchStudyConfig {
                points: 0,
                ..MatchStudyConfig::default()
            },
            "points",
        ),
        (
            MatchStudyConfig {
                model_error: 1.0,
                ..MatchStudyConfig::default()
            },
            "model-error",
        ),
        (
            MatchStudyConfig {
                model_error: -0.1,
                ..MatchStudyConfig::default()
            },
            "model-error",
        ),
        (
            MatchStudyConfig {
                strategies: Vec::new(),
                ..MatchStudyConfig::default()
            },
            "strategies",
        ),
    ] {
        let err = run_match_study(&base, &Signal::pulse(4.5, 0.125), &config, &NoProgress).unwrap_err();
        match err {
            Error::InvalidSetting { name, .. } => assert_eq!(name, what),
            other => panic!("{what}: {other}"),
        }
    }
}
