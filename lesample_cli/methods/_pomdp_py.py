"""pomdp-py (Zheng & Tellex 2020) behind one adapter: the grocery POMDP's generative model
as pomdp-py's State, Action, Observation, models and rollout policy, and one POMCP search.

Imported only when a POMCP-ER decision runs: pomdp-py pulls in scipy, which loads
``subprocess``, and the methods' modules are kept free of it (tests/test_architecture.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pomdp_py

from lesample.domains.grocery.pomdp import PackingModel

if TYPE_CHECKING:
    from lesample.domains.grocery import Action
    from lesample.domains.grocery.pomdp import PackingState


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


def agent(model: PackingModel, states: list, rng) -> "pomdp_py.Agent":
    """An agent whose belief is the particles ``states`` (PackingStates)."""
    return pomdp_py.Agent(pomdp_py.Particles([_State(s) for s in states]), _Policy(model, rng),
                          _Transition(model), _Sensor(), _Reward())


def pomcp(depth: int, discount: float, exploration: float, rollout) -> "pomdp_py.POMCP":
    """POMCP running one simulation per ``plan`` call, so the caller can watch the clock."""
    return pomdp_py.POMCP(max_depth=depth, num_sims=1, discount_factor=discount,
                          exploration_const=exploration, rollout_policy=rollout)
