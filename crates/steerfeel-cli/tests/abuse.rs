//! The abuse table (issue 20): every subcommand with the same families of bad options — a
//! number huge, tiny, zero, negative, NaN or infinite; an output that is also an input; an
//! output that is an existing file (a folder, for a file output) or cannot be written; standard
//! output to a full disk; a signal mid-run — each checked for its exit code, its time (under
//! 20 s), the folder it leaves behind (as it was, or complete) and its message. A new
//! subcommand is covered by adding its row to [`ROWS`].

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Where a command's results go.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Out {
    /// `OUT` is a folder it writes.
    Folder,
    /// `OUT` is a file it writes.
    File,
    /// It only prints.
    Stdout,
}

/// The input a row's `IN` stands for, made before its cases.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Input {
    /// No input file.
    None,
    /// A points CSV (`c_em` at 0.5 and 2).
    Points,
    /// A whole design's folder (a `scaling design` run).
    Study,
    /// A calibration spec of two evaluations.
    Spec,
    /// A motor torque table (t, T_em).
    Table,
}

/// One subcommand.
struct Row {
    /// Its name, for messages.
    name: &'static str,
    /// A quick valid run: `OUT` the output, `IN` the input.
    run: &'static [&'static str],
    /// What the run writes.
    out: Out,
    /// The input `IN` stands for.
    input: Input,
    /// A numeric option, given the family's value after `run`; `None` for a command of none.
    number: Option<&'static str>,
    /// The families whose value the command takes (exit 0), with why: a tiny latency is 0
    /// periods, a tiny confidence a confidence.
    accepted: &'static [&'static str],
    /// A run whose output is one of its inputs (`RUN` is `run`'s arguments, `OUT/params.toml` a
    /// parameter file inside `OUT`, `OUT/car.toml` a car file, `OUT/points.csv` a points CSV).
    same: Option<&'static [&'static str]>,
}

const ROWS: &[Row] = &[
    row(
        "paper",
        &["paper", "-q", "--out", "OUT"],
        Out::Folder,
        Input::None,
        Some("--sample"),
        PARAMS_IN_OUT,
    ),
    row(
        "simulate",
        &["simulate", "--system", "eps", "--amplitude", "1", "--out", "OUT"],
        Out::File,
        Input::Table,
        Some("--t-end"),
        Some(&[
            "simulate", "--system", "eps", "--input", "table", "--table", "IN", "--out", "IN",
        ]),
    ),
    row(
        "calibrate",
        &["calibrate", "-q", "--spec", "IN", "--out", "OUT"],
        Out::File,
        Input::Spec,
        Some("--rtol"),
        Some(&["calibrate", "-q", "--spec", "IN", "--out", "IN"]),
    ),
    row("params", &["params"], Out::Stdout, Input::None, None, None),
    row(
        "scaling sweep",
        SWEEP,
        Out::Folder,
        Input::None,
        Some("--points"),
        PARAMS_IN_OUT,
    ),
    row(
        "scaling design",
        DESIGN,
        Out::Folder,
        Input::None,
        Some("--samples"),
        PARAMS_IN_OUT,
    ),
    row(
        "scaling eval",
        &["scaling", "eval", "-q", "--points", "IN", "--out", "OUT"],
        Out::Folder,
        Input::Points,
        Some("--confidence"),
        Some(&["scaling", "eval", "--points", "OUT/points.csv", "--out", "OUT"]),
    )
    .accepting(&["tiny"]),
    row(
        "scaling merge",
        &["scaling", "merge", "--out", "OUT", "IN"],
        Out::Folder,
        Input::Study,
        Some("--resamples"),
        Some(&["scaling", "merge", "--out", "IN", "IN"]),
    ),
    // Into its own folder `indices` adds its pages (an update, not a conflict): no `same`.
    row(
        "scaling indices",
        &["scaling", "indices", "IN", "--out", "OUT"],
        Out::Folder,
        Input::Study,
        Some("--resamples"),
        None,
    ),
    row(
        "scaling predict",
        &["scaling", "predict"],
        Out::Stdout,
        Input::None,
        Some("--rtol"),
        None,
    ),
    row(
        "feel",
        &["feel", "--manoeuvre", "parking", "--out", "OUT"],
        Out::Folder,
        Input::None,
        Some("--latency"),
        Some(&["RUN", "--car", "OUT/car.toml"]),
    )
    .accepting(&["tiny", "zero"]),
    row(
        "match",
        &["match", "-q", "--out", "OUT"],
        Out::Folder,
        Input::None,
        Some("--rate"),
        PARAMS_IN_OUT,
    ),
    row(
        "match study",
        &[
            "match",
            "study",
            "-q",
            "--points",
            "2",
            "--strategies",
            "tracking",
            "--out",
            "OUT",
        ],
        Out::Folder,
        Input::None,
        Some("--model-error"),
        PARAMS_IN_OUT,
    )
    .accepting(&["tiny", "zero"]),
];

/// The `same` of a command whose parameter file may lie in its output folder.
const PARAMS_IN_OUT: Option<&[&str]> = Some(&["RUN", "--params", "OUT/params.toml"]);

/// A sweep of one factor at two values.
const SWEEP: &[&str] = &[
    "scaling",
    "sweep",
    "-q",
    "--factors",
    "c_em",
    "--points",
    "2",
    "--out",
    "OUT",
];

/// A design of one factor and two base samples.
const DESIGN: &[&str] = &[
    "scaling",
    "design",
    "-q",
    "--factors",
    "c_em",
    "--samples",
    "2",
    "--out",
    "OUT",
];

/// A row of a command that takes every number family as an input error and is strict.
const fn row(
    name: &'static str,
    run: &'static [&'static str],
    out: Out,
    input: Input,
    number: Option<&'static str>,
    same: Option<&'static [&'static str]>,
) -> Row {
    Row {
        name,
        run,
        out,
        input,
        number,
        accepted: &[],
        same,
    }
}

impl Row {
    /// The row with families whose value the command takes.
    const fn accepting(self, accepted: &'static [&'static str]) -> Row {
        Row { accepted, ..self }
    }
}

/// The number families: name and value.
const NUMBERS: [(&str, &str); 6] = [
    ("huge", "1e300"),
    ("tiny", "1e-300"),
    ("zero", "0"),
    ("negative", "-1"),
    ("NaN", "NaN"),
    ("inf", "inf"),
];

/// Most time one case may take.
const CASE_LIMIT: Duration = Duration::from_secs(20);

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_steerfeel"))
}

/// The arguments with `OUT` and `IN` (and `OUT/...`) put in, and `RUN` replaced by `run`.
fn args_of(template: &[&str], run: &[&str], out: &Path, input: &Path) -> Vec<String> {
    template
        .iter()
        .flat_map(|a| if *a == "RUN" { run.to_vec() } else { vec![*a] })
        .map(|a| match a {
            "OUT" => out.display().to_string(),
            "IN" => input.display().to_string(),
            other => match other.strip_prefix("OUT/") {
                Some(rest) => out.join(rest).display().to_string(),
                None => other.to_string(),
            },
        })
        .collect()
}

/// Runs `args` in `dir` with standard output to `stdout`; the output and the time taken.
/// [`args_of`] of a template without `RUN`.
fn args(template: &[&str], out: &Path, input: &Path) -> Vec<String> {
    args_of(template, &[], out, input)
}

fn run(args: &[String], dir: &Path, stdout: Stdio) -> (Output, Duration) {
    let start = Instant::now();
    let o = bin()
        .args(args)
        .current_dir(dir)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .expect("run steerfeel");
    (o, start.elapsed())
}

/// The names (recursively, `/` joined) under `path`, sorted; empty for a missing path.
fn listing(path: &Path) -> Vec<String> {
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let name = format!("{prefix}{}", e.file_name().to_string_lossy());
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                walk(&e.path(), &format!("{name}/"), out);
            }
            out.push(name);
        }
    }
    let mut out = Vec::new();
    walk(path, "", &mut out);
    out.sort();
    out
}

/// Anything of an unfinished run: staging, temporary files, old results, locks, probes.
fn leftovers(dir: &Path) -> Vec<String> {
    listing(dir)
        .into_iter()
        .filter(|n| {
            n.rsplit('/')
                .next()
                .is_some_and(|f| f.starts_with('.') && f.contains("steerfeel"))
        })
        .collect()
}

/// The input of a row, made in `dir`.
fn make_input(input: Input, dir: &Path) -> PathBuf {
    match input {
        Input::None => dir.join("none"),
        Input::Points => {
            let p = dir.join("points.csv");
            std::fs::write(&p, "c_em\n0.5\n2\n").unwrap();
            p
        }
        Input::Table => {
            let p = dir.join("table.csv");
            std::fs::write(&p, "t,T_em\n0,0\n0.1,1\n1,1\n").unwrap();
            p
        }
        Input::Spec => {
            let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/../../calibration/paper.toml");
            let text = std::fs::read_to_string(paper)
                .unwrap()
                .replace("max_evaluations = 1200", "max_evaluations = 2")
                .replace("restarts = 3", "restarts = 0");
            let p = dir.join("spec.toml");
            std::fs::write(&p, text).unwrap();
            p
        }
        Input::Study => {
            let p = dir.join("study");
            let o = bin().args(args(DESIGN, &p, &p)).output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            p
        }
    }
}

/// The outcome of the cases: the failed ones.
#[derive(Default)]
struct Tally {
    failed: Vec<String>,
    cases: usize,
}

impl Tally {
    fn check(&mut self, row: &Row, case: &str, ok: bool, why: impl FnOnce() -> String) {
        self.cases += 1;
        if ok {
            return;
        }
        self.failed.push(format!("{} [{case}]: {}", row.name, why()));
    }
}

/// Checks a refused case: the code, the time, the message and nothing left in `dir`.
#[allow(clippy::too_many_arguments)]
fn refused(
    tally: &mut Tally,
    row: &Row,
    case: &str,
    o: &Output,
    took: Duration,
    code: i32,
    words: &[&str],
    dir: &Path,
    before: &[String],
) {
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    tally.check(row, case, o.status.code() == Some(code), || {
        format!("exit {:?}, expected {code}: {stderr}", o.status.code())
    });
    tally.check(row, case, took < CASE_LIMIT, || format!("took {took:?}"));
    tally.check(
        row,
        case,
        !stderr.contains("panicked") && stderr.contains("error"),
        || format!("message: {stderr}"),
    );
    tally.check(row, case, words.iter().any(|w| stderr.contains(w)), || {
        format!("message lacks any of {words:?}: {stderr}")
    });
    let after = listing(dir);
    tally.check(row, case, after == before, || format!("left {after:?}, had {before:?}"));
}

#[test]
fn every_subcommand_takes_the_same_bad_options_the_same_way() {
    let mut tally = Tally::default();
    for row in ROWS {
        let dir = tempfile::tempdir().unwrap();
        let input = make_input(row.input, dir.path());
        let out = dir.path().join(match row.out {
            Out::File => "out.file",
            _ => "out",
        });
        let base = args(row.run, &out, &input);

        // A valid run: exit 0, a complete output; its listing is the complete one.
        let (o, took) = run(&base, dir.path(), Stdio::null());
        tally.check(row, "valid", o.status.success() && took < CASE_LIMIT, || {
            format!(
                "exit {:?} in {took:?}: {}",
                o.status.code(),
                String::from_utf8_lossy(&o.stderr)
            )
        });
        let complete = listing(&out);
        let _ = std::fs::remove_dir_all(&out);
        let _ = std::fs::remove_file(&out);
        let before = listing(dir.path());

        // The numbers.
        if let Some(option) = row.number {
            let words = [
                option.trim_start_matches('-'),
                &option.trim_start_matches('-').replace('-', "_"),
            ];
            for (family, value) in NUMBERS {
                let mut a = base.clone();
                a.extend([option.to_string(), value.to_string()]);
                let (o, took) = run(&a, dir.path(), Stdio::null());
                if row.accepted.contains(&family) {
                    tally.check(row, family, o.status.success(), || {
                        format!("exit {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr))
                    });
                    let _ = std::fs::remove_dir_all(&out);
                    let _ = std::fs::remove_file(&out);
                    continue;
                }
                let mut words: Vec<&str> = words.iter().map(|w| w.as_ref()).collect();
                words.push("unexpected argument"); // clap's for `-1`: a value, not an option
                words.push("invalid value"); // clap's for a count given a fraction
                words.push(value); // the figure it makes (`1e300 s sampled every ...`)
                refused(&mut tally, row, family, &o, took, 2, &words, dir.path(), &before);
            }
        }

        // An output that is also an input.
        if let Some(same) = row.same {
            if same.iter().any(|a| a.starts_with("OUT/")) {
                std::fs::create_dir_all(&out).unwrap();
                let (what, file) = match same.iter().find(|a| a.starts_with("OUT/")) {
                    Some(&"OUT/car.toml") => (vec!["params", "--car"], "car.toml"),
                    Some(&"OUT/points.csv") => (Vec::new(), "points.csv"),
                    _ => (vec!["params"], "params.toml"),
                };
                let text = if what.is_empty() {
                    b"c_em\n0.5\n2\n".to_vec()
                } else {
                    bin().args(&what).output().unwrap().stdout
                };
                std::fs::write(out.join(file), text).unwrap();
            }
            let inside = listing(dir.path());
            let (o, took) = run(&args_of(same, row.run, &out, &input), dir.path(), Stdio::null());
            let words = ["would replace the input", "which this command does not write"];
            refused(
                &mut tally,
                row,
                "output = input",
                &o,
                took,
                2,
                &words,
                dir.path(),
                &inside,
            );
            let _ = std::fs::remove_dir_all(&out);
        }

        if row.out != Out::Stdout {
            // An output that exists as the other kind (a file for a folder, a folder for a file).
            match row.out {
                Out::Folder => std::fs::write(&out, b"x").unwrap(),
                _ => std::fs::create_dir(&out).unwrap(),
            }
            let held = listing(dir.path());
            let (o, took) = run(&base, dir.path(), Stdio::null());
            let words = ["is a file, not a folder", "is a folder, not a file"];
            refused(
                &mut tally,
                row,
                "existing other kind",
                &o,
                took,
                2,
                &words,
                dir.path(),
                &held,
            );
            let _ = std::fs::remove_file(&out);
            let _ = std::fs::remove_dir(&out);

            // An output that cannot be written.
            let nowhere = Path::new("/proc/steerfeel-abuse/out");
            let (o, took) = run(&args(row.run, nowhere, &input), dir.path(), Stdio::null());
            let words = ["cannot be", "does not take new files", "does not exist"];
            refused(&mut tally, row, "unwritable", &o, took, 2, &words, dir.path(), &before);
        }

        // Standard output to a full disk: exit 3 for a command that prints, the files complete.
        if Path::new("/dev/full").exists() {
            let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
            let (o, took) = run(&base, dir.path(), Stdio::from(full));
            let prints = !matches!(row.name, "simulate");
            let code = if prints { 3 } else { 0 };
            let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
            tally.check(
                row,
                "/dev/full",
                o.status.code() == Some(code) && took < CASE_LIMIT,
                || format!("exit {:?} (expected {code}) in {took:?}: {stderr}", o.status.code()),
            );
            tally.check(row, "/dev/full", listing(&out) == complete, || {
                format!("left {:?}, a complete run has {complete:?}", listing(&out))
            });
            tally.check(row, "/dev/full", leftovers(dir.path()).is_empty(), || {
                format!("leftovers {:?}", leftovers(dir.path()))
            });
            let _ = std::fs::remove_dir_all(&out);
            let _ = std::fs::remove_file(&out);
        }

        // A signal mid-run: 130 (or 0 if it was done), the output absent or complete.
        #[cfg(unix)]
        {
            let mut child = bin()
                .args(&base)
                .current_dir(dir.path())
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap();
            std::thread::sleep(Duration::from_millis(60));
            let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
            let status = child.wait().unwrap();
            let now = listing(&out);
            tally.check(row, "signal", matches!(status.code(), Some(130) | Some(0)), || {
                format!("exit {status:?}")
            });
            tally.check(row, "signal", now.is_empty() || now == complete, || {
                format!("left {now:?}, a complete run has {complete:?}")
            });
            tally.check(row, "signal", leftovers(dir.path()).is_empty(), || {
                format!("leftovers {:?}", leftovers(dir.path()))
            });
        }
    }
    assert!(
        tally.failed.is_empty(),
        "{} of {} checks failed:\n{}",
        tally.failed.len(),
        tally.cases,
        tally.failed.join("\n")
    );
}

/// A second writer into the same folder is refused while the first runs (its lock names it),
/// and a dead writer's lock and staging are taken over and removed by the next run.
#[cfg(unix)]
#[test]
fn a_second_writer_is_refused_and_a_dead_ones_leftovers_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // A live writer: `feel --manoeuvre weave` runs for about a second.
    let mut first = bin()
        .args(["feel", "--manoeuvre", "weave", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lock = dir.path().join(".out.steerfeel.lock");
    let waited = Instant::now();
    while !lock.exists() && waited.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let o = bin().args(["paper", "-q", "--out"]).arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let status = first.wait().unwrap();
    assert!(status.success(), "the first writer finishes");
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("another steerfeel run (PID {})", first.id())),
        "{stderr}"
    );
    assert!(!lock.exists(), "the first writer releases its lock");

    // A dead writer (PID 4194303, the highest Linux gives, and no steerfeel run): its lock,
    // staging folder and temporary file are taken over and removed.
    let dead = 4_194_303u32;
    std::fs::write(&lock, format!("{dead}\n")).unwrap();
    let staging = dir.path().join(format!(".out.steerfeel-{dead}.staging"));
    std::fs::create_dir(&staging).unwrap();
    std::fs::write(staging.join("angles.csv"), b"partial").unwrap();
    let temp = out.join(format!(".feel.json.steerfeel-{dead}.tmp"));
    std::fs::write(&temp, b"partial").unwrap();
    let o = bin()
        .args(["feel", "--manoeuvre", "parking", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(leftovers(dir.path()).is_empty(), "{:?}", leftovers(dir.path()));
}

/// A failed re-run into a folder that holds a complete result keeps that result whole (it once
/// deleted it and left a part).
#[test]
fn a_failed_rerun_keeps_the_old_complete_result() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = bin()
        .args(["feel", "--manoeuvre", "parking", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    let old = listing(&out);
    let json = std::fs::read(out.join("feel.json")).unwrap();
    // The weave on the same folder, failing: RK4 at a step of 0.5 s.
    let o = bin()
        .args(["feel", "--manoeuvre", "weave", "--dt", "0.5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(listing(&out), old, "the old result is whole");
    assert_eq!(std::fs::read(out.join("feel.json")).unwrap(), json);
    assert!(leftovers(dir.path()).is_empty(), "{:?}", leftovers(dir.path()));
}

/// A short row in `scaling eval --points` once exited 1 after reading (`merge` said 2): it is the
/// file's fault, exit 2, naming the file and the row, before any point runs.
#[test]
fn a_short_points_row_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("short.csv");
    std::fs::write(&points, "c_em,k_tb\n1,1\n2\n").unwrap();
    let out = dir.path().join("out");
    let o = bin()
        .args(["scaling", "eval", "--points"])
        .arg(&points)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("short.csv: row 2"), "{stderr}");
    assert!(!out.exists() && leftovers(dir.path()).is_empty());
}

/// A check of a parameter's value made after reading (the search's longest pulse) once named the
/// key and not the file: it names both.
#[test]
fn a_late_parameter_check_names_the_file_and_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = String::from_utf8(bin().arg("params").output().unwrap().stdout).unwrap();
    let long = dir.path().join("long.toml");
    let line = text
        .lines()
        .find(|l| l.starts_with("duration "))
        .expect("the pulse's duration");
    std::fs::write(&long, text.replace(line, "duration = 4072")).unwrap();
    let o = bin()
        .args(["paper", "--no-family", "--params"])
        .arg(&long)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{}: invalid setting `excitation.duration` = 4072",
            long.display()
        )),
        "{stderr}"
    );
}

/// A failed `feel` once suggested `--solver auto`, which `feel` refuses, and did not say which
/// car failed (a mutated car file: a steering arm of 0.6 um, a stiff EPS car for Dopri5).
#[test]
fn a_feel_failure_names_the_car_and_only_options_feel_takes() {
    let dir = tempfile::tempdir().unwrap();
    let text = String::from_utf8(bin().args(["params", "--car"]).output().unwrap().stdout).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("steering_arm "))
        .expect("the steering arm");
    let car = dir.path().join("car.toml");
    std::fs::write(&car, text.replace(line, "steering_arm = 6.258e-7")).unwrap();
    let o = bin()
        .args(["feel", "--manoeuvre", "parking", "--car"])
        .arg(&car)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("the EPS car: the solver took"), "{stderr}");
    assert!(
        stderr.contains("--solver rodas4") && !stderr.contains("--solver auto"),
        "{stderr}"
    );
}
