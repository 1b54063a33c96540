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
    assert_eq!(json["written_strategy"], "emulation");
    let rows = json["strategies"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let emulation = rows.iter().find(|r| r["strategy"] == "emulation").unwrap();
    assert_eq!(emulation["meets_targets"], true);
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
}

#[test]
fn bad_match_options_exit_2_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let table = dir.path().join("backwards.csv");
    std::fs::write(&table, "t,T_em\n0,0\n0.2,1\n0.1,2\n").unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--strategy", "optimum"], "--strategy"),
        (&["--rate", "0"], "rate"),
        (&["--rate", "10"], "twice the fastest mode"),
        (
            &["--reference", "table", "--table", table.to_str().unwrap()],
            "times must increase",
        ),
        (&["--reference", "ramp"], "--ramp-rate"),
    ];
    for (extra, message) in cases {
        let mut args = vec!["match", "--out", out];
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
