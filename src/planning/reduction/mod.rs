//! Terminal reduction: the Pareto-optimal pieces between terminals ([`pieces`]), the terminal
//! multigraph built from them ([`terminal_graph`]), and the terminals' lexicographic
//! shortest-path trees one solve shares ([`lex_trees`]).

pub(crate) mod lex_trees;
pub(crate) mod piece_boxes;
pub(crate) mod pieces;
pub(crate) mod terminal_graph;
