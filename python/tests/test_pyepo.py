"""agvplan.pyepo: the budget decision as PyEPO's optModel. The model itself is tested
everywhere; its use by PyEPO's own losses only where PyEPO (and torch) is installed."""

import itertools

import numpy as np
import pytest

import agvplan
from agvplan.pyepo import PYEPO, AgvplanModel


def ladder():
    # Two routes a -> d: the short one over b (2 + 2), the long one over c (3 + 3), and a
    # detour b - c.
    return agvplan.Graph.from_edges(["a", "b", "a", "c", "b"], ["b", "d", "c", "d", "c"],
                                    np.array([2.0, 2.0, 3.0, 3.0, 1.5]))


def test_the_model_solves_the_budget_decision_exactly():
    g = ladder()
    cheap_long = np.array([5.0, 5.0, 1.0, 1.0, 9.0])
    within = AgvplanModel(g, "a", "d", eps=0.5)
    within.setObj(cheap_long)
    w, obj = within.solve()
    assert w.tolist() == [0, 0, 1, 1, 0] and obj == 2.0
    # The long route is 50 % longer: at eps 0.3 it is out of budget, the short one is kept.
    tight = AgvplanModel(g, "a", "d", eps=0.3)
    tight.setObj(cheap_long)
    w, obj = tight.solve()
    assert w.tolist() == [1, 1, 0, 0, 0] and obj == 10.0
    assert tight.num_cost == g.edge_count == 5


def test_the_decision_is_the_least_cost_walk_within_the_budget_among_all_walks():
    # Every simple path a -> d, by enumeration, against the model on random costs.
    g = ladder()
    ends = [("a", "b"), ("b", "d"), ("a", "c"), ("c", "d"), ("b", "c")]
    length = np.array([2.0, 2.0, 3.0, 3.0, 1.5])
    paths = []
    for k in range(1, 6):
        for edges in itertools.permutations(range(5), k):
            node, ok = "a", True
            for e in edges:
                u, v = ends[e]
                if node not in (u, v):
                    ok = False
                    break
                node = v if node == u else u
            if ok and node == "d":
                w = np.zeros(5)
                w[list(edges)] = 1
                paths.append(w)
    rng = np.random.default_rng(0)
    model = AgvplanModel(g, "a", "d", eps=0.6)
    shortest = min(length @ w for w in paths)
    for _ in range(20):
        c = rng.uniform(0.0, 5.0, 5)
        model.setObj(c)
        _, obj = model.solve()
        best = min(c @ w for w in paths if length @ w <= 1.6 * shortest + 1e-9)
        assert abs(obj - best) < 1e-9


def test_negative_costs_are_clipped_and_bad_costs_refused():
    g = ladder()
    model = AgvplanModel(g, "a", "d", eps=0.5)
    model.setObj(np.array([-1.0, -1.0, 1.0, 1.0, 0.0]))
    w, obj = model.solve()
    assert w.tolist() == [1, 1, 0, 0, 0] and obj == 0.0
    with pytest.raises(ValueError, match="4 costs for 5 edges"):
        model.setObj(np.zeros(4))
    with pytest.raises(ValueError, match="finite"):
        model.setObj(np.array([np.nan, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="setObj"):
        AgvplanModel(g, "a", "d").solve()
    twin_w, twin_obj = model.copy().solve()
    assert np.array_equal(twin_w, w) and twin_obj == obj


def test_the_module_example_runs():
    import doctest

    import agvplan.pyepo

    assert doctest.testmod(agvplan.pyepo).failed == 0


@pytest.mark.skipif(not PYEPO, reason="PyEPO is not installed (it needs torch): pip install pyepo torch")
def test_pyepo_spo_plus_runs_on_the_model():
    import torch
    from pyepo.func import SPOPlus

    g = ladder()
    model = AgvplanModel(g, "a", "d", eps=0.6)
    spop = SPOPlus(model, processes=1)
    c = torch.tensor([[5.0, 5.0, 1.0, 1.0, 9.0]], dtype=torch.float64)
    model.setObj(c[0].numpy())
    w, z = model.solve()
    pred = torch.tensor([[1.0, 1.0, 5.0, 5.0, 9.0]], dtype=torch.float64, requires_grad=True)
    loss = spop(pred, c, torch.tensor(np.array([w])), torch.tensor([[z]], dtype=torch.float64))
    loss.backward()
    assert loss.item() > 0 and pred.grad is not None
