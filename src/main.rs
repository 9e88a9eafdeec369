//! The `agvplan` command line: parses arguments, dispatches to the library (`src/cli/`) and
//! maps errors to exit codes (see `agvplan --help`).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    cli::restore_sigpipe();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", cli::message(&e));
            cli::exit_code(&e)
        }
    }
}
