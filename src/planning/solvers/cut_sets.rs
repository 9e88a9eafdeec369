//! A cut's sets as bitsets over the terminals, so that the branch and cut's LP can give any
//! column's coefficient in the cut's row without storing the row on every column.
//!
//! A subtour cut of a set `S` has a term on every piece crossing `S`: about `|S| (n - |S|)`
//! of the `n^2 / 2` pieces of a complete graph. Stored on every column, a few thousand such
//! rows of a 400-terminal instance hold gigabytes; stored as bitsets they hold kilobytes, and
//! the LP keeps terms only on the columns it holds (the core, see [`super::tour_lp`]).

use crate::planning::cuts::Cut;

/// The sets of one cut, each as a bitset over the terminals, and the smaller side of each
/// (the set or its complement: the same pieces cross both).
#[derive(Debug, Clone)]
pub(super) struct CutSets {
    words: usize,
    bits: Vec<u64>,
    sides: Vec<Vec<usize>>,
    /// Whether each side is the set itself (not its complement).
    side_is_set: Vec<bool>,
    /// Each set's weight.
    weights: Vec<f64>,
}

impl CutSets {
    /// The sets of `cut`, over `n` terminals.
    pub(super) fn new(cut: &Cut, n: usize) -> CutSets {
        let words = n.div_ceil(64).max(1);
        let mut bits = vec![0u64; words * cut.sets.len()];
        let mut sides = Vec::with_capacity(cut.sets.len());
        let mut side_is_set = Vec::with_capacity(cut.sets.len());
        for (s, set) in cut.sets.iter().enumerate() {
            for &v in set {
                bits[s * words + v / 64] |= 1 << (v % 64);
            }
            if 2 * set.len() <= n {
                sides.push(set.clone());
                side_is_set.push(true);
            } else {
                let inside = &bits[s * words..(s + 1) * words];
                sides.push(
                    (0..n)
                        .filter(|&v| inside[v / 64] & (1 << (v % 64)) == 0)
                        .collect(),
                );
                side_is_set.push(false);
            }
        }
        CutSets {
            words,
            bits,
            sides,
            side_is_set,
            weights: cut.weighted_sets().map(|(_, w)| w).collect(),
        }
    }

    /// Bytes it holds.
    pub(super) fn bytes(&self) -> usize {
        8 * self.bits.len()
            + self.sides.iter().map(|s| 24 + 8 * s.len()).sum::<usize>()
            + self.side_is_set.len()
            + 8 * self.weights.len()
            + std::mem::size_of::<Self>()
    }

    /// Whether terminal `v` is on set `s`'s smaller side.
    fn in_side(&self, s: usize, v: usize) -> bool {
        let inside = self.bits[s * self.words + v / 64] & (1 << (v % 64)) != 0;
        inside == self.side_is_set[s]
    }

    /// The terms of the cut's row on the columns `want` accepts, by column: each column's
    /// coefficient, found from the columns at the terminals of each set's smaller side
    /// (`incident[v]`: the columns at terminal `v`; `ends[j]`: column `j`'s terminals). Work
    /// `O(side * degree)` a set, not one test a column.
    pub(super) fn terms(
        &self,
        incident: &[Vec<usize>],
        ends: &[(usize, usize)],
        want: impl Fn(usize) -> bool,
    ) -> Vec<(usize, f64)> {
        let mut found: Vec<(usize, f64)> = Vec::new();
        self.for_each_crossing(incident, ends, want, |j, w| found.push((j, w)));
        found.sort_unstable_by_key(|t| t.0);
        // A column crossing several sets (a comb's handle and a tooth) adds up.
        found.dedup_by(|later, kept| {
            let same = later.0 == kept.0;
            if same {
                kept.1 += later.1;
            }
            same
        });
        // A local cut's weights of both signs may cancel.
        found.retain(|t| t.1 != 0.0);
        found
    }

    /// Calls `crossing(j, weight)` once for each set that column `j` crosses, with the set's
    /// weight, over the columns `want` accepts (as [`CutSets::terms`], unsorted and without a list: for reduced costs of
    /// every column, where sorting millions of terms a row would dominate).
    pub(super) fn for_each_crossing(
        &self,
        incident: &[Vec<usize>],
        ends: &[(usize, usize)],
        want: impl Fn(usize) -> bool,
        mut crossing: impl FnMut(usize, f64),
    ) {
        for (s, side) in self.sides.iter().enumerate() {
            for &v in side {
                for &j in &incident[v] {
                    let (a, b) = ends[j];
                    let other = if a == v { b } else { a };
                    if !self.in_side(s, other) && want(j) {
                        crossing(j, self.weights[s]);
                    }
                }
            }
        }
    }

    /// Adds `scale` times each set's weight to the terminals of its smaller side, for the sets
    /// whose weight times `scale` is positive: then `potential[a] + potential[b]` is at least
    /// `scale` times the coefficient of a piece between `a` and `b` (a piece crosses a set
    /// only with one end on its smaller side).
    pub(super) fn add_potential(&self, scale: f64, potential: &mut [f64]) {
        for (side, &w) in self.sides.iter().zip(&self.weights) {
            if w * scale > 0.0 {
                for &v in side {
                    potential[v] += w * scale;
                }
            }
        }
    }

    /// The coefficient of a piece between terminals `a` and `b` in the cut's row: the weights
    /// of the sets it crosses, summed.
    pub(super) fn coefficient(&self, a: usize, b: usize) -> f64 {
        let (wa, ma) = (a / 64, 1u64 << (a % 64));
        let (wb, mb) = (b / 64, 1u64 << (b % 64));
        self.bits
            .chunks_exact(self.words)
            .zip(&self.weights)
            .filter(|(set, _)| (set[wa] & ma != 0) != (set[wb] & mb != 0))
            .map(|(_, w)| w)
            .sum()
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
        // The same coefficients from the smaller sides, on a complete graph's columns.
        let ends: Vec<(usize, usize)> = (0..130)
            .flat_map(|a| (a + 1..130).map(move |b| (a, b)))
            .collect();
        let mut incident = vec![Vec::new(); 130];
        for (j, &(a, b)) in ends.iter().enumerate() {
            incident[a].push(j);
            incident[b].push(j);
        }
        let want = |j: usize| !j.is_multiple_of(3);
        let expected: Vec<(usize, f64)> = (0..ends.len())
            .filter(|&j| want(j) && direct(ends[j].0, ends[j].1) != 0.0)
            .map(|j| (j, direct(ends[j].0, ends[j].1)))
            .collect();
        assert_eq!(sets.terms(&incident, &ends, want), expected);
        // A set larger than half (its complement is the side searched from).
        let big = Cut::subtour((0..100).collect());
        let big_sets = CutSets::new(&big, 130);
        let expected: Vec<(usize, f64)> = (0..ends.len())
            .filter(|&j| (ends[j].0 < 100) != (ends[j].1 < 100))
            .map(|j| (j, 1.0))
            .collect();
        assert_eq!(big_sets.terms(&incident, &ends, |_| true), expected);
        // A local cut's weights, of both signs: each piece's weights summed, zeros left out.
        let local = Cut {
            sets: vec![vec![0, 1], (2..90).collect(), vec![1, 2]],
            weights: vec![-2, 3, 2],
            rhs: 1.0,
        };
        let local_sets = CutSets::new(&local, 130);
        let weighted = |a: usize, b: usize| -> f64 {
            local
                .weighted_sets()
                .filter(|(s, _)| s.contains(&a) != s.contains(&b))
                .map(|(_, w)| w)
                .sum()
        };
        let expected: Vec<(usize, f64)> = (0..ends.len())
            .map(|j| (j, weighted(ends[j].0, ends[j].1)))
            .filter(|&(_, c)| c != 0.0)
            .collect();
        assert!(expected.iter().any(|t| t.1 < 0.0));
        assert_eq!(local_sets.terms(&incident, &ends, |_| true), expected);
        for &(j, c) in &expected {
            assert_eq!(local_sets.coefficient(ends[j].0, ends[j].1), c);
        }
    }
}
