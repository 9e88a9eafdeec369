//! agvplan: exact multi-criteria mission planning for autonomous ground vehicles.
//!
//! A vehicle drives from a start to a destination of a terrain graph, visiting every node of a
//! mandatory set in any order, minimising distance and then a preference cost (the predicted
//! need for a human to take over). See `formulations/README.md` for the models.
//!
//! ```
//! use agvplan::io::read_graph;
//! use agvplan::mission::{MandatorySpec, Mission};
//! use agvplan::planning::{solve, Objective, SolveSettings, SolveStatus};
//! let graph = read_graph("instances/sample.tsv".as_ref(), None)?;
//! let mission = Mission::from_labels(&graph, "depot", "goal", &MandatorySpec::parse("c,d"))?;
//! let settings = SolveSettings::default().objective(Objective::Lex { eps: 0.1 });
//! let report = solve(&graph, &mission, &settings)?;
//! assert_eq!(report.status, SolveStatus::Optimal); // proven, and validated
//! # Ok::<(), agvplan::Error>(())
//! ```
//!
//! The modules, bottom up:
//! - [`graph`], [`mission`], [`io`], [`geo`]: the graph, the mission `(s, d, M)`, file
//!   formats (graphs, DEMs, OpenStreetMap, GeoJSON, Nav2 route graphs), geographic reference;
//! - [`algo`]: one algorithm a file (Dijkstra, bi-objective label setting, Held-Karp, max
//!   flow, local search);
//! - [`terrain`], [`sim`], [`learn`]: waypoint graphs on DEMs, the simulator (the teacher and
//!   its datasets), the learners and the preference costs they give;
//! - [`planning`]: the public face ([`planning::solve`], [`planning::pareto_front`], settings,
//!   reports, validation, replanning) over the model layer, solvers, reduction and engines;
//! - [`experiments`], [`mod@bench`], [`plot`], [`display`]: the paper's experiment, the
//!   benchmarks, pictures, and numbers for people;
//! - [`memory`], [`interrupt`], [`cancel`]: the run's memory budget, which readers and solvers
//!   keep to, the process-wide request to stop (Ctrl-C) and one caller's own.

#![warn(missing_docs)]

pub mod algo;
pub mod bench;
pub mod cancel;
pub mod display;
pub mod error;
pub mod experiments;
pub mod geo;
pub mod graph;
pub mod interrupt;
pub mod io;
pub mod learn;
pub mod memory;
pub mod mission;
pub mod planning;
pub mod plot;
pub mod provenance;
#[cfg(feature = "serve")]
pub mod serve;
pub mod sim;
pub mod terrain;

pub use error::{Error, Result};

/// The commit this build comes from (12 hex digits; `unknown` outside a git checkout).
pub const COMMIT: &str = env!("AGVPLAN_COMMIT");

/// This build's version and the commit it was built from: `0.2.0 (commit 1a2b3c4d5e6f)`.
pub const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("AGVPLAN_COMMIT"),
    ")"
);

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The user guide's Rust examples (the planning chapter's library example), compiled and run
/// as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/src/planning.md")]
pub struct GuideDoctests;
