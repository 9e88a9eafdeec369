//! Graph algorithms, one a file, with costs passed as closures.

pub mod alpha_nearness;
pub mod blocks;
pub mod cost;
pub mod dijkstra;
pub mod gomory_hu;
pub mod greedy_tour;
pub mod held_karp;
pub mod indexed_heap;
pub mod label_budget;
pub mod leg_bounds;
pub mod local_search;
pub mod max_flow;
pub mod neighbour_ils;
pub mod one_tree;
pub mod pareto_dijkstra;
pub mod stoer_wagner;
pub mod target_bounds;

pub use cost::{Lex, PathCost};
