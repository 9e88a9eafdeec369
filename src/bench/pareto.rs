//! `agvplan bench pareto`: the Pareto engine's targets on terrain graphs (lex, the exact
//! front, a 10,000-waypoint graph, replanning with kept searches).

use super::{median, timed};
use crate::error::Result;
use crate::graph::generate::random_nodes;
use crate::graph::Graph;
use crate::mission::Mission;
use crate::planning::{solve, Engine, Objective, SolveSettings, SolveStatus};
use std::fmt::Write;

/// Configuration of the Pareto-engine benchmark.
#[derive(Debug, Clone)]
pub struct ParetoBenchConfig {
    /// Seeded instances on the 300-node terrain graph.
    pub instances: usize,
    /// Instances on the large procedural graph.
    pub large_instances: usize,
    /// Waypoints of the large procedural graph.
    pub large_waypoints: usize,
    /// Seed of the missions.
    pub seed: u64,
}

impl Default for ParetoBenchConfig {
    /// 50 instances, 10 on a 10,000-waypoint graph, seed 1.
    fn default() -> Self {
        Self {
            instances: 50,
            large_instances: 10,
            large_waypoints: 10_000,
            seed: 1,
        }
    }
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

/// Times the Pareto engine on terrain graphs with oracle preferences (weather 6,4,3): `lex`
/// (eps 0.1, every stage) and the full front on `graph` with 10 mandatory nodes, and `lex` on a
/// large procedural graph with 15. Mandatory nodes are drawn uniformly over the graph.
pub fn run_pareto(
    config: &ParetoBenchConfig,
    graph: &Graph,
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    use crate::planning::{pareto_front_by, FrontMethod};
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
                    let f = pareto_front_by(g, &mission, FrontMethod::Dp)?;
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
        "Generated by `agvplan bench pareto` (release build, seed {}). Preferences are the \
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
            return Err(crate::Error::Internal(format!(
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
