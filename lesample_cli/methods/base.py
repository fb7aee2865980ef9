"""What every method shares: its context, its decision, and the search for a solvable
hypothesis."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Protocol

import numpy as np

from lesample.core.belief import Belief
from lesample.core.catalogue import Catalogue
from lesample.core.planner import Deadline, Planner
from lesample.errors import NoPlanError, UnsolvableError
from lesample.domains.grocery import Action, hypothesis_feasible
from lesample.loop.world import Observation


@dataclass
class MethodContext:
    planner: Planner  # the core's interface; Fast Downward behind it (loop.planning)
    catalogue: Catalogue
    rng: np.random.Generator
    options: dict[str, Any] = field(default_factory=dict)
    deadline: Deadline = field(default_factory=Deadline)  # when the current decision must end


@dataclass(frozen=True)
class Decision:
    # the scene graph the actions were planned for, which Validate checks picks against; None
    # for a method that plans in belief space and so commits to no hypothesis
    hypothesis: dict[str, str] | None
    actions: list[Action]
    commit: int | None = None  # execute at most this many actions, then decide again
    rejected: int = 0  # hypotheses drawn and found infeasible before this one
    # Validate by weight: a pick is a mistake only when its class's weight differs from the
    # hypothesis's (the plan depends on nothing else); an object missing from the hypothesis
    # is claimed nothing
    by_weight: bool = False
    # weights (as classes) the plan assumed for objects the hypothesis claims nothing about:
    # after such an object's pick the plan goes on only if the weight seen is this one; if not,
    # the decision ends there (no mistake: nothing was claimed) and the method decides again
    provisional: dict[str, str] | None = None


class Method(Protocol):
    name: str

    def decide(self, belief: Belief) -> Decision: ...

    def update(self, belief: Belief, action: Action, observation: Observation) -> None: ...


def plan_first_solvable(ctx: MethodContext, belief: Belief,
                        hypotheses: Iterable[dict[str, str]], commit: int | None = None) -> Decision:
    """Plan for the first of ``hypotheses`` whose goal is reachable.

    Infeasible hypotheses (more heavy items than box slots, or light items with nothing to
    rest on) are rejected without a planner call; the planner's own unsolvability proof
    catches whatever that check does not.
    """
    rejected = 0
    for hypothesis in hypotheses:
        if not hypothesis_feasible(belief.graph, hypothesis, ctx.catalogue.heavy_classes):
            rejected += 1
            continue
        try:
            return Decision(hypothesis, ctx.planner.solve(belief.graph, hypothesis), commit,
                            rejected)
        except UnsolvableError:
            rejected += 1
    raise NoPlanError(f"no solvable hypothesis among {rejected} tried")
