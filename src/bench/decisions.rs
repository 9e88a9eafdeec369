//! `agvplan bench decisions`: the decision-focused learners' oracle, timed. Each decision
//! instance ([`crate::experiments::decision_sim`], drawn as the benchmark's missions are) is
//! solved at the +30 % budget with its observed costs, once on one thread and once across
//! every core (rayon), a few rounds each; the figure is decisions solved a second, the
//! issue's target 1,000 a second on 2 cores.

use super::{median, timed};
use crate::error::Result;
use crate::learn::decision::{problems_of, DecisionProblem};
use crate::learn::decision_data::DecisionSet;
use rayon::prelude::*;
use std::fmt::Write;

/// Timed rounds of each case.
pub const DEFAULT_ROUNDS: usize = 5;

/// One set of decisions to time: its name and instances.
pub struct DecisionCase<'a> {
    /// The row's name (e.g. `same-map (jacksboro)`).
    pub name: String,
    /// The instances.
    pub set: &'a DecisionSet,
}

/// The problems of `set` at `budget`.
fn problems(set: &DecisionSet, budget: f64) -> Result<Vec<(DecisionProblem, &[f64])>> {
    let problems = problems_of(set, budget)?;
    Ok(problems
        .into_iter()
        .zip(&set.instances)
        .map(|(p, i)| (p, i.observed.as_slice()))
        .collect())
}

/// Seconds of the median of `rounds` runs of solving every problem on `threads` threads
/// (a pool of its own: a decision's own searches are parallel too, so one thread means one).
fn round_seconds(
    problems: &[(DecisionProblem, &[f64])],
    rounds: usize,
    threads: usize,
) -> Result<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| crate::error::Error::Internal(format!("a thread pool: {e}")))?;
    let mut times = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let ((), secs) = pool.install(|| {
            timed(|| {
                problems
                    .par_iter()
                    .try_for_each(|(p, c)| p.solve(c).map(|_| ()))
            })
        })?;
        times.push(secs);
    }
    Ok(median(times).unwrap_or(f64::NAN))
}

/// The Markdown table of `cases` at `budget`, `rounds` timed rounds each.
pub fn bench_decisions(cases: &[DecisionCase], budget: f64, rounds: usize) -> Result<String> {
    let threads = rayon::current_num_threads();
    let mut out = format!(
        "# The decision oracle: budget decisions solved a second\n\n\
         Each decision instance solved at the +{:.0} % distance budget with its observed costs \
         (the exact Pareto DP within the cap, the least-cost walk validated), median of {rounds} \
         rounds; on a pool of one thread, then of {threads} (rayon; a decision's own searches \
         run on the same pool). Target (issue 41): 1,000 \
         decisions a second on 2 cores.\n\n\
         | decisions | instances | maps | ms a decision (1 thread) | decisions a second (1 thread) | decisions a second ({threads} threads) |\n\
         |---|---|---|---|---|---|\n",
        100.0 * budget
    );
    for case in cases {
        let problems = problems(case.set, budget)?;
        let n = problems.len() as f64;
        let serial = round_seconds(&problems, rounds, 1)?;
        let parallel = round_seconds(&problems, rounds, threads)?;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.3} | {:.0} | {:.0} |",
            case.name,
            problems.len(),
            case.set.maps.len(),
            1000.0 * serial / n,
            n / serial,
            n / parallel
        );
    }
    Ok(out)
}
