//! `steerfeel identify`: every bad input of the issue exits 2 before any run, its message naming
//! the file, the row or the key, and no output is written; the protocol is written within the
//! torque limit; a short fit writes a whole parameter set and the JSON.

use std::path::Path;
use std::process::{Command, Output};

fn steerfeel(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_steerfeel"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

/// A good log of the default HWA: the protocol's first 0.5 s from `--protocol --simulate`.
fn good_log(dir: &Path) -> String {
    let o = steerfeel(
        dir,
        &[
            "identify",
            "--protocol",
            "--system",
            "hwa",
            "--out",
            "p.csv",
            "--simulate",
            "full.csv",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.join("full.csv")).unwrap();
    text.lines().take(502).map(|l| format!("{l}\n")).collect()
}

#[test]
fn bad_inputs_exit_2_naming_the_file_row_or_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = good_log(d);
    std::fs::write(d.join("good.csv"), &good).unwrap();
    std::fs::write(d.join("no_t.csv"), "T_em,theta_sw\n0,0\n1,1\n").unwrap();
    std::fs::write(
        d.join("decreasing.csv"),
        "t,T_em,theta_sw\n0,0,0\n0.002,1,0\n0.001,1,0\n",
    )
    .unwrap();
    std::fs::write(d.join("foreign.csv"), "t,T_em,x_r\n0,0,0\n0.001,1,0\n").unwrap();
    std::fs::write(d.join("nan.csv"), "t,T_em,theta_sw\n0,0,0\n0.001,NaN,0\n").unwrap();
    std::fs::write(d.join("short.csv"), "t,T_em,theta_sw\n0,0,0\n0.001,1,0\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--data", "no_t.csv", "--free", "hwa.motor.damping"],
            "no_t.csv: line 1: no time column `t`",
        ),
        (
            &["--data", "decreasing.csv", "--free", "hwa.motor.damping"],
            "decreasing.csv: line 4: column `t`",
        ),
        (
            &["--data", "foreign.csv", "--free", "hwa.motor.damping"],
            "foreign.csv: line 1: column `x_r`",
        ),
        (&["--data", "nan.csv", "--free", "hwa.motor.damping"], "nan.csv: line 3"),
        (
            &["--data", "good.csv", "--free", "hwa.motor.dampin"],
            "unknown parameter path `hwa.motor.dampin`",
        ),
        (
            &["--data", "good.csv", "--free", "hwa.motor.damping,hwa.motor.damping"],
            "free parameter `hwa.motor.damping`: given twice",
        ),
        (
            &["--data", "good.csv", "--free", "eps.rack.mass"],
            "free parameter `eps.rack.mass`: does not enter the HWA",
        ),
        (
            &["--data", "short.csv", "--free", "hwa.motor.damping,hwa.motor.inertia"],
            "2 measured values for 2 free parameters",
        ),
        (
            &[
                "--data",
                "good.csv",
                "--free",
                "hwa.motor.damping",
                "--noise",
                "x_r=1e-3",
            ],
            "noise.x_r",
        ),
        (
            &["--data", "missing.csv", "--free", "hwa.motor.damping"],
            "missing.csv: cannot read",
        ),
    ];
    for (extra, message) in cases {
        let mut args = vec!["identify", "--system", "hwa", "--out", "fit.toml"];
        args.extend_from_slice(extra);
        let o = steerfeel(d, &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: expected `{message}` in: {err}");
        assert!(!d.join("fit.toml").exists(), "{args:?}: no output after bad input");
    }
}

#[test]
fn the_protocol_is_within_the_torque_limit_and_a_fit_writes_a_whole_set_and_the_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = steerfeel(
        d,
        &[
            "identify",
            "--protocol",
            "--system",
            "hwa",
            "--torque-limit",
            "3",
            "--out",
            "p.csv",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(d.join("p.csv")).unwrap();
    let torques: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(torques.len(), 10_001);
    assert!(torques.iter().all(|t| t.abs() <= 3.0) && torques.contains(&3.0));
    std::fs::write(d.join("good.csv"), good_log(d)).unwrap();
    let o = steerfeel(
        d,
        &[
            "identify",
            "--system",
            "hwa",
            "--data",
            "good.csv",
            "--free",
            "hwa.steering_wheel.damping,hwa.motor.damping",
            "--noise",
            "theta_sw=1e-3",
            "--scaling-samples",
            "4",
            "--out",
            "fit.toml",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "parameters",
        "correlation",
        "residual_rms",
        "noise",
        "scaling_coefficient",
        "warnings",
        "iterations",
        "converged",
    ] {
        assert!(json.get(key).is_some(), "{key} in {json}");
    }
    let p = &json["parameters"][0];
    assert_eq!(p["path"], "hwa.steering_wheel.damping");
    let (est, lo, hi) = (
        p["estimate"].as_f64().unwrap(),
        p["ci95"][0].as_f64().unwrap(),
        p["ci95"][1].as_f64().unwrap(),
    );
    assert!(lo < est && est < hi, "{p}");
    assert_eq!(json["noise"]["theta_sw"].as_f64(), Some(1e-3), "a given noise is kept");
    let s = &json["scaling_coefficient"];
    assert!(s["ci95"][0].as_f64().unwrap() <= s["estimate"].as_f64().unwrap());
    let fitted = std::fs::read_to_string(d.join("fit.toml")).unwrap();
    let set = steerfeel::Parameters::from_toml_str(&fitted, "fit.toml").unwrap();
    assert_eq!(
        set.get("hwa.steering_wheel.damping").unwrap(),
        est,
        "the fitted set holds the estimate"
    );
    assert!(fitted.contains("[eps.rack]"), "a whole parameter set");
}
