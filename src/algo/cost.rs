//! Path costs: anything that adds up and compares, starting from zero.

use std::cmp::Ordering;
use std::ops::Add;

/// A cost that can be summed along a path and compared. Costs must be non-negative for
/// Dijkstra's algorithm to be exact.
pub trait PathCost: Copy + PartialOrd + Add<Output = Self> + std::fmt::Debug {
    /// The cost of the empty path.
    fn zero() -> Self;
    /// A cost above every path's (a sentinel for "no path").
    fn infinity() -> Self;
    /// A total order (floats compared with `total_cmp`).
    fn total_cmp(&self, other: &Self) -> Ordering;
}

impl PathCost for f64 {
    fn zero() -> Self {
        0.0
    }
    fn infinity() -> Self {
        f64::INFINITY
    }
    fn total_cmp(&self, other: &Self) -> Ordering {
        f64::total_cmp(self, other)
    }
}

/// Lexicographic pair: the first criterion decides, the second breaks ties.
///
/// ```
/// use agvplan::algo::Lex;
/// assert!(Lex(1.0, 9.0) < Lex(2.0, 0.0));
/// assert!(Lex(1.0, 1.0) < Lex(1.0, 2.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lex(pub f64, pub f64);

impl Add for Lex {
    type Output = Lex;
    fn add(self, o: Lex) -> Lex {
        Lex(self.0 + o.0, self.1 + o.1)
    }
}

impl PartialOrd for Lex {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(PathCost::total_cmp(self, other))
    }
}

impl PathCost for Lex {
    fn zero() -> Self {
        Lex(0.0, 0.0)
    }
    fn infinity() -> Self {
        Lex(f64::INFINITY, f64::INFINITY)
    }
    fn total_cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0).then(self.1.total_cmp(&other.1))
    }
}
