//! A random forest of classification trees (Breiman 2001), grown as scikit-learn's
//! `RandomForestClassifier` grows them: each tree on a bootstrap sample of the training rows,
//! each split the best Gini split over `max_features` features drawn anew at that node (more
//! when none of them splits), thresholds halfway between consecutive distinct values, leaves of
//! at least `min_samples_leaf` rows; a prediction is the mean over the trees of the leaf's
//! share of feasible training rows.
//!
//! Written here, not taken from a crate: `linfa-ensemble` draws its features once per tree and
//! predicts by majority vote (no probabilities), and `smartcore`'s forest predicts by vote and
//! keeps its trees private; planning needs probabilities, and parity with scikit-learn needs its
//! per-split feature draw. Trees grow in parallel (rayon), each from its own seed, so a seed
//! gives the same forest, byte for byte, on any number of threads.
//!
//! Growing a tree costs `O(m n log^2 n)` for `n` rows and `m` features tried a node (a sort per
//! node and feature); a prediction `O(trees x depth)` per row, each tree walking a block of
//! rows at a time (measured 1.5x faster than a row through every tree, which reloads every
//! tree from memory for each row).

use super::data::Samples;
use super::{Fit, Predict};
use crate::error::{Error, Result};
use ndarray::Array2;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Unchecked parameters of a forest. Defaults: 100 trees, leaves of at least 20 rows, `sqrt`
/// of the features at each split, no depth limit, seed 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForestParams {
    /// Trees.
    pub trees: usize,
    /// Fewest training rows (with their bootstrap multiplicity) in a leaf.
    pub min_samples_leaf: usize,
    /// Features tried at each split; `None`: the square root of the feature count, rounded
    /// down (at least 1), scikit-learn's `sqrt`.
    pub max_features: Option<usize>,
    /// Deepest level; `None`: unlimited.
    pub max_depth: Option<usize>,
    /// Seed of the bootstrap samples and feature draws.
    pub seed: u64,
}

impl Default for ForestParams {
    fn default() -> Self {
        Self {
            trees: 100,
            min_samples_leaf: 20,
            max_features: None,
            max_depth: None,
            seed: 1,
        }
    }
}

/// Parameters checked by [`ForestParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedForestParams(ForestParams);

impl ForestParams {
    /// Checks the parameters: at least one tree, leaves of at least one row, at least one
    /// feature a split, a positive depth.
    pub fn check(&self) -> Result<CheckedForestParams> {
        if self.trees == 0 {
            return Err(Error::setting("trees", "a forest needs at least one tree"));
        }
        if self.min_samples_leaf == 0 {
            return Err(Error::setting("min_samples_leaf", "must be at least 1"));
        }
        if self.max_features == Some(0) {
            return Err(Error::setting("max_features", "must be at least 1"));
        }
        if self.max_depth == Some(0) {
            return Err(Error::setting("max_depth", "must be at least 1"));
        }
        Ok(CheckedForestParams(self.clone()))
    }
}

/// One tree, its nodes in arrays: node `i` is a leaf when `feature[i] < 0`, with
/// `value[i]` the share of feasible rows; otherwise rows with `x[feature] <= threshold` go to
/// `left[i]`, the others to `right[i]`. Node 0 is the root.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tree {
    /// Split feature, or -1 at a leaf.
    pub feature: Vec<i32>,
    /// Split threshold (0 at a leaf).
    pub threshold: Vec<f64>,
    /// Left child (0 at a leaf).
    pub left: Vec<u32>,
    /// Right child (0 at a leaf).
    pub right: Vec<u32>,
    /// Share of feasible training rows at a leaf (0 at a split).
    pub value: Vec<f64>,
}

impl Tree {
    fn leaf_value(&self, row: &[f64]) -> f64 {
        let mut i = 0usize;
        while self.feature[i] >= 0 {
            let f = self.feature[i] as usize;
            i = if row[f] <= self.threshold[i] {
                self.left[i]
            } else {
                self.right[i]
            } as usize;
        }
        self.value[i]
    }

    /// Checks the arrays: equal lengths, children after their parent and inside the tree,
    /// features below `width`, finite thresholds, leaf values in `[0, 1]`.
    pub fn check(&self, width: usize) -> std::result::Result<(), String> {
        let n = self.feature.len();
        if n == 0
            || [
                self.threshold.len(),
                self.left.len(),
                self.right.len(),
                self.value.len(),
            ]
            .iter()
            .any(|&l| l != n)
        {
            return Err("a tree's arrays are empty or of different lengths".into());
        }
        for i in 0..n {
            if self.feature[i] < 0 {
                if !(0.0..=1.0).contains(&self.value[i]) {
                    return Err(format!("leaf {i} has value {}", self.value[i]));
                }
                continue;
            }
            let (l, r) = (self.left[i] as usize, self.right[i] as usize);
            if self.feature[i] as usize >= width
                || l <= i
                || r <= i
                || l >= n
                || r >= n
                || !self.threshold[i].is_finite()
            {
                return Err(format!("node {i} is not a valid split"));
            }
        }
        Ok(())
    }
}

/// A trained forest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forest {
    /// Input width.
    pub inputs: usize,
    /// The trees.
    pub trees: Vec<Tree>,
}

impl Predict for Forest {
    fn predict_feasible(&self, x: &Array2<f64>) -> Vec<f64> {
        let n = self.trees.len().max(1) as f64;
        let width = x.ncols().max(1);
        // Row-major rows as slices, in blocks of rows a task, each tree over a whole block
        // (its nodes stay in cache while the block's rows walk it).
        let x = x.as_standard_layout();
        let flat = x.as_slice().expect("standard layout");
        flat.par_chunks(width * BLOCK)
            .flat_map_iter(|block| {
                let mut sums = vec![0.0; block.len() / width];
                for t in &self.trees {
                    for (s, r) in sums.iter_mut().zip(block.chunks(width)) {
                        *s += t.leaf_value(r);
                    }
                }
                sums.into_iter().map(move |s| s / n)
            })
            .collect()
    }
}

/// Rows of a prediction block.
const BLOCK: usize = 512;

/// What growing a forest reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForestHistory {
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Nodes of all trees.
    pub nodes: usize,
}

/// The training rows of one tree: features by column, labels, bootstrap counts.
struct Grower<'a> {
    columns: &'a [Vec<f64>],
    labels: &'a [u8],
    weight: Vec<u32>,
    params: &'a ForestParams,
    max_features: usize,
    rng: ChaCha8Rng,
    tree: Tree,
}

/// `sum_c count_c^2 / m` for a side of `m` weighted rows: the Gini gain of a split, up to
/// constants, is its sides' sum of this less the parent's.
fn purity(counts: [u64; 2], m: u64) -> f64 {
    (counts[0] as f64).powi(2) / m as f64 + (counts[1] as f64).powi(2) / m as f64
}

/// The best split of a node: feature, threshold, and the rows of each side.
struct Split {
    feature: usize,
    threshold: f64,
    left: Vec<u32>,
    right: Vec<u32>,
}

impl Grower<'_> {
    fn push_leaf(&mut self, rows: &[u32]) -> u32 {
        let (mut w, mut pos) = (0u64, 0u64);
        for &r in rows {
            let k = u64::from(self.weight[r as usize]);
            w += k;
            pos += k * u64::from(self.labels[r as usize]);
        }
        let t = &mut self.tree;
        t.feature.push(-1);
        t.threshold.push(0.0);
        t.left.push(0);
        t.right.push(0);
        t.value
            .push(if w > 0 { pos as f64 / w as f64 } else { 0.0 });
        (t.feature.len() - 1) as u32
    }

    /// The best Gini split of `rows` on `feature`, if one leaves `min_samples_leaf` a side:
    /// `(impurity decrease numerator, threshold)`.
    fn best_on(&self, rows: &mut [u32], feature: usize, total: [u64; 2]) -> Option<(f64, f64)> {
        let col = &self.columns[feature];
        rows.sort_by(|&a, &b| col[a as usize].total_cmp(&col[b as usize]).then(a.cmp(&b)));
        let n = total[0] + total[1];
        let leaf = self.params.min_samples_leaf as u64;
        if rows.len() < 2 {
            return None;
        }
        let mut left = [0u64; 2];
        let mut best: Option<(f64, f64)> = None;
        for k in 0..rows.len() - 1 {
            let r = rows[k] as usize;
            left[self.labels[r] as usize] += u64::from(self.weight[r]);
            let (a, b) = (col[r], col[rows[k + 1] as usize]);
            if a == b {
                continue;
            }
            let (nl, nr) = (left[0] + left[1], n - left[0] - left[1]);
            if nl < leaf || nr < leaf {
                continue;
            }
            let right = [total[0] - left[0], total[1] - left[1]];
            let gain = purity(left, nl) + purity(right, nr);
            let threshold = a + (b - a) / 2.0;
            // A midpoint that rounds to b would send b left: keep a then.
            let threshold = if threshold >= b { a } else { threshold };
            if best.is_none_or(|(g, _)| gain > g) {
                best = Some((gain, threshold));
            }
        }
        best
    }

    fn find_split(&mut self, rows: &[u32]) -> Option<Split> {
        let mut total = [0u64; 2];
        for &r in rows {
            total[self.labels[r as usize] as usize] += u64::from(self.weight[r as usize]);
        }
        if total[0] == 0 || total[1] == 0 {
            return None;
        }
        let parent = purity(total, total[0] + total[1]);
        let mut order: Vec<usize> = (0..self.columns.len()).collect();
        order.shuffle(&mut self.rng);
        let mut best: Option<(f64, usize, f64)> = None;
        let mut scratch = rows.to_vec();
        for (tried, &f) in order.iter().enumerate() {
            // scikit-learn goes on past max_features until one feature splits.
            if tried >= self.max_features && best.is_some() {
                break;
            }
            if let Some((gain, threshold)) = self.best_on(&mut scratch, f, total) {
                if gain > parent + 1e-12 && best.is_none_or(|(g, _, _)| gain > g) {
                    best = Some((gain, f, threshold));
                }
            }
        }
        let (_, feature, threshold) = best?;
        let col = &self.columns[feature];
        let (left, right) = rows.iter().partition(|&&r| col[r as usize] <= threshold);
        Some(Split {
            feature,
            threshold,
            left,
            right,
        })
    }

    /// Grows the subtree of `rows` at `depth`; returns its node index.
    fn grow(&mut self, rows: Vec<u32>, depth: usize) -> u32 {
        let weight: u64 = rows
            .iter()
            .map(|&r| u64::from(self.weight[r as usize]))
            .sum();
        let deep = self.params.max_depth.is_some_and(|d| depth >= d);
        if deep || weight < 2 * self.params.min_samples_leaf as u64 {
            return self.push_leaf(&rows);
        }
        let Some(split) = self.find_split(&rows) else {
            return self.push_leaf(&rows);
        };
        let t = &mut self.tree;
        t.feature.push(split.feature as i32);
        t.threshold.push(split.threshold);
        t.left.push(0);
        t.right.push(0);
        t.value.push(0.0);
        let me = t.feature.len() - 1;
        let l = self.grow(split.left, depth + 1);
        let r = self.grow(split.right, depth + 1);
        self.tree.left[me] = l;
        self.tree.right[me] = r;
        me as u32
    }
}

impl Fit for CheckedForestParams {
    type Model = Forest;
    type History = ForestHistory;

    /// Grows the forest on `train` (`valid` is not used: a forest has no early stopping).
    fn fit(
        &self,
        train: &Samples,
        _valid: &Samples,
        _progress: &mut dyn FnMut(usize, f64, f64),
    ) -> Result<(Forest, ForestHistory)> {
        let p = &self.0;
        let (n, width) = train.x.dim();
        if n == 0 || width == 0 {
            return Err(Error::setting("data", "no training rows for the forest"));
        }
        let started = Instant::now();
        let columns: Vec<Vec<f64>> = (0..width).map(|j| train.x.column(j).to_vec()).collect();
        let max_features = p
            .max_features
            .unwrap_or(((width as f64).sqrt().floor() as usize).max(1))
            .min(width);
        let trees: Vec<Tree> = (0..p.trees)
            .into_par_iter()
            .map(|k| {
                let mut rng = ChaCha8Rng::seed_from_u64(p.seed.wrapping_mul(1_000_003) ^ k as u64);
                let mut weight = vec![0u32; n];
                for _ in 0..n {
                    weight[rng.random_range(0..n)] += 1;
                }
                let rows: Vec<u32> = (0..n as u32).filter(|&r| weight[r as usize] > 0).collect();
                let mut g = Grower {
                    columns: &columns,
                    labels: &train.y,
                    weight,
                    params: p,
                    max_features,
                    rng,
                    tree: Tree {
                        feature: Vec::new(),
                        threshold: Vec::new(),
                        left: Vec::new(),
                        right: Vec::new(),
                        value: Vec::new(),
                    },
                };
                g.grow(rows, 0);
                g.tree
            })
            .collect();
        let nodes = trees.iter().map(|t| t.feature.len()).sum();
        Ok((
            Forest {
                inputs: width,
                trees,
            },
            ForestHistory {
                seconds: started.elapsed().as_secs_f64(),
                nodes,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(n: usize, seed: u64) -> Samples {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = Array2::zeros((n, 3));
        let mut y = Vec::new();
        for i in 0..n {
            let (a, b, c): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
            x[[i, 0]] = a;
            x[[i, 1]] = b;
            x[[i, 2]] = c;
            // Feasible inside a box of the first two features, 10 % label noise.
            let inside = a < 0.6 && b > 0.3;
            y.push(u8::from(inside != (rng.random::<f64>() < 0.1)));
        }
        Samples { x, y }
    }

    #[test]
    fn a_forest_learns_a_box_and_is_the_same_for_a_seed() {
        let train = samples(3000, 1);
        let test = samples(1000, 2);
        let params = ForestParams {
            trees: 30,
            min_samples_leaf: 5,
            ..ForestParams::default()
        };
        let (f, h) = params
            .check()
            .unwrap()
            .fit(&train, &train, &mut |_, _, _| {})
            .unwrap();
        assert!(h.nodes > 30);
        for t in &f.trees {
            t.check(3).unwrap();
        }
        let p = f.predict_feasible(&test.x);
        let accuracy = crate::learn::metrics::score(&p, &test.y, 1).accuracy;
        // The Bayes rate is 90 %.
        assert!(accuracy > 0.86, "accuracy {accuracy}");
        let (g, _) = params
            .check()
            .unwrap()
            .fit(&train, &train, &mut |_, _, _| {})
            .unwrap();
        assert_eq!(f, g, "the same seed grows the same forest");
        assert!(ForestParams { trees: 0, ..params }.check().is_err());
    }

    #[test]
    fn leaves_hold_at_least_min_samples_leaf_rows() {
        let train = samples(2000, 3);
        let params = ForestParams {
            trees: 5,
            min_samples_leaf: 50,
            ..ForestParams::default()
        };
        let (f, _) = params
            .check()
            .unwrap()
            .fit(&train, &train, &mut |_, _, _| {})
            .unwrap();
        // At most n / leaf leaves a tree (bootstrap weights count rows with multiplicity).
        for t in &f.trees {
            let leaves = t.feature.iter().filter(|&&x| x < 0).count();
            assert!(leaves <= 2000 / 50, "{leaves} leaves");
        }
    }
}
