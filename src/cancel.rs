//! When a search must stop: its deadline, its own cancel token, or the process-wide request
//! of [`crate::interrupt`] (Ctrl-C).
//!
//! A [`CancelSource`] belongs to one caller (a server request, a host's call); the
//! [`CancelToken`]s it hands out go into [`crate::planning::SolveSettings::cancel`] and from
//! there, with the deadline, into every search as an [`Until`]. Cancelling a source, or
//! dropping it, stops the searches holding its tokens and no other. Tokens are `Copy` (the
//! settings are): a token names a slot of a fixed table and the slot's generation, so a token
//! that outlives its source reads "cancelled" and never a later source's state.
//!
//! ```
//! use agvplan::cancel::{CancelSource, Until};
//! let source = CancelSource::new();
//! let until = Until::new(None, Some(source.token()));
//! assert!(!until.passed());
//! source.cancel();
//! assert!(until.passed());
//! let other = CancelSource::new();
//! assert!(!Until::new(None, Some(other.token())).passed()); // another source: unaffected
//! ```

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Sources live at once; past it [`CancelSource::new`] hands out tokens that only the
/// deadline and the process-wide request stop (a server admits far fewer solves).
pub const SLOTS: usize = 4096;

/// A slot's state: its generation times two, plus one once cancelled.
static STATE: [AtomicU64; SLOTS] = [const { AtomicU64::new(0) }; SLOTS];
/// Slots no source holds; `None` until first used (then every slot is in it or held).
static FREE: Mutex<Option<Vec<u32>>> = Mutex::new(None);

/// The owner of a cancel request: see the module documentation. Dropping it cancels.
#[derive(Debug)]
pub struct CancelSource {
    token: CancelToken,
}

/// A copy of a source's request, read by the searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CancelToken {
    /// The slot and the generation it had when the source took it (`None`: the table was
    /// full, and this token never cancels).
    slot: Option<(u32, u64)>,
}

impl CancelSource {
    /// A source that has not cancelled.
    pub fn new() -> Self {
        let mut free = FREE.lock().unwrap_or_else(|e| e.into_inner());
        let free = free.get_or_insert_with(|| (0..SLOTS as u32).rev().collect());
        let slot = free.pop().map(|i| {
            let generation = STATE[i as usize].load(Ordering::SeqCst) / 2;
            (i, generation)
        });
        Self {
            token: CancelToken { slot },
        }
    }

    /// A token of this source, for [`crate::planning::SolveSettings::cancel`].
    pub fn token(&self) -> CancelToken {
        self.token
    }

    /// Stops every search holding this source's tokens.
    pub fn cancel(&self) {
        if let Some((i, generation)) = self.token.slot {
            // Only the live generation is marked: a stale token already reads cancelled.
            let _ = STATE[i as usize].compare_exchange(
                generation * 2,
                generation * 2 + 1,
                Ordering::SeqCst,
                Ordering::SeqCst,
            );
        }
    }
}

impl Default for CancelSource {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for CancelSource {
    fn drop(&mut self) {
        if let Some((i, generation)) = self.token.slot {
            // The next generation: this source's tokens now read cancelled.
            STATE[i as usize].store((generation + 1) * 2, Ordering::SeqCst);
            let mut free = FREE.lock().unwrap_or_else(|e| e.into_inner());
            free.get_or_insert_with(Vec::new).push(i);
        }
    }
}

impl CancelToken {
    /// Whether the source cancelled or is gone.
    pub fn is_cancelled(&self) -> bool {
        match self.slot {
            Some((i, generation)) => STATE[i as usize].load(Ordering::Relaxed) != generation * 2,
            None => false,
        }
    }
}

/// When a search must stop: a deadline, a cancel token, and always the process-wide request.
/// `Until::default()` is never (except that request).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Until {
    at: Option<Instant>,
    token: Option<CancelToken>,
}

impl Until {
    /// Stops at `at` (if any), when `token` cancels (if any), or on the process-wide request.
    pub fn new(at: Option<Instant>, token: Option<CancelToken>) -> Self {
        Self { at, token }
    }

    /// Never stops but on the process-wide request.
    pub fn never() -> Self {
        Self::default()
    }

    /// The deadline.
    pub fn at(&self) -> Option<Instant> {
        self.at
    }

    /// The cancel token.
    pub fn token(&self) -> Option<CancelToken> {
        self.token
    }

    /// The same token with `at` instead of the deadline.
    pub fn with_at(&self, at: Option<Instant>) -> Self {
        Self { at, ..*self }
    }

    /// The same token with the deadline brought forward by `reserve` (none stays none): time
    /// kept for what must run after the search.
    pub fn earlier_by(&self, reserve: std::time::Duration) -> Self {
        self.with_at(self.at.map(|d| d.checked_sub(reserve).unwrap_or(d)))
    }

    /// The same token with the deadline brought forward to `1 / part` of the time left
    /// (none stays none).
    pub fn share(&self, part: u32) -> Self {
        self.with_at(self.at.map(|d| {
            let now = Instant::now();
            now + d.saturating_duration_since(now) / part.max(1)
        }))
    }

    /// Whether the search was asked to stop: by the token or the process-wide request (the
    /// deadline aside).
    pub fn cancelled(&self) -> bool {
        crate::interrupt::requested() || self.token.is_some_and(|t| t.is_cancelled())
    }

    /// Whether the search must stop now: cancelled, or the deadline passed.
    pub fn passed(&self) -> bool {
        self.cancelled() || self.at.is_some_and(|d| Instant::now() >= d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_outliving_its_source_reads_cancelled_and_never_a_later_sources_state() {
        let first = CancelSource::new();
        let stale = first.token();
        drop(first);
        assert!(stale.is_cancelled());
        // Sources come and go (reusing slots): the stale token stays cancelled, and live
        // ones are not.
        let live: Vec<CancelSource> = (0..64).map(|_| CancelSource::new()).collect();
        assert!(stale.is_cancelled());
        assert!(live.iter().all(|s| !s.token().is_cancelled()));
        live[3].cancel();
        let cancelled: Vec<bool> = live.iter().map(|s| s.token().is_cancelled()).collect();
        assert_eq!(cancelled.iter().filter(|&&c| c).count(), 1);
        assert!(cancelled[3]);
    }

    #[test]
    fn a_share_of_the_time_left_keeps_the_token_and_none_stays_none() {
        let source = CancelSource::new();
        let far = Instant::now() + std::time::Duration::from_secs(100);
        let until = Until::new(Some(far), Some(source.token()));
        let third = until.share(3);
        assert!(third.at().unwrap() < far);
        source.cancel();
        assert!(third.passed());
        assert_eq!(Until::never().share(3).at(), None);
    }
}
