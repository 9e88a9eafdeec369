//! A mission `(s, d, M)`: start, destination and the mandatory nodes to visit in any order.

use crate::error::{Error, Result};
use crate::graph::{Graph, NodeId};
use serde::{Deserialize, Serialize};

/// A mission on a graph. `start == end` asks for a closed walk. `mandatory` is sorted and has no
/// repeats; it may contain the start or the end.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mission {
    /// Where the walk starts.
    pub start: NodeId,
    /// Where it ends.
    pub end: NodeId,
    /// The nodes it must visit, sorted, without repeats.
    pub mandatory: Vec<NodeId>,
}

/// How the mandatory set is given.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum MandatorySpec {
    /// Every node of the graph.
    All,
    /// These labels.
    Labels(Vec<String>),
}

impl MandatorySpec {
    /// Parses `all`, an empty string (no mandatory node) or a comma-separated label list.
    pub fn parse(text: &str) -> Self {
        let t = text.trim();
        if t.eq_ignore_ascii_case("all") {
            MandatorySpec::All
        } else {
            MandatorySpec::Labels(
                t.split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect(),
            )
        }
    }
}

impl MandatorySpec {
    /// The labels the spec names on `graph` (every node's for [`MandatorySpec::All`]).
    pub fn labels(&self, graph: &Graph) -> Vec<String> {
        match self {
            MandatorySpec::All => graph
                .node_ids()
                .map(|v| graph.label(v).to_string())
                .collect(),
            MandatorySpec::Labels(l) => l.clone(),
        }
    }
}

impl Mission {
    /// Builds a mission from node ids, sorting and de-duplicating the mandatory set.
    pub fn new(start: NodeId, end: NodeId, mut mandatory: Vec<NodeId>) -> Self {
        mandatory.sort();
        mandatory.dedup();
        Self {
            start,
            end,
            mandatory,
        }
    }

    /// Resolves labels against a graph; an unknown label is an error naming it.
    pub fn from_labels(
        graph: &Graph,
        start: &str,
        end: &str,
        mandatory: &MandatorySpec,
    ) -> Result<Self> {
        let find = |role: &str, label: &str| {
            graph.find(label).ok_or_else(|| {
                Error::InvalidMission(format!("{role} '{label}' is not a node of the graph"))
            })
        };
        let s = find("start", start)?;
        let d = find("end", end)?;
        let m = match mandatory {
            MandatorySpec::All => graph.node_ids().collect(),
            MandatorySpec::Labels(labels) => labels
                .iter()
                .map(|l| find("mandatory node", l))
                .collect::<Result<Vec<_>>>()?,
        };
        Ok(Self::new(s, d, m))
    }

    /// Whether the walk must end where it starts.
    pub fn is_closed(&self) -> bool {
        self.start == self.end
    }

    /// Mandatory nodes other than the start (the start is visited by every walk).
    pub fn targets(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.mandatory
            .iter()
            .copied()
            .filter(move |&m| m != self.start)
    }

    /// Terminals: the start, the mandatory nodes and the end, sorted, without repeats.
    pub fn terminals(&self) -> Vec<NodeId> {
        let mut t = self.mandatory.clone();
        t.push(self.start);
        t.push(self.end);
        t.sort();
        t.dedup();
        t
    }

    /// The first node (end or mandatory) that cannot be reached from the start, if any.
    pub fn unreachable_node(&self, graph: &Graph) -> Option<NodeId> {
        let seen = graph.reachable_from(self.start);
        std::iter::once(self.end)
            .chain(self.mandatory.iter().copied())
            .find(|v| !seen[v.index()])
    }
}
