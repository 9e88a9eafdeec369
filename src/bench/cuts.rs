//! `agvplan bench cuts`: what each cut family closes at the root of the reduced engine's
//! branch and cut on TSPLIB instances (issue 38): the root LP bound with subtour elimination
//! alone, then with each blossom family added, its time, and its share of the gap between the
//! subtour bound and the published optimum. In process, one instance and family set at a time.

use crate::algo::Lex;
use crate::cancel::Until;
use crate::error::{Error, Result};
use crate::mission::Mission;
use crate::planning::cuts::CutFamilies;
use crate::planning::model::formulation::StageObjective;
use crate::planning::model::tour::compile;
use crate::planning::reduction::terminal_graph::TerminalGraph;
use crate::planning::solvers::branch_cut::{branch_and_cut, SearchLimits};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What `run_cuts` measures.
#[derive(Debug, Clone)]
pub struct CutsBench {
    /// TSPLIB files, each a closed walk from node 1 through every node.
    pub instances: Vec<PathBuf>,
    /// The family sets, each measured on every instance.
    pub families: Vec<CutFamilies>,
    /// Seconds the root LP of one instance and family set may take.
    pub time_limit: f64,
    /// Bytes the branch and cut may hold.
    pub memory_limit: u64,
}

impl CutsBench {
    /// Issue 38's instances (ts225, pr439, pr1002, pr2392) in `dir`, with subtours alone, then
    /// fast blossoms, then block combs or exact blossoms added, then every family but
    /// tightening and local cuts, every family but local cuts, and every family;
    /// `time_limit` seconds a root.
    pub fn new(dir: &Path, time_limit: f64) -> Self {
        CutsBench {
            instances: ["ts225", "pr439", "pr1002", "pr2392"]
                .iter()
                .map(|n| dir.join(format!("{n}.tsp")))
                .collect(),
            families: vec![
                CutFamilies::SUBTOURS,
                CutFamilies {
                    fast_blossoms: true,
                    ..CutFamilies::SUBTOURS
                },
                CutFamilies {
                    fast_blossoms: true,
                    block_combs: true,
                    ..CutFamilies::SUBTOURS
                },
                CutFamilies {
                    fast_blossoms: true,
                    exact_blossoms: true,
                    ..CutFamilies::SUBTOURS
                },
                CutFamilies {
                    tightening: false,
                    local_cuts: false,
                    ..CutFamilies::ALL
                },
                CutFamilies {
                    local_cuts: false,
                    ..CutFamilies::ALL
                },
                CutFamilies::ALL,
            ],
            time_limit,
            memory_limit: crate::memory::limit(),
        }
    }
}

/// One root: its bound, whether its cutting loop ended, its cuts and time.
struct RootRow {
    families: CutFamilies,
    bound: Option<f64>,
    done: bool,
    subtours: usize,
    combs: usize,
    local: usize,
    seconds: f64,
}

/// The root LP of `tg`'s distance stage under `families`, within `time_limit` seconds.
fn root(tg: &TerminalGraph, families: CutFamilies, bench: &CutsBench) -> Result<RootRow> {
    let tour = compile(tg, StageObjective::Distance, &[], &[]);
    let started = Instant::now();
    let limits = SearchLimits {
        deadline: Until::new(
            Some(started + Duration::from_secs_f64(bench.time_limit)),
            None,
        ),
        node_limit: Some(1),
        memory_limit: Some(bench.memory_limit),
        families,
        ..SearchLimits::default()
    };
    let mut cuts = Vec::new();
    let outcome = branch_and_cut(tg, &tour, &mut cuts, None, &limits)?;
    let done = outcome.root.is_some();
    let bound = outcome.root.map(|r| r.objective).or(outcome.dual_bound);
    let local = cuts.iter().filter(|c| !c.is_unweighted()).count();
    let subtours = cuts
        .iter()
        .filter(|c| c.sets.len() == 1 && c.is_unweighted())
        .count();
    Ok(RootRow {
        families,
        bound,
        done,
        subtours,
        combs: cuts.len() - subtours - local,
        local,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Runs the benchmark; `optima` are the published tour optima by name. Returns the Markdown.
pub fn run_cuts(
    bench: &CutsBench,
    optima: &[(String, f64)],
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    let mut table = String::new();
    for path in &bench.instances {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.clone(),
            source: e,
        })?;
        let graph = crate::io::tsplib::parse(&text, Some(path.clone()))?;
        let start = graph
            .find("1")
            .ok_or_else(|| Error::InvalidGraph(format!("{}: no node 1", path.display())))?;
        let mission = Mission::new(start, start, graph.node_ids().collect());
        let tg = TerminalGraph::cheapest(&graph, &mission, |e| {
            Lex(graph.distance(e), graph.preference(e))
        });
        let optimum = optima.iter().find(|(n, _)| *n == name).map(|o| o.1);
        let mut subtour_bound = None;
        for &families in &bench.families {
            progress(format!("{name}: root with {}", families.name()));
            let row = root(&tg, families, bench)?;
            if families == CutFamilies::SUBTOURS {
                subtour_bound = row.bound.filter(|_| row.done);
            }
            render(
                &mut table,
                &name,
                tg.nodes.len(),
                &row,
                optimum,
                subtour_bound,
            );
        }
    }
    let mut out = String::new();
    writeln!(out, "# Cut families at the root").unwrap();
    writeln!(out).unwrap();
    writeln!(
        out,
        "Generated by `agvplan bench cuts`: the root LP of the reduced engine's branch and cut \
         (closed walk from node 1 through every node, distance; no first tour, so nothing \
         prunes) with subtour elimination alone and with each family added, at most \
         {} s a root. `gap` is to the published tour optimum; `closed` the share of the \
         subtour bound's gap that the families close. A root stopped by the time limit shows \
         the bound its LPs had proven (`done: no`).",
        bench.time_limit
    )
    .unwrap();
    writeln!(out).unwrap();
    writeln!(
        out,
        "| instance | terminals | families | root bound | gap | closed | done | subtour cuts | combs | local cuts | time |"
    )
    .unwrap();
    writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|").unwrap();
    out.push_str(&table);
    Ok(out)
}

/// One row of the table.
fn render(
    out: &mut String,
    name: &str,
    terminals: usize,
    row: &RootRow,
    optimum: Option<f64>,
    subtour_bound: Option<f64>,
) {
    let bound = row.bound.map_or("-".into(), |b| format!("{b:.1}"));
    let gap = match (row.bound, optimum) {
        (Some(b), Some(o)) => format!("{:.3} %", 100.0 * (o - b) / o),
        _ => "-".into(),
    };
    let closed = match (row.bound, optimum, subtour_bound) {
        (Some(b), Some(o), Some(s)) if o > s && row.families != CutFamilies::SUBTOURS => {
            format!("{:.1} %", 100.0 * (b - s) / (o - s))
        }
        _ => "-".into(),
    };
    writeln!(
        out,
        "| {name} | {terminals} | {} | {bound} | {gap} | {closed} | {} | {} | {} | {} | {:.1} s |",
        row.families.name(),
        if row.done { "yes" } else { "no" },
        row.subtours,
        row.combs,
        row.local,
        row.seconds
    )
    .unwrap();
}
