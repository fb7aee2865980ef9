"""FF-Replan (Yoon et al., ICAPS 2007) as the paper uses it: determinise each object's belief
to its most probable class, plan with Fast Downward, replan when Validate fails."""

from __future__ import annotations

from lesample_cli.belief import Belief
from lesample_cli.grocery import Action
from lesample_cli.methods.base import Decision, MethodContext, plan_first_solvable
from lesample_cli.sampling import ranked
from lesample_cli.world import Observation


class FFReplan:
    name = "ffreplan"

    def __init__(self, ctx: MethodContext):
        self.ctx = ctx

    def decide(self, belief: Belief) -> Decision:
        """The most probable joint hypothesis; if its goal is unreachable, the next most
        probable one (the paper's argmax alone can be unsolvable)."""
        return plan_first_solvable(self.ctx, belief, ranked(belief), limit=1000)

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """Nothing: the re-determinised belief already holds the observation."""
