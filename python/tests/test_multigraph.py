"""Graphs as people have them (issue 42): networkx multigraphs and directed graphs, an
OSMnx-shaped street graph, parallel edges kept."""

import itertools

import numpy as np
import pytest

import agvplan

nx = pytest.importorskip("networkx")

MANDATORY = ["(3, 17)", "(25, 4)", "(12, 12)", "(28, 27)"]


def weighted_grid():
    """A 30 x 30 grid with seeded lengths (1..2) and preferences (0..9)."""
    rng = np.random.default_rng(7)
    G = nx.grid_2d_graph(30, 30)
    for a, b in G.edges():
        G.edges[a, b]["length"] = round(float(rng.uniform(1, 2)), 3)
        G.edges[a, b]["risk"] = float(rng.integers(0, 10))
    return G


def exhaustive_distance(G, start, end, mandatory):
    """The shortest walk through `mandatory` by networkx's Dijkstra and every order."""
    name = {str(n): n for n in G.nodes}
    stops = [name[start], *(name[m] for m in mandatory), name[end]]
    dist = {s: nx.single_source_dijkstra_path_length(G, s, weight="length") for s in stops}
    best = float("inf")
    for order in itertools.permutations(stops[1:-1]):
        path = [stops[0], *order, stops[-1]]
        best = min(best, sum(dist[a][b] for a, b in zip(path, path[1:])))
    return best


def test_a_multidigraph_as_undirected_plans_the_walk_of_the_graph():
    G = weighted_grid()
    M = nx.MultiDiGraph()
    for a, b, data in G.edges(data=True):
        M.add_edge(a, b, **data)
        M.add_edge(b, a, **data)  # a two-way street: two arcs, one edge
    with pytest.raises(ValueError, match='directed="as-undirected"'):
        agvplan.from_networkx(M)
    with pytest.raises(ValueError, match='directed="as-undirected"'):
        agvplan.Graph.from_networkx(M, preference="risk")
    simple = agvplan.from_networkx(G, preference="risk")
    multi = agvplan.Graph.from_networkx(M, preference="risk", directed="as-undirected")
    assert multi.edge_count == simple.edge_count == G.number_of_edges()
    for objective in ("distance", "lex"):
        one = agvplan.solve(simple, "(0, 0)", "(29, 29)", MANDATORY, objective=objective)
        two = agvplan.solve(multi, "(0, 0)", "(29, 29)", MANDATORY, objective=objective)
        assert (one.walk, one.distance, one.preference) == (two.walk, two.distance, two.preference)
    want = exhaustive_distance(G, "(0, 0)", "(29, 29)", MANDATORY)
    assert agvplan.solve(multi, "(0, 0)", "(29, 29)", MANDATORY, objective="distance").distance == pytest.approx(want, abs=1e-9)


def test_parallel_edges_are_kept_and_round_trip():
    M = nx.MultiGraph()
    M.add_edge("s", "a", length=1.0, risk=5.0)  # short and steep
    M.add_edge("s", "a", length=2.0, risk=0.0)  # long and safe
    M.add_edge("a", "d", length=1.0, risk=0.0)
    g = agvplan.from_networkx(M, preference="risk")
    assert (g.node_count, g.edge_count) == (3, 3)
    assert sorted(g.labels()) == ["a", "d", "s"]
    fast = agvplan.solve(g, "s", "d", [], objective="distance")
    safe = agvplan.solve(g, "s", "d", [], objective="lex", eps=1.0)
    assert (fast.distance, fast.preference, fast.walk) == (2.0, 5.0, ["s", "a", "d"])
    assert (safe.distance, safe.preference, safe.walk) == (3.0, 0.0, ["s", "a", "d"])
    front = agvplan.pareto_front(g, "s", "d", [])
    assert list(zip(front.distance, front.preference)) == [(2.0, 5.0), (3.0, 0.0)]
    # Per-call preferences are by edge id, one a parallel edge.
    flipped = agvplan.solve(g, "s", "d", [], objective="lex", eps=1.0, preferences=np.array([0.0, 5.0, 0.0]))
    assert (flipped.distance, flipped.preference) == (2.0, 0.0)
    back = agvplan.to_networkx(g)
    assert isinstance(back, nx.MultiGraph) and back.number_of_edges() == 3
    assert sorted(d["length"] for _, _, d in back.edges(data=True)) == [1.0, 1.0, 2.0]


def osmnx_shaped():
    """A street graph as OSMnx writes one (MultiDiGraph; length, highway, oneway, x, y, crs),
    built here without OSMnx or a network: a 4 x 4 block grid, two-way streets as two arcs,
    a one-way street, and two roads joining the same corners (a parallel pair)."""
    G = nx.MultiDiGraph(crs="EPSG:4326")
    for i, j in itertools.product(range(4), range(4)):
        G.add_node(10 * i + j, x=24.93 + 0.001 * j, y=60.17 + 0.001 * i, street_count=3)
    kinds = ["residential", "primary", "service"]
    for i, j in itertools.product(range(4), range(4)):
        for di, dj in ((0, 1), (1, 0)):
            if i + di < 4 and j + dj < 4:
                a, b = 10 * i + j, 10 * (i + di) + j + dj
                data = {"length": 55.0 + 7 * ((i + 2 * j) % 3), "highway": kinds[(i + j) % 3]}
                oneway = (a, b) == (11, 12)
                G.add_edge(a, b, key=0, oneway=oneway, reversed=False, **data)
                if not oneway:
                    G.add_edge(b, a, key=0, oneway=False, reversed=True, **data)
    # A second, longer road between corners 21 and 22 (OSMnx keys it 1), two-way.
    for a, b in ((21, 22), (22, 21)):
        G.add_edge(a, b, key=1, length=90.0, highway="footway", oneway=False, reversed=a > b)
    return G


def test_an_osmnx_shaped_graph_plans_with_a_preference_from_its_attributes():
    G = osmnx_shaped()
    risk = {"primary": 4.0, "residential": 1.0, "service": 2.0, "footway": 0.0}
    for _, _, data in G.edges(data=True):
        data["risk"] = risk[data["highway"]]
    g = agvplan.Graph.from_networkx(G, preference="risk", directed="as-undirected")
    # Every two-way street one edge, the one-way street one, the parallel road one more.
    assert g.edge_count == 24 + 1
    assert g.crs == "EPSG:4326"
    nodes = g.nodes()
    at = nodes["label"].index("21")
    assert (nodes["x"][at], nodes["y"][at]) == (G.nodes[21]["x"], G.nodes[21]["y"])
    mandatory = ["3", "30", "22"]
    plan = agvplan.solve(g, "0", "33", mandatory, objective="distance")
    U = nx.MultiGraph(G.to_undirected(as_view=False))
    want = exhaustive_distance(U, "0", "33", mandatory)
    assert plan.distance == pytest.approx(want, abs=1e-9)
    lex = agvplan.solve(g, "0", "33", mandatory, objective="lex", eps=0.2)
    assert lex.distance <= 1.2 * want + 1e-9 and lex.preference <= plan.preference
    back = agvplan.to_networkx(g)
    assert back.graph["crs"] == "EPSG:4326" and back.nodes["21"]["x"] == G.nodes[21]["x"]
    assert back.number_of_edges() == 25
