//! Solver back ends on a [`crate::planning::model::linear::LinearModel`]: HiGHS for the MILP
//! ([`highs`]), clarabel for the LP relaxation bound ([`clarabel`]), and the reduced engine's
//! own branch and cut on the tour model (internal).

pub(crate) mod branch_cut;
mod branching;
pub mod certificate;
pub mod clarabel;
mod cut_rows;
mod cut_sets;
mod directed;
pub mod highs;
mod highs_rows;
mod node_lp;
mod open_nodes;
mod pricing;
pub(crate) mod restricted;
pub mod safe_bound;
#[cfg(test)]
pub(crate) mod test_tours;
mod tour_lp;
