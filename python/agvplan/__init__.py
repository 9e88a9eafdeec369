"""agvplan: exact multi-criteria mission planning for autonomous ground vehicles.

The compiled core (``agvplan._agvplan``) is the Rust library; this package adds what is
Python's own: the networkx bridge.

>>> import agvplan
>>> g = agvplan.Graph.read("instances/tsplib/berlin52.tsp")  # doctest: +SKIP
>>> agvplan.solve(g, "1", "1", "all", objective="distance").distance  # doctest: +SKIP
7542.0
"""

from ._agvplan import (
    Front,
    Graph,
    Plan,
    Replanner,
    __version__,
    experiment,
    features,
    join_tables,
    merge,
    pareto_front,
    solve,
    solve_many,
)

__all__ = [
    "Front",
    "Graph",
    "Plan",
    "Replanner",
    "__version__",
    "experiment",
    "features",
    "from_networkx",
    "join_tables",
    "merge",
    "pareto_front",
    "solve",
    "solve_many",
    "to_networkx",
]


def from_networkx(G, distance="length", preference=None):
    """A ``Graph`` from a networkx graph: every edge's ``distance`` attribute (and
    ``preference`` if named); node names become labels (``str``)."""
    import numpy as np

    u, v, d, p = [], [], [], []
    for a, b, data in G.edges(data=True):
        u.append(str(a))
        v.append(str(b))
        d.append(float(data[distance]))
        if preference is not None:
            p.append(float(data[preference]))
    return Graph.from_edges(
        u, v, np.asarray(d, dtype=float), np.asarray(p, dtype=float) if preference else None
    )


def to_networkx(graph):
    """The graph as a networkx ``Graph``: labels as nodes, ``length`` and (where set)
    ``preference`` on the edges, ``id`` the edge id."""
    import math

    import networkx as nx

    labels = graph.labels()
    e = graph.edges()
    G = nx.Graph()
    G.add_nodes_from(labels)
    for i, (a, b, d, p) in enumerate(zip(e["u"], e["v"], e["distance"], e["preference"])):
        attrs = {"length": float(d), "id": i}
        if not math.isnan(p):
            attrs["preference"] = float(p)
        G.add_edge(labels[a], labels[b], **attrs)
    return G

