//! The model layer, solver-neutral: a linear model ([`linear`]), the paper's flow formulation
//! on the whole graph ([`formulation`]), the tour model on the terminal multigraph (`tour.rs`, internal),
//! walks from arc values ([`walk`]) and LP/MPS
//! export ([`export`]).

pub mod export;
pub mod formulation;
pub mod linear;
pub(crate) mod tour;
pub mod walk;
