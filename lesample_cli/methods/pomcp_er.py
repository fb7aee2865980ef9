"""POMCP-ER: POMCP (Silver & Veness, NIPS 2010) with the paper's episodic rewards.

The search is pomdp-py's POMCP (Zheng & Tellex 2020) on the grocery POMDP of
``packing_pomdp``. The paper's budgets are the defaults: 10 iterations (simulations) per
decision, rollout depth 10, 10 particles, discount 1. One action is executed per decision.
A decision also stops at ``time_limit`` seconds, whichever comes first: the simulations are
run one at a time on the same tree to check the clock between them.
"""

from __future__ import annotations

import random
import time

import pomdp_py

from lesample.core.belief import Belief
from lesample.domains.grocery import Action
from lesample.methods.base import Decision, MethodContext
from lesample.domains.grocery.pomdp import R_GOAL, R_PACK, PackingModel, PackingState
from lesample.methods.particles import ParticleSet
from lesample.loop.world import Observation

DEFAULTS = {"iterations": 10, "depth": 10, "particles": 10, "discount": 1.0,
            "exploration": R_GOAL + R_PACK, "time_limit": 60.0, "preferred": True,
            "rollout": "informed"}  # informed reads the simulated state's hidden classes; blind not


class _State(pomdp_py.State):
    def __init__(self, packing: PackingState, observation=(True, None), reward: float = 0.0):
        self.packing, self.observation, self.reward = packing, observation, reward
        self._key = packing.key

    def __hash__(self):
        return hash(self._key)

    def __eq__(self, other):
        return isinstance(other, _State) and self._key == other._key


class _Action(pomdp_py.Action):
    def __init__(self, action: Action):
        self.action = action

    def __hash__(self):
        return hash(self.action)

    def __eq__(self, other):
        return isinstance(other, _Action) and self.action == other.action

    def __str__(self):
        return str(self.action)


class _Observation(pomdp_py.Observation):
    def __init__(self, value):
        self.value = value

    def __hash__(self):
        return hash(self.value)

    def __eq__(self, other):
        return isinstance(other, _Observation) and self.value == other.value


class _Transition(pomdp_py.TransitionModel):
    def __init__(self, model: PackingModel):
        self.model = model

    def sample(self, state, action):
        step = self.model.step(state.packing, action.action)
        return _State(step.state, step.observation, step.reward)


class _Sensor(pomdp_py.ObservationModel):
    def sample(self, next_state, action):
        return _Observation(next_state.observation)


class _Reward(pomdp_py.RewardModel):
    def sample(self, state, action, next_state):
        return next_state.reward


class _Policy(pomdp_py.RolloutPolicy):
    """The preferred actions at a node and the rollout's default policy."""

    def __init__(self, model: PackingModel, rng):
        self.model, self.rng = model, rng

    def get_all_actions(self, state=None, history=None):
        return [_Action(a) for a in self.model.actions(state.packing)]

    def rollout(self, state, history=None):
        return _Action(self.model.rollout_action(state.packing, self.rng))


class POMCPER:
    name = "pomcp-er"

    def __init__(self, ctx: MethodContext):
        self.ctx = ctx
        self.options = {**DEFAULTS, **ctx.options}
        self.model = PackingModel(ctx.catalogue.heavy_classes, bool(self.options["preferred"]),
                                  str(self.options["rollout"]))
        self.particles = ParticleSet(int(self.options["particles"]), ctx.rng)
        self.searches: list[tuple[int, float]] = []  # (simulations, seconds) per decision

    def decide(self, belief: Belief) -> Decision:
        particles = self.particles.sync(belief)
        states = [_State(self.model.state(belief.graph, p)) for p in particles]
        policy = _Policy(self.model, self.ctx.rng)
        agent = pomdp_py.Agent(pomdp_py.Particles(states), policy, _Transition(self.model),
                               _Sensor(), _Reward())
        action = self._search(agent)
        return Decision(None, [action.action], commit=1)  # no hypothesis: nothing to validate

    def _search(self, agent) -> _Action:
        opts = self.options
        random.seed(int(self.ctx.rng.integers(2**31)))  # pomdp-py draws with `random`
        planner = pomdp_py.POMCP(max_depth=int(opts["depth"]), num_sims=1,
                                 discount_factor=float(opts["discount"]),
                                 exploration_const=float(opts["exploration"]),
                                 rollout_policy=agent.policy_model)
        start, sims, action = time.perf_counter(), 0, None
        while sims < int(opts["iterations"]):
            action = planner.plan(agent)
            sims += 1
            if time.perf_counter() - start >= float(opts["time_limit"]):
                break
        self.searches.append((sims, time.perf_counter() - start))
        return action

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """The particle filter runs at the next decision (``ParticleSet.sync``)."""
