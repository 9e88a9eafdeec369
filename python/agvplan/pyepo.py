"""PyEPO's ``optModel`` on agvplan's exact planner, so that PyEPO's losses (SPO+, PFYL, ...)
train on agvplan's budget decision unchanged.

The decision is the one of ``agvplan train --loss spo+`` and the trade-off curves: on a fixed
graph and mission, the walk of least cost ``c`` (one entry an edge, by edge id) within
``(1 + eps)`` of the shortest distance, exact (``agvplan.solve(objective="lex", eps=eps)``: the
least-cost walk within the budget, the shortest among ties). ``solve()`` returns the walk as
edge-use counts (a walk may take an edge more than once) and its cost ``c . w``.

Costs must be finite. agvplan plans on costs of at least zero; SPO+ asks for ``2 c_hat - c``,
which can be negative: ``setObj`` clips it at zero, as agvplan's own SPO+ does
(``src/learn/spo_plus.rs``), and the objective returned is the clipped cost's.

>>> import agvplan, numpy as np
>>> from agvplan.pyepo import AgvplanModel
>>> g = agvplan.Graph.from_edges(["a", "b", "a"], ["b", "c", "c"], np.array([1.0, 1.0, 1.5]))
>>> m = AgvplanModel(g, "a", "c", [], eps=0.5)
>>> m.setObj(np.array([5.0, 5.0, 1.0]))
>>> w, obj = m.solve()
>>> w.tolist(), obj
([0.0, 0.0, 1.0], 1.0)

With PyEPO installed, ``AgvplanModel`` is a ``pyepo.model.opt.optModel``; without it, the same
class on a stand-in base (``PYEPO``: whether PyEPO was found).
"""

import numpy as np

from . import _agvplan

try:  # PyEPO imports torch: a heavy, optional dependency.
    from pyepo import EPO
    from pyepo.model.opt import optModel as _Base

    PYEPO = True
    _MINIMIZE = EPO.MINIMIZE
except ImportError:
    PYEPO = False
    _MINIMIZE = 1

    class _Base:
        """A stand-in for ``pyepo.model.opt.optModel`` where PyEPO is not installed."""

        def __init__(self):
            if not hasattr(self, "modelSense"):
                self.modelSense = _MINIMIZE
            self._model, self.x = self._getModel()

        @property
        def num_cost(self):
            return len(self.x)


class AgvplanModel(_Base):
    """The budget decision on ``graph`` for the mission ``start`` -> ``end`` through
    ``mandatory`` (labels, or ``"all"``), distance budget ``eps`` (0.3: the experiment's),
    solved by agvplan's exact engines (``engine``, as ``agvplan.solve``)."""

    def __init__(self, graph, start, end, mandatory=(), *, eps=0.3, engine="auto"):
        if not (0.0 <= eps <= 10.0):
            raise ValueError(f"eps must be in [0, 10], got {eps}")
        self.graph = graph
        self.start = start
        self.end = end
        self.mandatory = mandatory if isinstance(mandatory, str) else list(mandatory)
        self.eps = float(eps)
        self.engine = engine
        self.modelSense = _MINIMIZE
        self._cost = None
        super().__init__()

    def _getModel(self):
        # No solver model to hold: the decision variables are the edges, by id.
        return None, list(range(self.graph.edge_count))

    def setObj(self, c):
        """Sets the cost of each edge (length ``edge_count``); negative entries are clipped at
        zero."""
        c = np.asarray(c, dtype=np.float64).reshape(-1)
        if c.shape[0] != self.graph.edge_count:
            raise ValueError(f"{c.shape[0]} costs for {self.graph.edge_count} edges")
        if not np.all(np.isfinite(c)):
            raise ValueError("costs must be finite")
        self._cost = np.maximum(c, 0.0)

    def solve(self):
        """The decision at the costs set: ``(w, obj)``, ``w`` the walk's edge-use counts and
        ``obj`` its cost."""
        if self._cost is None:
            raise ValueError("set the costs with setObj(c) before solve()")
        plan = _agvplan.solve(
            self.graph,
            self.start,
            self.end,
            self.mandatory,
            objective="lex",
            eps=self.eps,
            preferences=self._cost,
            engine=self.engine,
        )
        if not plan.walk:
            raise RuntimeError(f"no walk: {plan.status}")
        w = np.zeros(self.graph.edge_count)
        np.add.at(w, np.asarray(plan.edges, dtype=np.int64), 1.0)
        return w, float(self._cost @ w)

    def copy(self):
        """A model of the same decision (the graph is shared: agvplan never changes it)."""
        twin = AgvplanModel(
            self.graph, self.start, self.end, self.mandatory, eps=self.eps, engine=self.engine
        )
        twin._cost = None if self._cost is None else self._cost.copy()
        return twin

    def addConstr(self, coefs, rhs):
        raise NotImplementedError("agvplan's decision takes no extra constraints")

    def relax(self):
        raise NotImplementedError("agvplan's decision is exact; it has no relaxation")
