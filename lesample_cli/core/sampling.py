"""Drawing scene-graph hypotheses from a belief (Section VI-A).

A hypothesis gives every detected object one class. LESAMPLE draws each object's class by
weighted sampling from its B_i(c), independently (the belief is a product over objects);
FF-Replan determinises to the most probable class. ``ranked`` enumerates joint hypotheses in
order of decreasing probability, for a determinising method whose first choice is unsolvable.
"""

from __future__ import annotations

import heapq
import math
from typing import Iterator

import numpy as np

from lesample.core.belief import Belief

Hypothesis = dict[str, str]


def sample(belief: Belief, rng: np.random.Generator) -> Hypothesis:
    """One weighted draw per object: P(class c for object i) = B_i(c)."""
    return {o.id: belief.classes[int(rng.choice(len(belief.classes), p=np.asarray(o.probs)))]
            for o in belief.objects}


def argmax(belief: Belief) -> Hypothesis:
    return {o.id: belief.classes[int(np.argmax(o.probs))] for o in belief.objects}


def probability(belief: Belief, hypothesis: Hypothesis) -> float:
    return math.prod(o.probs[belief.classes.index(hypothesis[o.id])] for o in belief.objects)


def ranked(belief: Belief) -> Iterator[Hypothesis]:
    """Joint hypotheses with non-zero probability, most probable first (lazy best-first)."""
    orders = [sorted(range(len(o.probs)), key=lambda c, o=o: -o.probs[c]) for o in belief.objects]
    logs = [[math.log(o.probs[c]) if o.probs[c] > 0 else -math.inf for c in order]
            for o, order in zip(belief.objects, orders)]

    def score(ranks: tuple[int, ...]) -> float:
        return sum(lg[r] for lg, r in zip(logs, ranks))

    start = (0,) * len(orders)
    heap = [(-score(start), start)]
    seen = {start}
    while heap:
        neg, ranks = heapq.heappop(heap)
        if neg == math.inf:
            return
        yield {o.id: belief.classes[order[r]]
               for o, order, r in zip(belief.objects, orders, ranks)}
        for i in range(len(ranks)):
            if ranks[i] + 1 < len(orders[i]):
                nxt = ranks[:i] + (ranks[i] + 1,) + ranks[i + 1:]
                if nxt not in seen:
                    seen.add(nxt)
                    heapq.heappush(heap, (-score(nxt), nxt))
