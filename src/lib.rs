//! agvplan: exact multi-criteria mission planning for autonomous ground vehicles.
//!
//! A vehicle drives from a start to a destination of a terrain graph, visiting every node of a
//! mandatory set, minimising distance and then a preference cost (the predicted need for a
//! human to take over). See `formulations/README.md` for the model.

pub mod algo;
pub mod bench;
pub mod display;
pub mod error;
pub mod experiments;
pub mod graph;
pub mod io;
pub mod learn;
pub mod mission;
pub mod planning;
pub mod plot;
pub mod sim;
pub mod terrain;

pub use error::{Error, Result};
