"""An unweighted particle belief over joint hypotheses, for POMCP-ER and DESPOT.

Each particle gives every object a class. Observations are exact (the class seen in the hand),
so the filter's update is rejection: particles that disagree with what has been observed are
dropped, and the set is refilled with draws from the episode's belief, which already holds
every observation (particle reinvigoration, Silver & Veness 2010, Section 3.2).
"""

from __future__ import annotations

import numpy as np

from lesample.core.belief import Belief
from lesample.core.sampling import Hypothesis, sample


class ParticleSet:
    def __init__(self, size: int, rng: np.random.Generator):
        self.size, self.rng = size, rng
        self.particles: list[Hypothesis] = []
        self.reinvigorated = 0

    def sync(self, belief: Belief) -> list[Hypothesis]:
        """Keep the particles consistent with ``belief``'s observed objects, give objects that
        joined the belief a class drawn from it, and refill to ``size``."""
        observed = {o.id: belief.top(o.id) for o in belief.objects if o.observed}
        kept = [p for p in self.particles
                if all(p.get(obj, cls) == cls for obj, cls in observed.items())]
        for particle in kept:
            missing = [o for o in belief.ids() if o not in particle]
            if missing:
                fresh = sample(belief, self.rng)
                particle.update({o: fresh[o] for o in missing})
        self.reinvigorated += self.size - len(kept) if self.particles else 0
        while len(kept) < self.size:
            kept.append(sample(belief, self.rng))
        self.particles = kept[:self.size]
        return self.particles
