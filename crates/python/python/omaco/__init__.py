"""omaco: multi-UAV persistent-monitoring planners (OMACO and others), the model and the
plan files, from Python.

    >>> import omaco
    >>> plan = omaco.solve(omaco.Scenario.builtin("paper-complete-10"), seed=1)
    >>> plan.metrics["j"]            # the same J as `omaco solve --seed 1`

See docs/python.md of the repository for a worked example.
"""

from ._omaco import (
    OmacoError,
    Plan,
    PlanFileError,
    PlannerError,
    Scenario,
    ScenarioError,
    __version__,
    evaluate,
    planner_names,
    solve,
)

__all__ = [
    "OmacoError",
    "Plan",
    "PlanFileError",
    "PlannerError",
    "Scenario",
    "ScenarioError",
    "__version__",
    "evaluate",
    "planner_names",
    "solve",
]
