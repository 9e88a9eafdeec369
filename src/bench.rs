//! `agvplan bench`: solve times of the engines on seeded random geometric graphs, as Markdown.

use crate::error::Result;
use crate::graph::generate::{random_geometric, random_nodes};
use crate::graph::Graph;
use crate::mission::Mission;
use crate::planning::{solve, Engine, Objective, SolveReport, SolveSettings, SolveStatus};
use std::fmt::Write;

/// What to run.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    pub sizes: Vec<usize>,
    pub mandatory: Vec<usize>,
    /// Seeded instances per configuration; medians are reported.
    pub repeats: usize,
    /// Time limit per solve, seconds.
    pub time_limit: f64,
    pub seed: u64,
}

/// One measured solve.
#[derive(Debug, Clone)]
struct Sample {
    seconds: f64,
    lp_seconds: f64,
    lp_gap: Option<f64>,
    status: SolveStatus,
    /// `(distance, preference)` of the plan.
    costs: Option<(f64, f64)>,
}

fn sample(report: &SolveReport) -> Sample {
    let lp_seconds: f64 = report
        .stages
        .iter()
        .filter_map(|s| s.lp_seconds)
        .fold(0.0, |a, b| a + b);
    Sample {
        seconds: report.solve_seconds - lp_seconds,
        lp_seconds,
        lp_gap: report.gap(),
        status: report.status,
        costs: report.plan.as_ref().map(|p| (p.distance, p.preference)),
    }
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// The seeded instance `repeat` of a configuration: graph, and mission with `k` mandatory nodes.
pub fn instance(n: usize, k: usize, repeat: usize, seed: u64) -> (Graph, Mission) {
    let graph_seed = seed
        .wrapping_mul(1_000_003)
        .wrapping_add((n * 1000 + repeat) as u64);
    let graph = random_geometric(n, 6.0, 1000.0 * (n as f64 / 100.0).sqrt(), graph_seed);
    let picks = random_nodes(&graph, k + 2, graph_seed ^ 0x5eed);
    let mission = Mission::new(picks[0], picks[1], picks[2..].to_vec());
    (graph, mission)
}

/// Runs the benchmark; `progress` receives one line per solve. Returns the Markdown report.
pub fn run(config: &BenchConfig, progress: &mut dyn FnMut(String)) -> Result<String> {
    let methods: [(&str, Objective, Engine); 7] = [
        ("distance", Objective::Distance, Engine::Full),
        ("distance", Objective::Distance, Engine::ScalarDp),
        ("distance", Objective::Distance, Engine::Dp),
        ("distance", Objective::Distance, Engine::Reduced),
        ("lex eps=0.1", Objective::Lex { eps: 0.1 }, Engine::Full),
        ("lex eps=0.1", Objective::Lex { eps: 0.1 }, Engine::Dp),
        ("lex eps=0.1", Objective::Lex { eps: 0.1 }, Engine::Reduced),
    ];
    // Index of the MILP row each method is compared with.
    let baseline = [0usize, 0, 0, 0, 4, 4, 4];
    let mut rows = String::new();
    let mut mismatches = Vec::new();
    for &n in &config.sizes {
        for &k in &config.mandatory {
            let mut samples: Vec<Vec<Sample>> = vec![Vec::new(); methods.len()];
            for r in 0..config.repeats {
                let (graph, mission) = instance(n, k, r, config.seed);
                for (mi, (name, objective, engine)) in methods.iter().enumerate() {
                    let settings = SolveSettings::default()
                        .objective(*objective)
                        .engine(*engine)
                        .time_limit(Some(config.time_limit))
                        .lp_bound(*engine == Engine::Full);
                    let report = solve(&graph, &mission, &settings)?;
                    let s = sample(&report);
                    progress(format!(
                        "n={n} |M|={k} #{r} {name} {engine:?}: {:?} {:.3} s (LP {:.3} s)",
                        s.status, s.seconds, s.lp_seconds
                    ));
                    samples[mi].push(s);
                }
                // The exact engines must agree wherever the MILP proved its answer.
                for (mi, &bi) in baseline.iter().enumerate() {
                    let (a, b) = (&samples[bi][r], &samples[mi][r]);
                    if a.status != SolveStatus::Optimal || mi == bi {
                        continue;
                    }
                    let same = |x: Option<(f64, f64)>, y: Option<(f64, f64)>| match (x, y) {
                        (Some(x), Some(y)) => {
                            (x.0 - y.0).abs() <= 1e-6 * x.0.max(1.0)
                                && (bi == 0 || (x.1 - y.1).abs() <= 1e-6 * x.1.max(1.0))
                        }
                        _ => false,
                    };
                    if !same(a.costs, b.costs) {
                        mismatches.push(format!(
                            "n={n} |M|={k} #{r} {}: {:?} vs {:?} ({:?})",
                            methods[mi].0, a.costs, b.costs, methods[mi].2
                        ));
                    }
                }
            }
            for (mi, (name, _, engine)) in methods.iter().enumerate() {
                let s = &samples[mi];
                let optimal = s
                    .iter()
                    .filter(|x| x.status == SolveStatus::Optimal)
                    .count();
                let fmt = |x: Option<f64>, unit: &str, scale: f64| {
                    x.map_or("-".to_string(), |v| format!("{:.3}{unit}", v * scale))
                };
                let t = median(s.iter().map(|x| x.seconds).collect());
                let tmax = s.iter().map(|x| x.seconds).fold(f64::NAN, f64::max);
                let lp = median(s.iter().map(|x| x.lp_seconds).collect());
                let gap = median(s.iter().filter_map(|x| x.lp_gap).collect());
                let engine_name = match engine {
                    Engine::Full | Engine::Auto => "MILP, full graph (HiGHS)",
                    Engine::ScalarDp => "DP, lexicographic (Held-Karp)",
                    Engine::Dp => "Pareto DP (terminal reduction)",
                    Engine::Reduced => "tour MILP on Pareto pieces (terminal reduction)",
                };
                // Median over instances of this engine's time over the MILP's.
                let ratio = median(
                    s.iter()
                        .zip(&samples[baseline[mi]])
                        .map(|(x, b)| x.seconds / b.seconds.max(1e-9))
                        .collect(),
                );
                let _ = writeln!(
                    rows,
                    "| {n} | {k} | {name} | {engine_name} | {} | {} | {} | {optimal}/{} | {} | {} |",
                    fmt(t, " s", 1.0),
                    fmt(Some(tmax), " s", 1.0),
                    if mi == baseline[mi] { "1".to_string() } else { ratio.map_or("-".into(), |r| format!("{r:.4}")) },
                    s.len(),
                    if *engine == Engine::Full {
                        fmt(lp, " s", 1.0)
                    } else {
                        "-".into()
                    },
                    if *engine == Engine::Full {
                        fmt(gap, " %", 100.0)
                    } else {
                        "-".into()
                    },
                );
            }
        }
    }
    let mut out = String::new();
    let _ = writeln!(out, "# Solve times\n");
    let _ = writeln!(
        out,
        "Generated by `agvplan bench --sizes {} --mandatory {} --repeats {} --time-limit {} --seed {}` \
         (release build). Seeded random geometric graphs (mean degree 6, side 1 km x sqrt(n/100)), \
         start, end and mandatory nodes drawn at random. Times are wall-clock medians over the \
         instances of a row; the MILP time excludes the LP relaxation, whose time is its own column. \
         `LP gap` is `(optimum - LP bound) / optimum` for the last stage. Every solve has the time \
         limit above; `optimal` counts proven optima.\n",
        join(&config.sizes),
        join(&config.mandatory),
        config.repeats,
        config.time_limit,
        config.seed
    );
    let _ = writeln!(
        out,
        "| nodes | \\|M\\| | objective | engine | median time | max time | time / MILP (median) | optimal | median LP time | median LP gap |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    out.push_str(&rows);
    let _ = writeln!(out);
    if mismatches.is_empty() {
        let _ = writeln!(
            out,
            "Every engine agrees with the MILP on every instance the MILP proved optimal (distance; and preference for lex)."
        );
    } else {
        let _ = writeln!(out, "MISMATCHES with the proven MILP optimum (a bug):");
        for m in mismatches {
            let _ = writeln!(out, "- {m}");
        }
    }
    Ok(out)
}

fn join(v: &[usize]) -> String {
    v.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

/// Times filling every edge's preference from a model on a procedural terrain graph with about
/// `edges` edges: the median and maximum of `repeats` runs (features, prediction, costs).
pub fn bench_prediction(
    model: &dyn crate::learn::Predict,
    model_name: &str,
    edges: usize,
    repeats: usize,
) -> Result<String> {
    use crate::learn::costs::{apply_model, CostKind};
    use crate::terrain::waypoints::WaypointParams;
    use crate::terrain::{build, TerrainSource};
    // A Delaunay graph has about 2.9 edges per waypoint once steep and long edges are dropped.
    let params = WaypointParams {
        waypoints: (edges as f64 / 2.9) as usize,
        seed: 1,
        ..WaypointParams::default()
    };
    let (_, doc) = build(&TerrainSource::Procedural { size: 400 }, &params)?;
    let mut graph = doc.graph;
    let weather = crate::sim::Weather::new(6, 4, 3)?;
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let started = std::time::Instant::now();
        apply_model(&mut graph, model, weather, CostKind::Expected)?;
        times.push(started.elapsed().as_secs_f64());
    }
    let max = times.iter().cloned().fold(0.0, f64::max);
    let med = median(times).expect("at least one run");
    let mut out = String::new();
    let _ = writeln!(out, "# Prediction time\n");
    let _ = writeln!(
        out,
        "Generated by `agvplan bench-predict` (release build): the time to fill every edge's \
         preference (features, prediction, `expected` cost) on a procedural terrain graph, \
         {} runs.\n",
        repeats.max(1)
    );
    let _ = writeln!(
        out,
        "| model | edges | median | max | edges per second (median) |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|");
    let _ = writeln!(
        out,
        "| {model_name} | {} | {:.3} ms | {:.3} ms | {:.2} M |",
        graph.edge_count(),
        med * 1e3,
        max * 1e3,
        graph.edge_count() as f64 / med / 1e6
    );
    Ok(out)
}

/// Configuration of the Pareto-engine benchmark.
#[derive(Debug, Clone)]
pub struct ParetoBenchConfig {
    /// Seeded instances on the 300-node terrain graph.
    pub instances: usize,
    /// Instances on the large procedural graph.
    pub large_instances: usize,
    /// Waypoints of the large procedural graph.
    pub large_waypoints: usize,
    pub seed: u64,
}

fn oracle_graph(mut graph: Graph, weather: crate::sim::Weather) -> Result<Graph> {
    use crate::learn::costs::{apply_oracle, CostKind};
    apply_oracle(
        &mut graph,
        &crate::sim::FailureModel::default(),
        weather,
        CostKind::Expected,
    )?;
    Ok(graph)
}

fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<(T, f64)> {
    let started = std::time::Instant::now();
    let v = f()?;
    Ok((v, started.elapsed().as_secs_f64()))
}

/// Times the Pareto engine on terrain graphs with oracle preferences (weather 6,4,3): `lex`
/// (eps 0.1, every stage) and the full front on `graph` with 10 mandatory nodes, and `lex` on a
/// large procedural graph with 15. Mandatory nodes are drawn uniformly over the graph.
pub fn run_pareto(
    config: &ParetoBenchConfig,
    graph: &Graph,
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    use crate::planning::front::Front;
    use crate::terrain::waypoints::WaypointParams;
    use crate::terrain::{build, TerrainSource};
    let weather = crate::sim::Weather::new(6, 4, 3)?;
    let g300 = oracle_graph(graph.clone(), weather)?;
    let lex_with = |engine| {
        SolveSettings::default()
            .objective(Objective::Lex { eps: 0.1 })
            .engine(engine)
    };
    let mut rows = String::new();
    let mut measure = |name: &str,
                       engine: Engine,
                       g: &Graph,
                       k: usize,
                       count: usize,
                       full_front: bool,
                       progress: &mut dyn FnMut(String)|
     -> Result<()> {
        let lex = lex_with(engine);
        let (mut times, mut sizes) = (Vec::new(), Vec::new());
        for i in 0..count {
            let picks = random_nodes(
                g,
                k + 2,
                config.seed.wrapping_mul(7919).wrapping_add(i as u64),
            );
            let mission = Mission::new(picks[0], picks[1], picks[2..].to_vec());
            let (size, secs) = if full_front {
                timed(|| {
                    let f = Front::compute(g, &mission, crate::planning::front::Bounds::NONE)?;
                    progress(format!(
                        "  reduction {:.4} s, dp {:.4} s, {} pieces",
                        f.reduction_seconds, f.dp_seconds, f.pieces
                    ));
                    Ok(f.points.len())
                })?
            } else {
                timed(|| {
                    let r = solve(g, &mission, &lex)?;
                    assert_eq!(r.status, SolveStatus::Optimal);
                    progress(format!("  reduction {:?} s", r.reduction_seconds));
                    Ok(r.stages.len())
                })?
            };
            progress(format!("{name} #{i}: {secs:.4} s ({size})"));
            times.push(secs);
            sizes.push(size as f64);
        }
        let max = times.iter().cloned().fold(0.0, f64::max);
        let _ = writeln!(
            rows,
            "| {name} | {} | {} | {} | {k} | {count} | {:.1} ms | {:.1} ms | {} |",
            if full_front {
                "dp".to_string()
            } else {
                format!("{engine:?}").to_lowercase()
            },
            g.node_count(),
            g.edge_count(),
            median(times).unwrap_or(f64::NAN) * 1e3,
            max * 1e3,
            if full_front {
                format!("median {} points", median(sizes).unwrap_or(f64::NAN))
            } else {
                "-".into()
            }
        );
        Ok(())
    };
    for engine in [Engine::Dp, Engine::Reduced] {
        measure(
            "lex eps=0.1 (all stages)",
            engine,
            &g300,
            10,
            config.instances,
            false,
            progress,
        )?;
    }
    measure(
        "lex eps=0.1 (all stages)",
        Engine::Reduced,
        &g300,
        30,
        config.instances,
        false,
        progress,
    )?;
    measure(
        "exact Pareto front",
        Engine::Dp,
        &g300,
        10,
        config.instances,
        true,
        progress,
    )?;
    let params = WaypointParams {
        waypoints: config.large_waypoints,
        seed: config.seed,
        ..WaypointParams::default()
    };
    let (_, doc) = build(&TerrainSource::Procedural { size: 600 }, &params)?;
    let large = oracle_graph(doc.graph, weather)?;
    for engine in [Engine::Dp, Engine::Reduced] {
        measure(
            "lex eps=0.1 (all stages)",
            engine,
            &large,
            15,
            config.large_instances,
            false,
            progress,
        )?;
    }
    let replans = replan_rows(&g300, config, progress)?;
    let mut out = String::new();
    let _ = writeln!(out, "# Pareto engine\n");
    let _ = writeln!(
        out,
        "Generated by `agvplan bench-pareto` (release build, seed {}). Preferences are the \
         simulator's expected interventions under weather (6, 4, 3); start, end and mandatory \
         nodes are drawn uniformly over the graph. Times are wall clock per instance, including \
         the terminal reduction; every lex solve is proven optimal and validated.\n",
        config.seed
    );
    let _ = writeln!(
        out,
        "| task | engine | nodes | edges | \\|M\\| | instances | median | max | front |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|");
    out.push_str(&rows);
    out.push_str(&replans);
    Ok(out)
}

/// Replanning on the 300-node graph: plan `lex` (eps 0.1) for a mission with 10 mandatory
/// nodes, drive a third of the walk, block the next edge the plan takes and add a mandatory
/// node; replan with the searches kept from the first plan, and from scratch, and check both
/// give the same costs.
fn replan_rows(
    g: &Graph,
    config: &ParetoBenchConfig,
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    use crate::planning::replan::{Changes, ReplanRequest, Replanner};
    let settings = SolveSettings::default().objective(Objective::Lex { eps: 0.1 });
    let label = |v: crate::graph::NodeId| g.label(v).to_string();
    let (mut kept, mut fresh, mut ratios, mut reused) = (vec![], vec![], vec![], vec![]);
    for i in 0..config.instances {
        let picks = random_nodes(
            g,
            13,
            config.seed.wrapping_mul(104_729).wrapping_add(i as u64),
        );
        let mission = Mission::new(picks[0], picks[1], picks[2..12].to_vec());
        let mut planner = Replanner::new(g.clone(), &settings)?;
        let first = planner.plan(&mission)?;
        let walk = first.plan.expect("connected terrain graph").walk;
        let at = walk.len() / 3;
        let request = ReplanRequest {
            current: label(walk[at]),
            end: label(mission.end),
            mandatory: mission.mandatory.iter().map(|&v| label(v)).collect(),
            visited: walk[..=at].iter().map(|&v| label(v)).collect(),
            changes: Changes {
                blocked: vec![(label(walk[at]), label(walk[at + 1]))],
                recost: vec![],
                new_mandatory: vec![label(picks[12])],
            },
        };
        let (changed_mission, with_cache) = planner.replan(&request)?;
        let (scratch, secs) = timed(|| solve(planner.graph(), &changed_mission, &settings))?;
        let costs =
            |r: &crate::planning::SolveReport| r.plan.as_ref().map(|p| (p.distance, p.preference));
        if with_cache.status != SolveStatus::Optimal || costs(&with_cache) != costs(&scratch) {
            return Err(crate::Error::Solver(format!(
                "replan #{i}: with kept searches {:?} {:?}, from scratch {:?} {:?}",
                with_cache.status,
                costs(&with_cache),
                scratch.status,
                costs(&scratch)
            )));
        }
        progress(format!(
            "replan #{i}: {:.4} s with kept searches ({:?} reused), {secs:.4} s from scratch",
            with_cache.solve_seconds, with_cache.reused_searches
        ));
        ratios.push(with_cache.solve_seconds / secs.max(1e-9));
        kept.push(with_cache.solve_seconds);
        fresh.push(secs);
        reused.push(with_cache.reused_searches.unwrap_or(0) as f64);
    }
    let ms = |v: Vec<f64>| median(v).unwrap_or(f64::NAN) * 1e3;
    let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max) * 1e3;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| replan, searches kept | dp | {} | {} | 10+1 | {} | {:.1} ms | {:.1} ms | median {} of 11 searches reused |",
        g.node_count(),
        g.edge_count(),
        config.instances,
        ms(kept.clone()),
        max(&kept),
        median(reused).unwrap_or(f64::NAN)
    );
    let _ = writeln!(
        out,
        "| replan, from scratch | dp | {} | {} | 10+1 | {} | {:.1} ms | {:.1} ms | kept / scratch: median {:.2} |",
        g.node_count(),
        g.edge_count(),
        config.instances,
        ms(fresh.clone()),
        max(&fresh),
        median(ratios).unwrap_or(f64::NAN)
    );
    Ok(out)
}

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

/// Closed walks through every node of each TSPLIB instance (`s = d = 1`), with a time limit per
/// instance, against the published tour optimum (a closed walk can be shorter where the
/// triangle inequality fails).
pub fn run_tsplib(
    dir: &std::path::Path,
    settings: &SolveSettings,
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    use crate::mission::{MandatorySpec, Mission};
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
    let mut rows = String::new();
    for name in names {
        let graph = crate::io::read_graph(&dir.join(format!("{name}.tsp")), None)?;
        let mission = Mission::from_labels(&graph, "1", "1", &MandatorySpec::All)?;
        let report = solve(&graph, &mission, settings)?;
        let optimum = TSPLIB_OPTIMA.iter().find(|(n, _)| *n == name).map(|x| x.1);
        let d = report.plan.as_ref().map(|p| p.distance);
        let verdict = match (report.status, d, optimum) {
            (SolveStatus::Optimal, Some(d), Some(o)) if d == o => "= tour optimum".to_string(),
            (SolveStatus::Optimal, Some(d), Some(o)) if d < o => {
                format!("{:.0} below the tour optimum (revisits pay)", o - d)
            }
            (SolveStatus::Optimal, Some(_), Some(_)) => "ABOVE the tour optimum: a bug".to_string(),
            (SolveStatus::TimeLimit, _, _) => "time limit: not proven".to_string(),
            _ => "-".to_string(),
        };
        progress(format!(
            "{name}: {:?} {d:?} in {:.2} s",
            report.status, report.solve_seconds
        ));
        let bc_nodes: Option<usize> = report
            .stages
            .iter()
            .filter_map(|s| s.nodes)
            .reduce(|a, b| a + b);
        let _ = writeln!(
            rows,
            "| {name} | {} | {} | {:?} | {} | {} | {:.2} s | {} | {verdict} |",
            graph.node_count(),
            format!("{:?}", report.engine).to_lowercase(),
            report.status,
            d.map_or("-".into(), |d| format!("{d:.0}")),
            optimum.map_or("-".into(), |o| format!("{o:.0}")),
            report.solve_seconds,
            bc_nodes.map_or("-".into(), |n| n.to_string())
        );
    }
    let mut out = String::from("# TSPLIB closed walks\n\n");
    let _ = writeln!(
        out,
        "Generated by `agvplan bench-tsplib` (release build): start = end = node 1, every node \
         mandatory, engine {:?} (auto: dp up to 16 targets, reduced above), connectivity {:?}, \
         time limit {:?} s per instance.\n",
        settings.engine, settings.connectivity, settings.time_limit
    );
    out.push_str("| instance | nodes | engine | status | closed walk | tour optimum | time | branch-and-cut nodes | |\n|---|---|---|---|---|---|---|---|---|\n");
    out.push_str(&rows);
    Ok(out)
}
