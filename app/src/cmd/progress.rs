//! A progress bar on a terminal: a line with the count, the rate and the ETA on stderr,
//! redrawn as items finish; quiet when stderr is not a terminal (logs, CI).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Progress on a terminal: a bar line with the rate and ETA on stderr (quiet otherwise).
pub struct Progress {
    total: usize,
    done: AtomicUsize,
    started: Instant,
    terminal: bool,
}

impl Progress {
    /// A bar for `total` items (drawn only when stderr is a terminal).
    pub fn new(total: usize) -> Self {
        Self {
            total,
            done: AtomicUsize::new(0),
            started: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// One more item done.
    pub fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if !self.terminal {
            return;
        }
        let secs = self.started.elapsed().as_secs_f64().max(1e-9);
        let rate = done as f64 / secs;
        let eta = (self.total - done.min(self.total)) as f64 / rate.max(1e-9);
        let width = 30;
        let filled = width * done / self.total.max(1);
        eprint!(
            "\r[{}{}] {done}/{} episodes, {rate:.1}/s, ETA {eta:.0} s   ",
            "#".repeat(filled),
            "-".repeat(width - filled),
            self.total
        );
    }

    /// Ends the bar's line.
    pub fn finish(&self) {
        if self.terminal && self.total > 0 {
            eprintln!();
        }
    }
}
