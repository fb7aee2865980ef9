"""Whether a hypothesis's goal is reachable, and the most probable hypothesis whose goal is.

A method rejects an infeasible hypothesis before calling the planner, which could only prove it
unsolvable by exhausting the state space.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, AbstractSet, Iterator, Mapping

from lesample.core.scenegraph import SceneGraph

if TYPE_CHECKING:
    import numpy as np

    from lesample.core.belief import Belief


def feasible(graph: SceneGraph, heavy: Mapping[str, bool]) -> bool:
    """Whether the goal is reachable from ``graph`` if the objects weigh as ``heavy`` says.

    Every heavy item needs its own floor slot, and light items need at least one packed item
    to rest on. Exact wherever no item believed heavy is already packed on top of another (the
    only states a plan can reach); for such a hypothesis the planner's goal, "every item
    packed", already holds for that item, and this check is conservative (it may reject a
    solvable hypothesis, never accept an unsolvable one). A method uses it to reject a hypothesis before paying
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


MAX_DRAWS = 200  # weighted draws before falling back to the most probable hypotheses
MAX_RANKED = 1000  # most probable hypotheses tried after the constrained argmax


def hypotheses(belief: "Belief", heavy_classes: AbstractSet[str], mode: str,
               rng: "np.random.Generator | None" = None) -> Iterator[dict[str, str]]:
    """The hypotheses a method tries, in order; one function for ``lesample sample``,
    LESAMPLE and FF-Replan.

    ``argmax`` (FF-Replan): the most probable hypothesis whose goal is reachable, then the
    most probable ones in order (should the planner still prove one unsolvable). ``sample``
    (LESAMPLE): weighted draws, then the same as ``argmax``. Infeasible ones are left to the
    caller to skip (``hypothesis_feasible``), so it can count them.
    """
    from lesample.core.belief import class_probs
    from lesample.core.sampling import ranked, sample

    if mode not in ("sample", "argmax"):
        raise ValueError(f"unknown mode {mode!r} (known: sample, argmax)")
    best = most_probable_feasible(belief.graph, class_probs(belief), heavy_classes)
    fallback = itertools.chain([best] if best else [], itertools.islice(ranked(belief), MAX_RANKED))
    if mode == "argmax":
        return fallback
    if rng is None:
        raise ValueError("sampling needs a random generator")
    return itertools.chain((sample(belief, rng) for _ in range(MAX_DRAWS)), fallback)
