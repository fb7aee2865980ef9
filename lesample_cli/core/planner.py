"""What the methods need of a task planner, and the clock a decision runs against.

The methods call ``Planner.solve`` and nothing else; the Fast Downward adapter
(``lesample.loop.planning.TaskPlanner``) implements it, and the core never imports it, so the
core and the methods load no subprocess machinery.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Mapping, Protocol

from lesample.core.scenegraph import SceneGraph
from lesample.domains.grocery.semantics import Action


class Planner(Protocol):
    calls: int  # plan calls so far
    seconds: float  # wall seconds spent in them

    def solve(self, graph: SceneGraph, hypothesis: Mapping[str, str]) -> list[Action]:
        """A plan to the goal if the world were as ``hypothesis`` (object id -> class) says.

        Raises UnsolvableError when there is none, PlannerTimeout when the time allowed
        ran out, and the other planner errors."""
        ...


@dataclass
class Deadline:
    """The time by which the current decision must end (``time.perf_counter`` seconds), set
    by the episode from what is left of its timeout; None: no bound."""
    at: float | None = None

    def set(self, seconds: float | None) -> None:
        self.at = None if seconds is None else time.perf_counter() + seconds

    def remaining(self) -> float | None:
        return None if self.at is None else self.at - time.perf_counter()

    def limit(self, own: float | None) -> float | None:
        """The tighter of ``own`` (a per-call limit, or None) and the time left."""
        left = self.remaining()
        if left is None:
            return own
        return left if own is None else min(own, left)
