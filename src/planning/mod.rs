//! Planning: the flow formulation, its solvers, the exact DP cross-check, and validation.

pub mod dp;
pub mod export;
pub mod formulation;
pub mod front;
pub mod linear;
pub mod milp;
pub mod probe;
pub mod relaxation;
pub mod replan;
pub mod report;
pub mod settings;
pub mod solve;
pub mod validation;
pub mod walk;

pub use report::{Plan, SolveReport, SolveStatus, StageReport, StageStatus};
pub use settings::{CheckedSettings, ConnectivityChoice, Engine, Objective, SolveSettings};
pub use solve::{pareto_front, solve, solve_checked};
