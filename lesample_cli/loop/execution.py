"""Executing a fixed plan with Validate after every pick (what ``lesample execute`` does; the
loop does the same inside an episode, with replanning)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import AbstractSet, Any

from lesample.domains.grocery import Action
from lesample.loop.world import Executor, Observation

FORMAT = "lesample-observation"


def validate(hypothesis: dict[str, str] | None, action: Action, obs: Observation,
             heavy_classes: AbstractSet[str] | None = None) -> bool:
    """Validate(Psi_s, a, Phi): after a pick, is the object in hand what the sample said? With
    ``heavy_classes``, only its weight is compared. An object the hypothesis does not name
    was claimed nothing, so it cannot be a mistake."""
    if hypothesis is None or not action.is_pick or obs.picked_class is None:
        return True
    claimed = hypothesis.get(action.obj)
    if claimed is None:
        return True
    if heavy_classes is not None:
        return (claimed in heavy_classes) == (obs.picked_class in heavy_classes)
    return obs.picked_class == claimed


@dataclass
class ExecutionReport:
    hypothesis: dict[str, str] | None
    observations: list[Observation] = field(default_factory=list)
    stopped: str | None = None  # None (plan done), "validation" or "action-failed"
    remaining: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        last = self.observations[-1] if self.observations else None
        return {"format": FORMAT, "version": 1, "hypothesis": self.hypothesis,
                "executed": [o.to_dict() for o in self.observations],
                "stopped": self.stopped, "valid": self.stopped != "validation",
                "observation": last.to_dict() if last else None,
                "remaining": self.remaining}


def execute_plan(world: Executor, actions: list[Action],
                 hypothesis: dict[str, str] | None) -> ExecutionReport:
    report = ExecutionReport(hypothesis)
    for k, action in enumerate(actions):
        obs = world.execute(action)
        report.observations.append(obs)
        if not obs.success:
            report.stopped = "action-failed"
        elif not validate(hypothesis, action, obs):
            report.stopped = "validation"
        if report.stopped:
            report.remaining = [str(a) for a in actions[k + 1:]]
            break
    return report
