//! `agvplan serve` under load and faults on loopback (issue 40), bounded in count and time:
//! 16 concurrent clients, 2,100 plan requests on the benchmark missions in seven rounds,
//! clients that go away mid-solve, and a hostile request in every 20. Every well-formed
//! request is answered as it is when asked alone, or with 503; every hostile one with a 4xx
//! (or 503); the server's memory stays flat (measured idle after each round: what the
//! allocator has handed out grows by less than 16 MiB from the second round to the last, and
//! the resident set stays under 512 MiB; the resident set alone moves with the arenas the
//! abandoned solves happened to use, up and down by 50-90 MiB a round as measured); and
//! afterwards no solve holds a slot and no thread is busy.
//!
//! Linux with glibc only (it reads `/proc/self` and the allocator's counters).
//!
//! One test in this file: its process is otherwise idle, so its CPU time and memory are the
//! server's.

#![cfg(all(target_os = "linux", target_env = "gnu"))]

use agvplan::bench::serve::{exchange, hostile_requests, mission_requests};
use agvplan::serve::{serve, ServeConfig};
use serde_json::{json, Value};
use std::io::Write;
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Resident memory of this process, bytes (Linux).
fn resident() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

/// Bytes the allocator has handed out and not had back (glibc, every arena; mapped chunks
/// included): a leak shows here, where the resident set also holds freed memory the
/// allocator keeps.
fn allocated() -> u64 {
    // SAFETY: mallinfo2 only reads the allocator's counters.
    let info = unsafe { libc::mallinfo2() };
    (info.uordblks + info.hblkhd) as u64
}

/// CPU seconds this process has used (user and system, Linux clock ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap();
    let after = &stat[stat.rfind(')').unwrap() + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks: u64 = fields[11].parse::<u64>().unwrap() + fields[12].parse::<u64>().unwrap();
    ticks as f64 / 100.0
}

/// A slow request (every node of the terrain graph mandatory), sent and then abandoned.
fn abandon(addr: SocketAddr, wait: Duration) {
    let body = json!({"graph": "jacksboro", "start": "w0", "end": "w0", "mandatory": "all",
                      "objective": "lex", "eps": 0.1, "oracle": true, "weather": [5, 5, 5]})
    .to_string();
    let mut s = TcpStream::connect(addr).unwrap();
    let head = format!(
        "POST /api/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    s.write_all(body.as_bytes()).unwrap();
    std::thread::sleep(wait);
}

/// Distance and preference of an answer.
fn costs(body: &[u8]) -> (f64, f64) {
    let v: Value = serde_json::from_slice(body).unwrap();
    (
        v["distance"].as_f64().unwrap(),
        v["preference"].as_f64().unwrap(),
    )
}

#[test]
fn the_server_holds_under_load_disconnects_and_hostile_requests() {
    let config = ServeConfig {
        graphs: repo("instances"),
        models: repo("results"),
        bind: "127.0.0.1:0".parse().unwrap(),
        time_limit: 5.0,
        ..ServeConfig::default()
    };
    let (pool, queue) = (config.max_concurrent, config.queue);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || serve(config, |a| tx.send(a).unwrap()).unwrap());
    let addr = rx.recv_timeout(Duration::from_secs(30)).unwrap();
    let missions: Vec<Vec<u8>> = mission_requests(&repo("instances/benchmarks/instances.json"))
        .unwrap()
        .iter()
        .map(|v| v.to_string().into_bytes())
        .collect();
    // Each mission asked alone: the answer every later one must equal.
    let alone: Vec<(f64, f64)> = missions
        .iter()
        .map(|b| {
            let (status, body) = exchange(addr, "POST", "/api/plan", b).unwrap();
            assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
            costs(&body)
        })
        .collect();
    let hostile = hostile_requests();
    let health = || -> Value {
        let (_, body) = exchange(addr, "GET", "/api/health", b"").unwrap();
        serde_json::from_slice(&body).unwrap()
    };
    // Every slot free again (the abandoned solves stopped).
    let wait_idle = || {
        let waiting = Instant::now();
        loop {
            let h = health();
            if h["solves_free"] == json!(pool) && h["queue_free"] == json!(pool + queue) {
                break;
            }
            assert!(
                waiting.elapsed() < Duration::from_secs(30),
                "still busy: {h}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    let (rounds, clients) = (7usize, 16usize);
    let requests = 300 * rounds;
    let next = AtomicUsize::new(0);
    let (answered, busy, refused) = (
        AtomicUsize::new(0),
        AtomicUsize::new(0),
        AtomicUsize::new(0),
    );
    let mut memory = Vec::new();
    for round in 0..rounds {
        std::thread::scope(|scope| {
            for client in 0..clients {
                let (next, answered, busy, refused) = (&next, &answered, &busy, &refused);
                let (missions, alone, hostile) = (&missions, &alone, &hostile);
                scope.spawn(move || loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= requests * (round + 1) / rounds {
                        return;
                    }
                    if i % 20 == 19 {
                        let (path, body) = &hostile[i / 20 % hostile.len()];
                        // Past 1 MiB the server may answer 413 and close before the body is
                        // all sent: the write fails, which is the refusal too.
                        let (status, text) = match exchange(addr, "POST", path, body) {
                            Err(_) if body.len() > 1 << 20 => (413, Vec::new()),
                            other => other.unwrap(),
                        };
                        assert!(
                            (400..500).contains(&status) || status == 503,
                            "hostile {} got {status}: {}",
                            i / 20 % hostile.len(),
                            String::from_utf8_lossy(&text)
                        );
                        refused.fetch_add(1, Ordering::Relaxed);
                    } else if i % 97 == 5 && client % 4 == 0 {
                        abandon(addr, Duration::from_millis(30 + (i % 5) as u64 * 40));
                    } else {
                        let m = i % missions.len();
                        let (status, body) =
                            exchange(addr, "POST", "/api/plan", &missions[m]).unwrap();
                        match status {
                            200 => {
                                let (d, p) = costs(&body);
                                assert!((d - alone[m].0).abs() <= 1e-9 * d.max(1.0), "mission {m}");
                                assert!((p - alone[m].1).abs() <= 1e-9 * p.max(1.0), "mission {m}");
                                answered.fetch_add(1, Ordering::Relaxed);
                            }
                            503 => {
                                // A client backs off before its next request (as Retry-After
                                // asks, shorter: the test is bounded in time).
                                busy.fetch_add(1, Ordering::Relaxed);
                                std::thread::sleep(Duration::from_millis(25));
                            }
                            s => panic!("mission {m}: {s} {}", String::from_utf8_lossy(&body)),
                        }
                    }
                });
            }
        });
        wait_idle();
        memory.push((allocated(), resident()));
    }
    let answered = answered.into_inner();
    let busy = busy.into_inner();
    // 16 clients against a pool and queue of 5 x the cores: some are refused, by design; the
    // rest are served.
    assert!(
        answered >= 500,
        "only {answered} of the plans answered 200 ({busy} busy)"
    );
    assert!(refused.into_inner() >= 100);
    // Memory flat: no growth in what is allocated after the first round, the resident set
    // bounded.
    let mib: Vec<(u64, u64)> = memory.iter().map(|m| (m.0 >> 20, m.1 >> 20)).collect();
    eprintln!("(allocated, resident) after each round, idle: {mib:?} MiB");
    assert!(
        memory[rounds - 1].0 < memory[1].0 + (16 << 20),
        "(allocated, resident) after each round, idle: {mib:?} MiB"
    );
    assert!(
        memory.iter().all(|m| m.1 < 512 << 20),
        "(allocated, resident) after each round, idle: {mib:?} MiB"
    );
    // No thread at work.
    let before = cpu_seconds();
    std::thread::sleep(Duration::from_secs(1));
    let used = cpu_seconds() - before;
    assert!(
        used < 0.3,
        "{used} CPU seconds in a second of idling: a solve is still running"
    );
}
