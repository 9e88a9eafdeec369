//! Planning: the public face (solve, settings, report, front, validation, replan) over the model
//! layer, the solver back ends, the terminal reduction and the engines.
//!
//! - [`solve`] / [`pareto_front`]: the entry points; they pick an engine and validate its plan.
//! - [`settings`]: [`SolveSettings`] with documented defaults, checked into [`CheckedSettings`].
//! - [`report`]: what a solve returns: a [`SolveStatus`], the [`Plan`] and one report per stage.
//! - [`front`]: the exact Pareto [`Front`] and the points read off it.
//! - [`validation`]: the independent validator every returned plan passes.
//! - [`replan`]: planning again during a mission, reusing the Pareto searches.
//! - [`model`]: the solver-neutral linear model, the paper's flow formulation, the tour model on
//!   the terminal multigraph, and LP/MPS export.
//! - [`solvers`]: HiGHS (MILP) and clarabel (LP relaxation) on a [`model::linear::LinearModel`].
//! - `reduction` and `engines` are internal: the Pareto pieces between terminals, and the
//!   engines `full`, `reduced`, `dp` (Pareto DP) and `scalar-dp` chosen by [`Engine`].

pub mod cuts;
pub(crate) mod engines;
pub mod front;
mod highs_lp;
pub mod model;
pub(crate) mod reduction;
pub mod replan;
pub mod report;
pub mod settings;
mod solve;
pub mod solvers;
pub mod validation;

pub use front::{Bounds, Front, FrontPoint, FrontStatus};
pub use reduction::pieces::PieceCache;
pub use replan::{Changes, ReplanRequest, Replanned, Replanner};
pub use report::{LpBoundStatus, Plan, SolveReport, SolveStatus, StageReport, StageStatus};
pub use settings::{
    CheckedSettings, ConnectivityChoice, Engine, LpBound, Objective, Probe, SolveSettings,
};
pub use solve::{
    pareto_front, pareto_front_by, pareto_front_with, pareto_front_within, solve, solve_cached,
    solve_checked, FrontMethod,
};
