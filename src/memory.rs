//! The memory budget of one run: how much the readers may commit to an input, and the default
//! of every solver's budget ([`SolveSettings::memory_limit`](crate::planning::SolveSettings)).
//!
//! The budget is process-wide, as an address-space limit is: the command line sets it once
//! from `--memory-limit`; a library caller may set it with [`set_limit`]. Readers compare what
//! a header claims with it before they allocate, so an input that needs more than the budget
//! is an error naming the file and line, not a run the operating system kills.
//!
//! ```
//! agvplan::memory::set_limit(64 << 20);
//! assert_eq!(agvplan::memory::limit(), 64 << 20);
//! assert!(agvplan::memory::check(100 << 20, "a 100 MB grid").is_err());
//! agvplan::memory::reset_limit();
//! ```

use std::sync::atomic::{AtomicU64, Ordering};

/// The budget set by [`set_limit`]; 0: not set (the default applies).
static LIMIT: AtomicU64 = AtomicU64::new(0);

/// The default budget: half the machine's physical memory (from `/proc/meminfo`, read once),
/// or 4 GiB where that cannot be read.
pub fn default_limit() -> u64 {
    static DEFAULT: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *DEFAULT.get_or_init(half_the_physical_memory)
}

fn half_the_physical_memory() -> u64 {
    let total_kb = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find(|l| l.starts_with("MemTotal:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<u64>().ok())
    });
    total_kb.map_or(4 << 30, |kb| kb * 1024 / 2)
}

/// The run's budget in bytes: the one set by [`set_limit`], else [`default_limit`].
pub fn limit() -> u64 {
    match LIMIT.load(Ordering::Relaxed) {
        0 => default_limit(),
        set => set,
    }
}

/// Sets the run's budget (`--memory-limit`); at least one byte.
pub fn set_limit(bytes: u64) {
    LIMIT.store(bytes.max(1), Ordering::Relaxed);
}

/// Returns the budget to [`default_limit`].
pub fn reset_limit() {
    LIMIT.store(0, Ordering::Relaxed);
}

/// An error message unless `bytes`, what `what` needs, fits the run's budget.
///
/// Callers add the file and line; the message names the budget and how to raise it.
pub fn check(bytes: u64, what: &str) -> Result<(), String> {
    let limit = limit();
    if bytes <= limit {
        return Ok(());
    }
    Err(format!(
        "{what} needs about {}, more than the memory limit of {} (raise --memory-limit)",
        crate::display::bytes(bytes),
        crate::display::bytes(limit)
    ))
}

/// `a * b` for size claims, saturating: a product past `u64` is over any budget anyway.
pub fn times(a: u64, b: u64) -> u64 {
    a.saturating_mul(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claim_over_the_budget_is_refused_with_both_sizes() {
        // The budget is process-wide; this test only reads it.
        let limit = limit();
        assert!(check(limit, "x").is_ok());
        let e = check(limit + 1, "a grid of 3 x 3 cells").unwrap_err();
        assert!(e.starts_with("a grid of 3 x 3 cells needs about"), "{e}");
        assert!(e.contains("--memory-limit"), "{e}");
        assert_eq!(times(u64::MAX, 2), u64::MAX);
    }
}
