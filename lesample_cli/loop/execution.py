"""Executing a fixed plan with Validate after every pick (what ``lesample execute`` does; the
loop does the same inside an episode, with replanning)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import AbstractSet, Any

from lesample.core.belief import Belief
from lesample.core.scenegraph import SceneGraph
from lesample.domains.grocery import Action
from lesample.errors import FormatError
from lesample.fileio import check_header, display_name, load_json
from lesample.loop.world import Executor, Observation

FORMAT = "lesample-observation"
VERSION = 1
MAX_STEPS = 10_000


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
        return {"format": FORMAT, "version": VERSION, "hypothesis": self.hypothesis,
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


# --- reading an observation back, and folding it into a belief (lesample update) ----------

def _mapping(value: Any, what: str, kind: type, fail) -> dict[str, Any]:
    def good(k: Any, v: Any) -> bool:
        return isinstance(k, str) and isinstance(v, kind) and not isinstance(v, bool)

    if not isinstance(value, dict) or not all(good(k, v) for k, v in value.items()):
        raise fail(f"{what}: expected a mapping of object ids to {kind.__name__}s")
    return value


def _step(entry: Any, k: int, source: str) -> tuple[Action, Observation]:
    def fail(message: str) -> FormatError:
        return FormatError(f"executed[{k}]: {message}", source=source)

    if not isinstance(entry, dict) or not isinstance(entry.get("action"), str):
        raise fail("expected a mapping with an 'action' string")
    try:
        action = Action.parse(entry["action"])
    except ValueError as err:
        raise fail(str(err)) from None
    success, seen = entry.get("success"), entry.get("picked_class")
    if not isinstance(success, bool):
        raise fail("success: expected true or false")
    if seen is not None and not isinstance(seen, str):
        raise fail("picked_class: expected a class name or null")
    graph = None
    if "support" in entry:
        support = _mapping(entry["support"], "support", str, fail)
        slots = _mapping(entry.get("slot", {}), "slot", int, fail)
        graph = SceneGraph(support, slots)
    return action, Observation(str(action), success, picked_class=seen, graph=graph)


def load_observation(path: str) -> list[tuple[Action, Observation]]:
    """The executed steps of an observation file (``lesample execute -o``), checked."""
    source = display_name(path)
    data = load_json(path)
    check_header(data, FORMAT, VERSION, source, "observation file")
    executed = data.get("executed")
    if not isinstance(executed, list):
        raise FormatError("executed: expected a list", source=source)
    if len(executed) > MAX_STEPS:
        raise FormatError(f"executed: more than {MAX_STEPS} steps", source=source)
    return [_step(entry, k, source) for k, entry in enumerate(executed)]


def fold(belief: Belief, steps: list[tuple[Action, Observation]], source: str) -> Belief:
    """The belief after the executed steps, as the loop updates it: every class seen in the
    hand collapses that object's belief (seen, so a later replan cannot forget it), and the
    structure (supports, slots, the object in hand) is the last one observed."""
    known = set(belief.ids())
    for k, (action, obs) in enumerate(steps):
        if not (obs.success and action.is_pick and obs.picked_class is not None):
            continue
        if action.obj not in known:
            raise FormatError(f"executed[{k}]: object {action.obj!r} is not in the belief",
                              source=source)
        if obs.picked_class not in belief.classes:
            raise FormatError(f"executed[{k}]: unknown class {obs.picked_class!r}", source=source)
        belief = belief.collapse(action.obj, obs.picked_class)
    graphs = [obs.graph for _, obs in steps if obs.graph is not None]
    if graphs:
        seen = graphs[-1]
        old = belief.graph
        support = {o: seen.support.get(o, old.support[o]) for o in belief.ids()}
        slots = {o: (seen.slot.get(o) if o in seen.support else old.slot.get(o))
                 for o in belief.ids()}
        graph = SceneGraph(support, {o: s for o, s in slots.items() if s is not None},
                           old.box_slots)
        graph.check(source)
        belief = belief.with_graph(graph)
    return belief
