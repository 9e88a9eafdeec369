//! `agvplan bench ...`: timed benchmarks that write Markdown to `results/`. One file a
//! subject: the engines side by side on random geometric graphs ([`engines`]), the Pareto
//! engine's targets on terrain graphs ([`pareto`]), TSPLIB closed walks ([`tsplib`]), what each cut family closes at the root ([`cuts`]) and
//! prediction time ([`predict`]), the decision oracle's throughput ([`decisions`]), exact fronts and lex with slack at scale on a street graph
//! (`scale`, Unix), and `agvplan serve` under load (`serve`). Speed targets are checked here,
//! not by timed unit tests.

#[cfg(unix)]
pub mod child;
pub mod cuts;
pub mod decisions;
pub mod engines;
pub mod pareto;
pub mod predict;
#[cfg(unix)]
pub mod scale;
#[cfg(feature = "serve")]
pub mod serve;
#[cfg(unix)]
pub mod tsplib;
#[cfg(unix)]
pub mod tsplib_table;

use crate::error::Result;

/// The median of `v` (the mean of the two middle values for an even count), `None` if empty.
pub(crate) fn median(mut v: Vec<f64>) -> Option<f64> {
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

/// Runs `f` and returns its value with the seconds it took.
pub(crate) fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<(T, f64)> {
    let started = std::time::Instant::now();
    let v = f()?;
    Ok((v, started.elapsed().as_secs_f64()))
}
