"""LESAMPLE (Algorithm 1): sample a scene graph from the belief, plan for it with Fast
Downward, execute until Validate fails, then update the belief and do it again."""

from __future__ import annotations

from lesample.core.belief import Belief
from lesample.domains.grocery import Action
from lesample.domains.grocery.feasibility import hypotheses
from lesample.loop.world import Observation
from lesample.methods.base import Decision, MethodContext, plan_first_solvable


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
        candidates = hypotheses(belief, self.ctx.catalogue.heavy_classes, "sample", self.ctx.rng)
        return plan_first_solvable(self.ctx, belief, candidates)

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """Nothing of its own: the shared belief has already collapsed on the observation."""
