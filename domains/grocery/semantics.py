"""The grocery-packing domain's actions and their semantics.

The planner reads ``domain.pddl`` beside this module; this module mirrors its semantics for the
simulators and for replaying plans in the tests.  The domain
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

import re
from dataclasses import dataclass
from typing import Mapping

from lesample.core.scenegraph import BOX, HAND, TABLE, SceneGraph

PICKS = ("pick", "unstack", "unpack")
PLACES = ("put-down", "pack-heavy", "pack-light")
ARITY = {"pick": 1, "unstack": 2, "unpack": 2, "put-down": 1, "pack-heavy": 2, "pack-light": 2}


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
