//! A memory budget shared by label-setting searches run side by side
//! ([`super::pareto_dijkstra`]).
//!
//! Each search adds the bytes of the labels it keeps, every few thousand labels and when it
//! ends, and stops once the searches together hold more than the budget. Labels are never
//! freed during a search, so the total only grows: the searches stop if and only if, run to
//! the end, they would hold more than the budget. Which one stops first depends on the
//! threads; the outcome does not.

use std::sync::atomic::{AtomicU64, Ordering};

/// Bytes the searches may hold together, and the bytes they hold.
#[derive(Debug)]
pub struct LabelBudget {
    limit: u64,
    held: AtomicU64,
}

/// The searches together would hold more than their budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OverBudget {
    /// The budget, in bytes.
    pub limit: u64,
}

impl LabelBudget {
    /// A budget of `limit` bytes.
    pub fn new(limit: u64) -> LabelBudget {
        LabelBudget {
            limit,
            held: AtomicU64::new(0),
        }
    }

    /// No budget.
    pub fn unlimited() -> LabelBudget {
        LabelBudget::new(u64::MAX)
    }

    /// Adds `bytes` the searches now hold; `Err` once they hold more than the budget.
    pub fn add(&self, bytes: u64) -> Result<(), OverBudget> {
        let held = self
            .held
            .fetch_add(bytes, Ordering::Relaxed)
            .saturating_add(bytes);
        if held > self.limit {
            Err(OverBudget { limit: self.limit })
        } else {
            Ok(())
        }
    }

    /// Bytes the searches hold.
    pub fn held(&self) -> u64 {
        self.held.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_is_passed_once_the_total_is_above_it() {
        let budget = LabelBudget::new(1000);
        assert!(budget.add(400).is_ok());
        assert!(budget.add(600).is_ok());
        assert_eq!(budget.held(), 1000);
        assert_eq!(budget.add(1), Err(OverBudget { limit: 1000 }));
        assert!(LabelBudget::unlimited().add(u64::MAX).is_ok());
    }
}
