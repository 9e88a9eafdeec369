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
    experiment_world,
    features,
    join_tables,
    merge,
    merge_worlds,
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
    "experiment_world",
    "features",
    "from_networkx",
    "join_tables",
    "merge",
    "merge_worlds",
    "pareto_front",
    "solve",
    "solve_many",
    "to_networkx",
]


def from_networkx(G, distance="length", preference=None, directed=None):
    """A ``Graph`` from a networkx ``Graph``, ``MultiGraph``, ``DiGraph`` or ``MultiDiGraph``
    (the type OSMnx returns): every edge's ``distance`` attribute (and ``preference`` if
    named); node names become labels (``str``); parallel edges are kept.

    agvplan's walks are undirected, so a directed graph is refused unless
    ``directed="as-undirected"``: every arc is then a two-way edge, and the two arcs of a
    two-way street (``u -> v`` and ``v -> u`` with equal distance and preference) one edge.
    Node coordinates are kept: OSMnx's ``x`` and ``y`` (with the graph's ``crs``), or a
    ``pos`` pair."""
    import numpy as np

    if directed not in (None, "as-undirected"):
        raise ValueError(f'directed must be None or "as-undirected", got {directed!r}')
    if G.is_directed() and directed != "as-undirected":
        raise ValueError(
            f"{type(G).__name__} is directed, and agvplan's walks are undirected: pass "
            'directed="as-undirected" to make every arc a two-way edge'
        )

    def costs(data, what):
        try:
            d = float(data[distance])
            p = float(data[preference]) if preference is not None else None
        except KeyError as missing:
            raise ValueError(f"edge {what} has no attribute {missing}") from None
        return d, p

    u, v, d, p = [], [], [], []
    unmatched = {}  # (head, tail, costs) -> arcs not yet paired with their reverse
    for a, b, data in G.edges(data=True):
        dist, pref = costs(data, (a, b))
        if G.is_directed():
            back = unmatched.get((b, a, dist, pref), 0)
            if back:
                unmatched[(b, a, dist, pref)] = back - 1
                continue  # the other arc of a two-way street
            unmatched[(a, b, dist, pref)] = unmatched.get((a, b, dist, pref), 0) + 1
        u.append(str(a))
        v.append(str(b))
        d.append(dist)
        p.append(pref)
    nodes, x, y = [], [], []
    for n, data in G.nodes(data=True):
        nodes.append(str(n))
        if "x" in data and "y" in data:
            x.append(float(data["x"]))
            y.append(float(data["y"]))
        elif "pos" in data:
            x.append(float(data["pos"][0]))
            y.append(float(data["pos"][1]))
        else:
            x.append(float("nan"))
            y.append(float("nan"))
    crs = G.graph.get("crs")
    return Graph.from_edges(
        u,
        v,
        np.asarray(d, dtype=float),
        np.asarray(p, dtype=float) if preference is not None else None,
        nodes=nodes,
        x=np.asarray(x, dtype=float),
        y=np.asarray(y, dtype=float),
        crs=None if crs is None else str(crs),
    )


def to_networkx(graph):
    """The graph as a networkx ``Graph`` (a ``MultiGraph`` when two edges join the same
    nodes): labels as nodes with their ``x`` and ``y`` where known (and the graph's ``crs``),
    ``length`` and (where set) ``preference`` on the edges, ``id`` the edge id."""
    import math

    import networkx as nx

    nodes = graph.nodes()
    labels = nodes["label"]
    e = graph.edges()
    pairs = {(min(a, b), max(a, b)) for a, b in zip(e["u"], e["v"])}
    G = nx.MultiGraph() if len(pairs) < len(e["u"]) else nx.Graph()
    if graph.crs is not None:
        G.graph["crs"] = graph.crs
    for label, x, y in zip(labels, nodes["x"], nodes["y"]):
        attrs = {} if math.isnan(x) else {"x": float(x), "y": float(y)}
        G.add_node(label, **attrs)
    for i, (a, b, d, p) in enumerate(zip(e["u"], e["v"], e["distance"], e["preference"])):
        attrs = {"length": float(d), "id": i}
        if not math.isnan(p):
            attrs["preference"] = float(p)
        G.add_edge(labels[a], labels[b], **attrs)
    return G

