//! Regression (found by the binary's `cmd::fuzz::say_messages`): `--say T:TEXT` took any
//! float for T, so `--say "nan:..."` and `--say "inf:..."` were accepted and never sent
//! (no sim time is at or past them) and `--say "-1:..."` named a time before the start.
//! A time must now be finite and 0 or more, or the run fails with one line, exit code 2.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

#[test]
fn a_say_time_that_is_not_a_time_fails_with_one_line() {
    for t in ["nan", "NaN", "inf", "-inf", "-1", "1e39"] {
        // `--say=` so that clap takes "-1:..." as the value, not a flag.
        let say = format!("--say={t}:search the barn first");
        let o = Command::new(env!("CARGO_BIN_EXE_heroic"))
            .args(["run", "--tier", "farm", "--lite", "--quiet", &say])
            .output()
            .expect("run heroic");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{say}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{say}: {err}");
        assert!(err.contains("is not a time in seconds"), "{say}: {err}");
    }
}
