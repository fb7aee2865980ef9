"""FF-Replan (Yoon et al., ICAPS 2007) as the paper uses it: determinise each object's belief
to its most probable class, plan with Fast Downward, replan when Validate fails."""

from __future__ import annotations

from lesample.core.belief import Belief
from lesample.domains.grocery import Action
from lesample.domains.grocery.feasibility import hypotheses
from lesample.loop.world import Observation
from lesample.methods.base import Decision, MethodContext, plan_first_solvable


class FFReplan:
    name = "ffreplan"

    def __init__(self, ctx: MethodContext):
        self.ctx = ctx

    def decide(self, belief: Belief) -> Decision:
        """The most probable joint hypothesis whose goal is reachable: the argmax when it is
        (the paper's argmax alone can put more heavy items than slots), then, should the
        planner still prove it unsolvable, the next most probable ones."""
        candidates = hypotheses(belief, self.ctx.catalogue.heavy_classes, "argmax")
        return plan_first_solvable(self.ctx, belief, candidates)

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """Nothing: the re-determinised belief already holds the observation."""
