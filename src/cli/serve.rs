//! `agvplan serve`: the planner in a browser and its JSON API.

use agvplan::serve::{serve as run_server, ServeConfig};
use clap::Args;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

/// `agvplan serve`.
#[derive(Args)]
pub struct ServeArgs {
    /// The folder of graphs the server may plan on (each by its file name).
    #[arg(long, default_value = "instances")]
    graphs: PathBuf,
    /// The folder of learners (agvplan model files and ONNX files, each by its file name).
    #[arg(long, default_value = "results")]
    models: PathBuf,
    /// Where to listen; beyond 127.0.0.1 only with --token or --insecure.
    #[arg(long, default_value = "127.0.0.1:8080")]
    bind: SocketAddr,
    /// A bearer token (16 characters or more) every API request must carry.
    #[arg(long)]
    token: Option<String>,
    /// Listen beyond loopback without a token.
    #[arg(long)]
    insecure: bool,
    /// Solves at a time (default: the cores).
    #[arg(long)]
    max_concurrent: Option<usize>,
    /// Requests that may wait beyond those; the rest get 503 (default: 4 x --max-concurrent).
    #[arg(long)]
    queue: Option<usize>,
    /// A request's time limit and its cap, seconds.
    #[arg(long, default_value_t = 10.0)]
    time_limit: f64,
}

/// Serves until Ctrl-C.
pub fn serve(args: ServeArgs) -> anyhow::Result<ExitCode> {
    let defaults = ServeConfig::default();
    let max_concurrent = args.max_concurrent.unwrap_or(defaults.max_concurrent);
    let config = ServeConfig {
        graphs: args.graphs,
        models: args.models,
        bind: args.bind,
        token: args.token,
        insecure: args.insecure,
        max_concurrent,
        queue: args.queue.unwrap_or(4 * max_concurrent),
        time_limit: args.time_limit,
        memory_limit: agvplan::memory::limit(),
    };
    run_server(config, |addr| {
        println!("agvplan serve: open http://{addr}/ (Ctrl-C stops)");
    })?;
    Ok(ExitCode::SUCCESS)
}
