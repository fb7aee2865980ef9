"""LESAMPLE (Algorithm 1): sample a scene graph from the belief, plan for it with Fast
Downward, execute until Validate fails, then update the belief and do it again."""

from __future__ import annotations

import itertools

from lesample.core.belief import Belief, class_probs
from lesample.domains.grocery import Action, most_probable_feasible, sample_feasible
from lesample.methods.base import Decision, MethodContext, plan_first_solvable
from lesample.core.sampling import ranked
from lesample.loop.world import Observation

MAX_DRAWS = 200  # draws the planner may reject before the most probable solvable hypotheses


class LESample:
    name = "lesample"

    def __init__(self, ctx: MethodContext):
        self.ctx = ctx

    def decide(self, belief: Belief) -> Decision:
        """Psi_s <- sample from B(Psi); pi <- FastDownward(Psi_s, G).

        A draw whose goal is unreachable would be redrawn (the paper does not say what it does
        then); ``sample_feasible`` draws from that conditional distribution directly, so the
        redrawing costs nothing however many objects are uncertain.
        """
        draws = (sample_feasible(belief.graph, belief.classes, dict(zip(belief.ids(), (
            o.probs for o in belief.objects))), self.ctx.catalogue.heavy_classes, self.ctx.rng)
            for _ in range(MAX_DRAWS))
        draws = itertools.takewhile(lambda d: d is not None, draws)  # None: none reachable
        best = most_probable_feasible(belief.graph, class_probs(belief),
                                      self.ctx.catalogue.heavy_classes)
        fallback = itertools.chain([best] if best else [], ranked(belief))
        return plan_first_solvable(self.ctx, belief, itertools.chain(draws, fallback),
                                   limit=MAX_DRAWS + 1000)

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """Nothing of its own: the shared belief has already collapsed on the observation."""
