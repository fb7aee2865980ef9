"""Task planning for a hypothesis: write it as a PDDL problem, solve it with Fast Downward.

The one place where the methods meet the planner; it counts the calls and the time spent.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from lesample.domains import grocery
from lesample import fd_wrapper
from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.domains.grocery import Action, problem_pddl
from lesample.core.scenegraph import SceneGraph


@dataclass
class PlannerOptions:
    domain: str | None = None  # the grocery domain shipped with lesample when None
    search: str | None = None
    alias: str | None = None
    time_limit: float | None = None
    driver: str | None = None
    inprocess: bool = False  # fd_wrapper.plan_inprocess: the same plans, faster


@dataclass
class TaskPlanner:
    options: PlannerOptions = field(default_factory=PlannerOptions)
    catalogue: Catalogue = field(default_factory=default_catalogue)
    calls: int = 0
    seconds: float = 0.0
    last: fd_wrapper.PlanResult | None = None  # the last call's result, command line included

    def __post_init__(self) -> None:
        self._scratch = tempfile.TemporaryDirectory(prefix="lesample-plan-")
        self.domain = self.options.domain or str(grocery.DOMAIN_PDDL)

    def problem(self, graph: SceneGraph, hypothesis: dict[str, str]) -> str:
        return problem_pddl(graph, hypothesis, self.catalogue.heavy_classes)

    def solve(self, graph: SceneGraph, hypothesis: dict[str, str]) -> list[Action]:
        """A plan to the goal if the world were as ``hypothesis`` says; raises
        UnsolvableError (and the other planner errors) when there is none."""
        path = Path(self._scratch.name) / f"problem{self.calls}.pddl"
        path.write_text(self.problem(graph, hypothesis))
        start = time.perf_counter()
        self.calls += 1
        try:
            solve = fd_wrapper.plan_inprocess if self.options.inprocess else fd_wrapper.plan
            self.last = solve(self.domain, path, search=self.options.search,
                              alias=self.options.alias, time_limit=self.options.time_limit,
                              driver=self.options.driver)
        finally:
            self.seconds += time.perf_counter() - start
            path.unlink(missing_ok=True)
        return [Action.parse(a) for a in self.last.actions]

    def close(self) -> None:
        self._scratch.cleanup()
