//! Stiff and far-out parameter sets: `--solver auto` (Dopri5, restarted on Rodas4 where Dopri5
//! runs out of steps) against the fixed solvers, bit for bit, and the three mutated parameter
//! files that once ran past 30 s (`crates/steerfeel/tests/data/mutations/`), each with the exit
//! code and the message it now ends with.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{stderr, steerfeel};

fn ok(o: &Output) -> &Output {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    o
}

/// A mutated parameter file of the mutation run.
fn mutant(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../steerfeel/tests/data/mutations/{name}.toml"))
}

/// The default set with its worm contact 10 000 times stiffer (1e11 N/m): a contact mode near
/// 1e6 rad/s, which Dopri5 can follow only at its stability limit (a mean step near 3 us, below
/// the step budget's 5 us) and Rodas4 steps over.
fn stiff_set(dir: &Path) -> PathBuf {
    let default = String::from_utf8(ok(&steerfeel(&["params"])).stdout.clone()).unwrap();
    let line = default
        .lines()
        .find(|l| l.starts_with("contact_stiffness "))
        .expect("the default set has a contact stiffness");
    assert!(line.contains("= 10000000.0 "), "the default is 1e7 N/m: {line}");
    let path = dir.join("stiff.toml");
    std::fs::write(&path, default.replace(line, "contact_stiffness = 1e11")).unwrap();
    path
}

/// `paper --json` output without the two keys that say how the solver was chosen.
fn without_choice(json: &[u8]) -> (serde_json::Value, serde_json::Value, serde_json::Value) {
    let mut v: serde_json::Value = serde_json::from_slice(json).expect("JSON");
    let object = v.as_object_mut().expect("an object");
    let choice = object.remove("solver_choice").expect("solver_choice");
    let switch = object.remove("solver_switch").expect("solver_switch");
    (v, choice, switch)
}

#[test]
fn auto_on_a_stiff_set_gives_rodas4s_answer_bit_for_bit_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let params = stiff_set(dir.path());
    let params = params.to_str().unwrap();
    let csv = |solver: &str| dir.path().join(format!("{solver}.csv"));
    let simulate = |solver: &str, quiet: bool| {
        let out = csv(solver);
        let mut args = vec![
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "4.5",
            "--params",
            params,
            "--solver",
            solver,
            "--out",
            out.to_str().unwrap(),
        ];
        if quiet {
            args.insert(0, "-q");
        }
        steerfeel(&args)
    };
    // Dopri5 alone stops at its step budget (exit 1) and names the cause and both ways out.
    let dopri5 = simulate("dopri5", false);
    assert_eq!(dopri5.status.code(), Some(1), "{}", stderr(&dopri5));
    for words in ["too stiff", "steps from t = 0 s", "--solver rodas4", "--solver auto"] {
        assert!(stderr(&dopri5).contains(words), "{words}: {}", stderr(&dopri5));
    }
    assert!(!csv("dopri5").exists(), "a failed run writes nothing");
    ok(&simulate("rodas4", false));
    let auto = simulate("auto", false);
    ok(&auto);
    assert!(
        stderr(&auto).contains("note: --solver auto: Dopri5 rtol = 1e-6, atol = 1e-8 used up its step budget")
            && stderr(&auto).contains("restarted on Rodas4 rtol = 1e-6, atol = 1e-8"),
        "{}",
        stderr(&auto)
    );
    assert_eq!(
        std::fs::read(csv("auto")).unwrap(),
        std::fs::read(csv("rodas4")).unwrap(),
        "auto's trajectory is Rodas4's, bit for bit"
    );
    let quiet = simulate("auto", true);
    assert!(ok(&quiet).stderr.is_empty(), "-q: no note: {}", stderr(&quiet));

    // The search: the same results as Rodas4's, with the switch in the JSON.
    let paper = |solver: &str| steerfeel(&["paper", "--no-family", "--json", "--params", params, "--solver", solver]);
    let (auto, auto_choice, auto_switch) = without_choice(&ok(&paper("auto")).stdout);
    let (rodas4, rodas4_choice, rodas4_switch) = without_choice(&ok(&paper("rodas4")).stdout);
    assert_eq!(auto, rodas4, "every figure is Rodas4's, bit for bit");
    assert_eq!(auto["solver"], "rodas4", "the solver the results are from");
    assert_eq!((auto_choice, rodas4_choice), ("auto".into(), "rodas4".into()));
    assert!(rodas4_switch.is_null());
    let switch = auto_switch.as_str().expect("the switch, as text");
    assert!(switch.contains("step budget") && switch.contains("Rodas4"), "{switch}");
}

#[test]
fn auto_on_a_set_dopri5_handles_is_dopri5_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let simulate = |solver: &str| {
        let out = dir.path().join(format!("{solver}.csv"));
        let o = steerfeel(&[
            "simulate",
            "--system",
            "hwa",
            "--amplitude",
            "3",
            "--solver",
            solver,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok(&o).stderr.is_empty(), "no switch, no note: {}", stderr(&o));
        std::fs::read(out).unwrap()
    };
    assert_eq!(simulate("auto"), simulate("dopri5"));
    let paper = |solver: &str| {
        let o = steerfeel(&["paper", "--json", "--solver", solver]);
        assert!(ok(&o).stderr.is_empty(), "{}", stderr(&o));
        without_choice(&o.stdout)
    };
    let (auto, choice, switch) = paper("auto");
    let (dopri5, _, _) = paper("dopri5");
    assert_eq!(auto, dopri5, "the whole experiment is Dopri5's, bit for bit");
    assert_eq!((choice, switch), ("auto".into(), serde_json::Value::Null));
}

#[test]
fn auto_is_refused_where_many_parameter_sets_are_evaluated_or_with_a_step() {
    let dir = tempfile::tempdir().unwrap();
    let fitted = dir.path().join("fitted.toml");
    let study = dir.path().join("study");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../calibration/paper.toml");
    let cases: [Vec<&str>; 3] = [
        vec![
            "calibrate",
            "--spec",
            spec.to_str().unwrap(),
            "--solver",
            "auto",
            "--out",
            fitted.to_str().unwrap(),
        ],
        vec!["scaling", "sweep", "--solver", "auto", "--out", study.to_str().unwrap()],
        vec!["paper", "--solver", "auto", "--dt", "1e-5"],
    ];
    let messages = [
        "--solver auto: not for a command whose runs are compared with each other",
        "--solver auto: not for a command whose runs are compared with each other",
        "no dt with the auto solver",
    ];
    for (args, message) in cases.iter().zip(messages) {
        let o = steerfeel(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
    assert!(!fitted.exists() && !study.exists());
}

/// mutant-0165 (a 4 072 s pulse, torsion bar 4.8e6 N m/rad, rack 6e-4 kg) and mutant-0776 (a
/// 2 890 s pulse, column inertia 4.6e-8 kg m^2) simulated minutes of pulse before failing for want
/// of a 5 tau_HWA inside 600 s (83 s and 40 s): now refused before any run, exit 2, by the
/// pulse's duration, under every solver.
#[test]
fn a_pulse_longer_than_the_longest_run_is_refused_before_the_search() {
    for (name, duration) in [("mutant-0165", "4072"), ("mutant-0776", "2890")] {
        let path = mutant(name);
        for extra in [&[][..], &["--no-family"][..], &["--solver", "auto"][..]] {
            let mut args = vec!["paper", "--params", path.to_str().unwrap()];
            args.extend_from_slice(extra);
            let o = steerfeel(&args);
            assert_eq!(o.status.code(), Some(2), "{name} {extra:?}: {}", stderr(&o));
            let expected =
                format!("invalid setting `excitation.duration` = {duration}: expected a pulse of at most 600 s");
            assert!(stderr(&o).contains(&expected), "{name}: {}", stderr(&o));
            assert!(o.stdout.is_empty());
        }
    }
}

/// mutant-0888 (column inertia 0.235 kg m^2, contact stiffness 6e11 N/m) made Dopri5 crawl at
/// its stability limit (a mean step of 1.7 us) through 51 HWA runs for 80 s, and to an answer 7 %
/// off in the angle: now its step budget stops the first run at once (exit 1, naming stiffness
/// and Rodas4), and `--solver auto` gives Rodas4's answer, bit for bit.
#[test]
fn a_stiff_contact_stops_at_the_step_budget_or_switches_under_auto() {
    let path = mutant("mutant-0888");
    let params = path.to_str().unwrap();
    for extra in [&[][..], &["--no-family"][..]] {
        let mut args = vec!["paper", "--params", params];
        args.extend_from_slice(extra);
        let o = steerfeel(&args);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {}", stderr(&o));
        for words in ["without reaching 0.125 s", "too stiff", "try --solver rodas4"] {
            assert!(stderr(&o).contains(words), "{words}: {}", stderr(&o));
        }
    }
    let run = |solver: &str| {
        ok(&steerfeel(&[
            "-q",
            "paper",
            "--no-family",
            "--params",
            params,
            "--solver",
            solver,
        ]))
        .stdout
        .clone()
    };
    let auto = run("auto");
    assert_eq!(auto, run("rodas4"), "auto's report is Rodas4's, bit for bit");
    assert!(String::from_utf8_lossy(&auto).contains("Rodas4 rtol = 1e-6, atol = 1e-8"));
}

/// The stiff mutant's matching: Rodas4 runs the EPS reference, but the ECU's emulated EPS
/// (fixed 0.1 ms RK4 substeps) diverges on its stiff contact: a failed run (exit 1) that names
/// the strategy, not a bad-input NaN in a torque table (exit 2, as it was).
#[test]
fn a_strategy_whose_real_time_model_diverges_is_a_failed_run() {
    let path = mutant("mutant-0888");
    let o = steerfeel(&["-q", "match", "--params", path.to_str().unwrap(), "--solver", "auto"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the tracking strategy failed at t = ") && stderr(&o).contains("NaN"),
        "{}",
        stderr(&o)
    );
}
