//! `agvplan serve`: the planner as a JSON API and a page in the browser, on axum and tokio.
//!
//! Every solve runs on tokio's blocking pool, at most [`ServeConfig::max_concurrent`] at a
//! time; past those, [`ServeConfig::queue`] more requests wait and the rest get `503` with
//! `Retry-After` at once, so the backlog is bounded. Each solve has its own time limit (the
//! request's, capped by the server's) and memory limit (the server's budget shared between
//! the concurrent solves). Graphs and models are named, never paths ([`catalog`]).

pub mod api;
pub mod catalog;
pub mod export;
pub mod page;
pub mod request;

use crate::error::{Error, Result};
use std::net::SocketAddr;
use std::path::PathBuf;

/// The largest request body, in bytes.
pub const MAX_BODY: usize = 1 << 20;
/// The deepest JSON nesting a request may have.
pub const MAX_DEPTH: usize = 64;
/// The largest `--time-limit` a server accepts, in seconds.
pub const MAX_TIME_LIMIT: f64 = 600.0;

/// How a server runs (the flags of `agvplan serve`, unchecked).
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// The folder of graphs it may plan on (default `instances/`).
    pub graphs: PathBuf,
    /// The folder of learners (default `results/`).
    pub models: PathBuf,
    /// Where it listens (default `127.0.0.1:8080`).
    pub bind: SocketAddr,
    /// The bearer token every API request must carry, if set.
    pub token: Option<String>,
    /// Listen beyond loopback without a token.
    pub insecure: bool,
    /// Solves at a time (default: the cores).
    pub max_concurrent: usize,
    /// Requests that may wait for a solve beyond those (default 4 x `max_concurrent`).
    pub queue: usize,
    /// A request's time limit and its cap, in seconds (default 10).
    pub time_limit: f64,
    /// The memory budget of all solves together, in bytes.
    pub memory_limit: u64,
}

impl Default for ServeConfig {
    fn default() -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Self {
            graphs: PathBuf::from("instances"),
            models: PathBuf::from("results"),
            bind: SocketAddr::from(([127, 0, 0, 1], 8080)),
            token: None,
            insecure: false,
            max_concurrent: cores,
            queue: 4 * cores,
            time_limit: 10.0,
            memory_limit: crate::memory::limit(),
        }
    }
}

impl ServeConfig {
    /// Checks the settings: limits in range, and an address beyond loopback only with a
    /// token or `insecure`.
    pub fn check(&self) -> Result<()> {
        if self.max_concurrent == 0 || self.max_concurrent > 1024 {
            return Err(Error::setting("max-concurrent", "must be 1..1024"));
        }
        if self.queue > 65_536 {
            return Err(Error::setting("queue", "must be at most 65536"));
        }
        if !(self.time_limit.is_finite()
            && self.time_limit > 0.0
            && self.time_limit <= MAX_TIME_LIMIT)
        {
            return Err(Error::setting(
                "time-limit",
                format!(
                    "must be a number of seconds in (0, {MAX_TIME_LIMIT}], got {}",
                    self.time_limit
                ),
            ));
        }
        if self.token.as_deref().is_some_and(|t| t.len() < 16) {
            return Err(Error::setting("token", "must be at least 16 characters"));
        }
        if !self.bind.ip().is_loopback() && self.token.is_none() && !self.insecure {
            return Err(Error::setting(
                "bind",
                format!(
                    "{} is reachable from other machines: give --token (or --insecure)",
                    self.bind
                ),
            ));
        }
        Ok(())
    }
}

/// Serves until Ctrl-C (or SIGTERM); `ready` gets the address bound (port 0 picks one).
pub fn serve(config: ServeConfig, ready: impl FnOnce(SocketAddr)) -> Result<()> {
    config.check()?;
    let state = api::State::new(&config)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .max_blocking_threads(config.max_concurrent + 2)
        .enable_all()
        .build()
        .map_err(|e| Error::Internal(format!("the server's runtime: {e}")))?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(config.bind)
            .await
            .map_err(|e| Error::Io {
                path: PathBuf::from(config.bind.to_string()),
                source: e,
            })?;
        let addr = listener
            .local_addr()
            .map_err(|e| Error::Internal(e.to_string()))?;
        ready(addr);
        axum::serve(listener, api::router(state))
            .with_graceful_shutdown(shutdown())
            .await
            .map_err(|e| Error::Internal(format!("the server stopped: {e}")))
    })
}

/// Resolves on Ctrl-C or SIGTERM.
async fn shutdown() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        if let Ok(mut s) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
        {
            s.recv().await;
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
}
