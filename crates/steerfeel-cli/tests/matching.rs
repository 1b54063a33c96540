//! `steerfeel match` end to end: its files, the torque read back as a table and judged by
//! another integrator, and the exit code 2 for bad options.

use steerfeel::{matching, simulate, Eps, Hwa, Inputs, Parameters, Rk4, Sampling, Signal, SolverConfig, Table};

mod common;
use common::steerfeel;

#[test]
fn match_writes_a_torque_that_meets_the_targets_when_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = steerfeel(&["match", "--out", out, "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["written_strategy"], "tracking");
    assert_eq!(json["model_is_plant"], true);
    assert_eq!(json["failed"].as_array().unwrap().len(), 0);
    let rows = json["strategies"].as_array().unwrap();
    assert_eq!(rows.len(), 5);
    for name in ["emulation", "tracking"] {
        let row = rows.iter().find(|r| r["strategy"] == name).unwrap();
        assert_eq!(row["meets_targets"], true, "{row}");
    }
    let optimal = rows.iter().find(|r| r["strategy"] == "optimal").unwrap();
    assert_eq!(optimal["real_time"], false);
    assert_eq!(optimal["meets_targets"], true, "{optimal}");
    // The default's distance from the offline optimum, in points: positive (a lower bound).
    assert!(json["default_above_optimal"]["window_points"].as_f64().unwrap() > 0.0);
    let scale = rows.iter().find(|r| r["strategy"] == "scale").unwrap();
    assert!(scale["status"].as_str().unwrap().starts_with("misses"), "{scale}");
    for f in [
        "comparison.csv",
        "fig6_matching_window.svg",
        "fig5_matching_error.png",
        "matching_torques.svg",
        "ecu/emulation.toml",
        "ecu/emulation.json",
        "ecu/steerfeel_emulation.h",
        "ecu/tracking.toml",
        "ecu/steerfeel_tracking.h",
        "ecu_log.csv",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} written");
    }
    let comparison = std::fs::read_to_string(dir.path().join("comparison.csv")).unwrap();
    assert!(comparison.starts_with("strategy,window_error_pct,whole_window_error_pct,max_error_after_10ms_pct,"));
    // torque.csv: `t,T_em`, from t = 0, strictly increasing, covering [0, 5 tau_HWA]; read as a
    // table (the `simulate --input table` reader) and run in RK4 at 20 us against the EPS in Dopri5.
    let table = Table::from_csv_path(&dir.path().join("torque.csv")).unwrap();
    assert_eq!(table.times()[0], 0.0);
    let window_end = json["window_end_s"].as_f64().unwrap();
    assert!(*table.times().last().unwrap() >= window_end);
    let p = Parameters::embedded();
    let sampling = Sampling {
        t_end: window_end,
        interval: 1e-3,
    };
    let hwa = simulate(
        &Hwa::new(*p.hwa()),
        &Inputs::motor(Signal::Table(table)),
        SolverConfig::Rk4(Rk4 { dt: 2e-5 }),
        sampling,
    )
    .unwrap();
    let eps = simulate(
        &Eps::new(*p.eps()),
        &Inputs::motor(Signal::pulse(4.5, 0.125)),
        SolverConfig::default(),
        sampling,
    )
    .unwrap();
    let e = matching::errors(&eps.column(0), &hwa.column(0), 126, 1e-3).unwrap();
    // The targets on the default set: <= 2 % in the window, <= 1 % over 5 tau_HWA.
    assert!(e.window_pct <= 2.0 && e.whole_window_pct <= 1.0, "{e:?}");
    let header = std::fs::read_to_string(dir.path().join("ecu/steerfeel_emulation.h")).unwrap();
    assert!(header.contains("#define STEERFEEL_EMULATION_RATE_HZ 1000.0"));
    // ecu_log.csv: one row per ECU period, what the tracking ECU read and commanded; the gains
    // file reads back to the gains the ECU ran on.
    let log = std::fs::read_to_string(dir.path().join("ecu_log.csv")).unwrap();
    assert!(log.starts_with(
        "t,T_em_start,T_em_end,theta_sw_measured,theta_em_measured,torsion_bar_torque_measured,T_em_hwa_start,T_em_hwa_end\n"
    ));
    assert!(log.lines().count() > 4900, "{} rows", log.lines().count());
    let gains = std::fs::read_to_string(dir.path().join("ecu/tracking.toml")).unwrap();
    let back = matching::ecu_files::tracking_from_toml(&gains, "tracking.toml").unwrap();
    assert_eq!(back, matching::tracking_data(&p, 1000.0).unwrap().gains);
}

#[test]
fn match_model_is_the_ecus_and_params_the_plant() {
    // The ECU's model off (the HWA motor damping 10 % high): the plant is judged, the model's
    // strategies run on it, and the JSON says the two differ.
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model.toml");
    std::fs::write(
        &model,
        format!("{}\n[hwa.motor]\ndamping = 0.00025267\n", steerfeel::EMBEDDED_TOML),
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = steerfeel(&[
        "match",
        "--model",
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["model_is_plant"], false);
    let rows = json["strategies"].as_array().unwrap();
    let whole = |name: &str| {
        rows.iter().find(|r| r["strategy"] == name).unwrap()["whole_window_error_pct"]
            .as_f64()
            .unwrap()
    };
    // The open-loop inverse drifts with the wrong damping; the PD on the encoder holds it.
    assert!(whole("tracking") < whole("emulation"), "{rows:?}");
    assert!(whole("tracking") <= 1.0);
}

#[test]
fn match_study_reports_each_strategy_over_a_design() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = steerfeel(&[
        "-q",
        "match",
        "study",
        "--points",
        "6",
        "--model-error",
        "0.1",
        "--strategies",
        "emulation,tracking",
        "--out",
        out,
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = json["strategies"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert_eq!(r["points"], 6);
        assert!(r["whole_window_error_pct"]["worst"].as_f64().unwrap().is_finite());
    }
    let points = std::fs::read_to_string(dir.path().join("points.csv")).unwrap();
    assert_eq!(points.lines().count(), 7, "a header and one row per point");
    assert!(points.starts_with("index,ratio_motor_inertia,"), "{points}");
    for f in ["summary.csv", "match_study_errors.svg", "match_study_errors.png"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
}

#[test]
fn bad_match_study_options_exit_2_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--points", "0"], "points"),
        (&["--model-error", "1"], "model-error"),
        (&["--model-error", "-0.1"], "model-error"),
        (&["--range", "2,0.5"], "range"),
        (&["--strategies", "best"], "strategy"),
    ];
    each_exits_2(&["-q", "match", "study", "--out", out], &cases);
}

#[test]
fn bad_match_options_exit_2_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let out = out_dir.to_str().unwrap();
    let table = dir.path().join("backwards.csv");
    std::fs::write(&table, "t,T_em\n0,0\n0.2,1\n0.1,2\n").unwrap();
    let missing = dir.path().join("no-such-model.toml");
    let cases: [(&[&str], &str); 7] = [
        (&["--model", missing.to_str().unwrap()], "no-such-model.toml"),
        (&["--angle-resolution", "-1"], "angle-resolution"),
        (&["--strategy", "optimum"], "--strategy"),
        (&["--rate", "0"], "rate"),
        (&["--rate", "10"], "twice the fastest mode"),
        (
            &["--reference", "table", "--table", table.to_str().unwrap()],
            "times must increase",
        ),
        (&["--reference", "ramp"], "--ramp-rate"),
    ];
    each_exits_2(&["match", "--out", out], &cases);
}

/// Runs `base` with each case's options added: exit 2, and a message that names what is wrong.
fn each_exits_2(base: &[&str], cases: &[(&[&str], &str)]) {
    for (extra, message) in cases {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let o = steerfeel(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(message), "{extra:?}: {stderr}");
    }
}

#[test]
fn match_strategy_optimal_writes_its_knots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = steerfeel(&["match", "--strategy", "optimal", "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("points above the offline optimum"), "{text}");
    // The optimum's torque.csv is its knots: piecewise linear, 2.5 ms apart in the window, the
    // first at t = 0, the last at or after 5 tau_HWA (4.914 s on the default set).
    let table = Table::from_csv_path(&dir.path().join("torque.csv")).unwrap();
    let t = table.times();
    assert_eq!(t[0], 0.0);
    assert!((t[1] - 2.5e-3).abs() < 1e-12, "{}", t[1]);
    assert!(*t.last().unwrap() >= 4.914);
    assert!(t.len() < 400, "knots, not a staircase: {} rows", t.len());
}
