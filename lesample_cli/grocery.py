"""The grocery-packing domain: actions, their semantics, and PDDL problems for Fast Downward.

The planner reads ``domains/grocery.pddl``; this module mirrors its semantics for the symbolic
simulator and for replaying plans in the tests, and writes problems against it.  The domain
corrects the paper's printed schemas (Section VI-C), whose ``pick`` never frees the support:

* ``pick ?x`` from the table, ``unstack ?x ?y`` from another object (``?y`` becomes clear),
  ``unpack ?x ?s`` from box floor slot ``?s``: each needs ``?x`` clear and the hand empty;
* ``put-down ?x`` on the table (free space is unbounded): unstacking and recovery;
* ``pack-heavy ?x ?s``: a heavy item onto a free box floor slot, and nothing else there;
* ``pack-light ?x ?y``: a light item on top of a clear packed item, and nowhere else in the box.

Goal: every detected object packed.  Because only heavy items reach the floor and nothing can
go on a light item but a light one, every goal state has heavy items at the bottom.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import AbstractSet, Mapping

from lesample_cli.errors import FormatError
from lesample_cli.scenegraph import BOX, HAND, TABLE, SceneGraph

PICKS = ("pick", "unstack", "unpack")
PLACES = ("put-down", "pack-heavy", "pack-light")
ARITY = {"pick": 1, "unstack": 2, "unpack": 2, "put-down": 1, "pack-heavy": 2, "pack-light": 2}
HYPOTHESIS_TAG = ";; lesample-hypothesis "
NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


@dataclass(frozen=True)
class Action:
    name: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"({' '.join((self.name,) + self.args)})"

    @property
    def obj(self) -> str:
        """The object the action moves: always its first argument."""
        return self.args[0]

    @property
    def is_pick(self) -> bool:
        return self.name in PICKS

    @classmethod
    def parse(cls, text: str) -> "Action":
        words = text.strip().strip("()").lower().split()
        if not words or words[0] not in ARITY or len(words) - 1 != ARITY[words[0]]:
            raise ValueError(f"not a grocery action: {text.strip()!r}")
        return cls(words[0], tuple(words[1:]))


def slot_name(slot: int) -> str:
    return f"slot{slot}"


def slot_number(name: str) -> int:
    if not re.fullmatch(r"slot[1-9][0-9]*", name):
        raise ValueError(f"not a box slot: {name!r}")
    return int(name[4:])


def violation(graph: SceneGraph, action: Action, heavy: Mapping[str, bool],
              strict: bool = False) -> str | None:
    """Why ``action`` is not applicable in ``graph`` given each object's weight, or None.

    A world grasps a clear object from wherever it rests: a robot told to pick ``x`` takes
    ``x`` even when perception named its support wrongly (an object hidden under it, which
    no plan can name). ``strict`` checks the PDDL preconditions to the letter, support
    included, for replaying plans against the domain.
    """
    x = action.obj
    if x not in graph.support:
        return f"no object {x!r}"
    if action.is_pick:
        if graph.held is not None:
            return f"the hand already holds {graph.held}"
        if not graph.is_clear(x):
            return f"{graph.above(x)} rests on {x}"
        expected = {"pick": TABLE, "unstack": action.args[-1], "unpack": BOX}[action.name]
        if strict and graph.support[x] != expected:
            return f"{x} is not on {expected}"
        if strict and action.name == "unpack" and graph.slot.get(x) != slot_number(action.args[1]):
            return f"{x} is not in {action.args[1]}"
        return None
    if graph.support[x] != HAND:
        return f"{x} is not in the hand"
    if action.name == "pack-heavy":
        if not heavy[x]:
            return f"{x} is light: only heavy items go on the box floor"
        if slot_number(action.args[1]) not in graph.free_slots():
            return f"{action.args[1]} is not free"
    if action.name == "pack-light":
        y = action.args[1]
        if heavy[x]:
            return f"{x} is heavy: it goes on the box floor, not on {y}"
        if y not in graph.support or not graph.is_packed(y) or not graph.is_clear(y):
            return f"{y} is not a clear packed object"
    return None


def apply(graph: SceneGraph, action: Action) -> SceneGraph:
    """The structural effect of an (applicable) action."""
    if action.is_pick:
        return graph.moved(action.obj, HAND)
    if action.name == "put-down":
        return graph.moved(action.obj, TABLE)
    if action.name == "pack-heavy":
        return graph.moved(action.obj, BOX, slot_number(action.args[1]))
    return graph.moved(action.obj, action.args[1])


def goal_reached(graph: SceneGraph) -> bool:
    return all(graph.is_packed(o) for o in graph.objects)


def arrangement_errors(graph: SceneGraph, heavy: Mapping[str, bool]) -> list[str]:
    """What is wrong with the packing (judged with the true weights): empty when the goal holds."""
    errors = [f"{o} is not packed" for o in graph.objects if not graph.is_packed(o)]
    for obj, below in graph.support.items():
        if below == BOX and not heavy[obj]:
            errors.append(f"light {obj} is on the box floor")
        if below not in (TABLE, HAND, BOX) and graph.is_packed(obj) and heavy[obj]:
            errors.append(f"heavy {obj} is on {below}, not on the box floor")
    return errors


def problem_pddl(graph: SceneGraph, hypothesis: Mapping[str, str], heavy_classes: AbstractSet[str],
                 name: str = "grocery") -> str:
    """A PDDL problem for ``grocery.pddl``: the structure of ``graph`` with the classes of
    ``hypothesis`` (object id -> class); the hypothesis rides along in a comment line."""
    objs = list(graph.objects)
    for obj in objs:
        if not NAME.match(obj):
            raise FormatError(f"object id {obj!r} is not a PDDL name ([a-z][a-z0-9_-]*)")
    slots = [slot_name(s) for s in range(1, graph.box_slots + 1)]
    facts = []
    for obj in objs:
        below = graph.support[obj]
        facts.append({TABLE: f"(on-table {obj})", HAND: f"(holding {obj})",
                      BOX: f"(at-slot {obj} {slot_name(graph.slot.get(obj, 0))})"}
                     .get(below, f"(on {obj} {below})"))
        if graph.is_clear(obj):
            facts.append(f"(clear {obj})")
        if graph.is_packed(obj):
            facts.append(f"(packed {obj})")
        weight = "heavy" if hypothesis[obj] in heavy_classes else "light"
        facts.append(f"({weight} {obj})")
    facts += [f"(slot-free {slot_name(s)})" for s in graph.free_slots()]
    if graph.held is None:
        facts.append("(handempty)")
    lines = [HYPOTHESIS_TAG + json.dumps(dict(hypothesis), sort_keys=True),
             f"(define (problem {name})", "  (:domain grocery)",
             f"  (:objects {' '.join(objs)} - item" + (f" {' '.join(slots)} - slot)" if slots else ")"),
             "  (:init", *(f"    {f}" for f in facts), "  )",
             "  (:goal (and", *(f"    (packed {o})" for o in objs), "  ))", ")"]
    return "\n".join(lines) + "\n"


def read_hypothesis(problem_text: str) -> dict[str, str] | None:
    """The hypothesis a problem was written from, if it carries one."""
    for line in problem_text.splitlines():
        if line.startswith(HYPOTHESIS_TAG):
            try:
                data = json.loads(line[len(HYPOTHESIS_TAG):])
            except json.JSONDecodeError:
                return None
            return {str(k): str(v) for k, v in data.items()} if isinstance(data, dict) else None
    return None


def feasible(graph: SceneGraph, heavy: Mapping[str, bool]) -> bool:
    """Whether the goal is reachable from ``graph`` if the objects weigh as ``heavy`` says.

    Exact for this domain: every heavy item needs its own floor slot, and light items need at
    least one packed item to rest on. A method uses it to reject a hypothesis before paying
    for a planner call that could only prove unsolvability (which exhausts the state space).
    """
    n_heavy = sum(1 for o in graph.objects if heavy[o])
    if n_heavy > graph.box_slots:
        return False
    has_light = any(not heavy[o] for o in graph.objects)
    return not has_light or n_heavy > 0 or any(graph.is_packed(o) for o in graph.objects)


def hypothesis_feasible(graph: SceneGraph, hypothesis: Mapping[str, str],
                        heavy_classes: AbstractSet[str]) -> bool:
    """``feasible`` for a hypothesis given as object id -> class."""
    return feasible(graph, {o: c in heavy_classes for o, c in hypothesis.items()})


def most_probable_feasible(graph: SceneGraph, probs: Mapping[str, Mapping[str, float]],
                           heavy_classes: AbstractSet[str]) -> dict[str, str] | None:
    """The most probable hypothesis whose goal is reachable (``feasible``), or None.

    The beliefs are independent per object and feasibility depends only on how many objects
    are heavy, so the constrained maximum is exact: give each object its more probable weight,
    then, while too many are heavy, turn light the heavy ones that lose least probability by it
    (and if no object is heavy while light ones need a base, make the cheapest one heavy).
    """
    best: dict[str, dict[bool, tuple[float, str | None]]] = {}
    for obj, dist in probs.items():
        best[obj] = {w: max(((p, c) for c, p in dist.items() if (c in heavy_classes) == w),
                            default=(0.0, None)) for w in (True, False)}
    heavy = {o: b[True][0] >= b[False][0] for o, b in best.items()}

    def loss(obj: str, to: bool) -> float:  # log-probability lost by switching obj's weight
        p_from, p_to = best[obj][not to][0], best[obj][to][0]
        return math.inf if p_to == 0 else math.log(p_from) - math.log(p_to)

    extra = sum(heavy.values()) - graph.box_slots
    for obj in sorted((o for o in heavy if heavy[o]), key=lambda o: loss(o, False))[:max(extra, 0)]:
        heavy[obj] = False
    if not any(heavy.values()) and not feasible(graph, heavy):
        heavy[min(heavy, key=lambda o: loss(o, True))] = True
    if not feasible(graph, heavy) or any(best[o][w][1] is None for o, w in heavy.items()):
        return None
    return {o: best[o][w][1] for o, w in heavy.items()}  # type: ignore[misc]
