"""Task planning for a hypothesis with Fast Downward: the adapter behind the core's
``Planner`` interface (``lesample.core.planner``).

For the shipped grocery domain the task is written directly as SAS+ (``domains.grocery.sas``)
and only FD's search binary runs, as a subprocess; with ``translator="fd"``, another domain,
an alias or another driver, the hypothesis is written as a PDDL problem and translated by FD
(in this process, or by the fast-downward.py driver). Every call is bounded by the per-call
limit and by the decision's deadline (what is left of the episode). It counts the calls and
keeps each call's timings.
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from lesample import fd_wrapper
from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.core.planner import Deadline
from lesample.core.scenegraph import SceneGraph
from lesample.domains import grocery
from lesample.domains.grocery import Action, problem_pddl, sas
from lesample.errors import LesampleError, PlannerTimeout

TRANSLATORS = ("direct", "fd")  # SAS+ written by lesample (grocery only), or FD's translator


@dataclass
class PlannerOptions:
    domain: str | None = None  # the grocery domain shipped with lesample when None
    search: str | None = None  # fd_wrapper.DEFAULT_SEARCH when None
    alias: str | None = None
    time_limit: float | None = None  # seconds per plan call (the episode's deadline also holds)
    driver: str | None = None
    inprocess: bool = True  # False: a fast-downward.py driver call per plan (same plans)
    translator: str = "direct"  # "fd": FD's translator on a PDDL problem, even for grocery


@dataclass(frozen=True)
class PlanCall:
    """One call's timings: ``seconds`` in all (wall), ``cpu`` the CPU seconds it used (this
    process and the planner's), ``write`` writing the task, ``search`` as FD's search reports
    it (None when it did not finish)."""
    seconds: float
    cpu: float
    write: float
    search: float | None
    actions: int | None  # None: no plan (unsolvable, timed out, ...)
    outcome: str = "plan"  # or the error's class name


def cpu_seconds() -> float:
    """CPU time of this process and of its children that have ended."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


@dataclass
class TaskPlanner:
    options: PlannerOptions = field(default_factory=PlannerOptions)
    catalogue: Catalogue = field(default_factory=default_catalogue)
    deadline: Deadline = field(default_factory=Deadline)
    calls: int = 0
    seconds: float = 0.0
    last: fd_wrapper.PlanResult | None = None  # the last call's result, command line included
    log: list[PlanCall] = field(default_factory=list)
    # ground actions the world refused for good (``pack-heavy o6 slot9``: the arm cannot set
    # that item down there), which no plan of this planner's may use again; the episode adds
    # them. Left out of the SAS task in process; the driver (alias, driver) keeps them.
    refused: set[str] = field(default_factory=set)

    def __post_init__(self) -> None:
        self._scratch: tempfile.TemporaryDirectory | None = None  # for PDDL problems, if any
        self.domain = self.options.domain or str(grocery.DOMAIN_PDDL)
        if self.options.translator not in TRANSLATORS:
            raise ValueError(f"unknown translator {self.options.translator!r}")

    @property
    def direct(self) -> bool:
        """Whether calls write the SAS+ task directly (the grocery domain, no driver)."""
        o = self.options
        return (o.translator == "direct" and o.inprocess and o.domain is None and not o.alias
                and not o.driver and not os.environ.get(fd_wrapper.planner.ENV_DRIVER))

    def problem(self, graph: SceneGraph, hypothesis: Mapping[str, str]) -> str:
        return problem_pddl(graph, hypothesis, self.catalogue.heavy_classes)

    def solve(self, graph: SceneGraph, hypothesis: Mapping[str, str]) -> list[Action]:
        """A plan to the goal if the world were as ``hypothesis`` says; raises
        UnsolvableError, PlannerTimeout (the call's limit or the deadline) and the other
        planner errors."""
        start, cpu = time.perf_counter(), cpu_seconds()
        self.calls += 1
        limit = self.deadline.limit(self.options.time_limit)
        written, search = start, None
        try:
            if limit is not None and limit <= 0:
                raise PlannerTimeout("no time left for a plan call (the episode's deadline)")
            if self.direct:
                task = sas.sas_task(graph, {o: c in self.catalogue.heavy_classes
                                            for o, c in hypothesis.items()})
                task = fd_wrapper.without_operators(task, sas.operator_names(graph, self.refused))
                written = time.perf_counter()
                result = self.last = fd_wrapper.search_sas(task, search=self.options.search,
                                                           time_limit=limit,
                                                           source="<grocery task>")
                actions = sas.plan(graph, result.actions)
            else:
                result, written = self._solve_pddl(graph, hypothesis, limit)
                actions = [Action.parse(a) for a in result.actions]
            search = result.search_time
        except LesampleError as err:
            self._record(start, cpu, written, search, None, type(err).__name__)
            raise
        self._record(start, cpu, written, search, len(actions))
        return actions

    def _solve_pddl(self, graph, hypothesis, limit):
        if self._scratch is None:
            self._scratch = tempfile.TemporaryDirectory(prefix="lesample-plan-")
        path = Path(self._scratch.name) / f"problem{self.calls}.pddl"
        path.write_text(self.problem(graph, hypothesis))
        written = time.perf_counter()
        try:
            solve = fd_wrapper.plan_inprocess if self.options.inprocess else fd_wrapper.plan
            extra = {"without": self.refused} if self.options.inprocess else {}
            self.last = solve(self.domain, path, search=self.options.search,
                              alias=self.options.alias, time_limit=limit,
                              driver=self.options.driver, **extra)
            return self.last, written
        finally:
            path.unlink(missing_ok=True)

    def _record(self, start: float, cpu: float, written: float, search: float | None,
                actions: int | None, outcome: str = "plan") -> None:
        seconds = time.perf_counter() - start
        self.seconds += seconds
        self.log.append(PlanCall(seconds, cpu_seconds() - cpu, written - start, search, actions,
                                 outcome))

    def close(self) -> None:
        if self._scratch is not None:
            self._scratch.cleanup()
