"""Solves from Python equal the command line's, errors and statuses are Python's."""

import threading
import time

import numpy as np
import pytest

import agvplan
from conftest import REPO, cli

SAMPLE = str(REPO / "instances" / "sample.tsv")
BERLIN = str(REPO / "instances" / "tsplib" / "berlin52.tsp")


def test_berlin52_closed_walk_is_its_optimum():
    g = agvplan.Graph.read(BERLIN)
    plan = agvplan.solve(g, "1", "1", "all", objective="distance")
    assert plan.status == "optimal"
    assert plan.distance == 7542.0
    assert plan.gap == 0.0 and plan.bound == 7542.0
    assert plan.walk[0] == "1" and plan.walk[-1] == "1"
    assert len(plan.edges) == len(plan.walk) - 1
    assert set(plan.walk) == set(g.labels())


@pytest.mark.parametrize(
    "objective, extra",
    [("distance", []), ("lex", []), ("lex", ["--eps", "0.2"]), ("probe", []), ("weighted", ["--lambda", "100"])],
)
def test_the_readme_missions_equal_the_cli(objective, extra):
    g = agvplan.Graph.read(SAMPLE)
    kwargs = {}
    if extra and extra[0] == "--eps":
        kwargs["eps"] = float(extra[1])
    if extra and extra[0] == "--lambda":
        kwargs["lam"] = float(extra[1])
    plan = agvplan.solve(g, "depot", "goal", ["c", "d"], objective=objective, **kwargs)
    want = cli("solve", "--graph", SAMPLE, "--start", "depot", "--end", "goal", "--mandatory", "c,d",
               "--objective", objective, *extra, "--json")
    assert plan.status == want["status"]
    assert plan.walk == want["walk"]
    assert plan.distance == want["distance"]
    assert plan.preference == want["preference"]
    assert plan.objective == want["objective"]
    assert plan.gap == want["gap"] == 0.0
    assert plan.report()["stages"][0]["name"] == want["stages"][0]["name"]


def test_numpy_preferences_plan_exactly_as_a_preferences_file(tmp_path):
    g = agvplan.Graph.read(SAMPLE)
    costs = np.linspace(0.05, 0.9, g.edge_count)[::-1].copy()
    path = tmp_path / "prefs.csv"
    path.write_text("edge,preference\n" + "".join(f"{i},{float(c)!r}\n" for i, c in enumerate(costs)))
    plan = agvplan.solve(g, "depot", "goal", "c,d", objective="lex", preferences=costs)
    want = cli("solve", "--graph", SAMPLE, "--start", "depot", "--end", "goal", "--mandatory", "c,d",
               "--objective", "lex", "--preferences", path, "--json")
    assert (plan.walk, plan.distance, plan.preference) == (want["walk"], want["distance"], want["preference"])


def test_bad_input_is_a_value_error_with_the_cli_message():
    g = agvplan.Graph.read(SAMPLE)
    with pytest.raises(ValueError, match="start 'nowhere' is not a node of the graph"):
        agvplan.solve(g, "nowhere", "goal")
    with pytest.raises(ValueError, match="objective 'fastest'"):
        agvplan.solve(g, "depot", "goal", objective="fastest")
    with pytest.raises(ValueError, match="preferences has 2 entries"):
        agvplan.solve(g, "depot", "goal", preferences=np.array([1.0, 2.0]))
    with pytest.raises(ValueError, match="finite and >= 0"):
        agvplan.solve(g, "depot", "goal", preferences=np.full(g.edge_count, -1.0))
    with pytest.raises(ValueError, match="cannot read"):
        agvplan.Graph.read(str(REPO / "no-such-file.tsv"))
    with pytest.raises(ValueError, match="distance must be finite"):
        agvplan.Graph.from_edges(["a"], ["b"], np.array([np.inf]))


def test_infeasibility_is_a_status_not_an_exception():
    # A path a - b - c: from a to a through c needs b twice.
    g = agvplan.Graph.from_edges(["a", "b"], ["b", "c"], np.array([1.0, 1.0]))
    plan = agvplan.solve(g, "a", "a", ["c"], objective="distance", max_passes=1, engine="full")
    assert plan.status == "infeasible"
    assert plan.walk == [] and plan.distance is None
    assert "passes" in plan.reason


def test_solve_many_equals_solve_in_input_order():
    g = agvplan.Graph.read(SAMPLE)
    labels = g.labels()
    rng = np.random.default_rng(7)
    missions = [(labels[i % len(labels)], "goal", [labels[(3 * i + 1) % len(labels)]]) for i in range(12)]
    prefs = rng.uniform(0.0, 1.0, size=(len(missions), g.edge_count))
    many = agvplan.solve_many(g, missions, prefs, objective="lex")
    assert len(many) == len(missions)
    for (s, e, m), row, got in zip(missions, prefs, many):
        one = agvplan.solve(g, s, e, m, objective="lex", preferences=row)
        assert (got.walk, got.distance, got.preference, got.status) == (one.walk, one.distance, one.preference, one.status)
    with pytest.raises(ValueError, match="rows"):
        agvplan.solve_many(g, missions, prefs[:3])


def test_return_edges_counts_the_walks_of_solve():
    # Closed walks through every node of berlin52 revisit nothing; the sample graph's walks
    # may take an edge twice, which the counts must show.
    g = agvplan.Graph.read(SAMPLE)
    labels = g.labels()
    rng = np.random.default_rng(3)
    missions = [(labels[i % len(labels)], labels[(5 * i + 2) % len(labels)], [labels[(7 * i + 3) % len(labels)]])
                for i in range(10)]
    prefs = rng.uniform(0.0, 1.0, size=(len(missions), g.edge_count))
    plans, uses = agvplan.solve_many(g, missions, prefs, objective="lex", eps=0.3, return_edges=True)
    assert uses.shape == (len(missions), g.edge_count) and uses.dtype == np.float64
    for (s, e, m), row, plan, used in zip(missions, prefs, plans, uses):
        one = agvplan.solve(g, s, e, m, objective="lex", eps=0.3, preferences=row)
        counts = np.zeros(g.edge_count)
        for edge in one.edges:
            counts[edge] += 1
        assert np.array_equal(used, counts) and plan.walk == one.walk
        assert used.sum() == len(one.walk) - 1
        assert abs(float(row @ used) - one.preference) < 1e-9 * max(1.0, one.preference)
    assert isinstance(agvplan.solve_many(g, missions[:1]), list)


def test_the_gil_is_released_during_a_solve():
    # While a 2 s solve runs on a thread, this thread keeps running Python.
    g = agvplan.Graph.read(str(REPO / "instances" / "tsplib" / "pcb442.tsp"))
    done = threading.Event()

    def work():
        agvplan.solve(g, "1", "1", "all", objective="distance", time_limit=2.0)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    time.sleep(0.3)  # the solve is under way (reading takes ~50 ms)
    ticks = 0
    started = time.perf_counter()
    while not done.is_set() and time.perf_counter() - started < 1.0:
        ticks += 1
    t.join()
    # Held, the GIL would give this loop a switch interval's share at most (5 ms a turn).
    assert ticks > 100_000, ticks
