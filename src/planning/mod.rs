//! Planning: the flow formulation, its solvers, the exact DP cross-check, and validation.

pub mod branch_cut;
pub mod dp;
pub mod export;
pub mod formulation;
pub mod front;
pub mod linear;
pub mod milp;
pub mod pieces;
pub mod probe;
pub mod reduced;
pub mod relaxation;
pub mod replan;
pub mod report;
pub mod settings;
pub mod solve;
pub mod terminal_graph;
pub mod tour;
pub mod validation;
pub mod walk;

pub use report::{Plan, SolveReport, SolveStatus, StageReport, StageStatus};
pub use settings::{CheckedSettings, ConnectivityChoice, Engine, Objective, SolveSettings};
pub use solve::{pareto_front, solve, solve_cached, solve_checked};
