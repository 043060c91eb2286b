//! What every CLI test file shares: running the `heroic` binary and reading its output.
#![allow(dead_code, clippy::expect_used)]

use std::process::{Command, Output};

/// Runs `heroic` with `args` and waits for it.
pub fn heroic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_heroic"))
        .args(args)
        .output()
        .expect("run heroic")
}

/// Its standard output, as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Its standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
