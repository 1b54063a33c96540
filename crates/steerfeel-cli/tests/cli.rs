//! The `steerfeel` binary on good and bad input: outputs, formats and exit codes.

use std::path::Path;

mod common;
use common::{stderr, steerfeel};

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn params_prints_the_embedded_documented_file() {
    let o = steerfeel(&["params"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("[eps.worm_drive]") && text.contains("(mu_kmax)") && text.contains("[N s/m]"));
    steerfeel::Parameters::from_toml_str(&text, "stdout").unwrap();
}

#[test]
fn simulate_writes_the_documented_columns() {
    let dir = tempfile::tempdir().unwrap();
    for (system, header) in [
        ("eps", "t,theta_sw,theta_ww,theta_wg,theta_em,x_r"),
        ("hwa", "t,theta_sw,theta_ww,theta_wg,theta_em"),
        ("rwa", "t,theta_ww,theta_wg,theta_em,x_r"),
    ] {
        let out = dir.path().join(format!("{system}.csv"));
        let o = steerfeel(&[
            "simulate",
            "--system",
            system,
            "--amplitude",
            "4.5",
            "--t-end",
            "0.2",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = read(&out);
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(header));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 201, "one row per 1 ms sample from 0 to 0.2 s");
        assert_eq!(rows[0][0], 0.0);
        assert!(rows[0][1..].iter().all(|&v| v == 0.0), "starts from rest");
        assert!(rows[200][1] > 0.0, "a positive torque turns it positively");
    }
}

#[test]
fn simulate_other_inputs_and_velocities() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("t_em.csv");
    std::fs::write(&table, "t,T_em\n0,0\n0.05,2\n0.1,0\n").unwrap();
    // Each input turns the steering wheel its own way: (name, options, sign of theta_sw at 0.1 s).
    let cases = [
        ("step", vec!["--input", "step", "--amplitude", "1"], 1.0),
        (
            "ramp",
            vec!["--input", "ramp", "--rate", "10", "--duration", "0.05"],
            1.0,
        ),
        (
            "sine",
            vec!["--input", "sine", "--amplitude", "-2", "--frequency", "5"],
            -1.0,
        ),
        (
            "table",
            vec!["--input", "table", "--table", table.to_str().unwrap()],
            1.0,
        ),
    ];
    let mut finals = Vec::new();
    for (name, extra, sign) in cases {
        let out = dir.path().join(format!("{name}.csv"));
        let mut args = vec!["simulate", "--system", "hwa", "--t-end", "0.1", "--velocities", "--out"];
        args.push(out.to_str().unwrap());
        args.extend(extra.iter());
        let o = steerfeel(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let text = read(&out);
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("t,theta_sw,theta_ww,theta_wg,theta_em,omega_sw,omega_ww,omega_wg,omega_em")
        );
        let last: Vec<f64> = lines.last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(last.len(), 9);
        assert_eq!(last[0], 0.1);
        assert!(last[1] * sign > 0.0, "{name}: theta_sw(0.1 s) = {}", last[1]);
        finals.push(last[1]);
    }
    finals.dedup();
    assert_eq!(finals.len(), 4, "each input gives its own motion: {finals:?}");
}

#[test]
fn inputs_the_system_has_no_port_for_exit_2_naming_the_option_and_port() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("load.csv");
    std::fs::write(&table, "t,value\n0,0\n0.1,50\n").unwrap();
    let out = dir.path().join("o.csv");
    for (system, option, port, name) in [
        ("hwa", "--rack-force", "rack_force", "HWA"),
        ("rwa", "--driver-torque", "driver_torque", "RWA"),
    ] {
        let o = steerfeel(&[
            "simulate",
            "--system",
            system,
            "--amplitude",
            "1",
            option,
            table.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{system}: {}", stderr(&o));
        let msg = stderr(&o);
        assert!(
            msg.contains(option) && msg.contains(name) && msg.contains(&format!("`{port}`")),
            "{msg}"
        );
        assert!(!out.exists(), "nothing written");
    }
    // The EPS has both ports.
    let o = steerfeel(&[
        "simulate",
        "--system",
        "eps",
        "--amplitude",
        "1",
        "--t-end",
        "0.1",
        "--rack-force",
        table.to_str().unwrap(),
        "--driver-torque",
        table.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn paper_json_has_the_documented_keys() {
    let o = steerfeel(&["paper", "--json", "--dt", "5e-5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "family",
        "best",
        "tau_hwa",
        "scaling_coefficient",
        "excitation_window_error_pct",
        "criterion_met",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let family = v["family"].as_array().unwrap();
    assert_eq!(family.len(), 13);
    for (j, m) in family.iter().enumerate() {
        assert_eq!(m["index"], j, "grid order");
        assert_eq!(m["amplitude"], steerfeel::PAPER_AMPLITUDES[j]);
    }
    assert_eq!(family[8]["amplitude"], 3.2769);
    assert_eq!(family[0]["mean_relative_error_pct"], 100.0);
    assert!(v["best"]["amplitude"].as_f64().unwrap() > 0.0);
    assert!(v["best"]["mean_relative_error_pct"].as_f64().is_some());
}

/// `paper --no-family` is the fast search: the full run's best amplitude to the 1e-4 N m
/// tolerance and every shared key with the same meaning, in a few HWA runs; options that only a
/// family has are refused.
#[test]
fn paper_without_family_is_the_fast_search_with_the_full_runs_answer() {
    let json = |args: &[&str]| -> serde_json::Value {
        let o = steerfeel(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let full = json(&["paper", "--json"]);
    let fast = json(&["paper", "--json", "--no-family"]);
    assert!(fast.get("family").is_none());
    let number = |v: &serde_json::Value, path: &[&str]| path.iter().fold(v, |v, k| &v[*k]).as_f64().unwrap();
    let amplitude = |v: &serde_json::Value| number(v, &["best", "amplitude"]);
    assert!((amplitude(&fast) - amplitude(&full)).abs() <= 1e-4, "{fast} {full}");
    assert!((number(&fast, &["tau_hwa"]) - number(&full, &["tau_hwa"])).abs() <= 1e-4);
    for key in ["criterion_met", "solver", "rtol", "atol", "sample_interval", "paper"] {
        assert_eq!(fast[key], full[key], "{key}");
    }
    assert!(number(&fast, &["hwa_simulations"]) <= 3.0);
    let text = steerfeel(&["paper", "--no-family"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("s_EPS2HWA (Eq. 5.1)                          0.7251"));
    for extra in [
        ["--out", "never"],
        ["--amplitudes", "1,2"],
        ["--grid-points", "5"],
        ["--members", "0"],
    ] {
        let o = steerfeel(&["paper", "--no-family", extra[0], extra[1]]);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
    }
    assert!(!Path::new("never").exists());
}

/// An input far too large for the model (1e300 N m) once made Dopri5 crawl with ever smaller
/// steps and never return; the step budget (a mean step of 1 us at least) stops it at once,
/// exit 1, naming the cause and the stiff solver, and writing nothing.
#[test]
fn an_adaptive_run_out_of_steps_exits_1_at_once_with_the_stiff_solver_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.csv");
    let o = steerfeel(&[
        "simulate",
        "--system",
        "eps",
        "--amplitude",
        "1e300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("steps at t = 0 s") && e.contains("try --solver rodas4"),
        "{e}"
    );
    assert!(!out.exists());
    // RK4 has no step control: it finishes, and its huge numbers are written in short form.
    let o = steerfeel(&[
        "simulate",
        "--system",
        "eps",
        "--amplitude",
        "1e300",
        "--solver",
        "rk4",
        "--dt",
        "1e-4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&out);
    assert!(csv.lines().all(|l| l.len() < 200), "numbers in exponent form");
    assert!(csv.contains("e30"), "{}", &csv[..300.min(csv.len())]);
}

#[test]
fn paper_text_and_out_dir() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = steerfeel(&["paper", "--dt", "5e-5", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("Table 1") && text.contains("tau_HWA") && text.contains("s_EPS2HWA"));
    let table = read(&out.join("table.csv"));
    assert!(table.starts_with("index,amplitude,mean_relative_error_pct,paper_error_pct\n"));
    assert_eq!(table.lines().count(), 1 + 13 + 1);
    let angles = read(&out.join("angles.csv"));
    assert!(angles.starts_with("t,theta_sw_eps,theta_sw_hwa_j0,"));
    assert!(angles.lines().next().unwrap().ends_with(",theta_sw_hwa_best"));
    assert!(read(&out.join("torques.csv")).starts_with("t,t_em_eps,t_em_hwa_j0,"));
    assert!(read(&out.join("momentary_error.csv")).starts_with("t,delta_pct\n0,\n"));
    serde_json::from_str::<serde_json::Value>(&read(&out.join("summary.json"))).unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

#[test]
fn bad_parameter_file_exits_2_naming_the_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    let text: String = steerfeel::EMBEDDED_TOML
        .lines()
        .map(|l| {
            if l.starts_with("mass ") {
                "mass = -3.0\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(&bad, text).unwrap();
    for cmd in [
        vec!["paper"],
        vec!["params"],
        vec!["simulate", "--system", "eps", "--amplitude", "1", "--out", "x.csv"],
        vec!["calibrate", "--spec", "spec.toml", "--out", "fitted.toml"],
    ] {
        let mut args = cmd.clone();
        args.extend(["--params", bad.to_str().unwrap()]);
        let o = steerfeel(&args);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}");
        let msg = stderr(&o);
        assert!(
            msg.contains("bad.toml") && msg.contains("eps.rack.mass") && msg.contains("-3"),
            "{msg}"
        );
    }
    let o = steerfeel(&["paper", "--params", "/nonexistent/p.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/p.toml"));
}

#[test]
fn bad_usage_exits_2() {
    // Each case with a piece of the message that says what is wrong.
    let cases: [(&[&str], &str); 7] = [
        (&["frobnicate"], "unrecognized subcommand 'frobnicate'"),
        (&["paper", "--dt=-1"], "`--dt` = -1"),
        (&["paper", "--amplitudes=1,-2"], "`amplitudes` = -2"),
        (&["simulate", "--system", "eps", "--out", "x.csv"], "needs --amplitude"),
        (
            &["simulate", "--system", "car", "--amplitude", "1", "--out", "x.csv"],
            "[possible values: eps, hwa, rwa]",
        ),
        (
            &[
                "simulate",
                "--system",
                "eps",
                "--amplitude",
                "1",
                "--sample",
                "0",
                "--out",
                "x.csv",
            ],
            "`sample` = 0",
        ),
        (&["paper", "--solver", "dopri5", "--dt", "1e-5"], "`--dt` = 0.00001"),
    ];
    for (args, expected) in cases {
        let o = steerfeel(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn divergence_exits_1_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.csv");
    let o = steerfeel(&[
        "simulate",
        "--system",
        "eps",
        "--amplitude",
        "4.5",
        "--solver",
        "rk4",
        "--dt",
        "1e-3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(msg.contains("diverged") && msg.contains("became"), "{msg}");
    // The hint fits the solver: a step ten times smaller, written short.
    assert!(
        msg.trim_end().ends_with("; try a smaller step, e.g. --dt 1e-4"),
        "{msg}"
    );
    assert!(!out.exists(), "no partial output");
}

#[test]
fn calibrate_fits_and_writes_a_parameter_file_and_report() {
    let dir = tempfile::tempdir().unwrap();
    // A "measurement" made by the model itself with a rack damping of 1000 N s/m.
    let truth = dir.path().join("truth.toml");
    let mut p = steerfeel::Parameters::embedded();
    p.set("eps.rack.damping", 1000.0).unwrap();
    std::fs::write(&truth, p.to_documented_toml()).unwrap();
    let measured = dir.path().join("measured.csv");
    let o = steerfeel(&[
        "simulate",
        "--system",
        "eps",
        "--params",
        truth.to_str().unwrap(),
        "--amplitude",
        "4.5",
        "--t-end",
        "0.5",
        "--dt",
        "5e-5",
        "--sample",
        "5e-3",
        "--out",
        measured.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let spec = dir.path().join("spec.toml");
    std::fs::write(
        &spec,
        "[settings]\ndt = 5e-5\nsample = 5e-3\nmax_evaluations = 40\n\
         [[parameter]]\npath = \"eps.rack.damping\"\nlower = 200.0\nupper = 3900.0\n\
         [[target]]\nkind = \"trajectory\"\nsystem = \"eps\"\ncsv = \"measured.csv\"\ncolumn = \"theta_sw\"\namplitude = 4.5\n",
    )
    .unwrap();
    let out = dir.path().join("fitted.toml");
    let report = dir.path().join("fit.txt");
    let o = steerfeel(&[
        "calibrate",
        "--spec",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fitted = steerfeel::Parameters::from_file(&out).unwrap();
    assert!(
        (fitted.eps().rack.damping - 1000.0).abs() < 10.0,
        "{}",
        fitted.eps().rack.damping
    );
    let text = read(&report);
    assert!(
        text.contains("trajectory theta_sw") && text.contains("eps.rack.damping"),
        "{text}"
    );
    // The solver options replace the spec's (here its dt, which would clash with dopri5).
    let calibrate_with = |solver: &[&str]| {
        let mut args = vec![
            "calibrate",
            "--spec",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(solver);
        steerfeel(&args)
    };
    let o = calibrate_with(&["--solver", "dopri5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fitted = steerfeel::Parameters::from_file(&out).unwrap();
    assert!(
        (fitted.eps().rack.damping - 1000.0).abs() < 10.0,
        "{}",
        fitted.eps().rack.damping
    );
    let o = calibrate_with(&["--solver", "dopri5", "--dt", "1e-5"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));

    std::fs::write(&spec, "[[parameter]]\npath = \"eps.rack.dampin\"\nlower = 1.0\nupper = 2.0\n[[target]]\nkind = \"tau_hwa\"\nvalue = 1.0\n").unwrap();
    let o = steerfeel(&[
        "calibrate",
        "--spec",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("did you mean `eps.rack.damping`"), "{}", stderr(&o));
}

/// `friction_law = "lugre"`: `simulate` runs the LuGre model (its bristle deflection `z` the last
/// column), with `--end-stops` too, `params` writes the law back, `feel` runs it in both cars, and
/// the commands that refuse it (`match`, `scaling predict`) exit 2 naming the key.
#[test]
fn a_lugre_parameter_file_runs_where_honoured_and_is_refused_elsewhere() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("lugre.toml");
    let text = steerfeel::EMBEDDED_TOML.replace(
        "[eps.rack]",
        "[eps.lugre]\nstatic_friction = 0.03\ncoulomb_friction = 0.013\nstribeck_speed = 0.001\n\
         bristle_stiffness = 1306.0\nbristle_damping = 4.13\nviscous_friction = 0.0\n\n[eps.rack]",
    );
    let text = text.replacen(
        "friction_sharpness ",
        "friction_law = \"lugre\"\nfriction_sharpness ",
        1,
    );
    std::fs::write(&params, text).unwrap();
    let p = params.to_str().unwrap();
    // The first CSV line of `simulate --system <system> <extra>` on the LuGre file, with velocities.
    let header = |system: &str, extra: &[&str]| {
        let out = dir.path().join(format!("{system}.csv"));
        let mut args = vec![
            "simulate",
            "--system",
            system,
            "--params",
            p,
            "--amplitude",
            "1",
            "--t-end",
            "0.05",
        ];
        args.extend_from_slice(extra);
        args.extend(["--velocities", "--out", out.to_str().unwrap()]);
        let o = steerfeel(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        read(&out).lines().next().map(str::to_string)
    };
    assert_eq!(
        header("hwa", &[]).as_deref(),
        Some("t,theta_sw,theta_ww,theta_wg,theta_em,omega_sw,omega_ww,omega_wg,omega_em,z")
    );
    // With the rack's end stops too: the end-stopped RWA is the LuGre one.
    assert_eq!(
        header("rwa", &["--end-stops"]).as_deref(),
        Some("t,theta_ww,theta_wg,theta_em,x_r,omega_ww,omega_wg,omega_em,v_r,z")
    );
    let o = steerfeel(&["params", "--params", p]);
    let written = String::from_utf8(o.stdout).unwrap();
    assert!(written.contains("friction_law         = \"lugre\"") && written.contains("[eps.lugre]"));
    for args in [vec!["match", "--params", p], vec!["scaling", "predict", "--params", p]] {
        let o = steerfeel(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert!(e.contains("eps.worm_drive.friction_law") && e.contains("tanh"), "{e}");
    } // Both cars of `feel` run it (their plants' contacts), each manoeuvre stable.
    for manoeuvre in ["weave", "parking"] {
        let o = steerfeel(&["feel", "--manoeuvre", manoeuvre, "--params", p, "--json"]);
        assert!(o.status.success(), "feel --manoeuvre {manoeuvre}: {}", stderr(&o));
        let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(report["stability"]["stable"], true, "{manoeuvre}");
    }
}
