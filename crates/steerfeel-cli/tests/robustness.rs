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
        message: "steps from t = 0 s",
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
];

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
