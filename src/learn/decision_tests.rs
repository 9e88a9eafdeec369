//! The decision-focused losses against enumeration: on small random graphs every walk within
//! the budget is listed, and the decision, SPO+ and PFYL are checked against it.

use super::decision::{bare, dot, Decision, DecisionProblem};
use super::pfyl::{pfyl, Perturbation};
use super::spo_plus::spo_plus;
use crate::graph::generate::random_geometric;
use crate::graph::{Graph, NodeId};
use crate::mission::Mission;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// A walk's edge-use vector and distance.
type Listed = (Vec<f64>, f64);

/// Edge-use vectors and distances of every walk from `start` to `end` through `mandatory`
/// within `cap` (finite: every edge has a positive length).
fn every_walk(g: &Graph, m: &Mission, cap: f64) -> Vec<Listed> {
    fn go(
        g: &Graph,
        m: &Mission,
        cap: f64,
        at: NodeId,
        (uses, dist): (&mut Vec<f64>, f64),
        out: &mut Vec<Listed>,
        seen: &mut Vec<NodeId>,
    ) {
        if at == m.end && m.mandatory.iter().all(|v| seen.contains(v)) {
            out.push((uses.clone(), dist));
        }
        for (next, e) in g.neighbours(at) {
            let d = dist + g.distance(e);
            if d <= cap {
                uses[e.index()] += 1.0;
                seen.push(next);
                go(g, m, cap, next, (uses, d), out, seen);
                seen.pop();
                uses[e.index()] -= 1.0;
            }
        }
    }
    let mut out = Vec::new();
    let mut uses = vec![0.0; g.edge_count()];
    go(
        g,
        m,
        cap,
        m.start,
        (&mut uses, 0.0),
        &mut out,
        &mut vec![m.start],
    );
    out
}

/// A small connected instance with a mandatory node, its problem and its listed walks.
fn instance(seed: u64) -> Option<(DecisionProblem, Vec<Listed>)> {
    let g = random_geometric(7, 3.0, 100.0, seed);
    let nodes: Vec<NodeId> = g.node_ids().collect();
    let m = Mission {
        start: nodes[0],
        end: nodes[1],
        mandatory: vec![nodes[2]],
    };
    let g = bare(&g);
    let problem = DecisionProblem::new(Arc::clone(&g), m.clone(), 0.3).ok()?;
    let cap = crate::planning::model::formulation::with_slack(1.3 * problem.shortest());
    let walks = every_walk(&g, &m, cap);
    (walks.len() > 1 && walks.len() < 200_000).then_some((problem, walks))
}

fn least(walks: &[Listed], c: &[f64]) -> f64 {
    walks
        .iter()
        .map(|(w, _)| dot(c, w))
        .fold(f64::INFINITY, f64::min)
}

fn random_costs(n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..n).map(|_| rng.random::<f64>()).collect()
}

#[test]
fn the_decision_is_the_least_listed_walk() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut checked = 0;
    for seed in 0..60 {
        let Some((problem, walks)) = instance(seed) else {
            continue;
        };
        let c = random_costs(problem.edge_count(), &mut rng);
        let got = problem.solve(&c).unwrap();
        assert!(
            (got.objective - least(&walks, &c)).abs() < 1e-9,
            "seed {seed}"
        );
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} instances");
}

/// SPO+ by enumeration: `-min q+ . w + q . w*(c)`, `q = 2 c_hat - c`.
fn spo_listed(walks: &[Listed], c_hat: &[f64], c: &[f64], truth: &Decision) -> f64 {
    let q: Vec<f64> = c_hat.iter().zip(c).map(|(h, t)| 2.0 * h - t).collect();
    let clipped: Vec<f64> = q.iter().map(|v| v.max(0.0)).collect();
    -least(walks, &clipped) + dot(&q, &truth.uses)
}

#[test]
fn spo_plus_and_its_subgradient_match_enumeration() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut checked = 0;
    for seed in 0..60 {
        let Some((problem, walks)) = instance(seed) else {
            continue;
        };
        let n = problem.edge_count();
        let c = random_costs(n, &mut rng);
        let truth = problem.solve(&c).unwrap();
        // Half the cases with no clipping (2 c_hat >= c), where SPO+ is the paper's.
        let unclipped = seed % 2 == 0;
        let c_hat: Vec<f64> = (0..n)
            .map(|e| {
                let r = rng.random::<f64>();
                if unclipped {
                    c[e] / 2.0 + r
                } else {
                    r
                }
            })
            .collect();
        let got = spo_plus(&problem, &c_hat, &c, &truth).unwrap();
        let listed = spo_listed(&walks, &c_hat, &c, &truth);
        assert!(
            (got.loss - listed).abs() < 1e-9,
            "seed {seed}: {} vs {listed}",
            got.loss
        );
        if unclipped {
            // The paper's form, and its bound on the regret.
            let paper = walks
                .iter()
                .map(|(w, _)| {
                    c.iter()
                        .zip(&c_hat)
                        .zip(w)
                        .map(|((t, h), u)| (t - 2.0 * h) * u)
                        .sum::<f64>()
                })
                .fold(f64::NEG_INFINITY, f64::max)
                + 2.0 * dot(&c_hat, &truth.uses)
                - truth.objective;
            assert!((got.loss - paper).abs() < 1e-9);
            let chosen = problem.solve(&c_hat).unwrap();
            assert!(got.loss >= dot(&c, &chosen.uses) - truth.objective - 1e-9);
        }
        // Finite differences of the listed loss along each edge.
        let h = 1e-7;
        for e in 0..n {
            let mut up = c_hat.clone();
            up[e] += h;
            let fd = (spo_listed(&walks, &up, &c, &truth) - listed) / h;
            assert!(
                (fd - got.gradient[e]).abs() < 1e-4,
                "seed {seed} edge {e}: {fd} vs {}",
                got.gradient[e]
            );
        }
        checked += 1;
    }
    assert!(checked >= 20);
}

#[test]
fn pfyl_gradient_is_the_loss_gradient_with_its_sign_and_scale() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let perturbation = Perturbation {
        samples: 16,
        sigma: 0.5,
    };
    let mut checked = 0;
    for seed in 0..40 {
        let Some((problem, _)) = instance(seed) else {
            continue;
        };
        let n = problem.edge_count();
        let c = random_costs(n, &mut rng);
        let truth = problem.solve(&c).unwrap();
        let c_hat = random_costs(n, &mut rng);
        let run = |x: &[f64]| {
            pfyl(
                &problem,
                x,
                &truth,
                perturbation,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
            .unwrap()
        };
        let got = run(&c_hat);
        assert_eq!(got.solves, 16);
        // The same noise: the gradient is the loss's, by finite differences.
        let h = 1e-7;
        for e in 0..n {
            let mut up = c_hat.clone();
            up[e] += h;
            let fd = (run(&up).loss - got.loss) / h;
            assert!((fd - got.gradient[e]).abs() < 1e-4, "seed {seed} edge {e}");
        }
        // Sign: the true walk's edges are pushed down (a positive gradient lowers them),
        // the others only up; scale: at most the uses of the walks.
        let most = truth.uses.iter().fold(0.0f64, |a, &b| a.max(b));
        for (e, g) in got.gradient.iter().enumerate() {
            if truth.uses[e] == 0.0 {
                assert!(*g <= 1e-12, "an edge the true walk does not use gets {g}");
            }
            assert!(g.abs() <= most.max(1.0) * 10.0);
        }
        // Predicting the true costs with little noise: the perturbed walks are the true one.
        let calm = Perturbation {
            samples: 4,
            sigma: 1e-6,
        };
        let at_truth = pfyl(
            &problem,
            &c,
            &truth,
            calm,
            &mut ChaCha8Rng::seed_from_u64(seed),
        )
        .unwrap();
        assert!(
            at_truth.gradient.iter().all(|g| g.abs() < 1e-4),
            "seed {seed}"
        );
        assert!(at_truth.loss.abs() < 1e-4);
        checked += 1;
    }
    assert!(checked >= 15);
}

#[test]
fn bad_costs_are_refused() {
    let (problem, _) = (0..60).find_map(instance).unwrap();
    let n = problem.edge_count();
    assert!(problem.solve(&vec![0.5; n + 1]).is_err());
    let mut c = vec![0.5; n];
    c[0] = -1.0;
    assert!(problem
        .solve(&c)
        .unwrap_err()
        .to_string()
        .contains("non-negative"));
    c[0] = f64::NAN;
    assert!(problem.solve(&c).is_err());
}
