//! Every cut family checked valid (issue 38): on small instances each cut a separator returns
//! (local cuts included) is met by every tour (closed) or every Hamiltonian path from the start to the end (open),
//! enumerated; nothing is separated from a point inside the tour polytope; the exact blossom
//! separation finds the most violated blossom that enumerating every handle finds; and on
//! 200 seeded instances the root bound with every family stays at or below the optimum that
//! enumeration gives, which the branch and cut then proves.

use super::block_comb::block_combs;
use super::exact_blossom::exact_blossoms;
use super::fast_blossom::blossoms;
use super::local_cut::local_cuts;
use super::subtour::subtour_cuts;
use super::support::Support;
use super::tighten::tightened;
use super::*;
use crate::cancel::Until;
use crate::planning::model::formulation::StageObjective;
use crate::planning::model::tour::{compile, cut_terms};
use crate::planning::solvers::branch_cut::{branch_and_cut, SearchLimits};
use crate::planning::solvers::test_tours::{permute, random_tour};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};

/// Every tour of `tg` as its cycle of terminals (an open walk's path closed by the step from
/// the end back to the start), each once up to direction.
fn every_tour(tg: &TerminalGraph) -> Vec<Vec<usize>> {
    let n = tg.nodes.len();
    let inner: Vec<usize> = (1..n).filter(|&v| tg.is_closed() || v != tg.end).collect();
    let mut out = Vec::new();
    permute(&mut inner.clone(), 0, &mut |order| {
        let mut cycle = vec![0];
        cycle.extend_from_slice(order);
        if !tg.is_closed() {
            cycle.push(tg.end);
        } else if order.first() > order.last() {
            return; // the same cycle the other way
        }
        out.push(cycle);
    });
    out
}

/// The edges of a cycle of terminals, each `(a, b)` with `a < b`.
fn cycle_edges(cycle: &[usize]) -> Vec<(usize, usize)> {
    (0..cycle.len())
        .map(|i| {
            let (u, v) = (cycle[i], cycle[(i + 1) % cycle.len()]);
            (u.min(v), u.max(v))
        })
        .collect()
}

/// A cycle's piece values (the closing step of an open walk is no piece).
fn piece_values(tg: &TerminalGraph, cycle: &[usize]) -> Vec<f64> {
    let mut x = vec![0.0; tg.pieces.len()];
    for (a, b) in cycle_edges(cycle) {
        if !tg.is_closed() && (a, b) == (0, tg.end) {
            continue;
        }
        let p = tg.pieces.iter().position(|p| (p.a, p.b) == (a, b)).unwrap();
        x[p] += 1.0;
    }
    x
}

/// Asserts that `cut` holds for every tour, counted on the cycle's edges and as the LP's
/// row on the pieces.
fn assert_valid(tg: &TerminalGraph, tours: &[Vec<usize>], cut: &Cut, what: &str) {
    let pieces: Vec<(usize, usize, usize)> = tg
        .pieces
        .iter()
        .enumerate()
        .map(|(j, p)| (p.a, p.b, j))
        .collect();
    let (terms, rhs) = cut_terms(tg, &pieces, cut);
    for cycle in tours {
        let edges = cycle_edges(cycle);
        let lhs: f64 = cut
            .weighted_sets()
            .map(|(s, w)| {
                let crossed = edges
                    .iter()
                    .filter(|e| s.contains(&e.0) != s.contains(&e.1))
                    .count();
                w * crossed as f64
            })
            .sum();
        assert!(lhs >= cut.rhs - 1e-9, "{what}: {cut:?} cuts off {cycle:?}");
        let x = piece_values(tg, cycle);
        let row: f64 = terms.iter().map(|&(j, c)| c * x[j]).sum();
        assert!(
            row >= rhs - 1e-9,
            "{what}: the row of {cut:?} cuts off {cycle:?}"
        );
    }
}

/// A random half-integral point with every degree 2, the kind that violates blossoms (a
/// fractional 2-matching, outside the 2-matching polytope): an even number of disjoint odd
/// cycles at 1/2, joined in pairs of their nodes by paths at 1 through the other terminals (the
/// start and the end next to each other on one path when the walk is open). As support
/// values on terminal pairs; `None` when the draw puts two values on one pair.
fn half_integral(
    rng: &mut impl Rng,
    n: usize,
    end: usize,
    closed: bool,
) -> Option<std::collections::BTreeMap<(usize, usize), f64>> {
    let mut nodes: Vec<usize> = (1..n).filter(|&v| closed || v != end).collect();
    nodes.shuffle(rng);
    let mut free = vec![0];
    if !closed {
        free.push(end);
    }
    // Two odd cycles (3 and 3, or 3 and 5 when there are terminals to spare).
    let lengths = if nodes.len() >= 8 && rng.random_bool(0.5) {
        [3, 5]
    } else {
        [3, 3]
    };
    let mut cycles = Vec::new();
    for len in lengths {
        cycles.push(nodes.drain(..len).collect::<Vec<usize>>());
    }
    free.extend(nodes);
    let mut support = std::collections::BTreeMap::<(usize, usize), f64>::new();
    let mut add =
        |a: usize, b: usize, v: f64| *support.entry((a.min(b), a.max(b))).or_default() += v;
    for c in &cycles {
        for (a, b) in cycle_edges(c) {
            add(a, b, 0.5);
        }
    }
    // Pair the cycles' nodes at random; the free terminals (the start and the end together,
    // first) go on the paths between them.
    let mut ends: Vec<usize> = cycles.concat();
    ends.shuffle(rng);
    let mut paths: Vec<Vec<usize>> = ends.chunks(2).map(|p| vec![p[0]]).collect();
    let start_block: Vec<usize> = free.drain(..2 - usize::from(closed)).collect();
    paths[0].extend(start_block);
    for v in free {
        let k = rng.random_range(0..paths.len());
        paths[k].push(v);
    }
    for (path, pair) in paths.iter_mut().zip(ends.chunks(2)) {
        path.push(pair[1]);
        for w in path.windows(2) {
            add(w[0], w[1], 1.0);
        }
    }
    support
        .values()
        .all(|&v| v <= 1.0 + 1e-9)
        .then_some(support)
}

/// A random point with every degree 2: a half-integral point ([`half_integral`]), alone or
/// mixed with a tour.
fn random_point(rng: &mut impl Rng, tg: &TerminalGraph, tours: &[Vec<usize>]) -> Vec<f64> {
    let n = tg.nodes.len();
    let support = loop {
        if let Some(s) = half_integral(rng, n, tg.end, tg.is_closed()) {
            break s;
        }
    };
    mixed_into_pieces(rng, tg, tours, support, 0.1..0.5)
}

/// The piece values of a support with every degree 2 (the closing step of an open walk
/// included), mixed half the time with a random tour at a weight drawn from `weights`.
fn mixed_into_pieces(
    rng: &mut impl Rng,
    tg: &TerminalGraph,
    tours: &[Vec<usize>],
    mut support: std::collections::BTreeMap<(usize, usize), f64>,
    weights: std::ops::Range<f64>,
) -> Vec<f64> {
    if rng.random_bool(0.5) {
        let w = rng.random_range(weights);
        support.values_mut().for_each(|v| *v *= 1.0 - w);
        for e in cycle_edges(&tours[rng.random_range(0..tours.len())]) {
            *support.entry(e).or_default() += w;
        }
    }
    if !tg.is_closed() {
        *support.get_mut(&(0, tg.end)).unwrap() -= 1.0;
    }
    tg.pieces
        .iter()
        .map(|p| support.get(&(p.a, p.b)).copied().unwrap_or(0.0).max(0.0))
        .collect()
}

/// The most violated blossom at `values` by enumeration: every handle, every odd set of at
/// least 3 support edges crossing it as teeth. Its violation (0 when none).
fn most_violated_blossom(tg: &TerminalGraph, values: &[f64]) -> f64 {
    let support = Support::new(tg, values);
    let n = support.n;
    let mut best: f64 = 0.0;
    for mask in 1u32..(1 << (n - 1)) {
        let inside: Vec<bool> = (0..n).map(|v| v > 0 && mask >> (v - 1) & 1 == 1).collect();
        let crossing: Vec<(usize, usize)> = support
            .pairs
            .keys()
            .copied()
            .filter(|&(a, b)| inside[a] != inside[b])
            .collect();
        for teeth in 1u32..(1 << crossing.len()) {
            if teeth.count_ones() < 3 || teeth.count_ones() % 2 == 0 {
                continue;
            }
            let handle: Vec<usize> = (0..n).filter(|&v| inside[v]).collect();
            let teeth: Vec<Vec<usize>> = (0..crossing.len())
                .filter(|&i| teeth >> i & 1 == 1)
                .map(|i| vec![crossing[i].0, crossing[i].1])
                .collect();
            best = best.max(support.shortfall(&Cut::comb(handle, teeth)));
        }
    }
    best
}

#[test]
fn every_family_s_cuts_hold_for_every_tour_and_exact_blossoms_find_the_most_violated() {
    let mut separated = [0usize; 6];
    let (mut exact_checked, mut violated) = (0, 0);
    for seed in 0..200u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let closed = seed % 2 == 0;
        let n = if closed {
            8
        } else {
            8 + (seed as usize / 2 % 2)
        };
        let tg = random_tour(seed, n, closed);
        let tours = every_tour(&tg);
        // Inside the polytope (a mean of tours): no family separates anything.
        let inside: Vec<f64> = {
            let (a, b) = (&tours[seed as usize % tours.len()], &tours[0]);
            let (xa, xb) = (piece_values(&tg, a), piece_values(&tg, b));
            xa.iter().zip(&xb).map(|(u, v)| (u + v) / 2.0).collect()
        };
        assert!(subtour_cuts(&tg, &inside).is_empty(), "seed {seed}");
        assert!(blossoms(&tg, &inside).is_empty(), "seed {seed}");
        assert!(exact_blossoms(&tg, &inside).is_empty(), "seed {seed}");
        assert!(block_combs(&tg, &inside).is_empty(), "seed {seed}");
        let never = Until::never();
        assert!(
            local_cuts(&tg, &inside, &never).unwrap().is_empty(),
            "seed {seed}"
        );
        for _ in 0..5 {
            let x = random_point(&mut rng, &tg, &tours);
            let subtours = subtour_cuts(&tg, &x);
            for cut in &subtours {
                assert_valid(&tg, &tours, cut, "subtour");
            }
            separated[0] += subtours.len();
            for cut in blossoms(&tg, &x).into_iter().map(|b| b.into_cut()) {
                assert_valid(&tg, &tours, &cut, "fast blossom");
                separated[1] += 1;
            }
            let exact = exact_blossoms(&tg, &x);
            for cut in &exact {
                assert_valid(&tg, &tours, cut, "exact blossom");
            }
            separated[2] += exact.len();
            let block = block_combs(&tg, &x);
            for cut in &block {
                assert_valid(&tg, &tours, cut, "block comb");
            }
            separated[3] += block.len();
            let local = local_cuts(&tg, &x, &never).unwrap();
            for cut in &local {
                assert_valid(&tg, &tours, cut, "local cut");
                assert!(Support::new(&tg, &x).shortfall(cut) > 1e-6, "{cut:?}");
            }
            separated[5] += local.len();
            // This point's combs tightened at it moved toward a tour.
            let w = rng.random_range(0.1..0.3);
            let toward = piece_values(&tg, &tours[rng.random_range(0..tours.len())]);
            let y: Vec<f64> = x
                .iter()
                .zip(&toward)
                .map(|(a, b)| (1.0 - w) * a + w * b)
                .collect();
            let combs: Vec<&Cut> = exact.iter().chain(&block).collect();
            // The pool's reading of a cut's shortfall is the support's.
            let support = Support::new(&tg, &y);
            let mut neighbours = support::Neighbours::new(&support);
            for cut in subtours.iter().chain(combs.iter().copied()).chain(&local) {
                let (slow, fast) = (support.shortfall(cut), neighbours.shortfall(cut));
                assert!((slow - fast).abs() < 1e-9, "{cut:?}: {slow} against {fast}");
            }
            for cut in tightened(&support, &combs) {
                assert_valid(&tg, &tours, &cut, "tightened comb");
                separated[4] += 1;
            }
            if subtours.is_empty() {
                let most = most_violated_blossom(&tg, &x);
                let found = exact
                    .first()
                    .map_or(0.0, |c| Support::new(&tg, &x).shortfall(c));
                assert!(
                    found >= most - 1e-9,
                    "seed {seed}: exact separation found {found}, enumeration {most}"
                );
                exact_checked += 1;
                violated += usize::from(most > 1e-6);
            }
        }
    }
    // The points were hard enough for every family to have something to separate.
    assert!(separated.iter().all(|&s| s >= 20), "{separated:?}");
    // ... and the exactness check saw violated blossoms (it is not vacuous).
    eprintln!(
        "cuts separated {separated:?}; {violated} of {exact_checked} points violate a blossom"
    );
    assert!(
        exact_checked >= 100 && violated >= 50,
        "{violated} of {exact_checked}"
    );
}

/// The optimal tour's cost by enumeration.
fn optimum(tg: &TerminalGraph, tours: &[Vec<usize>]) -> f64 {
    tours
        .iter()
        .map(|c| {
            let x = piece_values(tg, c);
            tg.pieces
                .iter()
                .zip(&x)
                .map(|(p, v)| p.distance * v)
                .sum::<f64>()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_root_bound_with_every_family_stays_below_the_optimum_on_200_instances() {
    for seed in 0..200u64 {
        let n = 5 + (seed as usize % 4);
        let closed = seed % 2 == 0;
        let tg = random_tour(1000 + seed, n, closed);
        let tours = every_tour(&tg);
        let best = optimum(&tg, &tours);
        let tour = compile(&tg, StageObjective::Distance, &[], &[]);
        for families in [CutFamilies::SUBTOURS, CutFamilies::ALL] {
            let root_only = SearchLimits {
                node_limit: Some(1),
                families,
                ..SearchLimits::default()
            };
            let mut cuts = Vec::new();
            let root = branch_and_cut(&tg, &tour, &mut cuts, None, &root_only).unwrap();
            let bound = root.root.map_or(f64::NEG_INFINITY, |r| r.objective);
            assert!(
                bound <= best + 1e-6,
                "seed {seed}: root {bound} above {best}"
            );
            for cut in &cuts {
                assert_valid(&tg, &tours, cut, "a root cut");
            }
            let limits = SearchLimits {
                families,
                ..SearchLimits::default()
            };
            let solved = branch_and_cut(&tg, &tour, &mut Vec::new(), None, &limits).unwrap();
            let found = solved.objective.unwrap();
            assert!(
                (found - best).abs() < 1e-6,
                "seed {seed}: {found} against {best}"
            );
        }
    }
}

/// A random point that violates a comb with a large tooth but with its terminals relabelled:
/// handle `{h0, h1, h2}` at 1/2; tooth `{h0, a, b}` with `h0-a`, `h0-b`, `a-c`, `b-c` at 1/2 and
/// `a-b` at 1 (so `h0` is a cut node of the fractional graph); teeth `{h1, t1}`, `{h2, t2}` at
/// 1 (the second through an extra node when there are 9 terminals); `c-t1`, `c-t2`, `t1-t2` at
/// 1/2. The edge from the start to the end of an open walk is the one at 1 from `a` to `b`.
/// Mixed with a tour at weight `w` in [0, 0.3) half the time.
fn comb_point(rng: &mut impl Rng, tg: &TerminalGraph, tours: &[Vec<usize>]) -> Vec<f64> {
    let n = tg.nodes.len();
    // Roles: a b h0 h1 h2 c t1 t2 [s]; `a` and `b` are the start and the end when open.
    let mut rest: Vec<usize> = (1..n).filter(|&v| tg.is_closed() || v != tg.end).collect();
    rest.shuffle(rng);
    let (a, b) = if tg.is_closed() {
        (0, rest.pop().unwrap())
    } else {
        (0, tg.end)
    };
    let role: Vec<usize> = [a, b].into_iter().chain(rest).collect();
    let (h0, h1, h2, c, t1, t2) = (role[2], role[3], role[4], role[5], role[6], role[7]);
    let mut support = std::collections::BTreeMap::<(usize, usize), f64>::new();
    let mut put =
        |u: usize, v: usize, x: f64| *support.entry((u.min(v), u.max(v))).or_default() += x;
    for (u, v) in [
        (h0, h1),
        (h1, h2),
        (h0, h2),
        (h0, a),
        (h0, b),
        (a, c),
        (b, c),
    ] {
        put(u, v, 0.5);
    }
    for (u, v) in [(c, t1), (c, t2), (t1, t2)] {
        put(u, v, 0.5);
    }
    put(a, b, 1.0);
    put(h1, t1, 1.0);
    match role.get(8) {
        Some(&s) => {
            put(h2, s, 1.0);
            put(s, t2, 1.0);
        }
        None => put(h2, t2, 1.0),
    }
    mixed_into_pieces(rng, tg, tours, support, 0.0..0.3)
}

#[test]
fn block_combs_with_large_teeth_hold_for_every_tour() {
    let (mut found, mut large) = (0, 0);
    for seed in 0..200u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(500 + seed);
        let closed = seed % 2 == 0;
        let n = 8 + (seed as usize / 2 % 2);
        let tg = random_tour(500 + seed, n, closed);
        let tours = every_tour(&tg);
        let x = comb_point(&mut rng, &tg, &tours);
        assert!(
            subtour_cuts(&tg, &x).is_empty(),
            "seed {seed}: not a subtour point"
        );
        for cut in block_combs(&tg, &x) {
            assert!(
                block_comb::is_comb(n, &cut.sets[0], &cut.sets[1..]),
                "{cut:?}"
            );
            assert_valid(&tg, &tours, &cut, "block comb");
            found += 1;
            large += usize::from(cut.sets[1..].iter().any(|t| t.len() >= 3));
        }
    }
    eprintln!("{found} block combs, {large} with a large tooth");
    assert!(
        large >= 150,
        "{large} of {found} block combs have a large tooth"
    );
}

/// A random 2-factor of `n` terminals as support values: disjoint cycles of 3 or more
/// terminals covering them all, the start's cycle holding the end next to it when the walk is
/// open (`end`, their step the closing one).
fn two_factor(
    rng: &mut impl Rng,
    n: usize,
    end: usize,
    closed: bool,
) -> std::collections::BTreeMap<(usize, usize), f64> {
    let mut others: Vec<usize> = (1..n).filter(|&v| closed || v != end).collect();
    others.shuffle(rng);
    let mut first = vec![0];
    // The start's cycle: with the end, at least one more terminal; without, at least two;
    // at least 3 terminals are left for the other cycles.
    let own = if closed { 2 } else { 1 } + rng.random_range(0..=others.len().saturating_sub(5));
    first.extend(others.drain(..own.min(others.len())));
    if !closed {
        first.push(end);
    }
    let mut cycles = vec![first];
    while !others.is_empty() {
        // Cycles of 3 or more; the last takes what is left.
        let take = if others.len() < 6 { others.len() } else { 3 };
        cycles.push(others.drain(..take).collect());
    }
    let mut support = std::collections::BTreeMap::new();
    for cycle in &cycles {
        for e in cycle_edges(cycle) {
            *support.entry(e).or_default() += 1.0;
        }
    }
    support
}

#[test]
fn subtour_separation_with_shrinking_is_exact_on_mixtures_of_two_factors() {
    let (mut violated, mut met) = (0, 0);
    for seed in 0..200u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1000 + seed);
        let closed = seed % 2 == 0;
        let n = 8 + (seed as usize % 3);
        let tg = random_tour(seed, n, closed);
        let tours = every_tour(&tg);
        // Two to four 2-factors mixed: every degree 2; some subtours violated, some not.
        let parts = rng.random_range(2..=4);
        let weights: Vec<f64> = (0..parts).map(|_| rng.random_range(0.1..1.0)).collect();
        let total: f64 = weights.iter().sum();
        let mut support = std::collections::BTreeMap::<(usize, usize), f64>::new();
        for w in &weights {
            for (e, v) in two_factor(&mut rng, n, tg.end, closed) {
                *support.entry(e).or_default() += v * w / total;
            }
        }
        let x = mixed_into_pieces(&mut rng, &tg, &tours, support, 0.1..0.6);
        // The least crossing of a set without the start, by enumeration.
        let whole = Support::new(&tg, &x);
        let least = (1..(1u32 << (n - 1)))
            .map(|mask| {
                let inside: Vec<bool> = (0..n).map(|v| v > 0 && mask >> (v - 1) & 1 == 1).collect();
                whole.crossing(&inside)
            })
            .fold(f64::INFINITY, f64::min);
        let found = subtour_cuts(&tg, &x);
        for cut in &found {
            assert_valid(&tg, &tours, cut, "subtour");
            assert!(
                whole.shortfall(cut) > 1e-6,
                "seed {seed}: {cut:?} not violated"
            );
        }
        if least < 2.0 - 1e-5 {
            assert!(
                !found.is_empty(),
                "seed {seed}: a set crosses {least}, none found"
            );
            violated += 1;
        } else if least >= 2.0 - 1e-7 {
            assert!(
                found.is_empty(),
                "seed {seed}: found {found:?} at least {least}"
            );
            met += 1;
        }
    }
    // The mixtures hold both kinds of points.
    assert!(
        violated >= 50 && met >= 20,
        "{violated} violated, {met} met"
    );
}
