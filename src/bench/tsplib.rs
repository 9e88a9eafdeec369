//! `agvplan bench tsplib`: closed walks through every node of each TSPLIB instance.

use crate::error::Result;
use crate::planning::{solve, LpBound, SolveSettings, SolveStatus};
use std::fmt::Write;

/// Published optimal tour lengths of the TSPLIB95 instances shipped in `instances/tsplib/`.
pub const TSPLIB_OPTIMA: [(&str, f64); 20] = [
    ("att48", 10628.0),
    ("bayg29", 1610.0),
    ("bays29", 2020.0),
    ("berlin52", 7542.0),
    ("brazil58", 25395.0),
    ("burma14", 3323.0),
    ("dantzig42", 699.0),
    ("eil51", 426.0),
    ("eil76", 538.0),
    ("fri26", 937.0),
    ("gr17", 2085.0),
    ("gr21", 2707.0),
    ("gr24", 1272.0),
    ("gr48", 5046.0),
    ("hk48", 11461.0),
    ("pr76", 108159.0),
    ("st70", 675.0),
    ("swiss42", 1273.0),
    ("ulysses16", 6859.0),
    ("ulysses22", 7013.0),
];

/// Which instances `run_tsplib` solves, and with what time limits.
#[derive(Debug, Clone)]
pub struct TsplibBench {
    /// Instances with more nodes are skipped.
    pub max_nodes: usize,
    /// Instances up to this many nodes get `small_time_limit`, larger ones `large_time_limit`.
    pub small_nodes: usize,
    /// Seconds per instance of at most `small_nodes` nodes.
    pub small_time_limit: f64,
    /// Seconds per larger instance.
    pub large_time_limit: f64,
    /// Whether each proven instance is solved again with `--lp-bound never` (the `engine
    /// only` column); off for long runs of large instances, where it doubles the time.
    pub engine_pass: bool,
}

impl Default for TsplibBench {
    /// Issue 13's targets: every instance up to 200 nodes in 20 s, all up to 442 in 300 s.
    fn default() -> Self {
        Self {
            max_nodes: 442,
            small_nodes: 200,
            small_time_limit: 20.0,
            large_time_limit: 300.0,
            engine_pass: true,
        }
    }
}

/// Published tour optima: `optima.txt` in `dir` (`name<TAB>length` lines, `#` comments) if it
/// is there, else [`TSPLIB_OPTIMA`].
pub fn published_optima(dir: &std::path::Path) -> Result<Vec<(String, f64)>> {
    let path = dir.join("optima.txt");
    if !path.exists() {
        return Ok(TSPLIB_OPTIMA
            .iter()
            .map(|(n, o)| (n.to_string(), *o))
            .collect());
    }
    let text = std::fs::read_to_string(&path).map_err(|e| crate::Error::Io {
        path: path.clone(),
        source: e,
    })?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut fields = line.split_whitespace();
        let parsed = match (fields.next(), fields.next().map(str::parse::<f64>)) {
            (Some(name), Some(Ok(v))) if v.is_finite() => Some((name.to_string(), v)),
            _ => None,
        };
        let Some(entry) = parsed else {
            return Err(crate::Error::parse(
                crate::error::Location::new(Some(path.clone()), Some(i + 1)),
                format!("expected `name<TAB>length`, got '{line}'"),
            ));
        };
        out.push(entry);
    }
    Ok(out)
}

/// Closed walks through every node of each TSPLIB instance (`s = d = 1`), with a time limit per
/// instance by its size, against the published tour optimum (a closed walk can be shorter
/// where the triangle inequality fails). `settings`' time limit is replaced by `bench`'s.
pub fn run_tsplib(
    dir: &std::path::Path,
    settings: &SolveSettings,
    bench: &TsplibBench,
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    use crate::mission::{MandatorySpec, Mission};
    let optima = published_optima(dir)?;
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| crate::Error::Io {
            path: dir.to_path_buf(),
            source: e,
        })?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "tsp"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    names.sort();
    let mut instances = Vec::new();
    for name in names {
        let path = dir.join(format!("{name}.tsp"));
        let graph = crate::io::read_graph(&path, None)?;
        let text = std::fs::read_to_string(&path).map_err(|e| crate::Error::Io {
            path: path.clone(),
            source: e,
        })?;
        // The instance's own problem: a tour, or with one fixed edge (a, b) a Hamiltonian
        // path from a to b (its published optimum is the path's).
        let ends = match crate::io::tsplib::fixed_edges(&text).as_slice() {
            [] => ("1".to_string(), "1".to_string()),
            [(a, b)] => (a.clone(), b.clone()),
            more => {
                return Err(crate::Error::parse(
                    crate::error::Location::new(Some(path.clone()), None),
                    format!(
                        "{} fixed edges: only one (a Hamiltonian path) has a walk equivalent",
                        more.len()
                    ),
                ))
            }
        };
        if graph.node_count() <= bench.max_nodes {
            instances.push((name, graph, ends));
        }
    }
    instances.sort_by(|a, b| a.1.node_count().cmp(&b.1.node_count()).then(a.0.cmp(&b.0)));
    let mut rows = String::new();
    let (mut proven_small, mut small, mut proven, mut within) = (0, 0, 0, 0);
    // Seconds of the proven instances, default and engine only; the worst ratio.
    let (mut totals, mut worst) = ((0.0, 0.0), 0.0f64);
    for (name, graph, (start, end)) in &instances {
        let n = graph.node_count();
        let limit = if n <= bench.small_nodes {
            small += 1;
            bench.small_time_limit
        } else {
            bench.large_time_limit
        };
        let mission = Mission::from_labels(graph, start, end, &MandatorySpec::All)?;
        let started = std::time::Instant::now();
        let report = solve(graph, &mission, &(*settings).time_limit(Some(limit)))?;
        let seconds = started.elapsed().as_secs_f64();
        // The same solve without the clarabel bound beside the search, so that the default's
        // cost shows (issue 27). An unproven solve ran to its limit either way: not repeated.
        let engine_only = if report.status == SolveStatus::Optimal && bench.engine_pass {
            let started = std::time::Instant::now();
            let never = (*settings).time_limit(Some(limit)).lp_bound(LpBound::Never);
            let alone = solve(graph, &mission, &never)?;
            let engine = started.elapsed().as_secs_f64();
            totals.0 += seconds;
            totals.1 += engine;
            worst = worst.max(seconds / engine.max(1e-9));
            match alone.status {
                SolveStatus::Optimal => format!("{engine:.2} s"),
                // Near the limit the engine alone may not prove it: say so.
                other => format!("{engine:.2} s ({other:?})"),
            }
        } else if bench.engine_pass {
            "-".to_string()
        } else {
            "not run".to_string()
        };
        let optimum = optima.iter().find(|(o, _)| o == name).map(|x| x.1);
        let d = report.plan.as_ref().map(|p| p.distance);
        let optimal = report.status == SolveStatus::Optimal;
        if optimal {
            proven += 1;
            if n <= bench.small_nodes {
                proven_small += 1;
            }
            if seconds <= limit {
                within += 1;
            }
        }
        let verdict = match (report.status, d, optimum) {
            (SolveStatus::Optimal, Some(d), Some(o)) if d == o => "= tour optimum".to_string(),
            (SolveStatus::Optimal, Some(d), Some(o)) if d < o => {
                format!("{:.0} below the tour optimum (revisits pay)", o - d)
            }
            (SolveStatus::Optimal, Some(_), Some(_)) => "ABOVE the tour optimum: a bug".to_string(),
            (SolveStatus::TimeLimit, Some(_), _) => "time limit: best walk, not proven".to_string(),
            (SolveStatus::TimeLimit, None, _) => "time limit: no walk".to_string(),
            (SolveStatus::MemoryLimit, Some(_), _) => {
                "memory limit: best walk, not proven".to_string()
            }
            (SolveStatus::MemoryLimit, None, _) => "memory limit: no walk".to_string(),
            _ => "-".to_string(),
        };
        // The proven gap of the last stage: its best walk against its dual bound.
        let proven_gap = report.stages.iter().rev().find_map(|s| s.mip_gap);
        let gap = match (proven_gap, optimal) {
            (_, true) => "0".to_string(),
            (Some(g), false) => percent(g),
            (None, false) => "-".to_string(),
        };
        let lower_bound = match (optimal, d) {
            (true, Some(d)) => format!("{d:.0}"),
            _ => report
                .stages
                .iter()
                .rev()
                .find_map(|s| s.dual_bound)
                .map_or("-".into(), |b| format!("{b:.1}")),
        };
        progress(format!(
            "{name} ({n}): {:?} {d:?} in {seconds:.2} s",
            report.status
        ));
        let bc_nodes: Option<usize> = report
            .stages
            .iter()
            .filter_map(|s| s.nodes)
            .reduce(|a, b| a + b);
        let _ = writeln!(
            rows,
            "| {} | {n} | {} | {:?} | {} | {lower_bound} | {gap} | {} | {limit:.0} s | {seconds:.2} s | {engine_only} | {} | {verdict} |",
            // A file name from the user's folder.
            crate::plot::escape::markdown_cell(name),
            format!("{:?}", report.engine).to_lowercase(),
            report.status,
            d.map_or("-".into(), |d| format!("{d:.0}")),
            optimum.map_or("-".into(), |o| format!("{o:.0}")),
            bc_nodes.map_or("-".into(), |n| n.to_string())
        );
    }
    let mut out = String::from("## TSPLIB closed walks\n\n");
    // Without small instances (--small-nodes 0) one limit applies to all.
    let (limits, small_part) = if bench.small_nodes == 0 {
        (
            format!("time limit {:.0} s per instance", bench.large_time_limit),
            String::new(),
        )
    } else {
        (
            format!(
                "time limit {:.0} s per instance up to {} nodes, {:.0} s above",
                bench.small_time_limit, bench.small_nodes, bench.large_time_limit
            ),
            format!(
                "{proven_small} of {small} instances up to {} nodes, ",
                bench.small_nodes
            ),
        )
    };
    let comparison = if bench.engine_pass {
        format!(
            " Default against engine only, over the proven instances: {:.1} s and {:.1} s in all \
             ({:.2}x), at most {:.2}x on one instance.",
            totals.0,
            totals.1,
            totals.0 / totals.1.max(1e-9),
            worst
        )
    } else {
        String::new()
    };
    let engine_note = if bench.engine_pass {
        ""
    } else {
        " (not run this time: `--no-engine-pass`)"
    };
    let _ = writeln!(
        out,
        "Generated by `agvplan bench tsplib` (release build) on the instances of `{}` with at most {} nodes: \
         start = end = node 1 (an instance with one fixed edge `(a, b)`, linhp318: from a to b, its problem being \
         the Hamiltonian path), every node mandatory, engine {:?} (auto: dp up to 16 targets, reduced above), \
         connectivity {:?}; {limits}. Time is the whole \
         solve, wall clock, of the default command (the LP bound `auto`); `engine only` is the same solve with \
         `--lp-bound never`, run right after (proven instances only: an unproven one runs to its limit either \
         way){engine_note}. `lower bound` is the search's proven bound (the walk when optimal), `gap` the proven relative gap of the best walk \
         to it (0 when optimal; two significant digits below 0.1 %). The tour \
         optimum is the published one (`optima.txt`; for linhp318 the path's); a walk may be shorter, never longer.\n\n\
         Proven optimal: {small_part}{proven} of {} in all \
         ({within} within their limit).{comparison}\n",
        dir.display(),
        bench.max_nodes,
        settings.engine,
        settings.connectivity,
        instances.len(),
    );
    out.push_str("| instance | nodes | engine | status | closed walk | lower bound | gap | tour optimum | limit | time | engine only | branch-and-cut nodes | |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    out.push_str(&rows);
    Ok(out)
}

/// A relative gap as a percentage: two decimals from 0.1 %, two significant digits below (so
/// that a gap of 0.003 % does not read as 0.00 %).
fn percent(gap: f64) -> String {
    let p = 100.0 * gap;
    if p >= 0.1 || p <= 0.0 {
        return format!("{p:.2} %");
    }
    let decimals = (1.0 - p.log10().floor()) as usize;
    format!("{p:.decimals$} %")
}

/// Replaces the section of `markdown` that starts with the line `heading` (up to the next
/// heading of the same or a higher level) by `section`, or appends it.
pub fn replace_section(markdown: &str, heading: &str, section: &str) -> String {
    let level = heading.chars().take_while(|&c| c == '#').count();
    let ends_section = |line: &str| {
        let l = line.chars().take_while(|&c| c == '#').count();
        l > 0 && l <= level && line[l..].starts_with(' ')
    };
    let lines: Vec<&str> = markdown.lines().collect();
    let Some(start) = lines.iter().position(|l| l.trim_end() == heading) else {
        let mut out = markdown.trim_end().to_string();
        out.push_str("\n\n");
        out.push_str(section);
        return out;
    };
    let end = lines[start + 1..]
        .iter()
        .position(|l| ends_section(l))
        .map_or(lines.len(), |i| start + 1 + i);
    let mut out = lines[..start].join("\n");
    out.push('\n');
    out.push_str(section.trim_end());
    out.push('\n');
    if end < lines.len() {
        out.push('\n');
        out.push_str(&lines[end..].join("\n"));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{percent, replace_section};

    #[test]
    fn small_gaps_keep_two_significant_digits() {
        assert_eq!(percent(0.0289), "2.89 %");
        assert_eq!(percent(0.001), "0.10 %");
        assert_eq!(percent(0.00049), "0.049 %");
        assert_eq!(percent(0.0000312), "0.0031 %");
        assert_eq!(percent(0.0), "0.00 %");
    }

    #[test]
    fn a_section_is_replaced_up_to_the_next_heading_of_its_level() {
        let md = "# A\n\ntext\n\n## T\n\nold\n### sub\nold too\n\n## U\n\nkept\n";
        let out = replace_section(md, "## T", "## T\n\nnew\n");
        assert_eq!(out, "# A\n\ntext\n\n## T\n\nnew\n\n## U\n\nkept\n");
        let appended = replace_section("# A\n", "## T", "## T\n\nnew\n");
        assert_eq!(appended, "# A\n\n## T\n\nnew\n");
    }
}
