//! Inputs that once aborted, hung or were accepted as nonsense (the robustness issue), each with
//! the exit code and the words of the message it must now give, and no output file left behind.

use std::process::Command;

/// One refused or bounded input: the arguments (`OUT` stands for an output path in a fresh
/// folder), the exit code, and a fragment of the message.
struct Case {
    args: &'static [&'static str],
    code: i32,
    message: &'static str,
}

const CASES: &[Case] = &[
    // Aborts (memory allocation of 8 GB failed) and a silent 10 GB CSV: refused before the run.
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--t-end",
            "1e9",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "1e9 s sampled every 0.001 s needs 1e12 samples, more than the limit of 1e7",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--sample",
            "1e-12",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "needs 5e12 samples",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--t-end",
            "1e5",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "raise --max-samples if you mean it",
    },
    Case {
        args: &["paper", "--horizon", "1e9"],
        code: 2,
        message: "needs 1e12 samples",
    },
    Case {
        args: &["paper", "--horizon", "1e6"],
        code: 2,
        message: "needs 1e9 samples",
    },
    Case {
        args: &["paper", "--sample", "1e-12"],
        code: 2,
        message: "needs 5.5e12 samples",
    },
    // Hangs: refused before the run (fixed steps), or stopped at once by the step budget.
    Case {
        args: &["paper", "--dt", "1e-12"],
        code: 2,
        message: "5.5 s at a fixed step of 1e-12 s needs 5.5e12 steps, more than the limit of 1e9",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--dt",
            "1e-12",
            "--amplitude",
            "1",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "raise --max-steps if you mean it",
    },
    Case {
        args: &["feel", "--manoeuvre", "weave", "--dt", "1e-12"],
        code: 2,
        message: "20 s at a fixed step of 1e-12 s needs 2e13 steps, more than the limit of 1e9",
    },
    Case {
        args: &["paper", "--grid-points", "100000000"],
        code: 2,
        message: "--grid-points 100000000: expected 2 to 10000",
    },
    Case {
        args: &["simulate", "--system", "eps", "--amplitude", "1e300", "--out", "OUT"],
        code: 1,
        message: "try --solver rodas4",
    },
    Case {
        args: &["simulate", "--system", "hwa", "--amplitude", "1e150", "--out", "OUT"],
        code: 1,
        message: "steps at t = 0 s",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--input",
            "sine",
            "--amplitude",
            "1",
            "--frequency",
            "1e12",
            "--t-end",
            "0.01",
            "--out",
            "OUT",
        ],
        code: 1,
        message: "inputs are very large or very fast",
    },
    // Accepted nonsense: options that do not apply to the input, an output named twice.
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--table",
            "t.csv",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "--table does not apply to --input pulse (it takes --amplitude, --duration, --start)",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--frequency",
            "2",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "--frequency does not apply to --input pulse",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--rate",
            "2",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "--rate does not apply to --input pulse",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--input",
            "table",
            "--table",
            "t.csv",
            "--amplitude",
            "2",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "--amplitude does not apply to --input table (it takes --table)",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--out",
            "same.svg",
            "--plot",
            "same.svg",
        ],
        code: 2,
        message: "--plot same.svg: is also the file of --out: each output needs its own path",
    },
    // Checked too late: unwritable outputs are refused before the run or the fit.
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--out",
            "/proc/x.csv",
        ],
        code: 2,
        message: "--out /proc/x.csv: cannot be written",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--out",
            "OUT",
            "--plot",
            "nowhere/p.svg",
        ],
        code: 2,
        message: "--plot nowhere/p.svg: the folder nowhere does not exist",
    },
    Case {
        args: &["calibrate", "--spec", SPEC, "--out", "/proc/f.toml"],
        code: 2,
        message: "--out /proc/f.toml: cannot be written",
    },
    Case {
        args: &["calibrate", "--spec", SPEC, "--out", "OUT", "--report", "/proc/r.txt"],
        code: 2,
        message: "--report /proc/r.txt: cannot be written",
    },
    Case {
        args: &["paper", "--out", "/proc/p"],
        code: 2,
        message: "--out /proc/p: cannot be created",
    },
    Case {
        args: &["feel", "--manoeuvre", "weave", "--out", "/proc/f"],
        code: 2,
        message: "--out /proc/f: cannot be created",
    },
    // Misleading messages: a negative number is a value, not an option; the hint divides the
    // step the run used (RK4 is cut at every 1 ms sample), not a --dt it never took.
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "1",
            "--t-end",
            "-1",
            "--out",
            "OUT",
        ],
        code: 2,
        message: "invalid setting `t_end` = -1: expected a finite time > 0 s",
    },
    Case {
        args: &["paper", "--horizon", "-3"],
        code: 2,
        message: "invalid setting `horizon` = -3",
    },
    Case {
        args: &[
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "100000",
            "--dt",
            "1",
            "--out",
            "OUT",
        ],
        code: 1,
        message: "(step 0.001 s); try a smaller step, e.g. --dt 1e-4",
    },
    Case {
        args: &["paper", "--params", "nope.toml"],
        code: 2,
        message: "nope.toml: cannot read: No such file or directory (os error 2)\n",
    },
    // Accepted nonsense: a tau_HWA target of 0 (fitted by its relative residual) made every cost
    // infinite, and the fit still wrote its file.
    Case {
        args: &["calibrate", "--spec", SPEC_TAU_ZERO, "--out", "OUT"],
        code: 2,
        message: "key `target[0].value` = 0: expected a finite value > 0 s",
    },
];

/// A calibration spec whose tau_HWA target is 0.
const SPEC_TAU_ZERO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tau_zero.toml");

/// The paper's calibration spec.
const SPEC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../calibration/paper.toml");

#[test]
fn each_input_that_once_aborted_or_hung_gets_its_exit_code_and_message() {
    for case in CASES {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.csv");
        let args: Vec<&str> = case
            .args
            .iter()
            .map(|a| if *a == "OUT" { out.to_str().unwrap() } else { a })
            .collect();
        let o = Command::new(env!("CARGO_BIN_EXE_steerfeel"))
            .args(&args)
            .current_dir(dir.path())
            .output()
            .expect("run steerfeel");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(case.code), "{args:?}: {stderr}");
        assert!(
            stderr.contains(case.message),
            "{args:?}: `{stderr}` lacks `{}`",
            case.message
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} left {}", out.display());
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{args:?} left files: {left:?}");
    }
}

/// SIGINT or SIGTERM at any moment of `paper --out DIR` (about 0.1 s of work and 18 files) once
/// left hidden `.NAME.PID.tmp` files and a subset of the files; now the folder holds all of the
/// run's files or none, and never a temporary one.
#[cfg(unix)]
#[test]
fn a_signal_during_a_run_leaves_all_its_files_or_none() {
    let whole = {
        let dir = tempfile::tempdir().unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_steerfeel"))
            .args(["paper", "-q", "--out"])
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        assert!(o.status.success());
        std::fs::read_dir(dir.path().join("out")).unwrap().count()
    };
    for i in 0..24u64 {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let mut child = Command::new(env!("CARGO_BIN_EXE_steerfeel"))
            .args(["paper", "-q", "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Delays spread over the run, its writing phase included (deterministic, not random).
        std::thread::sleep(std::time::Duration::from_millis(5 * i + (i * 7) % 5));
        let signal = if i % 2 == 0 { "-INT" } else { "-TERM" };
        let _ = Command::new("kill").args([signal, &child.id().to_string()]).status();
        let _ = child.wait();
        let files: Vec<String> = std::fs::read_dir(&out)
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        assert!(
            files.iter().all(|f| !f.ends_with(".tmp")),
            "after {signal} at step {i}: {files:?}"
        );
        assert!(
            files.is_empty() || files.len() == whole,
            "after {signal} at step {i}: {} of {whole} files: {files:?}",
            files.len()
        );
    }
}

/// `steerfeel paper --json | head -c 600` once panicked ("failed printing to stdout: Broken
/// pipe", exit 101): a reader that closes standard output ends the command quietly, exit 0.
#[test]
fn a_closed_standard_output_ends_the_command_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_steerfeel"))
        .args(["paper", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the run prints
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
