"""Type stubs of agvplan's compiled core."""

from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Mandatory = Union[str, Sequence[str]]

class Graph:
    """An undirected graph with a distance (and optionally a preference) on every edge."""

    @staticmethod
    def read(path: str, format: Optional[str] = None) -> "Graph": ...
    @staticmethod
    def from_edges(
        u: Sequence[Any],
        v: Sequence[Any],
        distance: npt.NDArray[np.float64],
        preference: Optional[npt.NDArray[np.float64]] = None,
    ) -> "Graph": ...
    @property
    def node_count(self) -> int: ...
    @property
    def edge_count(self) -> int: ...
    def labels(self) -> list[str]: ...
    def edges(self) -> dict[str, np.ndarray]: ...

class Plan:
    """The outcome of a solve."""

    status: str
    walk: list[str]
    edges: list[int]
    distance: Optional[float]
    preference: Optional[float]
    objective: Optional[float]
    bound: Optional[float]
    gap: Optional[float]
    engine: str
    reason: Optional[str]
    notes: list[str]
    solve_seconds: float
    json: str
    def report(self) -> dict[str, Any]: ...

class Front:
    """The exact Pareto front of a mission."""

    status: str
    distance: list[float]
    preference: list[float]
    walks: list[list[str]]
    pieces: int
    seconds: Tuple[float, float]
    def to_numpy(self) -> npt.NDArray[np.float64]: ...
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...

def solve(
    graph: Graph,
    start: str,
    end: str,
    mandatory: Mandatory = ...,
    *,
    objective: str = "lex",
    eps: float = 0.0,
    lam: float = 1.0,
    probe: str = "greedy",
    preferences: Optional[npt.NDArray[np.float64]] = None,
    engine: str = "auto",
    time_limit: Optional[float] = None,
    max_passes: Optional[int] = None,
    lp_bound: str = "auto",
) -> Plan: ...
def solve_many(
    graph: Graph,
    missions: Sequence[Tuple[str, str, Mandatory]],
    preferences: Optional[npt.NDArray[np.float64]] = None,
    *,
    objective: str = "lex",
    eps: float = 0.0,
    lam: float = 1.0,
    probe: str = "greedy",
    engine: str = "auto",
    time_limit: Optional[float] = None,
    max_passes: Optional[int] = None,
    lp_bound: str = "auto",
    return_edges: bool = False,
) -> Union[list[Plan], Tuple[list[Plan], npt.NDArray[np.float64]]]: ...
def pareto_front(
    graph: Graph,
    start: str,
    end: str,
    mandatory: Mandatory = ...,
    *,
    preferences: Optional[npt.NDArray[np.float64]] = None,
    time_limit: Optional[float] = None,
) -> Front: ...
def features(
    graph: Graph, weather: Tuple[int, int, int], set: str = "paper"
) -> Tuple[npt.NDArray[np.float64], list[str]]: ...

class Replanner:
    """Plans and replans missions on one graph, keeping the Pareto searches still valid."""

    def __init__(
        self,
        graph: Graph,
        *,
        objective: str = "lex",
        eps: float = 0.0,
        lam: float = 1.0,
        probe: str = "greedy",
        preferences: Optional[npt.NDArray[np.float64]] = None,
        engine: str = "auto",
        time_limit: Optional[float] = None,
        lp_bound: str = "auto",
    ) -> None: ...
    def plan(self, start: str, end: str, mandatory: Mandatory = ...) -> Plan: ...
    def replan(
        self,
        current: str,
        end: str,
        mandatory: Sequence[str],
        *,
        visited: Sequence[str] = ...,
        blocked: Sequence[Tuple[str, str]] = ...,
        recost: Optional[
            Union[dict[Tuple[str, str], float], Sequence[Tuple[Tuple[str, str], float]]]
        ] = None,
        new_mandatory: Sequence[str] = ...,
    ) -> Plan: ...
    @property
    def graph(self) -> Graph: ...

def experiment(
    protocol: Optional[str] = "new-map",
    *,
    learners: Optional[Sequence[Tuple[str, str]]] = None,
    shard: Optional[Tuple[int, int]] = None,
    graph: Optional[str] = None,
    instances: Optional[str] = None,
    models: str = "results",
    out_dir: str = "results",
    force: bool = False,
) -> dict[str, Any]: ...
def merge(shards: Sequence[str], out_dir: str, *, force: bool = False) -> list[str]: ...
def join_tables(out_dir: str, *, force: bool = False) -> list[str]: ...
def experiment_world(
    world: int,
    worlds: int,
    *,
    per_group: int = 50,
    graph: Optional[str] = None,
    models: str = "results",
    out_dir: str = "results",
    force: bool = False,
) -> str: ...
def merge_worlds(files: Sequence[str], out_dir: str, *, force: bool = False) -> str: ...
