//! Learners compared where it matters: the trade-off curve. For each instance and learner (and
//! the oracle), the least-preference walk within distance budgets of +0, 5, 10, 20, 30 and
//! 50 % of the PCO distance (lex with that eps, read off one exact Pareto front per source),
//! evaluated under the simulator; per weather class, the mean interventions at each budget, the
//! share of the oracle's cut each learner captures, and paired t-tests against PCO.

use super::benchmark::{Benchmark, Instance};
use super::bootstrap::{self, Bootstrap, Interval};
use super::figures::PALETTE;
use super::format::{percent, percent_interval};
use super::runs::{evaluate_walk, first_seen, graph_for, Learners, Shard};
use super::stats::paired_t;
use crate::error::{Error, Result};
use crate::graph::Graph;
use crate::planning::engines::pareto_dp::front_within;
use crate::planning::engines::pareto_solve::complete;
use crate::planning::engines::scalar_dp::scalar_dp;
use crate::planning::front::Bounds;
use crate::planning::model::formulation::with_slack;
use crate::planning::reduction::lex_trees::LexTrees;
use crate::planning::validation::{validate, Requirements};
use crate::planning::Objective;
use crate::plot::chart::{write_chart, Chart, Series};
use crate::sim::WeatherClass;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The distance budgets, as the lex slack over the PCO distance.
pub const BUDGETS: [f64; 6] = [0.0, 0.05, 0.1, 0.2, 0.3, 0.5];

/// The curve name of the oracle (the simulator's true probabilities).
pub const ORACLE: &str = "Oracle";

/// One point of one curve on one instance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TradeoffRow {
    /// The instance's id.
    pub instance: u32,
    /// Its group.
    pub group: String,
    /// The learner (or `Oracle`).
    pub learner: String,
    /// The budget (lex eps).
    pub budget: f64,
    /// Distance of the walk, metres.
    pub distance: f64,
    /// One seeded simulation.
    pub interventions: u32,
    /// Mean of 100 further simulations.
    pub interventions_mean100: f64,
    /// Expected interventions (true probabilities).
    pub interventions_expected: f64,
}

fn curve_rows(graph: &Graph, instance: &Instance, learners: &Learners) -> Result<Vec<TradeoffRow>> {
    let mission = instance.mission(graph)?;
    // The PCO distance does not depend on the preferences: one solve for every source.
    let d_star = scalar_dp(graph, &mission, Objective::Distance)?
        .map(|a| a.distance)
        .ok_or_else(|| Error::Internal(format!("instance {}: no walk", instance.id)))?;
    let mut out = Vec::new();
    for (name, source) in learners.with_oracle(ORACLE) {
        let g = graph_for(graph, source, learners, instance.weather)?;
        // The front within the largest budget is all any budget needs.
        let limit = crate::planning::settings::default_memory_limit();
        let lex = LexTrees::new(&g, &mission);
        let outcome = front_within(
            &g,
            &mission,
            &lex,
            Bounds {
                distance: with_slack((1.0 + BUDGETS[BUDGETS.len() - 1]) * d_star),
                preference: f64::INFINITY,
            },
            limit,
            crate::cancel::Until::never(),
        )?;
        let front = complete(outcome, limit, Bounds::NONE)?;
        for budget in BUDGETS {
            let p = front
                .lex(budget)
                .ok_or_else(|| Error::Internal("the front has a point in every budget".into()))?;
            validate(
                &g,
                &mission,
                &p.walk,
                Some((p.distance, p.preference)),
                &Requirements {
                    distance_cap: Some(with_slack((1.0 + budget) * d_star)),
                    ..Requirements::default()
                },
            )
            .map_err(Error::Validation)?;
            let (sampled, mean100, expected) =
                evaluate_walk(graph, instance, &p.walk, &learners.teacher)?;
            out.push(TradeoffRow {
                instance: instance.id,
                group: instance.group.clone(),
                learner: name.clone(),
                budget,
                distance: p.distance,
                interventions: sampled,
                interventions_mean100: mean100,
                interventions_expected: expected,
            });
        }
    }
    Ok(out)
}

/// The curves of the shard's instances, in parallel; rows in instance, learner, budget order.
pub fn run(
    graph: &Graph,
    benchmark: &Benchmark,
    learners: &Learners,
    shard: Shard,
) -> Result<Vec<TradeoffRow>> {
    let chosen = shard.pick(benchmark);
    let parts: Vec<Result<Vec<TradeoffRow>>> = chosen
        .par_iter()
        .map(|i| curve_rows(graph, i, learners))
        .collect();
    let mut rows = Vec::new();
    for p in parts {
        rows.extend(p?);
    }
    Ok(rows)
}

/// Joins shards' curve rows into the single-run order (instance, then the first shard's learner
/// order, then budget).
pub fn merge(parts: Vec<Vec<TradeoffRow>>) -> Vec<TradeoffRow> {
    let names = first_seen(parts.iter().flatten().map(|r| r.learner.clone()));
    let mut rows: Vec<TradeoffRow> = parts.into_iter().flatten().collect();
    rows.sort_by(|a, b| {
        let pos = |r: &TradeoffRow| names.iter().position(|n| *n == r.learner);
        (a.instance, pos(a))
            .cmp(&(b.instance, pos(b)))
            .then(a.budget.total_cmp(&b.budget))
    });
    rows
}

/// Reads curve rows back.
pub fn read_rows(path: &Path) -> Result<Vec<TradeoffRow>> {
    crate::io::read_csv_records(path, "trade-off row")
}

/// One cell of the trade-off table.
pub(crate) struct Cell {
    pub(crate) expected: f64,
    distance: f64,
    pub(crate) captured: Option<f64>,
    /// The paired bootstrap interval of `captured` ([`super::bootstrap`]).
    pub(crate) captured_interval: Option<Interval>,
    /// Normalised regret against the oracle at the same budget, and its interval.
    regret: Option<f64>,
    regret_interval: Option<Interval>,
    p_vs_pco: Option<f64>,
    n: usize,
}

fn learner_names(rows: &[TradeoffRow]) -> Vec<String> {
    first_seen(rows.iter().map(|r| r.learner.clone()))
}

/// Each instance's expected interventions of `learner` at `budget` in `class`, by instance id.
pub(crate) fn by_instance(
    rows: &[TradeoffRow],
    class: &str,
    learner: &str,
    budget: f64,
) -> std::collections::BTreeMap<u32, f64> {
    rows.iter()
        .filter(|r| r.group == class && r.learner == learner && r.budget == budget)
        .map(|r| (r.instance, r.interventions_expected))
        .collect()
}

/// The values of `maps` on the instances all of them hold, in instance order (the pairing of
/// the bootstrap); `None` when they do not hold the same instances.
pub(crate) fn paired(maps: &[&std::collections::BTreeMap<u32, f64>]) -> Option<Vec<Vec<f64>>> {
    let first = maps.first()?;
    if maps
        .iter()
        .any(|m| m.len() != first.len() || !m.keys().eq(first.keys()))
    {
        return None;
    }
    Some(maps.iter().map(|m| m.values().copied().collect()).collect())
}

/// The bootstrap stream of a class and budget: every learner of the cell is read on the same
/// draws.
pub(crate) fn stream(class: &str, budget: f64) -> u64 {
    let c = class
        .bytes()
        .fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(u64::from(b)));
    c.wrapping_mul(1000)
        .wrapping_add((budget * 100.0).round() as u64)
}

pub(crate) fn cells(
    rows: &[TradeoffRow],
    class: &str,
    bootstrap: &Bootstrap,
) -> Vec<(String, f64, Cell)> {
    let pick = |learner: &str, budget: f64| -> Vec<&TradeoffRow> {
        rows.iter()
            .filter(|r| r.group == class && r.learner == learner && r.budget == budget)
            .collect()
    };
    let mean = |v: &[&TradeoffRow], f: &dyn Fn(&TradeoffRow) -> f64| {
        v.iter().map(|r| f(r)).sum::<f64>() / v.len().max(1) as f64
    };
    // PCO is the budget-0 walk of any source (every source's shortest walk is distance-optimal;
    // its interventions differ by ties only): the oracle's, the same walk for every learner's
    // comparison.
    let pco = pick(ORACLE, 0.0);
    let e_pco = mean(&pco, &|r| r.interventions_expected);
    let pco_by = by_instance(rows, class, ORACLE, 0.0);
    let mut out = Vec::new();
    for budget in BUDGETS {
        let oracle = pick(ORACLE, budget);
        let e_oracle = mean(&oracle, &|r| r.interventions_expected);
        let oracle_by = by_instance(rows, class, ORACLE, budget);
        let draws = bootstrap::draws(pco_by.len(), bootstrap, stream(class, budget));
        for name in learner_names(rows) {
            let sel = pick(&name, budget);
            if sel.is_empty() {
                continue;
            }
            let e = mean(&sel, &|r| r.interventions_expected);
            let a: Vec<f64> = sel.iter().map(|r| r.interventions_expected).collect();
            let b: Vec<f64> = pco.iter().map(|r| r.interventions_expected).collect();
            let learner_by = by_instance(rows, class, &name, budget);
            let intervals = paired(&[&learner_by, &pco_by, &oracle_by]).map(|v| {
                let capture: Vec<f64> = draws
                    .iter()
                    .map(|d| bootstrap::capture_on(&v[0], &v[1], &v[2], d))
                    .collect();
                let regret: Vec<f64> = draws
                    .iter()
                    .map(|d| bootstrap::regret_on(&v[0], &v[2], d))
                    .collect();
                let at = |s: &[f64]| bootstrap::percentile(s, bootstrap.resamples, bootstrap.level);
                (at(&capture), at(&regret))
            });
            let (captured_interval, regret_interval) = intervals.unwrap_or((None, None));
            out.push((
                name.clone(),
                budget,
                Cell {
                    expected: e,
                    distance: mean(&sel, &|r| r.distance),
                    captured: (e_pco - e_oracle > 1e-9).then(|| (e_pco - e) / (e_pco - e_oracle)),
                    captured_interval,
                    regret: (e_oracle > 1e-12).then(|| (e - e_oracle) / e_oracle),
                    regret_interval,
                    p_vs_pco: (a.len() == b.len())
                        .then(|| paired_t(&a, &b))
                        .flatten()
                        .map(|t| t.p),
                    n: sel.len(),
                },
            ));
        }
    }
    out
}

/// The share of the oracle's cut that `learner`'s walks capture at `budget` in `class` (PCO
/// minus learner over PCO minus oracle, mean expected interventions); `None` when the class has
/// no rows for it or the oracle cuts nothing.
pub fn captured(rows: &[TradeoffRow], class: &str, learner: &str, budget: f64) -> Option<f64> {
    let none = Bootstrap {
        resamples: 0,
        ..Bootstrap::default()
    };
    cells(rows, class, &none)
        .into_iter()
        .find(|(n, b, _)| n == learner && *b == budget)
        .and_then(|(_, _, c)| c.captured)
}

/// The trade-off table (Markdown and CSV) per weather class, each share with its paired
/// bootstrap interval over the class's missions (`bootstrap`).
pub fn tables(rows: &[TradeoffRow], bootstrap: &Bootstrap) -> (String, String) {
    tables_with(rows, bootstrap, &|_| String::new())
}

/// [`tables`], with `after_class(class)` appended to each class's Markdown section (the
/// experiment puts each learner against its ceiling and the NN there,
/// [`super::differences::table`]).
pub fn tables_with(
    rows: &[TradeoffRow],
    bootstrap: &Bootstrap,
    after_class: &dyn Fn(&str) -> String,
) -> (String, String) {
    let mut md = String::from("# Trade-off curves: interventions against the distance budget\n\n");
    let _ = writeln!(
        md,
        "For each instance and learner, the least-preference walk (the learner's predicted \
         expected interventions) within +0 .. 50 % of the PCO distance, evaluated under the \
         simulator: mean expected interventions (true probabilities), mean distance, the share \
         of the oracle's cut (PCO minus learner over PCO minus oracle, at the same budget) the \
         learner captures, normalised regret (learner minus oracle over oracle, at the same \
         budget), each with its {:.0} % interval (a paired percentile bootstrap over the \
         class's missions, {} resamples, seed {}: every learner, PCO and the oracle read on the \
         same resampled missions), and the p-value of a paired t-test of the learner's expected \
         interventions against PCO's. Generated by `agvplan experiment`.",
        100.0 * bootstrap.level,
        bootstrap.resamples,
        bootstrap.seed
    );
    let mut csv = String::from(
        "weather,learner,budget,n,interventions_expected_mean,distance_mean,oracle_cut_captured,captured_low,captured_high,regret,regret_low,regret_high,p_vs_pco\n",
    );
    let bound = |i: Option<Interval>, high: bool| {
        i.map_or(String::new(), |i| {
            format!("{:.4}", if high { i.high } else { i.low })
        })
    };
    for class in WeatherClass::ALL
        .map(|c| c.name())
        .into_iter()
        .chain(["mixed"])
    {
        let cs = cells(rows, class, bootstrap);
        if cs.is_empty() {
            continue;
        }
        let _ = writeln!(md, "\n## {class}\n");
        md.push_str("| learner | budget | n | expected interventions | distance (m) | oracle's cut captured | 95 % interval | normalised regret | 95 % interval | p vs PCO |\n|---|---|---|---|---|---|---|---|---|---|\n");
        for (name, budget, c) in &cs {
            let p = c.p_vs_pco.map_or("-".to_string(), |x| format!("{x:.2e}"));
            let _ = writeln!(
                md,
                "| {name} | +{:.0} % | {} | {:.3} | {:.0} | {} | {} | {} | {} | {p} |",
                100.0 * budget,
                c.n,
                c.expected,
                c.distance,
                percent(c.captured),
                percent_interval(c.captured_interval),
                percent(c.regret),
                percent_interval(c.regret_interval),
            );
            let _ = writeln!(
                csv,
                "{class},{name},{budget},{},{:.5},{:.3},{},{},{},{},{},{},{}",
                c.n,
                c.expected,
                c.distance,
                c.captured.map_or(String::new(), |x| format!("{x:.4}")),
                bound(c.captured_interval, false),
                bound(c.captured_interval, true),
                c.regret.map_or(String::new(), |x| format!("{x:.4}")),
                bound(c.regret_interval, false),
                bound(c.regret_interval, true),
                c.p_vs_pco.map_or(String::new(), |x| format!("{x:.4e}"))
            );
        }
        md.push_str(&after_class(class));
    }
    (md, csv)
}

/// One chart per weather class: mean expected interventions against the budget, a curve per
/// learner and the oracle; written as `tradeoff-CLASS.svg` and `.png` in `dir`.
pub fn plots(dir: &Path, rows: &[TradeoffRow]) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let none = Bootstrap {
        resamples: 0,
        ..Bootstrap::default()
    };
    for class in WeatherClass::ALL.map(|c| c.name()) {
        let cs = cells(rows, class, &none);
        if cs.is_empty() {
            continue;
        }
        let names = learner_names(rows);
        let series: Vec<Series> = names
            .iter()
            .enumerate()
            .map(|(k, name)| Series {
                name,
                points: cs
                    .iter()
                    .filter(|(n, _, _)| n == name)
                    .map(|(_, b, c)| (100.0 * b, c.expected))
                    .collect(),
                color: PALETTE[k % PALETTE.len()],
                line: true,
                dashed: name.starts_with(super::ceilings::CEILING_PREFIX),
            })
            .collect();
        let title = format!("{class} weather: interventions within a distance budget");
        let chart = Chart {
            title: &title,
            x_label: "distance budget over PCO (%)",
            y_label: "mean expected interventions",
            series,
            diagonal: false,
        };
        for ext in ["svg", "png"] {
            let p = dir.join(format!("tradeoff-{class}.{ext}"));
            write_chart(&p, &chart)?;
            written.push(p);
        }
    }
    Ok(written)
}
