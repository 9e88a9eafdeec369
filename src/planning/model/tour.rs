//! The tour MILP on the terminal multigraph (`formulations/README.md`, section "Reduced
//! model"), and its cuts as rows.
//!
//! By the first-visit argument of [`crate::planning::reduction::pieces`], some optimal walk visits the
//! terminals in one order, one piece between consecutive ones: a Hamiltonian path from the
//! start to the end on the terminal multigraph (a Hamiltonian cycle when they coincide). With
//! the closing end-start step implicit, every terminal has degree 2 (eq. R1), and every set of
//! terminals without the start is crossed at least twice, once if it holds the end (eq. R2,
//! the subtour elimination constraints of Dantzig, Fulkerson and Johnson, 1954). There are
//! exponentially many of eq. R2, so they are added in rounds, with the other families of
//! [`crate::planning::cuts`].

use super::formulation::{Cap, Criterion, StageObjective};
use super::linear::{Col, LinExpr, LinearModel, Sense};
use crate::planning::cuts::Cut;
use crate::planning::reduction::terminal_graph::TerminalGraph;

/// A compiled tour model.
#[derive(Debug, Clone)]
pub struct TourModel {
    pub model: LinearModel,
    /// Column of each piece, `None` for pieces left out (see [`compile`]).
    pub piece_cols: Vec<Option<Col>>,
    pub distance: LinExpr,
    pub preference: LinExpr,
}

impl TourModel {
    /// Pieces used by a solution, with their multiplicities.
    pub fn used(&self, x: &[f64]) -> Vec<(usize, u32)> {
        self.piece_cols
            .iter()
            .enumerate()
            .filter_map(|(p, c)| {
                let v = x[c.as_ref()?.0].round();
                (v >= 1.0).then_some((p, v as u32))
            })
            .collect()
    }

    /// Value of each piece's column (0 for pieces left out).
    pub fn piece_values(&self, x: &[f64]) -> Vec<f64> {
        self.piece_cols
            .iter()
            .map(|c| c.map_or(0.0, |c| x[c.0]))
            .collect()
    }
}

/// Whether a piece can be left out of a stage: without caps, only the best piece of each pair
/// by the stage's objective can be in an optimal tour (swap it in otherwise).
fn best_per_pair(tg: &TerminalGraph, objective: StageObjective) -> Vec<bool> {
    let key = |i: usize| {
        let p = &tg.pieces[i];
        match objective {
            StageObjective::Distance => (p.distance, p.preference),
            StageObjective::Preference => (p.preference, p.distance),
            StageObjective::Weighted(l) => (p.distance + l * p.preference, p.distance),
        }
    };
    let mut keep = vec![false; tg.pieces.len()];
    let mut best: std::collections::HashMap<(usize, usize), usize> = Default::default();
    for i in 0..tg.pieces.len() {
        let pair = (tg.pieces[i].a, tg.pieces[i].b);
        let better = best.get(&pair).is_none_or(|&j| {
            let (ki, kj) = (key(i), key(j));
            ki.0.total_cmp(&kj.0).then(ki.1.total_cmp(&kj.1)).is_lt()
        });
        if better {
            best.insert(pair, i);
        }
    }
    for &i in best.values() {
        keep[i] = true;
    }
    keep
}

/// Whether the implicit end-start step of an open walk crosses `set`.
fn closing_step_crosses(tg: &TerminalGraph, set: &[usize]) -> bool {
    !tg.is_closed() && set.contains(&0) != set.contains(&tg.end)
}

/// A cut's right-hand side on the pieces: `rhs` less the crossings of the closing step.
pub fn cut_rhs(tg: &TerminalGraph, cut: &Cut) -> f64 {
    let fixed: f64 = cut
        .weighted_sets()
        .filter(|(s, _)| closing_step_crosses(tg, s))
        .map(|(_, w)| w)
        .sum();
    cut.rhs - fixed
}

/// A cut as a row on the piece columns: crossings `>=` the returned right-hand side.
pub fn cut_row(tg: &TerminalGraph, piece_cols: &[Option<Col>], cut: &Cut) -> (LinExpr, f64) {
    let pieces: Vec<(usize, usize, usize)> = tg
        .pieces
        .iter()
        .zip(piece_cols)
        .filter_map(|(p, col)| col.map(|c| (p.a, p.b, c.0)))
        .collect();
    let (terms, rhs) = cut_terms(tg, &pieces, cut);
    let mut crossing = LinExpr::new();
    for (col, coefficient) in terms {
        crossing.add(Col(col), coefficient);
    }
    (crossing.normalized(), rhs)
}

/// A cut as a row on the given pieces only, each `(a, b, column)`: the terms of
/// [`cut_row`] on those columns (the search leaves out columns fixed at zero for good).
pub fn cut_terms(
    tg: &TerminalGraph,
    pieces: &[(usize, usize, usize)],
    cut: &Cut,
) -> (Vec<(usize, f64)>, f64) {
    let n = tg.nodes.len();
    let mut coefficient = vec![0.0; pieces.len()];
    for (set, weight) in cut.weighted_sets() {
        let mut inside = vec![false; n];
        for &v in set {
            inside[v] = true;
        }
        for (k, &(a, b, _)) in pieces.iter().enumerate() {
            if inside[a] != inside[b] {
                coefficient[k] += weight;
            }
        }
    }
    let mut terms: Vec<(usize, f64)> = pieces
        .iter()
        .zip(coefficient)
        .filter(|(_, c)| *c != 0.0)
        .map(|(&(_, _, col), c)| (col, c))
        .collect();
    terms.sort_by_key(|t| t.0);
    (terms, cut_rhs(tg, cut))
}

/// The pieces of nonzero value, with their values: what [`cut_shortfall`] reads.
pub fn used_pieces(piece_values: &[f64]) -> Vec<(usize, f64)> {
    (0..piece_values.len())
        .filter(|&p| piece_values[p] != 0.0)
        .map(|p| (p, piece_values[p]))
        .collect()
}

/// How far the point whose pieces in use are `used` ([`used_pieces`]) falls short of `cut`
/// (at most zero when it meets it). Given the used pieces once, checking many cuts reads
/// only them (a pass over every piece a cut is cubic on a complete graph).
pub fn cut_shortfall(tg: &TerminalGraph, used: &[(usize, f64)], cut: &Cut) -> f64 {
    let n = tg.nodes.len();
    let mut crossing = 0.0;
    let mut inside = vec![false; n];
    for (set, weight) in cut.weighted_sets() {
        inside.iter_mut().for_each(|b| *b = false);
        for &v in set {
            inside[v] = true;
        }
        for &(p, v) in used {
            if inside[tg.pieces[p].a] != inside[tg.pieces[p].b] {
                crossing += weight * v;
            }
        }
    }
    cut_rhs(tg, cut) - crossing
}

/// Compiles the tour model with the given objective, caps and subtour cuts.
pub fn compile(
    tg: &TerminalGraph,
    objective: StageObjective,
    caps: &[Cap],
    cuts: &[Cut],
) -> TourModel {
    let n = tg.nodes.len();
    let mut model = LinearModel::new("agvplan-tour");
    let keep = if caps.is_empty() {
        best_per_pair(tg, objective)
    } else {
        vec![true; tg.pieces.len()]
    };
    // A closed walk through one target uses a piece twice, or two pieces of the same pair.
    let upper = if n == 2 && tg.is_closed() { 2.0 } else { 1.0 };
    let piece_cols: Vec<Option<Col>> = tg
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| {
            keep[i].then(|| model.column(format!("y_{}_{}_{i}", p.a, p.b), 0.0, upper, true))
        })
        .collect();
    let mut degree = vec![LinExpr::new(); n];
    let mut distance = LinExpr::new();
    let mut preference = LinExpr::new();
    for (p, col) in tg.pieces.iter().zip(&piece_cols) {
        let Some(col) = *col else { continue };
        degree[p.a].add(col, 1.0);
        degree[p.b].add(col, 1.0);
        distance.add(col, p.distance);
        preference.add(col, p.preference);
    }
    // A single terminal (a closed walk with no target) needs no piece: no degree rows.
    for (v, expr) in degree.into_iter().enumerate().filter(|_| n > 1) {
        // eq. R1: the implicit closing step gives the start and the end of an open walk one.
        let rhs = if !tg.is_closed() && (v == 0 || v == tg.end) {
            1.0
        } else {
            2.0
        };
        model.row(format!("degree_{v}"), expr, Sense::Eq, rhs);
    }
    for (i, cut) in cuts.iter().enumerate() {
        let (crossing, rhs) = cut_row(tg, &piece_cols, cut);
        let name = match (cut.sets.len(), cut.is_unweighted()) {
            (1, true) => "subtour",
            (_, true) => "comb",
            (_, false) => "local",
        };
        model.row(format!("{name}_{i}"), crossing, Sense::Ge, rhs); // eq. R2 and R4
    }
    for cap in caps {
        let (name, expr) = match cap.criterion {
            Criterion::Distance => ("cap_distance", &distance),
            Criterion::Preference => ("cap_preference", &preference),
        };
        model.row(name.to_string(), expr.clone(), Sense::Le, cap.value); // eq. R3
    }
    model.set_objective(match objective {
        StageObjective::Distance => distance.clone(),
        StageObjective::Preference => preference.clone(),
        StageObjective::Weighted(l) => distance.plus_scaled(&preference, l),
    });
    TourModel {
        model,
        piece_cols,
        distance: distance.normalized(),
        preference: preference.normalized(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::Lex;
    use crate::mission::Mission;
    use crate::planning::cuts::{component_cuts, separate, CutFamilies};

    /// Two triangles joined by one long edge: a-b-c and d-e-f, c-d.
    fn two_triangles() -> TerminalGraph {
        let g =
            crate::io::edgelist::parse("a b 1\nb c 1\nc a 1\nd e 1\ne f 1\nf d 1\nc d 10\n", None)
                .unwrap();
        let all: Vec<_> = g.node_ids().collect();
        let m = Mission::new(g.find("a").unwrap(), g.find("a").unwrap(), all);
        TerminalGraph::cheapest(&g, &m, |e| Lex(g.distance(e), 0.0))
    }

    #[test]
    fn two_subtours_are_found_as_a_component_and_as_a_minimum_cut() {
        let tg = two_triangles();
        let model = compile(&tg, StageObjective::Distance, &[], &[]);
        // The two triangles, each a cycle of three unit pieces.
        let tri = |x: usize, y: usize| {
            tg.pieces
                .iter()
                .position(|p| (p.a, p.b) == (x.min(y), x.max(y)))
                .unwrap()
        };
        let names: Vec<_> = tg.nodes.iter().map(|v| v.index()).collect();
        assert_eq!(names.len(), 6);
        let mut x = vec![0.0; tg.pieces.len()];
        for (u, v) in [(0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3)] {
            x[tri(u, v)] = 1.0;
        }
        assert_eq!(component_cuts(&tg, &x), vec![Cut::subtour(vec![3, 4, 5])]);
        assert_eq!(
            separate(&tg, &x, CutFamilies::ALL),
            vec![Cut::subtour(vec![3, 4, 5])]
        );
        // A tour has neither.
        let mut tour = vec![0.0; tg.pieces.len()];
        for (u, v) in [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0)] {
            tour[tri(u, v)] = 1.0;
        }
        assert!(component_cuts(&tg, &tour).is_empty());
        assert!(separate(&tg, &tour, CutFamilies::ALL).is_empty());
        // Half a tour on each of two 6-cycles passes eq. R2 with equality.
        let mut half = vec![0.0; tg.pieces.len()];
        for (u, v) in [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0)] {
            half[tri(u, v)] += 0.5;
        }
        for (u, v) in [(0, 2), (2, 1), (1, 3), (3, 5), (5, 4), (4, 0)] {
            half[tri(u, v)] += 0.5;
        }
        assert!(separate(&tg, &half, CutFamilies::ALL).is_empty());
        assert_eq!(model.model.rows.len(), 6);
    }
}
