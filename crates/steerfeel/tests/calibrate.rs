//! Calibration: recovering known parameters from synthetic targets, and rejecting bad specs.

mod common;

use common::check_rel;
use steerfeel::{
    calibrate, run_experiment, simulate, CalibrationSpec, Eps, Error, ExperimentConfig, Hwa, Inputs, NoProgress,
    Parameters, Rk4, Sampling, Signal, SolverConfig,
};

/// Writes a "measured" steering wheel angle of the given system as CSV (t, theta_sw).
fn write_measurement(path: &std::path::Path, params: &Parameters, system: &str) {
    let rk4 = Rk4 { dt: 5e-5 };
    let sampling = Sampling {
        t_end: 1.0,
        interval: 5e-3,
    };
    let inputs = Inputs::motor(Signal::pulse(4.5, 0.125));
    let traj = match system {
        "eps" => simulate(&Eps::new(*params.eps()), &inputs, rk4, sampling).unwrap(),
        _ => simulate(&Hwa::new(*params.hwa()), &inputs, rk4, sampling).unwrap(),
    };
    let mut text = String::from("t,theta_sw\n");
    for k in 0..traj.len() {
        text.push_str(&format!("{},{}\n", traj.times()[k], traj.row(k)[0]));
    }
    std::fs::write(path, text).unwrap();
}

/// Two dampings are recovered from two synthetic trajectories (the EPS sees both, the HWA only
/// the steering wheel's). The fit stops on a cost spread of 1e-12, far below what 0.1 % of
/// either parameter changes the RMS error by.
#[test]
fn recovers_known_dampings_from_trajectories() {
    let dir = tempfile::tempdir().unwrap();
    let mut truth = Parameters::embedded();
    truth.set("eps.rack.damping", 1000.0).unwrap();
    truth.set("eps.steering_wheel.damping", 0.12).unwrap();
    write_measurement(&dir.path().join("eps.csv"), &truth, "eps");
    write_measurement(&dir.path().join("hwa.csv"), &truth, "hwa");
    let spec_text = r#"
        [settings]
        dt = 5e-5
        sample = 5e-3
        max_evaluations = 300
        tolerance = 1e-12
        [[parameter]]
        path = "eps.rack.damping"
        lower = 200.0
        upper = 3900.0
        start = 2000.0
        [[parameter]]
        path = "eps.steering_wheel.damping"
        lower = 0.02
        upper = 0.36
        start = 0.05
        [[target]]
        kind = "trajectory"
        system = "eps"
        csv = "eps.csv"
        column = "theta_sw"
        amplitude = 4.5
        [[target]]
        kind = "trajectory"
        system = "hwa"
        csv = "hwa.csv"
        column = "theta_sw"
        amplitude = 4.5
    "#;
    let spec_path = dir.path().join("spec.toml");
    std::fs::write(&spec_path, spec_text).unwrap();
    let spec = CalibrationSpec::from_file(&spec_path).unwrap();
    let result = calibrate(&Parameters::embedded(), &spec, &NoProgress).unwrap();
    assert!(
        result.cost < 1e-6 * result.start_cost,
        "cost {} from {}",
        result.cost,
        result.start_cost
    );
    check_rel(
        "c_r",
        result.params.eps().rack.damping,
        1000.0,
        1e-3,
        "noise-free synthetic data",
    );
    check_rel(
        "c_sw",
        result.params.eps().steering_wheel.damping,
        0.12,
        1e-3,
        "noise-free synthetic data",
    );
    assert_eq!(
        result.params.hwa().steering_wheel.damping,
        result.params.eps().steering_wheel.damping,
        "inherited"
    );
    // Same spec, same answer, bit for bit, also on another thread (other thread-locals, other
    // hash seeds): the fit reuses costs on the premise that evaluations are deterministic.
    let again = on_one_thread_pool(|| calibrate(&Parameters::embedded(), &spec, &NoProgress).unwrap());
    same_fit(&again, &result);
}

/// `f` run inside a fresh one-thread rayon pool (on the pool's thread, not the caller's).
fn on_one_thread_pool<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(f)
}

/// Two fits are the same, bit for bit: parameters, costs, evaluation counts, residuals.
fn same_fit(a: &steerfeel::CalibrationResult, b: &steerfeel::CalibrationResult) {
    assert_eq!(a.params, b.params);
    assert_eq!(a.cost.to_bits(), b.cost.to_bits(), "cost {} vs {}", a.cost, b.cost);
    assert_eq!(a.start_cost.to_bits(), b.start_cost.to_bits());
    assert_eq!(
        (a.evaluations, a.failed_evaluations),
        (b.evaluations, b.failed_evaluations)
    );
    for (x, y) in a.parameters.iter().zip(&b.parameters) {
        assert_eq!(x.fitted.to_bits(), y.fitted.to_bits(), "{}", x.path);
    }
    for (x, y) in a.targets.iter().zip(&b.targets) {
        assert_eq!(x.residual.to_bits(), y.residual.to_bits(), "{}", x.name);
    }
}

/// A parameter is recovered from the experiment's own outputs (tau_HWA and Table 1 rows).
#[test]
fn recovers_a_parameter_from_experiment_targets() {
    let mut truth = Parameters::embedded();
    truth.set("eps.column.damping", 0.04).unwrap();
    let amplitudes = vec![0.0, 2.0, 3.2769, 4.5];
    let config = ExperimentConfig {
        solver: SolverConfig::Rk4(Rk4 { dt: 1e-4 }),
        amplitudes: amplitudes.clone(),
        ..Default::default()
    };
    let r = run_experiment(&truth, &config, &NoProgress).unwrap();
    let spec = format!(
        r#"
        [settings]
        dt = 1e-4
        amplitudes = [0.0, 2.0, 3.2769, 4.5]
        max_evaluations = 60
        tolerance = 1e-10
        [[parameter]]
        path = "eps.column.damping"
        lower = 0.01
        upper = 0.1
        start = 0.02
        [[target]]
        kind = "tau_hwa"
        value = {}
        [[target]]
        kind = "table_row"
        amplitude = 2.0
        error_pct = {}
        "#,
        r.tau_hwa, r.family[1].mean_relative_error_pct
    );
    let spec = CalibrationSpec::from_toml_str(&spec, "spec").unwrap();
    let result = calibrate(&Parameters::embedded(), &spec, &NoProgress).unwrap();
    check_rel(
        "c_ww",
        result.params.eps().column.damping,
        0.04,
        2e-3,
        "noise-free targets, 60 evaluations",
    );
    assert!(result.parameters[0].fitted > 0.01 && !result.parameters[0].at_bound);
    // Each cost runs the experiment, whose family is parallel (rayon): on one thread the fit
    // must be the same, bit for bit.
    let serial = on_one_thread_pool(|| calibrate(&Parameters::embedded(), &spec, &NoProgress).unwrap());
    same_fit(&serial, &result);
}

#[test]
fn bad_specs_are_clear_errors() {
    let base = Parameters::embedded();
    let cases = [
        ("eps.rack.dampin", "lower = 1.0\nupper = 2.0", "eps.rack.damping"),
        ("eps.rack.damping", "lower = 3.0\nupper = 2.0", "lower <= upper"),
        (
            "eps.rack.damping",
            "lower = 1.0\nupper = 2.0\nstart = 5.0",
            "start inside",
        ),
        ("eps.rack.damping", "lower = -1.0\nupper = 2.0", "admits"),
        (
            "eps.rack.damping",
            "lower = 0.0\nupper = 2.0\nscale = \"log\"",
            "linear",
        ),
    ];
    for (path, bounds, words) in cases {
        let text = format!("[[parameter]]\npath = \"{path}\"\n{bounds}\n[[target]]\nkind = \"tau_hwa\"\nvalue = 1.0\n");
        let spec = CalibrationSpec::from_toml_str(&text, "spec.toml").unwrap();
        let err = calibrate(&base, &spec, &NoProgress).unwrap_err();
        assert!(err.to_string().contains(words), "`{err}` lacks `{words}`");
    }
    let err = CalibrationSpec::from_toml_str("[settings]\ndtt = 1.0\n", "spec.toml").unwrap_err();
    assert!(
        matches!(err, Error::ParamsSyntax { .. }) && err.to_string().contains("dtt"),
        "{err}"
    );
    let err = CalibrationSpec::from_toml_str("[[target]]\nkind = \"tau\"\nvalue = 1.0\n", "spec.toml").unwrap_err();
    assert!(err.to_string().contains("tau"), "{err}");
}

/// The fit's solver is chosen as on the command line: nothing gives the library default, `dt`
/// alone gives RK4, and a step for an adaptive solver (or tolerances for RK4) is an error that
/// names the setting. The spec file writes solver/dt/rtol/atol; parsing builds the
/// [`SolverConfig`], so a bad combination is an error of reading the spec.
#[test]
fn fit_solver_follows_the_command_line_rules() {
    let settings = |text: &str| CalibrationSpec::from_toml_str(text, "spec.toml").map(|s| s.settings);
    assert_eq!(settings("").unwrap().solver, SolverConfig::default());
    assert_eq!(
        settings("[settings]\ndt = 5e-5\n").unwrap().solver,
        SolverConfig::Rk4(Rk4 { dt: 5e-5 })
    );
    assert_eq!(
        settings("[settings]\nsolver = \"dopri5\"\nrtol = 1e-6\n")
            .unwrap()
            .solver,
        SolverConfig::Dopri5(steerfeel::Dopri5::new(1e-6, SolverConfig::DEFAULT_ATOL).unwrap())
    );
    assert_eq!(
        settings("[settings]\nsolver = \"rodas4\"\natol = 1e-9\n")
            .unwrap()
            .solver,
        SolverConfig::Rodas4(steerfeel::Rodas4::new(SolverConfig::DEFAULT_RTOL, 1e-9).unwrap())
    );
    for (text, words) in [
        ("[settings]\nsolver = \"dopri5\"\ndt = 5e-5\n", "settings.dt"),
        ("[settings]\nsolver = \"rk4\"\nrtol = 1e-6\n", "settings.rtol"),
        ("[settings]\ndt = 5e-5\natol = 1e-9\n", "settings.atol"),
        ("[settings]\nsolver = \"euler\"\n", "euler"),
    ] {
        let err = settings(text).unwrap_err();
        assert!(err.to_string().contains(words), "`{err}` lacks `{words}`");
    }
}

/// Regression guard: a start whose simulation fails is costed like every failed point (the fit
/// goes on from it), not an error that ends the fit. A worm inertia of 1e-7 kg m^2 puts the worm's
/// stiff mode ten times higher than the default's 1e-5, beyond RK4's stability at dt = 1e-4 s, so
/// the start diverges; the first simplex reaches the stable end of the range.
#[test]
fn a_failing_start_is_costed_not_fatal() {
    let dir = tempfile::tempdir().unwrap();
    write_measurement(&dir.path().join("eps.csv"), &Parameters::embedded(), "eps");
    let spec_text = r#"
        [settings]
        dt = 1e-4
        sample = 5e-3
        max_evaluations = 8
        initial_step = 3.0
        [[parameter]]
        path = "eps.worm.inertia"
        lower = 1e-7
        upper = 1e-5
        start = 1e-7
        [[target]]
        kind = "trajectory"
        system = "eps"
        csv = "eps.csv"
        column = "theta_sw"
        amplitude = 4.5
    "#;
    let spec_path = dir.path().join("spec.toml");
    std::fs::write(&spec_path, spec_text).unwrap();
    let spec = CalibrationSpec::from_file(&spec_path).unwrap();
    let result = calibrate(&Parameters::embedded(), &spec, &NoProgress).unwrap();
    assert!(result.start_cost >= 1e12, "start cost {}", result.start_cost);
    assert!(result.failed_evaluations >= 1, "the start failed");
    assert!(result.cost < 1.0, "a stable point was found: cost {}", result.cost);
}
