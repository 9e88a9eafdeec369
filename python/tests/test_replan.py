"""Replanning from Python equals `agvplan replan` and a fresh solve on the changed graph."""

import numpy as np
import pytest

import agvplan
from conftest import REPO, cli

JACKSBORO = str(REPO / "instances" / "jacksboro.json")


def costs_of(g):
    return np.random.default_rng(7).uniform(0.0, 1.0, g.edge_count)


def test_a_replan_equals_the_cli_and_a_fresh_solve(tmp_path):
    g = agvplan.Graph.read(JACKSBORO)
    costs = costs_of(g)
    prefs = tmp_path / "prefs.csv"
    prefs.write_text("edge,preference\n" + "".join(f"{i},{float(c)!r}\n" for i, c in enumerate(costs)))
    labels = g.labels()
    e = g.edges()
    # An edge at w7 to re-cost (a real one, whichever comes first).
    k = next(i for i in range(g.edge_count) if "w7" in (labels[e["u"][i]], labels[e["v"][i]]))
    recost = ((labels[e["u"][k]], labels[e["v"][k]]), 2.5)

    planner = agvplan.Replanner(g, objective="lex", eps=0.1, preferences=costs)
    first = planner.plan("w0", "w12", ["w3", "w7", "w30"])
    assert first.status == "optimal"
    plan = planner.replan("w3", "w12", ["w3", "w7", "w30"], visited=["w3"], blocked=[("w3", "w34")],
                          recost={recost[0]: recost[1]}, new_mandatory=["w50"])
    want = cli("replan", "--graph", JACKSBORO, "--start", "w0", "--current", "w3", "--end", "w12",
               "--mandatory", "w3,w7,w30", "--visited", "w3", "--block", "w3:w34",
               "--recost", f"{recost[0][0]}:{recost[0][1]}={recost[1]}", "--add-mandatory", "w50",
               "--objective", "lex", "--eps", "0.1", "--preferences", prefs, "--json")
    assert plan.status == "optimal"
    assert (plan.walk, plan.distance, plan.preference) == (want["walk"], want["distance"], want["preference"])
    assert plan.walk[0] == "w3" and plan.walk[-1] == "w12"
    assert {"w7", "w30", "w50"} <= set(plan.walk)
    # The changes stay: the graph lost the blocked edge, and a fresh solve on it agrees.
    changed = planner.graph
    assert changed.edge_count == g.edge_count - 1
    fresh = agvplan.solve(changed, "w3", "w12", ["w7", "w30", "w50"], objective="lex", eps=0.1)
    assert (fresh.walk, fresh.distance, fresh.preference) == (plan.walk, plan.distance, plan.preference)
    # A list of pairs is the same request as a dict.
    again = agvplan.Replanner(g, objective="lex", eps=0.1, preferences=costs)
    listed = again.replan("w3", "w12", ["w3", "w7", "w30"], visited=["w3"], blocked=[("w3", "w34")],
                          recost=[recost], new_mandatory=["w50"])
    assert (listed.walk, listed.distance) == (plan.walk, plan.distance)


def test_replanner_errors_are_value_errors():
    g = agvplan.Graph.read(JACKSBORO)
    planner = agvplan.Replanner(g, objective="distance")
    with pytest.raises(ValueError, match="there is no edge"):
        planner.replan("w3", "w12", ["w7"], blocked=[("w3", "w12")])
    with pytest.raises(ValueError, match="nowhere"):
        planner.plan("nowhere", "w12")
    with pytest.raises(ValueError, match="finite"):
        planner.replan("w3", "w12", ["w7"], recost={("w3", "w34"): -1.0})
