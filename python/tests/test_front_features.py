"""Fronts equal `agvplan pareto`'s point for point; features equal `agvplan features`; the
networkx bridge keeps the graph."""

import csv

import numpy as np
import pytest

import agvplan
from conftest import REPO, cli

JACKSBORO = str(REPO / "instances" / "jacksboro.json")


def seeded_costs(g, seed=3):
    return np.random.default_rng(seed).integers(0, 10, size=g.edge_count).astype(float)


def test_the_front_equals_the_cli_point_for_point(tmp_path):
    g = agvplan.Graph.read(JACKSBORO)
    costs = seeded_costs(g)
    prefs = tmp_path / "prefs.csv"
    prefs.write_text("edge,preference\n" + "".join(f"{i},{float(c)!r}\n" for i, c in enumerate(costs)))
    front = agvplan.pareto_front(g, "w0", "w12", ["w3", "w7", "w30", "w93"], preferences=costs)
    out = tmp_path / "front.json"
    cli("pareto", "--graph", JACKSBORO, "--start", "w0", "--end", "w12", "--mandatory", "w3,w7,w30,w93",
        "--preferences", prefs, "--out", out, json_out=False)
    import json

    want = json.loads(out.read_text())
    assert front.status == want["status"] == "complete"
    assert len(front) == len(want["points"]) > 1
    for d, p, walk, w in zip(front.distance, front.preference, front.walks, want["points"]):
        assert (d, p, walk) == (w["distance"], w["preference"], w["walk"])
    a = front.to_numpy()
    assert a.shape == (len(front), 2)
    assert np.all(np.diff(a[:, 0]) > 0) and np.all(np.diff(a[:, 1]) < 0)


def test_the_front_as_a_pandas_table():
    pd = pytest.importorskip("pandas")
    g = agvplan.Graph.read(JACKSBORO)
    front = agvplan.pareto_front(g, "w0", "w12", "w3,w7", preferences=seeded_costs(g))
    table = front.to_pandas()
    assert isinstance(table, pd.DataFrame)
    assert list(table.columns) == ["distance", "preference", "walk"]
    assert table["distance"].tolist() == front.distance


@pytest.mark.parametrize("weather", [(7, 3, 5), (0, 0, 0), (10, 10, 10)])
def test_features_equal_the_cli(tmp_path, weather):
    g = agvplan.Graph.read(JACKSBORO)
    x, names = agvplan.features(g, weather, set="extended")
    out = tmp_path / "features.csv"
    cli("features", "--graph", JACKSBORO, "--weather", ",".join(map(str, weather)), "--out", out, json_out=False)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    assert x.shape == (g.edge_count, len(names)) and len(rows) == g.edge_count
    for i, row in enumerate(rows):
        assert int(row["edge"]) == i
        assert [float(row[n]) for n in names] == x[i].tolist()
    paper, paper_names = agvplan.features(g, weather)
    assert paper_names == ["rain", "fog", "wind", "max_slope", "distance"]
    assert paper.tolist() == x[:, [names.index(n) for n in paper_names]].tolist()
    with pytest.raises(ValueError, match="rain"):
        agvplan.features(g, (11, 0, 0))


def test_networkx_round_trip():
    nx = pytest.importorskip("networkx")
    g = agvplan.Graph.read(str(REPO / "instances" / "sample.tsv"))
    G = agvplan.to_networkx(g)
    assert isinstance(G, nx.Graph) and G.number_of_edges() == g.edge_count
    back = agvplan.from_networkx(G, distance="length", preference="preference")
    assert sorted(back.labels()) == sorted(g.labels())
    one = agvplan.solve(g, "depot", "goal", "c,d")
    two = agvplan.solve(back, "depot", "goal", "c,d")
    assert (one.walk, one.distance, one.preference) == (two.walk, two.distance, two.preference)
    e = back.edges()
    assert set(e) == {"u", "v", "distance", "preference"} and len(e["distance"]) == g.edge_count
