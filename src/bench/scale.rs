//! `agvplan bench scale`: exact fronts with growing mandatory sets, and lex with a distance
//! slack at |M| = 30, on the street graph of the shipped Helsinki extract (every highway, seeded
//! integer preferences 0..9). Each case runs `agvplan` as a child process, so its wall time and
//! its peak resident memory (`wait4`'s `ru_maxrss`) are its own.

use crate::error::{Error, Result};
use crate::io::osm::{read, HighwayFilter};
use crate::terrain::tracks::{track_graph, TrackParams};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// What was measured for one case.
pub struct Measured {
    /// Wall-clock seconds of the child.
    pub seconds: f64,
    /// Its peak resident memory, bytes.
    pub peak_bytes: u64,
    /// Its exit status and the last line it printed.
    pub outcome: String,
}

/// Runs `program args` and measures it.
#[cfg(unix)]
pub fn measure(program: &Path, args: &[String]) -> Result<Measured> {
    use std::os::unix::process::ExitStatusExt;
    let started = std::time::Instant::now();
    let child = std::process::Command::new(program)
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .map_err(|e| Error::Internal(format!("cannot run {}: {e}", program.display())))?;
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value to be overwritten by wait4.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our child, not yet waited for; status and usage are valid pointers.
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let seconds = started.elapsed().as_secs_f64();
    if r != pid {
        return Err(Error::Internal("wait4 failed".into()));
    }
    let mut text = String::new();
    if let Some(mut out) = child.stdout {
        use std::io::Read;
        let _ = out.read_to_string(&mut text);
    }
    let code = std::process::ExitStatus::from_raw(status);
    let last = text
        .lines()
        .find(|l| l.starts_with("status") || l.contains("non-dominated"))
        .unwrap_or("")
        .to_string();
    Ok(Measured {
        seconds,
        peak_bytes: usage.ru_maxrss as u64 * 1024,
        outcome: format!(
            "{} {}",
            code.code().map_or("killed".into(), |c| format!("exit {c}")),
            last
        ),
    })
}

/// Writes the street graph and runs the cases; returns the Markdown table.
pub fn run_scale(
    program: &Path,
    work: &Path,
    seed: u64,
    lex_missions: usize,
    progress: &mut dyn FnMut(String),
) -> Result<String> {
    let pbf = crate::terrain::default_dem_path()
        .parent()
        .and_then(|p| p.parent())
        .map(|p| p.join("osm/helsinki.osm.pbf"))
        .ok_or_else(|| Error::Internal("no instances folder".into()))?;
    let extract = read(&pbf, &HighwayFilter::All)?;
    let mut doc = track_graph(&extract, None, &TrackParams::default())?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ids: Vec<_> = doc.graph.edge_ids().collect();
    for e in ids {
        doc.graph.edge_mut(e).preference = Some(f64::from(rng.random_range(0..10u8)));
    }
    std::fs::create_dir_all(work).map_err(|e| Error::Io {
        path: work.to_path_buf(),
        source: e,
    })?;
    let graph_path = work.join("bench-streets.json");
    crate::io::files::write_bytes(&graph_path, crate::io::json::write(&doc).as_bytes())?;
    let labels: Vec<String> = doc
        .graph
        .node_ids()
        .map(|v| doc.graph.label(v).to_string())
        .collect();
    let mut pick = |n: usize| {
        let mut l = labels.clone();
        l.shuffle(&mut rng);
        l.truncate(n + 2);
        l
    };
    let mut table = format!(
        "# Scale: exact fronts and lex with slack on a street graph\n\n\
         Street graph: `agvplan osm --pbf instances/osm/helsinki.osm.pbf --highways all` ({} nodes, {} edges), \
         preferences seeded integers 0..9 (seed {seed}); missions seeded random node sets. Each case is one \
         `agvplan` child process: wall time and peak resident memory (`ru_maxrss`) are its own. \
         Measured on this machine in one run.\n\n\
         | case | mandatory | seconds | peak memory | outcome |\n|---|---|---|---|---|\n",
        doc.graph.node_count(),
        doc.graph.edge_count()
    );
    let graph_arg = graph_path.display().to_string();
    let row = |case: &str,
               k: usize,
               args: Vec<String>,
               table: &mut String,
               progress: &mut dyn FnMut(String)|
     -> Result<f64> {
        let m = measure(program, &args)?;
        let line = format!(
            "| {case} | {k} | {:.2} | {:.0} MB | {} |\n",
            m.seconds,
            m.peak_bytes as f64 / 1e6,
            m.outcome.trim()
        );
        progress(line.trim().to_string());
        table.push_str(&line);
        Ok(m.seconds)
    };
    for k in [6, 8, 10, 12, 15, 18, 20] {
        let l = pick(k);
        let args = vec![
            "pareto".into(),
            "--graph".into(),
            graph_arg.clone(),
            "--start".into(),
            l[0].clone(),
            "--end".into(),
            l[1].clone(),
            "--mandatory".into(),
            l[2..].join(","),
            "--out".into(),
            work.join("bench-front.json").display().to_string(),
            "--force".into(),
        ];
        row("exact front", k, args, &mut table, progress)?;
    }
    for eps in ["0", "0.1"] {
        let mut times = Vec::new();
        for _ in 0..lex_missions {
            let l = pick(30);
            let args = vec![
                "solve".into(),
                "--graph".into(),
                graph_arg.clone(),
                "--start".into(),
                l[0].clone(),
                "--end".into(),
                l[1].clone(),
                "--mandatory".into(),
                l[2..].join(","),
                "--objective".into(),
                "lex".into(),
                "--eps".into(),
                eps.into(),
                "--no-lp-bound".into(),
            ];
            times.push(row(
                &format!("lex eps {eps}"),
                30,
                args,
                &mut table,
                progress,
            )?);
        }
        table.push_str(&format!(
            "| lex eps {eps}: median of {lex_missions} | 30 | {:.2} | | |\n",
            super::median(times).unwrap_or(f64::NAN)
        ));
    }
    Ok(table)
}
