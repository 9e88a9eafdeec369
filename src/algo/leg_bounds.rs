//! The least cost of a visiting order that takes a given leg: for every leg (start to a
//! target, target to target, target to end), the cheapest Held-Karp order through all targets
//! that uses it. Forward and backward subset tables, `O(2^k k^2)` time and `O(2^k k)` memory
//! for `k` targets. A walk cut at its first visits of the targets has a piece on each leg of
//! its order, so a piece on leg `(a, b)` of a walk of cost at most `C` costs at most
//! `C - leg_bound(a, b) + least(a, b)`: how the front's planner bounds the pieces it needs.

use super::held_karp::MAX_TARGETS;

/// Per leg, the least total over visiting orders that use it (`INFINITY`: none does).
#[derive(Debug, Clone, PartialEq)]
pub struct LegBounds {
    /// `from_start[j]`: orders that visit target `j` first.
    pub from_start: Vec<f64>,
    /// `between[i * k + j]`: orders that go from target `i` straight to target `j`.
    pub between: Vec<f64>,
    /// `to_end[i]`: orders that visit target `i` last.
    pub to_end: Vec<f64>,
    /// The direct leg, used only without targets.
    pub start_to_end: f64,
}

/// The bounds for `k` targets given the leg costs (`INFINITY` for an impossible leg).
///
/// ```
/// use agvplan::algo::leg_bounds::leg_bounds;
/// // Start 0, targets at 1 and 2 on a line, end at 3: the order 1, 2 costs 3, the order 2, 1
/// // costs 2 + 1 + 2 = 5.
/// let pos = [1.0, 2.0];
/// let b = leg_bounds(2, |i| pos[i], |i, j| (pos[i] - pos[j]).abs(), |i| 3.0 - pos[i], 3.0);
/// assert_eq!(b.from_start, vec![3.0, 5.0]);
/// assert_eq!(b.between, vec![f64::INFINITY, 3.0, 5.0, f64::INFINITY]);
/// assert_eq!(b.to_end, vec![5.0, 3.0]);
/// ```
pub fn leg_bounds(
    k: usize,
    from_start: impl Fn(usize) -> f64,
    between: impl Fn(usize, usize) -> f64,
    to_end: impl Fn(usize) -> f64,
    start_to_end: f64,
) -> LegBounds {
    assert!(
        k <= MAX_TARGETS,
        "leg_bounds: at most {MAX_TARGETS} targets"
    );
    if k == 0 {
        return LegBounds {
            from_start: Vec::new(),
            between: Vec::new(),
            to_end: Vec::new(),
            start_to_end,
        };
    }
    let full = (1usize << k) - 1;
    let legs: Vec<f64> = (0..k * k).map(|x| between(x / k, x % k)).collect();
    // ahead[mask * k + j]: least from the start through exactly `mask`, ending at j in mask.
    let mut ahead = vec![f64::INFINITY; (full + 1) * k];
    for j in 0..k {
        ahead[(1 << j) * k + j] = from_start(j);
    }
    for mask in 1..=full {
        for j in 0..k {
            let here = ahead[mask * k + j];
            if mask & (1 << j) == 0 || here == f64::INFINITY {
                continue;
            }
            for next in 0..k {
                if mask & (1 << next) == 0 {
                    let to = (mask | 1 << next) * k + next;
                    ahead[to] = ahead[to].min(here + legs[j * k + next]);
                }
            }
        }
    }
    // behind[mask * k + j]: least from j (in mask, everything in mask visited) through the
    // rest to the end.
    let mut behind = vec![f64::INFINITY; (full + 1) * k];
    for j in 0..k {
        behind[full * k + j] = to_end(j);
    }
    for mask in (1..full).rev() {
        for j in 0..k {
            if mask & (1 << j) == 0 {
                continue;
            }
            let mut best = f64::INFINITY;
            for next in 0..k {
                if mask & (1 << next) == 0 {
                    best = best.min(legs[j * k + next] + behind[(mask | 1 << next) * k + next]);
                }
            }
            behind[mask * k + j] = best;
        }
    }
    let mut through = vec![f64::INFINITY; k * k];
    for mask in 1..full {
        for i in 0..k {
            let here = ahead[mask * k + i];
            if mask & (1 << i) == 0 || here == f64::INFINITY {
                continue;
            }
            for j in 0..k {
                if mask & (1 << j) == 0 {
                    let total = here + legs[i * k + j] + behind[(mask | 1 << j) * k + j];
                    through[i * k + j] = through[i * k + j].min(total);
                }
            }
        }
    }
    LegBounds {
        from_start: (0..k)
            .map(|j| from_start(j) + behind[(1 << j) * k + j])
            .collect(),
        between: through,
        to_end: (0..k).map(|i| ahead[full * k + i] + to_end(i)).collect(),
        start_to_end: f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Every order, by brute force: the least total of those using each leg.
    fn by_enumeration(k: usize, cost: &[Vec<f64>]) -> LegBounds {
        // Node 0 the start, 1..=k the targets, k + 1 the end.
        let mut b = LegBounds {
            from_start: vec![f64::INFINITY; k],
            between: vec![f64::INFINITY; k * k],
            to_end: vec![f64::INFINITY; k],
            start_to_end: f64::INFINITY,
        };
        let mut order: Vec<usize> = (0..k).collect();
        permutations(&mut order, 0, &mut |o| {
            let mut total = cost[0][o[0] + 1] + cost[o[k - 1] + 1][k + 1];
            for w in o.windows(2) {
                total += cost[w[0] + 1][w[1] + 1];
            }
            b.from_start[o[0]] = b.from_start[o[0]].min(total);
            b.to_end[o[k - 1]] = b.to_end[o[k - 1]].min(total);
            for w in o.windows(2) {
                b.between[w[0] * k + w[1]] = b.between[w[0] * k + w[1]].min(total);
            }
        });
        b
    }

    fn permutations(v: &mut Vec<usize>, from: usize, f: &mut impl FnMut(&[usize])) {
        if from == v.len() {
            f(v);
            return;
        }
        for i in from..v.len() {
            v.swap(from, i);
            permutations(v, from + 1, f);
            v.swap(from, i);
        }
    }

    #[test]
    fn equals_the_least_order_through_each_leg() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        for k in 1..=6 {
            for _ in 0..20 {
                let cost: Vec<Vec<f64>> = (0..k + 2)
                    .map(|_| (0..k + 2).map(|_| rng.random_range(0..20) as f64).collect())
                    .collect();
                let b = leg_bounds(
                    k,
                    |j| cost[0][j + 1],
                    |i, j| cost[i + 1][j + 1],
                    |i| cost[i + 1][k + 1],
                    cost[0][k + 1],
                );
                let expected = by_enumeration(k, &cost);
                assert_eq!(b.from_start, expected.from_start, "k = {k}");
                assert_eq!(b.to_end, expected.to_end, "k = {k}");
                for i in 0..k {
                    for j in 0..k {
                        if i != j {
                            assert_eq!(b.between[i * k + j], expected.between[i * k + j]);
                        }
                    }
                }
            }
        }
    }
}
