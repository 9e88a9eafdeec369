//! Iterated local search on a cycle with neighbour lists and don't-look bits (Bentley, "Fast
//! algorithms for geometric traveling salesman problems", ORSA J. Computing 4, 1992; Johnson
//! and McGeoch, "The traveling salesman problem: a case study in local optimization", 1997).
//!
//! 2-opt and Or-opt moves are only tried towards a node's `K` cheapest neighbours, and only
//! from nodes whose surroundings changed (don't-look bits), so a kick (a random segment swap,
//! the double bridge of Martin, Otto and Felten, 1991, kept local) costs about the moves it
//! triggers rather than a full `O(n^2)` pass: thousands of kicks a second where a full pass
//! per kick allows hundreds. A heuristic: no optimality claim. One edge may be fixed (never
//! removed), which turns the cycle into a path between its ends.

use rand::{Rng, SeedableRng};
use std::collections::VecDeque;

/// Neighbours per node that moves are tried towards.
const NEIGHBOURS: usize = 10;
/// Largest segment a kick moves, and the window it is drawn in.
const KICK_SPAN: usize = 30;

/// A cycle with positions, its cost function and its fixed edge.
struct Cycle<'a, C: Fn(usize, usize) -> f64> {
    tour: Vec<usize>,
    pos: Vec<usize>,
    cost: &'a C,
    fixed: Option<(usize, usize)>,
}

impl<C: Fn(usize, usize) -> f64> Cycle<'_, C> {
    fn n(&self) -> usize {
        self.tour.len()
    }
    fn at(&self, p: usize) -> usize {
        self.tour[p % self.n()]
    }
    fn succ(&self, v: usize) -> usize {
        self.at(self.pos[v] + 1)
    }
    fn pred(&self, v: usize) -> usize {
        self.at(self.pos[v] + self.n() - 1)
    }
    fn c(&self, a: usize, b: usize) -> f64 {
        (self.cost)(a, b)
    }
    /// Whether edge `(a, b)` may be removed.
    fn removable(&self, a: usize, b: usize) -> bool {
        self.fixed != Some((a.min(b), a.max(b)))
    }
    fn total(&self) -> f64 {
        (0..self.n())
            .map(|p| self.c(self.at(p), self.at(p + 1)))
            .sum()
    }

    /// Reverses the cycle's path from position `i` for `len` nodes (the shorter side).
    fn reverse(&mut self, i: usize, len: usize) {
        let n = self.n();
        let (i, len) = if 2 * len > n {
            ((i + len) % n, n - len)
        } else {
            (i, len)
        };
        for k in 0..len / 2 {
            let (p, q) = ((i + k) % n, (i + len - 1 - k) % n);
            self.tour.swap(p, q);
            self.pos[self.tour[p]] = p;
            self.pos[self.tour[q]] = q;
        }
    }

    /// Length of the path from `a` forward to `b`, both included.
    fn span(&self, a: usize, b: usize) -> usize {
        (self.pos[b] + self.n() - self.pos[a]) % self.n() + 1
    }

    /// The best improving 2-opt move from `a`, applied; the nodes whose edges changed.
    fn two_opt(&mut self, a: usize, neighbours: &[usize], tol: f64) -> Option<[usize; 4]> {
        for forward in [true, false] {
            let b = if forward { self.succ(a) } else { self.pred(a) };
            if !self.removable(a, b) {
                continue;
            }
            let ab = self.c(a, b);
            for &c in neighbours {
                let ac = self.c(a, c);
                if ac >= ab - tol {
                    break; // neighbours are sorted: no gain from here on
                }
                let d = if forward { self.succ(c) } else { self.pred(c) };
                if c == b || d == a || !self.removable(c, d) {
                    continue;
                }
                let delta = ac + self.c(b, d) - ab - self.c(c, d);
                if delta < -tol {
                    // forward: a b .. c d -> a c .. b d; backward: d c .. b a -> d b .. c a.
                    if forward {
                        let len = self.span(b, c);
                        self.reverse(self.pos[b], len);
                    } else {
                        let len = self.span(c, b);
                        self.reverse(self.pos[c], len);
                    }
                    return Some([a, b, c, d]);
                }
            }
        }
        None
    }

    /// The first improving Or-opt move of a segment of 1-3 nodes starting at `s` (forward),
    /// inserted next to a neighbour of either end, applied; the nodes whose edges changed.
    fn or_opt(&mut self, s: usize, lists: &[Vec<usize>], tol: f64) -> Option<[usize; 6]> {
        let n = self.n();
        for len in 1..=3.min(n.saturating_sub(3)) {
            let e = self.at(self.pos[s] + len - 1);
            let (p, q) = (self.pred(s), self.succ(e));
            if !self.removable(p, s) || !self.removable(e, q) {
                continue;
            }
            let removed = self.c(p, s) + self.c(e, q) - self.c(p, q);
            if removed <= tol {
                continue;
            }
            let inside = |cy: &Self, v: usize| cy.span(s, v) <= len;
            for &end in [s, e].iter() {
                for &c in &lists[end] {
                    if self.c(end, c) >= removed - tol {
                        break;
                    }
                    if inside(self, c) {
                        continue;
                    }
                    for (u, v) in [(c, self.succ(c)), (self.pred(c), c)] {
                        if inside(self, u) || inside(self, v) || !self.removable(u, v) {
                            continue;
                        }
                        let uv = self.c(u, v);
                        let straight = self.c(u, s) + self.c(e, v) - uv;
                        let reversed = self.c(u, e) + self.c(s, v) - uv;
                        let (added, reverse) = if reversed < straight {
                            (reversed, true)
                        } else {
                            (straight, false)
                        };
                        if removed - added > tol {
                            self.move_segment(s, len, u, reverse);
                            return Some([p, q, s, e, u, v]);
                        }
                    }
                }
            }
        }
        None
    }

    /// Moves the `len` nodes from `s` forward to just after `u` (reversed if asked).
    fn move_segment(&mut self, s: usize, len: usize, u: usize, reverse: bool) {
        let n = self.n();
        let start = self.pos[s];
        let mut segment: Vec<usize> = (0..len).map(|k| self.at(start + k)).collect();
        if reverse {
            segment.reverse();
        }
        let mut rest: Vec<usize> = (len..n).map(|k| self.at(start + k)).collect();
        let at_u = rest
            .iter()
            .position(|&v| v == u)
            .expect("u is outside the segment");
        rest.splice(at_u + 1..at_u + 1, segment);
        self.tour = rest;
        for (p, &v) in self.tour.iter().enumerate() {
            self.pos[v] = p;
        }
    }

    /// 2-opt and Or-opt moves from the queued nodes until none improves.
    fn local_search(
        &mut self,
        lists: &[Vec<usize>],
        queue: &mut VecDeque<usize>,
        queued: &mut [bool],
    ) {
        while let Some(a) = queue.pop_front() {
            queued[a] = false;
            let scale = self.c(a, self.succ(a)).abs().max(1.0);
            let tol = 1e-10 * scale;
            let touched: Option<Vec<usize>> = self
                .two_opt(a, &lists[a], tol)
                .map(|t| t.to_vec())
                .or_else(|| self.or_opt(a, lists, tol).map(|t| t.to_vec()));
            if let Some(touched) = touched {
                for v in touched.into_iter().chain([a]) {
                    if !queued[v] {
                        queued[v] = true;
                        queue.push_back(v);
                    }
                }
            }
        }
    }
}

/// Each node's `NEIGHBOURS` cheapest other nodes of `order`, cheapest first (indexed by
/// node; empty for nodes not in `order`). `O(n^2 log n)`.
pub fn nearest_lists(order: &[usize], cost: &impl Fn(usize, usize) -> f64) -> Vec<Vec<usize>> {
    let size = order.iter().max().map_or(0, |&m| m + 1);
    let mut lists: Vec<Vec<usize>> = vec![Vec::new(); size];
    for &v in order {
        let mut others: Vec<usize> = order.iter().copied().filter(|&u| u != v).collect();
        others.sort_by(|&a, &b| cost(v, a).total_cmp(&cost(v, b)).then(a.cmp(&b)));
        others.truncate(NEIGHBOURS);
        lists[v] = others;
    }
    lists
}

/// Improves the cycle `order` by local search and `kicks` kicks (stopping early at `until`),
/// never removing the edge `fixed`; returns the best cycle, rotated to start where `order`
/// does. Moves from a node go towards the nodes of its list in `lists` (indexed by node), which
/// must be sorted by cost from it ([`nearest_lists`], or any candidates so sorted).
/// Deterministic for a given `seed` when `until` does not stop it.
pub fn improve_cycle(
    order: &[usize],
    fixed: Option<(usize, usize)>,
    cost: &impl Fn(usize, usize) -> f64,
    lists: &[Vec<usize>],
    kicks: usize,
    seed: u64,
    until: Option<std::time::Instant>,
) -> Vec<usize> {
    let n = order.len();
    if n < 8 {
        return order.to_vec();
    }
    let size = order.iter().max().map_or(0, |&m| m + 1);
    let mut pos = vec![usize::MAX; size];
    for (p, &v) in order.iter().enumerate() {
        pos[v] = p;
    }
    let mut cycle = Cycle {
        tour: order.to_vec(),
        pos,
        cost,
        fixed: fixed.map(|(a, b)| (a.min(b), a.max(b))),
    };
    let mut queue: VecDeque<usize> = order.iter().copied().collect();
    let mut queued = vec![false; size];
    for &v in order {
        queued[v] = true;
    }
    cycle.local_search(lists, &mut queue, &mut queued);
    let mut best = cycle.total();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let span = KICK_SPAN.min((n - 2) / 3).max(1);
    for kick in 0..kicks {
        if kick % 64 == 0 && until.is_some_and(|u| std::time::Instant::now() >= u) {
            break;
        }
        // Swap two adjacent segments: a [b .. c] [d .. e] f -> a [d .. e] [b .. c] f.
        let i = rng.random_range(0..n);
        // Every second kick swaps segments anywhere (the classic double bridge): local kicks
        // alone stay in one basin on clustered instances (fl417, pr439 in TSPLIB).
        let wide = if kick % 2 == 1 { (n - 2) / 3 } else { span };
        let l1 = rng.random_range(1..=wide);
        let l2 = rng.random_range(1..=wide);
        let at = |k: usize| cycle.at(i + k);
        let (a, b, c, d, e, f) = (
            at(0),
            at(1),
            at(l1),
            at(l1 + 1),
            at(l1 + l2),
            at(l1 + l2 + 1),
        );
        if !cycle.removable(a, b) || !cycle.removable(c, d) || !cycle.removable(e, f) {
            continue;
        }
        let (saved_tour, saved_pos) = (cycle.tour.clone(), cycle.pos.clone());
        cycle.move_segment(b, l1, e, false);
        for v in [a, b, c, d, e, f] {
            if !queued[v] {
                queued[v] = true;
                queue.push_back(v);
            }
        }
        cycle.local_search(lists, &mut queue, &mut queued);
        let now = cycle.total();
        // Ties are kept too: on instances with many equal distances the search then drifts
        // across plateaus instead of stalling.
        if now <= best + 1e-12 * best.abs().max(1.0) {
            best = best.min(now);
        } else {
            cycle.tour = saved_tour;
            cycle.pos = saved_pos;
        }
    }
    let start = cycle.pos[order[0]];
    (0..n).map(|k| cycle.at(start + k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kicks_improve_a_random_cycle_and_keep_the_fixed_edge() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let n = 120;
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
            .collect();
        let cost = |a: usize, b: usize| (pts[a].0 - pts[b].0).hypot(pts[a].1 - pts[b].1);
        // Index order, but with 7 right after 0 (the edge fixed below).
        let start: Vec<usize> = [0, 7]
            .into_iter()
            .chain((1..n).filter(|&v| v != 7))
            .collect();
        let total = |o: &[usize]| (0..n).map(|k| cost(o[k], o[(k + 1) % n])).sum::<f64>();
        let lists = nearest_lists(&start, &cost);
        let local = improve_cycle(&start, None, &cost, &lists, 0, 1, None);
        let kicked = improve_cycle(&start, None, &cost, &lists, 5000, 1, None);
        assert!(total(&local) < 0.5 * total(&start));
        assert!(
            total(&kicked) < total(&local),
            "{} {}",
            total(&kicked),
            total(&local)
        );
        // A permutation starting where the input does, and the same for the same seed.
        let mut sorted = kicked.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..n).collect::<Vec<_>>());
        assert_eq!(kicked[0], 0);
        assert_eq!(
            kicked,
            improve_cycle(&start, None, &cost, &lists, 5000, 1, None)
        );
        // With the edge (0, 7) fixed, it stays in the cycle.
        let fixed = improve_cycle(&start, Some((7, 0)), &cost, &lists, 2000, 1, None);
        let has = |o: &[usize]| {
            (0..n).any(|k| {
                let (a, b) = (o[k], o[(k + 1) % n]);
                (a.min(b), a.max(b)) == (0, 7)
            })
        };
        assert!(has(&start) && has(&fixed));
    }
}
