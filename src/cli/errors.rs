//! How an error reaches the user: a message that names the command-line flag of a bad setting,
//! and an exit code by the error's family.

use agvplan::error::ErrorKind;
use agvplan::Error;
use std::process::ExitCode;

/// Exit code of bad input or usage (clap uses it for usage errors too).
const BAD_INPUT: u8 = 2;
/// Exit code of a bug in agvplan.
const BUG: u8 = 3;
/// Exit code of a run without an answer (infeasible, or a budget ran out first).
const NO_ANSWER: u8 = 1;
/// Exit code of a solver back end's failure.
const SOLVER_FAILURE: u8 = 4;
/// Exit code of a run stopped on request (the shells' code for SIGINT).
const INTERRUPTED: u8 = 130;

/// The flag that sets a library setting, where it is not `--` and the setting's name.
fn flag_of(setting: &str) -> String {
    match setting {
        "picture" => "--plot or --map".into(),
        "mlp" => {
            "--hidden, --learning-rate, --momentum, --batch-size, --max-epochs or --patience".into()
        }
        "data" => "--data".into(),
        "shards" => "the shard files".into(),
        other => format!("--{}", other.replace('_', "-")),
    }
}

/// The message printed for `e`: the library's, with the flag named for a bad setting and for
/// an output that exists.
pub fn message(e: &anyhow::Error) -> String {
    match e.downcast_ref::<Error>() {
        Some(Error::InvalidSetting { setting, message }) => {
            format!("{} {message}", flag_of(setting))
        }
        Some(Error::OutputExists { path }) => {
            format!("{} exists; pass --force to overwrite it", path.display())
        }
        _ => format!("{e:#}"),
    }
}

/// The exit code for `e`: 3 for a bug, 4 for a solver failure, 1 for a budget that ran out, 130
/// for a stop on request, 2 for everything else (bad input, usage, files).
pub fn exit_code(e: &anyhow::Error) -> ExitCode {
    ExitCode::from(match e.downcast_ref::<Error>().map(Error::kind) {
        Some(ErrorKind::Bug) => BUG,
        Some(ErrorKind::SolverFailure) => SOLVER_FAILURE,
        Some(ErrorKind::Limit) => NO_ANSWER,
        Some(ErrorKind::Interrupted) => INTERRUPTED,
        _ => BAD_INPUT,
    })
}
