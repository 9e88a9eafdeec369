//! Iterated local search on a cycle with neighbour lists and don't-look bits (Bentley, "Fast
//! algorithms for geometric traveling salesman problems", ORSA J. Computing 4, 1992; Johnson
//! and McGeoch, "The traveling salesman problem: a case study in local optimization", 1997).
//!
//! Lin-Kernighan moves (chains of up to eight 2-opt steps) and Or-opt moves are only
//! tried towards a node's candidates (its cheapest neighbours, or its alpha-nearest nodes as
//! [`super::local_search`] gives them), and only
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

/// Breadth of a Lin-Kernighan chain at each depth (alternatives tried for its next step, the
/// best by partial gain): five at the first, three at the second, then one; its length is the
/// chain's depth.
const LK_BREADTH: [usize; 8] = [5, 3, 1, 1, 1, 1, 1, 1];
/// The largest of [`LK_BREADTH`] (the size of each level's buffer of steps).
const LK_MAX_BREADTH: usize = {
    let mut max = 0;
    let mut i = 0;
    while i < LK_BREADTH.len() {
        if LK_BREADTH[i] > max {
            max = LK_BREADTH[i];
        }
        i += 1;
    }
    max
};

/// A Lin-Kernighan chain under way: its flips (to undo), its added and removed edges (each
/// `(min, max)`, never removed or added again), its best closed gain with the number of flips
/// reaching it, and the nodes it touched. Kept across moves to reuse its buffers.
#[derive(Default)]
struct Chain {
    flips: Vec<(usize, usize)>,
    added: Vec<(usize, usize)>,
    removed: Vec<(usize, usize)>,
    best: (f64, usize),
    touched: Vec<usize>,
}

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

    /// The cycle's neighbour of `v` in direction `forward`.
    fn next(&self, v: usize, forward: bool) -> usize {
        if forward {
            self.succ(v)
        } else {
            self.pred(v)
        }
    }

    /// One Lin-Kernighan move from `t1`: a chain of 2-opt steps, each removing the edge
    /// `(t1, t2)` closed by the last and adding one towards a neighbour of `t2`, kept while the
    /// partial gain stays positive, the best closed tour of the chain kept (Lin and Kernighan,
    /// 1973; the 2-opt-step variant of Johnson and McGeoch, 1997). Applied if it improves by
    /// more than `tol`, when its touched nodes are left in `chain.touched`. Its first step is
    /// a 2-opt move.
    fn lin_kernighan(
        &mut self,
        t1: usize,
        lists: &[Vec<usize>],
        tol: f64,
        chain: &mut Chain,
    ) -> bool {
        for forward in [true, false] {
            let t2 = self.next(t1, forward);
            if !self.removable(t1, t2) {
                continue;
            }
            chain.flips.clear();
            chain.added.clear();
            chain.removed.clear();
            chain.removed.push((t1.min(t2), t1.max(t2)));
            chain.touched.clear();
            chain.touched.extend([t1, t2]);
            chain.best = (tol, 0);
            self.lk_steps(t1, t2, self.c(t1, t2), 0, chain, lists);
            while chain.flips.len() > chain.best.1 {
                let (i, len) = chain.flips.pop().expect("flips beyond the best");
                self.reverse(i, len);
            }
            if chain.best.1 > 0 {
                return true;
            }
        }
        false
    }

    /// The chain's steps from `t2` (with `t1`'s edge to it to be removed) at partial gain
    /// `gain`; whether an improving tour was found (the chain then stops).
    fn lk_steps(
        &mut self,
        t1: usize,
        t2: usize,
        gain: f64,
        depth: usize,
        chain: &mut Chain,
        lists: &[Vec<usize>],
    ) -> bool {
        let Some(&breadth) = LK_BREADTH.get(depth) else {
            return false;
        };
        let forward = self.succ(t1) == t2;
        let key = |a: usize, b: usize| (a.min(b), a.max(b));
        // The `breadth` best steps by partial gain, best first.
        let mut steps = [(f64::NEG_INFINITY, 0usize, 0usize); LK_MAX_BREADTH];
        let mut count = 0;
        for &t3 in &lists[t2] {
            let partial = gain - self.c(t2, t3);
            if partial <= 0.0 {
                break; // sorted lists: no positive partial gain from here on
            }
            let t4 = self.next(t3, !forward);
            if t3 == t1 || t4 == t2 || t3 == t2 || !self.removable(t3, t4) {
                continue;
            }
            if chain.added.contains(&key(t3, t4)) || chain.removed.contains(&key(t2, t3)) {
                continue;
            }
            let step = (partial + self.c(t3, t4), t3, t4);
            let mut at = count.min(breadth);
            while at > 0 && steps[at - 1].0 < step.0 {
                at -= 1;
            }
            if at < breadth {
                let last = (count + 1).min(breadth);
                steps.copy_within(at..last - 1, at + 1);
                steps[at] = step;
                count = last;
            }
        }
        let last_level = depth + 1 == LK_BREADTH.len();
        for &(next_gain, t3, t4) in &steps[..count] {
            let closed = next_gain - self.c(t4, t1);
            if last_level && closed <= chain.best.0 {
                continue; // no deeper steps: flip only to close better
            }
            // forward: t1 t2 .. t4 t3 -> t1 t4 .. t2 t3; backward mirrored.
            let (i, len) = if forward {
                (self.pos[t2], self.span(t2, t4))
            } else {
                (self.pos[t4], self.span(t4, t2))
            };
            self.reverse(i, len);
            chain.flips.push((i, len));
            chain.added.push(key(t2, t3));
            chain.removed.push(key(t3, t4));
            chain.touched.extend([t3, t4]);
            if closed > chain.best.0 {
                chain.best = (closed, chain.flips.len());
            }
            if self.lk_steps(t1, t4, next_gain, depth + 1, chain, lists) || chain.best.1 > 0 {
                return true;
            }
            let (i, len) = chain.flips.pop().expect("the flip just made");
            self.reverse(i, len);
            chain.added.pop();
            chain.removed.pop();
        }
        false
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

    /// Lin-Kernighan and Or-opt moves from the queued nodes until none improves.
    fn local_search(
        &mut self,
        lists: &[Vec<usize>],
        queue: &mut VecDeque<usize>,
        queued: &mut [bool],
        chain: &mut Chain,
    ) {
        while let Some(a) = queue.pop_front() {
            queued[a] = false;
            let scale = self.c(a, self.succ(a)).abs().max(1.0);
            let tol = 1e-10 * scale;
            let or_moved: [usize; 6];
            let touched: &[usize] = if self.lin_kernighan(a, lists, tol, chain) {
                &chain.touched
            } else if let Some(t) = self.or_opt(a, lists, tol) {
                or_moved = t;
                &or_moved
            } else {
                continue;
            };
            for &v in touched.iter().chain([&a]) {
                if !queued[v] {
                    queued[v] = true;
                    queue.push_back(v);
                }
            }
        }
    }
}

/// Each node's `NEIGHBOURS` cheapest other nodes of `order`, cheapest first, ties by index
/// (indexed by node; empty for nodes not in `order`). `O(n^2)`: each node's costs are
/// computed once and only the `NEIGHBOURS` cheapest sorted.
pub fn nearest_lists(order: &[usize], cost: &impl Fn(usize, usize) -> f64) -> Vec<Vec<usize>> {
    let size = order.iter().max().map_or(0, |&m| m + 1);
    let mut lists: Vec<Vec<usize>> = vec![Vec::new(); size];
    let by_cost = |x: &(f64, usize), y: &(f64, usize)| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1));
    for &v in order {
        let mut others: Vec<(f64, usize)> = order
            .iter()
            .filter(|&&u| u != v)
            .map(|&u| (cost(v, u), u))
            .collect();
        if others.len() > NEIGHBOURS {
            others.select_nth_unstable_by(NEIGHBOURS - 1, by_cost);
            others.truncate(NEIGHBOURS);
        }
        others.sort_unstable_by(by_cost);
        lists[v] = others.into_iter().map(|(_, u)| u).collect();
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
    until: crate::cancel::Until,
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
    let mut chain = Chain::default();
    cycle.local_search(lists, &mut queue, &mut queued, &mut chain);
    let mut best = cycle.total();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let span = KICK_SPAN.min((n - 2) / 3).max(1);
    let mut saved_tour = cycle.tour.clone();
    for kick in 0..kicks {
        if kick % 64 == 0 && until.passed() {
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
        saved_tour.copy_from_slice(&cycle.tour);
        cycle.move_segment(b, l1, e, false);
        for v in [a, b, c, d, e, f] {
            if !queued[v] {
                queued[v] = true;
                queue.push_back(v);
            }
        }
        cycle.local_search(lists, &mut queue, &mut queued, &mut chain);
        let now = cycle.total();
        // Ties are kept too: on instances with many equal distances the search then drifts
        // across plateaus instead of stalling.
        if now <= best + 1e-12 * best.abs().max(1.0) {
            best = best.min(now);
        } else {
            cycle.tour.copy_from_slice(&saved_tour);
            for (p, &v) in cycle.tour.iter().enumerate() {
                cycle.pos[v] = p;
            }
        }
    }
    let start = cycle.pos[order[0]];
    (0..n).map(|k| cycle.at(start + k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` points drawn uniformly in a 100 x 100 square.
    fn random_points(n: usize, seed: u64) -> Vec<(f64, f64)> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
            .collect()
    }

    #[test]
    fn nearest_lists_are_the_cheapest_sorted_with_ties_by_index() {
        let pts = random_points(60, 3);
        // Rounded to whole units: many ties, broken by index.
        let cost = |a: usize, b: usize| (pts[a].0 - pts[b].0).hypot(pts[a].1 - pts[b].1).round();
        let order: Vec<usize> = (0..60).rev().collect();
        let lists = nearest_lists(&order, &cost);
        for (v, list) in lists.iter().enumerate() {
            let mut all: Vec<usize> = (0..60).filter(|&u| u != v).collect();
            all.sort_by(|&a, &b| cost(v, a).total_cmp(&cost(v, b)).then(a.cmp(&b)));
            all.truncate(NEIGHBOURS);
            assert_eq!(list, &all, "node {v}");
        }
        assert_eq!(lists.len(), 60);
        // Fewer nodes than a list holds: every other node.
        assert_eq!(nearest_lists(&[4, 2, 9], &cost)[2].len(), 2);
    }

    #[test]
    fn kicks_improve_a_random_cycle_and_keep_the_fixed_edge() {
        let n = 120;
        let pts = random_points(n, 5);
        let cost = |a: usize, b: usize| (pts[a].0 - pts[b].0).hypot(pts[a].1 - pts[b].1);
        // Index order, but with 7 right after 0 (the edge fixed below).
        let start: Vec<usize> = [0, 7]
            .into_iter()
            .chain((1..n).filter(|&v| v != 7))
            .collect();
        let total = |o: &[usize]| (0..n).map(|k| cost(o[k], o[(k + 1) % n])).sum::<f64>();
        let lists = nearest_lists(&start, &cost);
        let local = improve_cycle(
            &start,
            None,
            &cost,
            &lists,
            0,
            1,
            crate::cancel::Until::never(),
        );
        let kicked = improve_cycle(
            &start,
            None,
            &cost,
            &lists,
            5000,
            1,
            crate::cancel::Until::never(),
        );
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
            improve_cycle(
                &start,
                None,
                &cost,
                &lists,
                5000,
                1,
                crate::cancel::Until::never()
            )
        );
        // With the edge (0, 7) fixed, it stays in the cycle.
        let fixed = improve_cycle(
            &start,
            Some((7, 0)),
            &cost,
            &lists,
            2000,
            1,
            crate::cancel::Until::never(),
        );
        let has = |o: &[usize]| {
            (0..n).any(|k| {
                let (a, b) = (o[k], o[(k + 1) % n]);
                (a.min(b), a.max(b)) == (0, 7)
            })
        };
        assert!(has(&start) && has(&fixed));
    }

    #[test]
    fn a_local_optimum_admits_no_improving_two_opt_or_node_move() {
        let n = 150;
        let pts = random_points(n, 11);
        let cost = |a: usize, b: usize| (pts[a].0 - pts[b].0).hypot(pts[a].1 - pts[b].1);
        let start: Vec<usize> = (0..n).collect();
        // Every node's list holds every other node, so the moves' neighbourhoods are complete.
        let lists: Vec<Vec<usize>> = (0..n)
            .map(|v| {
                let mut others: Vec<usize> = (0..n).filter(|&u| u != v).collect();
                others.sort_by(|&a, &b| cost(v, a).total_cmp(&cost(v, b)));
                others
            })
            .collect();
        let tour = improve_cycle(
            &start,
            None,
            &cost,
            &lists,
            0,
            1,
            crate::cancel::Until::never(),
        );
        let at = |k: usize| tour[k % n];
        for i in 0..n {
            for j in i + 2..n {
                if (j + 1) % n == i {
                    continue;
                }
                let (a, b, c, d) = (at(i), at(i + 1), at(j), at(j + 1));
                let delta = cost(a, c) + cost(b, d) - cost(a, b) - cost(c, d);
                assert!(delta > -1e-9, "2-opt improves by {delta} at {i}, {j}");
            }
            // Moving node `v` between `u` and `w` elsewhere.
            let (p, v, q) = (at(i + n - 1), at(i), at(i + 1));
            let removed = cost(p, v) + cost(v, q) - cost(p, q);
            for k in 0..n {
                let (u, w) = (at(k), at(k + 1));
                if u == v || w == v {
                    continue;
                }
                let added = cost(u, v) + cost(v, w) - cost(u, w);
                assert!(added - removed > -1e-9, "moving {v} improves");
            }
        }
    }
}
