"""Writing grocery problems as PDDL for ``domain.pddl``, and reading back the hypothesis a
problem was written from (its first line, ``;; lesample-hypothesis {...}``)."""

from __future__ import annotations

import json
import re
from typing import AbstractSet, Mapping

from lesample.core.scenegraph import BOX, HAND, TABLE, SceneGraph
from lesample.domains.grocery.semantics import slot_name
from lesample.errors import FormatError

HYPOTHESIS_TAG = ";; lesample-hypothesis "
NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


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
