//! The anti-replay window an [`Inbox`](super::Inbox) keeps per sender (as IPsec and DTLS
//! do): the newest sequence number accepted and a 64-bit map of which of the 64 numbers up
//! to it were accepted. A number seen before is a duplicate, one below the window is
//! refused as stale (it may be a replay; the window cannot tell), and one the channel
//! merely delayed behind newer ones is still accepted. Memory stays at 16 bytes a sender
//! however long the mission.

/// How many sequence numbers, up to and including the newest, the window remembers.
pub const REPLAY_WINDOW: u32 = 64;

/// Why the window refuses a sequence number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Refusal {
    /// Accepted before.
    Duplicate,
    /// Below the window; `newest` is the newest number accepted.
    Stale {
        /// The newest sequence number accepted from this sender.
        newest: u32,
    },
}

/// One sender's window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct ReplayWindow {
    /// The newest sequence number accepted, if any.
    newest: Option<u32>,
    /// Bit k set: `newest - k` was accepted.
    seen: u64,
}

impl ReplayWindow {
    /// Whether `seq` may be accepted (changes nothing).
    pub(super) fn check(&self, seq: u32) -> Result<(), Refusal> {
        let Some(newest) = self.newest else {
            return Ok(());
        };
        if seq > newest {
            return Ok(());
        }
        let behind = newest - seq;
        if behind >= REPLAY_WINDOW {
            return Err(Refusal::Stale { newest });
        }
        if self.seen & (1u64 << behind) != 0 {
            return Err(Refusal::Duplicate);
        }
        Ok(())
    }

    /// Records `seq` as accepted (after [`check`](Self::check) passed it), sliding the
    /// window forward when it is the newest yet.
    pub(super) fn mark(&mut self, seq: u32) {
        match self.newest {
            Some(newest) if seq <= newest => {
                let behind = newest - seq;
                if behind < REPLAY_WINDOW {
                    self.seen |= 1u64 << behind;
                }
            }
            Some(newest) => {
                let ahead = seq - newest;
                self.seen = if ahead >= REPLAY_WINDOW {
                    0
                } else {
                    self.seen << ahead
                };
                self.seen |= 1;
                self.newest = Some(seq);
            }
            None => {
                self.seen = 1;
                self.newest = Some(seq);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accept(w: &mut ReplayWindow, seq: u32) -> Result<(), Refusal> {
        w.check(seq)?;
        w.mark(seq);
        Ok(())
    }

    #[test]
    fn in_order_and_reordered_numbers_pass_once() {
        let mut w = ReplayWindow::default();
        for seq in [0, 1, 2, 5, 4, 3, 9, 6, 8, 7] {
            assert_eq!(accept(&mut w, seq), Ok(()), "{seq}");
        }
        for seq in 0..10 {
            assert_eq!(accept(&mut w, seq), Err(Refusal::Duplicate), "{seq}");
        }
        // The first number need not be 0.
        let mut w = ReplayWindow::default();
        assert_eq!(accept(&mut w, 1000), Ok(()));
        assert_eq!(accept(&mut w, 999), Ok(()));
    }

    #[test]
    fn the_window_edge_is_exact() {
        let mut w = ReplayWindow::default();
        accept(&mut w, 100).unwrap();
        // 37..=100 is inside (64 numbers); 36 is not.
        assert_eq!(w.check(100 - (REPLAY_WINDOW - 1)), Ok(()));
        assert_eq!(
            w.check(100 - REPLAY_WINDOW),
            Err(Refusal::Stale { newest: 100 })
        );
        accept(&mut w, 37).unwrap();
        assert_eq!(w.check(37), Err(Refusal::Duplicate));
        // One step forward pushes 37 out of the window: no longer a duplicate, but stale.
        accept(&mut w, 101).unwrap();
        assert_eq!(w.check(37), Err(Refusal::Stale { newest: 101 }));
        // A jump wider than the window forgets everything below it.
        accept(&mut w, 500).unwrap();
        assert_eq!(w.check(101), Err(Refusal::Stale { newest: 500 }));
        assert_eq!(w.check(499), Ok(()));
        assert_eq!(w.check(500), Err(Refusal::Duplicate));
    }

    #[test]
    fn the_window_matches_a_set_of_everything_seen_within_it() {
        // A reference model: the full set of accepted numbers and the newest.
        let mut w = ReplayWindow::default();
        let mut seen = std::collections::BTreeSet::new();
        let mut rng = crate::rng::Rng::new(5, "replay");
        for _ in 0..5000 {
            let newest = seen.last().copied().unwrap_or(0u32);
            let seq = (newest + 8).saturating_sub((rng.unit() * 90.0) as u32);
            let expected = match seen.last() {
                Some(&n) if seq <= n && n - seq >= REPLAY_WINDOW => {
                    Err(Refusal::Stale { newest: n })
                }
                _ if seen.contains(&seq) => Err(Refusal::Duplicate),
                _ => Ok(()),
            };
            assert_eq!(accept(&mut w, seq), expected, "{seq} after {newest}");
            if expected.is_ok() {
                seen.insert(seq);
            }
        }
    }
}
