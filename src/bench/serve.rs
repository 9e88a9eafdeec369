//! `agvplan bench serve`: `agvplan serve` under load on loopback. A server in this process
//! (the default pool, one solve a core; the queue holds every client, so that a level
//! measures solves rather than refusals, which `tests/serve_load.rs` checks), and 1, 4 and 16 clients
//! sending the shipped benchmark missions (`instances/benchmarks/instances.json`, the README's
//! learner and objective) one after another as fast as they are answered; then the exact
//! Pareto front of the same missions. Throughput and latency percentiles a level.
//!
//! Clients and server share the machine's cores, as a planner's browser and its server on one
//! laptop would. Each request opens its own connection (`Connection: close`), the way the page
//! talks to the server.

use crate::error::{Error, Result};
use crate::experiments::benchmark::Benchmark;
use crate::serve::{serve, ServeConfig};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::time::{Duration, Instant};

/// What to measure.
#[derive(Debug, Clone)]
pub struct ServeBenchConfig {
    /// Concurrent clients of each level.
    pub clients: Vec<usize>,
    /// Plan requests a level.
    pub plans: usize,
    /// Front requests a level.
    pub fronts: usize,
    /// The benchmark missions.
    pub benchmark: std::path::PathBuf,
}

impl Default for ServeBenchConfig {
    fn default() -> Self {
        Self {
            clients: vec![1, 4, 16],
            plans: 2000,
            fronts: 200,
            benchmark: "instances/benchmarks/instances.json".into(),
        }
    }
}

/// The targets of issue 40: plans a second and p99 at 4 clients, and the front's p99.
const PLANS_PER_SECOND: f64 = 200.0;
const PLAN_P99_MS: f64 = 50.0;
const FRONT_P99_MS: f64 = 300.0;
const HOSTILE_P99_MS: f64 = 100.0;
const TARGET_CLIENTS: usize = 4;

/// One level's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// `plan` or `front`.
    pub kind: &'static str,
    /// Concurrent clients.
    pub clients: usize,
    /// Requests answered 200.
    pub ok: usize,
    /// Requests answered 503 (busy).
    pub busy: usize,
    /// Any other answer.
    pub failed: usize,
    /// Wall seconds of the level.
    pub seconds: f64,
    /// Latencies of the 200 answers, milliseconds, sorted.
    pub latencies_ms: Vec<f64>,
}

impl Level {
    /// Answered requests a second.
    pub fn throughput(&self) -> f64 {
        self.ok as f64 / self.seconds.max(1e-9)
    }
    /// The `q` quantile of the latencies (nearest rank), ms.
    pub fn quantile(&self, q: f64) -> f64 {
        let n = self.latencies_ms.len();
        if n == 0 {
            return f64::NAN;
        }
        let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
        self.latencies_ms[rank - 1]
    }
}

/// One HTTP/1.1 exchange on a fresh connection: the status and the body.
pub fn exchange(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> Result<(u16, Vec<u8>)> {
    let io = |e: std::io::Error| Error::Io {
        path: addr.to_string().into(),
        source: e,
    };
    let mut s = TcpStream::connect(addr).map_err(io)?;
    s.set_read_timeout(Some(Duration::from_secs(120)))
        .map_err(io)?;
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).map_err(io)?;
    s.write_all(body).map_err(io)?;
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).map_err(io)?;
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .ok_or_else(|| Error::Internal("an HTTP answer without a head".into()))?;
    let status = std::str::from_utf8(&raw[..split])
        .ok()
        .and_then(|h| h.split(' ').nth(1))
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    Ok((status, raw[split + 4..].to_vec()))
}

/// The plan requests of the benchmark's missions (the README's learner and objective).
pub fn mission_requests(benchmark: &Path) -> Result<Vec<Value>> {
    let b = Benchmark::load(benchmark)?;
    Ok(b.instances
        .iter()
        .map(|i| {
            json!({"graph": "jacksboro", "start": i.start, "end": i.end, "mandatory": i.mandatory,
                   "objective": "lex", "eps": 0.1, "model": "model-mlp",
                   "weather": [i.weather.rain, i.weather.fog, i.weather.wind]})
        })
        .collect())
}

/// Hostile requests (path, body): malformed, too deep, too large, a path for a name, markup
/// for a label, weather out of range, a mandatory set larger than the graph, a replan without
/// its vehicle. Each must get a 4xx with agvplan's message.
pub fn hostile_requests() -> Vec<(String, Vec<u8>)> {
    let deep = format!("{}{}", "[".repeat(200), "]".repeat(200));
    let many: Vec<String> = (0..5000).map(|i| format!("x{i}")).collect();
    let plan = |v: Value| v.to_string().into_bytes();
    vec![
        // A body cut off in the middle.
        (
            "/api/plan".into(),
            plan(json!({"graph": "jacksboro"}))[..10].to_vec(),
        ),
        ("/api/plan".into(), deep.into_bytes()),
        ("/api/plan".into(), vec![b' '; (1 << 20) + 10]),
        (
            "/api/plan".into(),
            plan(json!({"graph": "../etc/passwd", "start": "w0", "end": "w1"})),
        ),
        (
            "/api/plan".into(),
            plan(json!({"graph": "jacksboro", "start": "<script>alert(1)</script>", "end": "w1"})),
        ),
        (
            "/api/plan".into(),
            plan(
                json!({"graph": "jacksboro", "start": "w0", "end": "w1", "model": "model-mlp", "weather": [1e300, 0, 0]}),
            ),
        ),
        (
            "/api/front".into(),
            plan(json!({"graph": "jacksboro", "start": "w0", "end": "w1", "mandatory": many})),
        ),
        (
            "/api/replan".into(),
            plan(json!({"graph": "jacksboro", "start": "w0", "end": "w1", "block": ["w0"]})),
        ),
    ]
}

/// `requests` requests by `clients` clients, each taking the next (path, body) in turn;
/// `answered` says which statuses count as answers.
fn level(
    addr: SocketAddr,
    kind: &'static str,
    bodies: &[(String, Vec<u8>)],
    answered: fn(u16) -> bool,
    clients: usize,
    requests: usize,
) -> Result<Level> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let started = Instant::now();
    let answers: Vec<Vec<(u16, f64)>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..clients)
            .map(|_| {
                scope.spawn(|| -> Result<Vec<(u16, f64)>> {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= requests {
                            return Ok(mine);
                        }
                        let (path, body) = &bodies[i % bodies.len()];
                        let sent = Instant::now();
                        // Past 1 MiB the server may answer 413 and close before the body is
                        // all sent: the failed write is that refusal.
                        let status = match exchange(addr, "POST", path, body) {
                            Err(_) if body.len() > crate::serve::MAX_BODY => 413,
                            other => other?.0,
                        };
                        mine.push((status, sent.elapsed().as_secs_f64() * 1e3));
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("a client thread"))
            .collect::<Result<Vec<_>>>()
    })?;
    let seconds = started.elapsed().as_secs_f64();
    let all: Vec<(u16, f64)> = answers.into_iter().flatten().collect();
    let mut latencies_ms: Vec<f64> = all.iter().filter(|a| answered(a.0)).map(|a| a.1).collect();
    latencies_ms.sort_by(f64::total_cmp);
    Ok(Level {
        kind,
        clients,
        ok: latencies_ms.len(),
        busy: all.iter().filter(|a| a.0 == 503).count(),
        failed: all.iter().filter(|a| !answered(a.0) && a.0 != 503).count(),
        seconds,
        latencies_ms,
    })
}

/// Runs the benchmark against a server on `graphs` and `models`; the Markdown report.
pub fn run_serve(
    config: &ServeBenchConfig,
    graphs: &Path,
    models: &Path,
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    let defaults = ServeConfig::default();
    let most = config.clients.iter().copied().max().unwrap_or(1);
    let server = ServeConfig {
        graphs: graphs.to_path_buf(),
        models: models.to_path_buf(),
        bind: SocketAddr::from(([127, 0, 0, 1], 0)),
        queue: defaults.queue.max(most),
        ..defaults
    };
    let (pool, queue) = (server.max_concurrent, server.queue);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || serve(server, |a| tx.send(a).unwrap_or(())));
    let addr = rx
        .recv_timeout(Duration::from_secs(30))
        .map_err(|_| Error::Internal("the server did not start".into()))?;
    let missions = mission_requests(&config.benchmark)?;
    let on = |path: &str| -> Vec<(String, Vec<u8>)> {
        missions
            .iter()
            .map(|v| (path.to_string(), v.to_string().into_bytes()))
            .collect()
    };
    let (plans, fronts, hostile) = (on("/api/plan"), on("/api/front"), hostile_requests());
    // Warm: the catalog reads the graph and the model on first use.
    for (plan, front) in plans.iter().zip(&fronts).take(4) {
        exchange(addr, "POST", &plan.0, &plan.1)?;
        exchange(addr, "POST", &front.0, &front.1)?;
    }
    let ok: fn(u16) -> bool = |s| s == 200;
    let refused: fn(u16) -> bool = |s| (400..500).contains(&s);
    let mut levels = Vec::new();
    for &clients in &config.clients {
        for (kind, bodies, answered, n) in [
            ("plan", &plans, ok, config.plans),
            ("front", &fronts, ok, config.fronts),
            ("hostile", &hostile, refused, config.fronts),
        ] {
            let l = level(addr, kind, bodies, answered, clients, n)?;
            progress(format!(
                "{kind} x {clients} clients: {:.0}/s, p50 {:.1} ms, p99 {:.1} ms ({} busy, {} failed)",
                l.throughput(),
                l.quantile(0.5),
                l.quantile(0.99),
                l.busy,
                l.failed
            ));
            levels.push(l);
        }
    }
    Ok(report(&levels, config, pool, queue, missions.len()))
}

fn report(
    levels: &[Level],
    config: &ServeBenchConfig,
    pool: usize,
    queue: usize,
    missions: usize,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# agvplan serve under load\n");
    let _ = writeln!(
        s,
        "Generated by `agvplan bench serve` (release build): a server in the same process on loopback (pool {pool} solves, queue {queue}: room for every client), and concurrent clients on the same {} cores, each sending the next request as soon as its last is answered, a fresh connection each (`Connection: close`). Requests: the {missions} benchmark missions of `{}` in turn, lex with eps 0.1 on `model-mlp` under each mission's weather (`plan`: `POST /api/plan`; `front`: `POST /api/front`, the exact Pareto front); `hostile`: the {} hostile requests of `bench::serve::hostile_requests` in turn (malformed, too deep, over 1 MiB, a path for a name, markup for a label, weather out of range, a mandatory set larger than the graph, a replan without its vehicle), answered when refused with a 4xx. Latency: from connecting to the last byte of the answer. `busy`: answered 503 (the pool and queue full); `failed`: any other status.\n",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        config.benchmark.display(),
        hostile_requests().len()
    );
    let _ = writeln!(
        s,
        "| request | clients | answered | busy | failed | per second | p50 ms | p99 ms | max ms |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for l in levels {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.0} | {:.2} | {:.2} | {:.2} |",
            l.kind,
            l.clients,
            l.ok,
            l.busy,
            l.failed,
            l.throughput(),
            l.quantile(0.5),
            l.quantile(0.99),
            l.latencies_ms.last().copied().unwrap_or(f64::NAN)
        );
    }
    let at = |kind: &str| {
        levels
            .iter()
            .find(|l| l.kind == kind && l.clients == TARGET_CLIENTS)
    };
    let _ = writeln!(s, "\nTargets (issue 40) at {TARGET_CLIENTS} clients:\n");
    if let Some(p) = at("plan") {
        let met = |ok: bool| if ok { "met" } else { "missed" };
        let _ = writeln!(
            s,
            "- plans: {:.0} a second (target at least {PLANS_PER_SECOND:.0}: {}), p99 {:.2} ms (target under {PLAN_P99_MS:.0} ms: {});",
            p.throughput(),
            met(p.throughput() >= PLANS_PER_SECOND),
            p.quantile(0.99),
            met(p.quantile(0.99) < PLAN_P99_MS)
        );
        if let Some(f) = at("front") {
            let _ = writeln!(
                s,
                "- fronts: p99 {:.2} ms (target under {FRONT_P99_MS:.0} ms: {});",
                f.quantile(0.99),
                met(f.quantile(0.99) < FRONT_P99_MS)
            );
        }
        if let Some(h) = at("hostile") {
            let _ = writeln!(
                s,
                "- hostile requests: every one refused with a 4xx: {}; p99 {:.2} ms (target under {HOSTILE_P99_MS:.0} ms: {}).",
                if h.failed == 0 && h.busy == 0 { "yes" } else { "NO" },
                h.quantile(0.99),
                met(h.quantile(0.99) < HOSTILE_P99_MS)
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_take_the_nearest_rank() {
        let l = Level {
            kind: "plan",
            clients: 1,
            ok: 100,
            busy: 0,
            failed: 0,
            seconds: 2.0,
            latencies_ms: (1..=100).map(f64::from).collect(),
        };
        assert_eq!(
            (l.quantile(0.5), l.quantile(0.99), l.quantile(1.0)),
            (50.0, 99.0, 100.0)
        );
        assert_eq!(l.throughput(), 50.0);
    }
}
