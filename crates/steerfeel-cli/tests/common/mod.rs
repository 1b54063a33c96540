//! What the command-line tests share: running the built `steerfeel` and reading its stderr.

// Each test binary includes this module and uses what it needs.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs the `steerfeel` binary of this build with `args`.
pub fn steerfeel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_steerfeel"))
        .args(args)
        .output()
        .expect("run steerfeel")
}

/// The command's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
