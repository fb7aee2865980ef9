"""POMCP-ER: POMCP (Silver & Veness, NIPS 2010) with the paper's episodic rewards.

The search is pomdp-py's POMCP (Zheng & Tellex 2020) on the grocery POMDP of
``packing_pomdp``. The paper's budgets are the defaults: 10 iterations (simulations) per
decision, rollout depth 10, 10 particles, discount 1. One action is executed per decision.
A decision also stops at ``time_limit`` seconds, or when the episode's time is up, whichever
comes first: the simulations are run one at a time on the same tree to check the clock between
them. pomdp-py itself is imported only when a decision runs (``_pomdp_py``).
"""

from __future__ import annotations

import random
import time

from lesample.core.belief import Belief
from lesample.domains.grocery import Action
from lesample.methods.base import Decision, MethodContext
from lesample.domains.grocery.pomdp import R_GOAL, R_PACK, PackingModel
from lesample.methods.particles import ParticleSet
from lesample.loop.world import Observation

DEFAULTS = {"iterations": 10, "depth": 10, "particles": 10, "discount": 1.0,
            "exploration": R_GOAL + R_PACK, "time_limit": 60.0, "preferred": True,
            "rollout": "informed"}  # informed reads the simulated state's hidden classes; blind not


class POMCPER:
    name = "pomcp-er"

    def __init__(self, ctx: MethodContext):
        from lesample.methods import _pomdp_py  # here, not in the first decision's time

        self.adapter = _pomdp_py
        self.ctx = ctx
        self.options = {**DEFAULTS, **ctx.options}
        self.model = PackingModel(ctx.catalogue.heavy_classes, bool(self.options["preferred"]),
                                  str(self.options["rollout"]))
        self.particles = ParticleSet(int(self.options["particles"]), ctx.rng)
        self.searches: list[tuple[int, float]] = []  # (simulations, seconds) per decision

    def decide(self, belief: Belief) -> Decision:
        particles = self.particles.sync(belief)
        states = [self.model.state(belief.graph, p) for p in particles]
        action = self._search(self.adapter, self.adapter.agent(self.model, states, self.ctx.rng))
        return Decision(None, [action.action], commit=1)  # no hypothesis: nothing to validate

    def _search(self, adapter, agent):
        opts = self.options
        random.seed(int(self.ctx.rng.integers(2**31)))  # pomdp-py draws with `random`
        planner = adapter.pomcp(int(opts["depth"]), float(opts["discount"]),
                                float(opts["exploration"]), agent.policy_model)
        limit = self.ctx.deadline.limit(float(opts["time_limit"]))
        start, sims, action = time.perf_counter(), 0, None
        while sims < int(opts["iterations"]):
            action = planner.plan(agent)
            sims += 1
            if time.perf_counter() - start >= limit:
                break
        self.searches.append((sims, time.perf_counter() - start))
        return action

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """The particle filter runs at the next decision (``ParticleSet.sync``)."""
