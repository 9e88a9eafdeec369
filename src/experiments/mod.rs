//! The paper's experiments: benchmark instances, methods, runs, tables and pictures.

pub mod benchmark;
pub mod bootstrap;
pub mod calibration;
pub mod ceiling_error;
pub mod ceilings;
pub mod decision_report;
pub mod decision_sim;
pub mod differences;
pub mod figures;
pub mod format;
pub mod learners;
pub mod pipeline;
pub mod protocol;
pub mod run_intervals;
pub mod runs;
pub mod stats;
pub mod tables;
pub mod tradeoff;
pub mod world;
pub mod world_shards;
pub mod worlds;
