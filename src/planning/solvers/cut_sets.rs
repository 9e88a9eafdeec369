//! A cut's sets as bitsets over the terminals, so that the branch and cut's LP can give any
//! column's coefficient in the cut's row without storing the row on every column.
//!
//! A subtour cut of a set `S` has a term on every piece crossing `S`: about `|S| (n - |S|)`
//! of the `n^2 / 2` pieces of a complete graph. Stored on every column, a few thousand such
//! rows of a 400-terminal instance hold gigabytes; stored as bitsets they hold kilobytes, and
//! the LP keeps terms only on the columns it holds (the core, see [`super::tour_lp`]).

use crate::planning::model::tour::Cut;

/// The sets of one cut, each as a bitset over the terminals.
#[derive(Debug, Clone)]
pub(super) struct CutSets {
    words: usize,
    bits: Vec<u64>,
}

impl CutSets {
    /// The sets of `cut`, over `n` terminals.
    pub(super) fn new(cut: &Cut, n: usize) -> CutSets {
        let words = n.div_ceil(64).max(1);
        let mut bits = vec![0u64; words * cut.sets.len()];
        for (s, set) in cut.sets.iter().enumerate() {
            for &v in set {
                bits[s * words + v / 64] |= 1 << (v % 64);
            }
        }
        CutSets { words, bits }
    }

    /// Bytes it holds.
    pub(super) fn bytes(&self) -> usize {
        8 * self.bits.len() + std::mem::size_of::<Self>()
    }

    /// The coefficient of a piece between terminals `a` and `b` in the cut's row: how many of
    /// the sets it crosses.
    pub(super) fn coefficient(&self, a: usize, b: usize) -> f64 {
        let (wa, ma) = (a / 64, 1u64 << (a % 64));
        let (wb, mb) = (b / 64, 1u64 << (b % 64));
        let crossed = self
            .bits
            .chunks_exact(self.words)
            .filter(|set| (set[wa] & ma != 0) != (set[wb] & mb != 0))
            .count();
        crossed as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_count_the_sets_crossed() {
        // A comb on 130 terminals (three words): handle {0..=64}, teeth {64, 65}, {0, 100},
        // {1, 129}.
        let cut = Cut::comb(
            (0..=64).collect(),
            vec![vec![64, 65], vec![0, 100], vec![1, 129]],
        );
        let sets = CutSets::new(&cut, 130);
        let direct = |a: usize, b: usize| {
            cut.sets
                .iter()
                .filter(|s| s.contains(&a) != s.contains(&b))
                .count() as f64
        };
        for a in 0..130 {
            for b in 0..130 {
                assert_eq!(sets.coefficient(a, b), direct(a, b), "piece {a}-{b}");
            }
        }
        assert_eq!(sets.coefficient(64, 100), 3.0);
    }
}
