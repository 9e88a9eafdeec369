//! Terminal reduction: the Pareto-optimal pieces between terminals ([`pieces`]) and the
//! terminal multigraph built from them ([`terminal_graph`]).

pub(crate) mod piece_boxes;
pub(crate) mod pieces;
pub(crate) mod terminal_graph;
