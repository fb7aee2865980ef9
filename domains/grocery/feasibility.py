"""Whether a hypothesis's goal is reachable, and the most probable hypothesis whose goal is.

A method rejects an infeasible hypothesis before calling the planner, which could only prove it
unsolvable by exhausting the state space.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, AbstractSet, Iterator, Mapping, Sequence

import numpy as np

from lesample.core.scenegraph import SceneGraph

if TYPE_CHECKING:
    from lesample.core.belief import Belief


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


def heavy_count_bounds(graph: SceneGraph) -> tuple[int, int]:
    """The numbers of heavy items for which the goal is reachable (``feasible``): at most one
    per box slot, and at least one unless something is packed already (light items rest only on
    packed items; with no light item either, all of them are heavy and the bound holds)."""
    packed = any(graph.is_packed(o) for o in graph.objects)
    return (0 if packed or not graph.objects else 1), graph.box_slots


def sample_feasible(graph: SceneGraph, classes: Sequence[str],
                    probs: Mapping[str, Sequence[float]], heavy_classes: AbstractSet[str],
                    rng: np.random.Generator) -> dict[str, str] | None:
    """One draw from the per-object beliefs ``probs`` (object id -> probabilities aligned with
    ``classes``) conditioned on the goal being reachable; None if no reachable hypothesis has
    any probability.

    The same distribution as drawing and redrawing until ``feasible`` (rejection sampling), in
    O(N x slots) time however improbable a reachable draw is: reachability depends only on how
    many objects are heavy, so each object's weight is drawn in turn with the probability that
    the objects after it can still bring the count into bounds (the Poisson-binomial tail), and
    then its class from its belief restricted to that weight.
    """
    objs = list(probs)
    heavy_mask = np.array([c in heavy_classes for c in classes])
    rows = np.array([probs[o] for o in objs], dtype=float).reshape(len(objs), len(classes))
    q = rows[:, heavy_mask].sum(axis=1)  # P(object i is heavy)
    # A weight of probability zero must never be drawn: a sum like 0.9999999999999999 for a
    # certain object would otherwise leave its other weight a 1e-16 chance, which the count
    # condition could make the only choice (an observed heavy item planned as light).
    q = np.where(q > 1.0 - 1e-9, 1.0, np.where(q < 1e-9, 0.0, q))
    lo, hi = heavy_count_bounds(graph)
    tail = _count_tails(q, hi)  # tail[i][k]: P(exactly k heavy among objects i.., k <= hi)
    count, weights = 0, []
    for i in range(len(objs)):
        heavy_ok = q[i] * _within(tail[i + 1], lo - count - 1, hi - count - 1)
        light_ok = (1.0 - q[i]) * _within(tail[i + 1], lo - count, hi - count)
        if heavy_ok + light_ok <= 0.0:
            return None
        heavy = rng.random() * (heavy_ok + light_ok) < heavy_ok
        weights.append(heavy)
        count += heavy
    hypothesis = {}
    for obj, row, heavy in zip(objs, rows, weights):
        restricted = np.where(heavy_mask == heavy, row, 0.0)
        hypothesis[obj] = classes[int(np.searchsorted(np.cumsum(restricted),
                                                      rng.random() * restricted.sum(),
                                                      side="right").clip(0, len(classes) - 1))]
    return hypothesis


def _count_tails(q: np.ndarray, hi: int) -> list[np.ndarray]:
    """For each i, the distribution of the number of heavy objects among i.. (truncated at
    hi + 1 entries: more than hi is never in bounds)."""
    tails = [np.zeros(hi + 1)]
    tails[0][0] = 1.0
    for p in q[::-1]:
        prev = tails[-1]
        nxt = prev * (1.0 - p)
        nxt[1:] += prev[:-1] * p
        tails.append(nxt)
    return tails[::-1]


def _within(dist: np.ndarray, lo: int, hi: int) -> float:
    """P(lo <= K <= hi) for K distributed as ``dist`` (indices 0..len-1)."""
    lo, hi = max(lo, 0), min(hi, len(dist) - 1)
    return float(dist[lo:hi + 1].sum()) if lo <= hi else 0.0


def plan_length_bound(graph: SceneGraph, heavy: Mapping[str, bool]) -> int:
    """A lower bound on the length of any plan to the goal: the fewest actions where their
    closed form applies (``optimal.fewest_actions``: a pick and a place for every unpacked
    item, plus a put-down and a second pick for every light item that must leave the hand
    before anything is packed), else a pick and a place for every unpacked item."""
    from lesample.domains.grocery.optimal import fewest_actions

    fewest = fewest_actions(graph, heavy)
    if fewest is not None:
        return fewest
    unpacked = [o for o in graph.objects if not graph.is_packed(o)]
    return 2 * len(unpacked) - (1 if graph.held in unpacked else 0)


MAX_DRAWS = 200  # weighted draws before falling back to the most probable hypotheses
MAX_RANKED = 1000  # most probable hypotheses tried after the constrained argmax


def hypotheses(belief: "Belief", heavy_classes: AbstractSet[str], mode: str,
               rng: np.random.Generator | None = None) -> Iterator[dict[str, str]]:
    """The hypotheses a method tries, in order; one function for ``lesample sample``,
    LESAMPLE and FF-Replan.

    ``argmax`` (FF-Replan): the most probable hypothesis whose goal is reachable, then the
    most probable ones in order (should the planner still prove one unsolvable). ``sample``
    (LESAMPLE): weighted draws conditioned on a reachable goal (``sample_feasible``), then the
    same as ``argmax``. Infeasible ones are left to the caller to skip
    (``hypothesis_feasible``), so it can count them.
    """
    from lesample.core.belief import class_probs
    from lesample.core.sampling import ranked

    if mode not in ("sample", "argmax"):
        raise ValueError(f"unknown mode {mode!r} (known: sample, argmax)")
    best = most_probable_feasible(belief.graph, class_probs(belief), heavy_classes)
    fallback = itertools.chain([best] if best else [], itertools.islice(ranked(belief), MAX_RANKED))
    if mode == "argmax":
        return fallback
    if rng is None:
        raise ValueError("sampling needs a random generator")
    probs = {o.id: o.probs for o in belief.objects}
    draws = (sample_feasible(belief.graph, belief.classes, probs, heavy_classes, rng)
             for _ in range(MAX_DRAWS))
    return itertools.chain(itertools.takewhile(lambda d: d is not None, draws), fallback)
