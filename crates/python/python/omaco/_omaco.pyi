"""Type stubs of the extension module omaco._omaco (re-exported by omaco)."""

import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, "os.PathLike[str]"]
NodeId = Union[str, int]

class OmacoError(ValueError):
    """Base class of every error omaco raises for bad input."""

class ScenarioError(OmacoError):
    """A scenario was refused; the message names the file, the key and, where known, the line."""

class PlanFileError(OmacoError):
    """A plan file (omaco-plan/1) could not be read, used or written."""

class PlannerError(OmacoError):
    """An unknown planner, a bad planner parameter, or a problem no planner can fly."""

class Scenario:
    """A validated scenario (site, fleet, horizon, cost settings) with its discretised graph."""

    @staticmethod
    def from_toml(path_or_text: Union[PathLike, str]) -> "Scenario":
        """Reads a scenario from a TOML file or from TOML text (a str with a newline or '=')."""
    @staticmethod
    def from_graph(
        nodes: Union[Mapping[NodeId, Tuple[float, float]], Sequence[Tuple[float, float]]],
        edges: Union[str, Sequence[Union[Tuple[NodeId, NodeId], Tuple[NodeId, NodeId, float]]]],
        periods: Union[float, Sequence[float], Mapping[NodeId, float]],
        *,
        steps: int,
        uavs: Optional[int] = None,
        start: Optional[NodeId] = None,
        starts: Optional[Sequence[NodeId]] = None,
        segment_length: float = 40.0,
        speed: float = 8.0,
        weight: float = 0.6,
        reading: str = "paper",
        name: str = "graph",
    ) -> "Scenario":
        """A scenario made of Python values, checked as a scenario file is."""
    @staticmethod
    def import_patrolling_sim(
        path: PathLike,
        *,
        uavs: int = 3,
        steps: int = 500,
        scale: float = 1.0,
        period: Optional[float] = None,
    ) -> "Scenario":
        """A scenario from a patrolling_sim .graph map, as `omaco import-graph` makes it."""
    @staticmethod
    def builtin(name: str) -> "Scenario":
        """One of the shipped scenarios, e.g. "paper-complete-10"."""
    @staticmethod
    def builtin_names() -> List[str]:
        """Names of the shipped scenarios."""
    def to_toml(self) -> str:
        """The scenario as the TOML of a scenario file."""
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str:
        """Where the scenario came from, as messages name it."""
    @property
    def labels(self) -> List[str]:
        """Ids of the task nodes, in index order."""
    @property
    def task_count(self) -> int:
        """N: generalised nodes 0..N are the task nodes."""
    @property
    def node_count(self) -> int:
        """|V'|: task and virtual nodes."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Positions of all generalised nodes, metres, shape (|V'|, 2)."""
    @property
    def graph_edges(self) -> npt.NDArray[np.int64]:
        """Edges of the discretised graph by generalised node index, shape (E', 2)."""
    @property
    def edges(self) -> List[Tuple[int, int, float]]:
        """Edges of the task graph: (a, b, length in metres) by task node index."""
    @property
    def periods(self) -> npt.NDArray[np.float64]:
        """T_i in seconds, one per task node."""
    @property
    def uavs(self) -> int: ...
    @property
    def starts(self) -> npt.NDArray[np.int64]:
        """The start of each UAV, as task node indices."""
    @property
    def steps(self) -> int:
        """K."""
    @property
    def step_seconds(self) -> float: ...
    @property
    def segment_length(self) -> float: ...
    @property
    def speed(self) -> float: ...
    @property
    def weight(self) -> float: ...
    @property
    def reading(self) -> str: ...
    @property
    def solver(self) -> Dict[str, Any]:
        """The scenario's [solver] table (only the keys it sets)."""

class Plan:
    """A plan: one path of K generalised nodes per UAV, with its costs and checker report."""

    @property
    def paths(self) -> npt.NDArray[np.int64]:
        """Shape (M, K); paths[m, k - 1] is the node of UAV m + 1 at step k (-1 pads a short path)."""
    @property
    def metrics(self) -> Dict[str, Any]:
        """j1, j2, j, min_entropy, entropies, feasible, violations, swaps, forced_moves,
        per_node (dict of arrays), and idleness / privacy where present."""
    def evaluate(self) -> Dict[str, Any]:
        """The model's costs recomputed from the paths (the keys of `metrics`)."""
    def check(self) -> List[Dict[str, Any]]:
        """Every broken constraint: {"constraint", "step", "uav", "detail"}; [] when feasible."""
    @property
    def feasible(self) -> bool: ...
    def mismatches(self) -> List[str]:
        """Where the costs the plan carries differ from those recomputed."""
    def save(self, path: PathLike) -> None:
        """Writes the plan file (omaco-plan/1)."""
    @staticmethod
    def load(path: PathLike) -> "Plan":
        """Reads a plan file and rebuilds its instance from the file alone."""
    def to_json(self) -> str: ...
    @property
    def scenario(self) -> str: ...
    @property
    def planner(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def params(self) -> Dict[str, Any]: ...
    @property
    def uavs(self) -> int: ...
    @property
    def horizon(self) -> int: ...
    @property
    def step_seconds(self) -> float: ...
    @property
    def task_count(self) -> int: ...
    @property
    def labels(self) -> List[str]: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]: ...
    @property
    def graph_edges(self) -> npt.NDArray[np.int64]: ...
    @property
    def history(self) -> Optional[Dict[str, Any]]:
        """How the planner's run went (None for a loaded or evaluated plan)."""

def solve(
    scenario: Scenario,
    planner: Optional[str] = None,
    seed: Optional[int] = None,
    *,
    progress: Optional[Callable[[int, int, float], object]] = None,
    threads: Optional[int] = None,
    **params: Union[int, float],
) -> Plan:
    """Plans a scenario; planner and seed default to its [solver] table, else "omaco-ls" and 1."""

def evaluate(
    scenario: Scenario,
    paths: Union[Sequence[Sequence[int]], npt.ArrayLike],
    *,
    planner: str = "python",
    seed: int = 0,
) -> Plan:
    """Scores paths made by any code with the model; returns them as a Plan."""

def planner_names() -> List[str]:
    """Names of every planner solve knows."""
