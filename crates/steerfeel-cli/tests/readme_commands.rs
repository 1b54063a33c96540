//! The README's commands cannot drift: every line of its fenced `sh` blocks is checked. A
//! `steerfeel` command runs (in a fresh folder holding the repository's `params/` and
//! `calibration/`, and a `t_em.csv` where the README assumes the user's own table) and must exit
//! 0, or still be running after [`ACCEPTED_AFTER`] (a long fit or study has then passed every
//! input check, all of which come before the first simulation). Any other command (cargo,
//! python, pip, scripts) must name files, examples and benchmarks that exist.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How long a command may run before it counts as accepted and is stopped.
const ACCEPTED_AFTER: Duration = Duration::from_secs(20);

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The command lines of the README's `sh` blocks: continuations joined, comments dropped.
fn readme_commands() -> Vec<String> {
    let text = std::fs::read_to_string(repo().join("README.md")).expect("README.md");
    let mut commands = Vec::new();
    let mut in_sh = false;
    let mut pending = String::new();
    for line in text.lines() {
        let trimmed = line.trim();
        if !in_sh {
            in_sh = trimmed == "```sh";
            continue;
        }
        if trimmed == "```" {
            in_sh = false;
            continue;
        }
        let code = match trimmed.find(" #") {
            Some(i) => &trimmed[..i],
            None if trimmed.starts_with('#') => "",
            None => trimmed,
        };
        if let Some(head) = code.strip_suffix('\\') {
            pending.push_str(head);
            pending.push(' ');
            continue;
        }
        pending.push_str(code);
        let command = std::mem::take(&mut pending).trim().to_string();
        if !command.is_empty() {
            commands.push(command);
        }
    }
    commands
}

/// Splits a command line as a shell would for these simple lines (double and single quotes).
fn words(command: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    let mut quote = None;
    for c in command.chars() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, ' ') => {
                if !word.is_empty() {
                    out.push(std::mem::take(&mut word));
                }
            }
            (_, c) => word.push(c),
        }
    }
    if !word.is_empty() {
        out.push(word);
    }
    out
}

/// Runs a `steerfeel` command of the README in `dir`: its exit code, or `None` when it was still
/// running after [`ACCEPTED_AFTER`].
fn run_steerfeel(args: &[String], dir: &Path) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_steerfeel"))
        .args(args)
        .arg("--quiet")
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run steerfeel");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let mut stderr = String::new();
            use std::io::Read as _;
            let _ = child.stderr.take().expect("stderr").read_to_string(&mut stderr);
            return (status.code(), stderr);
        }
        if start.elapsed() > ACCEPTED_AFTER {
            let _ = child.kill();
            let _ = child.wait();
            return (None, String::new());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The paths a non-steerfeel command names that must exist: scripts, Python files, requirement
/// files, parameter files, crates, and cargo's `--example` / `--bench` targets.
fn named_paths(words: &[String]) -> Vec<PathBuf> {
    let mut paths = Vec::new();
    for (i, w) in words.iter().enumerate() {
        let previous = i.checked_sub(1).map(|j| words[j].as_str());
        match previous {
            Some("--example") => paths.push(PathBuf::from(format!("crates/steerfeel/examples/{w}.rs"))),
            Some("--bench") => paths.push(PathBuf::from(format!("crates/steerfeel/benches/{w}.rs"))),
            Some("--out" | "--check-with") => {}
            _ => {
                let looks_like_file = w.starts_with("scripts/")
                    || w.starts_with("./crates/")
                    || w.starts_with("crates/")
                    || [".py", ".toml", ".txt"].iter().any(|e| w.ends_with(e));
                if looks_like_file && !w.starts_with('-') && !w.contains('=') {
                    paths.push(PathBuf::from(w.trim_start_matches("./").trim_end_matches(']')));
                }
            }
        }
    }
    paths
}

#[test]
fn every_command_of_the_readme_runs_or_names_what_exists() {
    let commands = readme_commands();
    assert!(commands.len() >= 10, "the README's sh blocks: {commands:?}");
    let dir = tempfile::tempdir().unwrap();
    for folder in ["params", "calibration"] {
        std::os::unix::fs::symlink(repo().join(folder), dir.path().join(folder)).unwrap();
    }
    // The user's own EPS torque table the match example reads: a 4.5 N m, 125 ms pulse.
    std::fs::write(
        dir.path().join("t_em.csv"),
        "t,T_em\n0,4.5\n0.125,4.5\n0.125000001,0\n10,0\n",
    )
    .unwrap();
    let mut ran = 0;
    for command in &commands {
        let words = words(command);
        if words[0] == "steerfeel" {
            let (code, stderr) = run_steerfeel(&words[1..], dir.path());
            assert!(
                code.is_none() || code == Some(0),
                "README: `{command}` exited {code:?}: {stderr}"
            );
            ran += 1;
        } else {
            // `cd DIR && ...`: the paths after it are inside DIR.
            let base = match words.as_slice() {
                [cd, d, and, ..] if cd == "cd" && and == "&&" => repo().join(d),
                _ => repo(),
            };
            for path in named_paths(&words) {
                let at = if path.starts_with("crates") || path.starts_with("scripts") {
                    repo()
                } else {
                    base.clone()
                };
                assert!(
                    at.join(&path).exists() || repo().join(&path).exists(),
                    "README: `{command}` names {}, which does not exist",
                    path.display()
                );
            }
        }
    }
    assert!(ran >= 5, "the README shows at least five steerfeel commands, {ran} ran");
}
