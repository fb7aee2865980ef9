"""Anytime regularised DESPOT (Ye, Somani, Hsu & Lee, JAIR 2017) on the grocery POMDP.

A DESPOT is the belief tree of K sampled scenarios: each scenario fixes a start state (a
particle) and the random numbers of every later step. In this domain transitions and
observations are deterministic given the state, so a scenario's randomness lies in its start
state and in the default policy's picks (seeded per scenario and depth). A node holds the
scenarios consistent with its history, and for every value the weight |Phi_b| / K.

Each trial descends from the root along the action with the largest regularised upper bound
mu(b, a) and the child with the largest weighted excess uncertainty
E(b) = mu(b) - l(b) - |Phi_b| / K * xi * (mu(b0) - l(b0)), expanding as it goes, and then
backs the bounds up the path (Ye et al. 2017, Algorithms 3-6):

    l(b)  = max(l0(b), max_a  rho(b, a) + sum_z l(b'))   rho(b, a) = sum_phi gamma^depth R / K - lambda
    mu(b) = max(l0(b), max_a  rho(b, a) + sum_z mu(b'))

l0 is the default policy's value over the node's scenarios, mu's initial value an optimistic
bound (``PackingModel.upper_bound``). The search stops after ``iterations`` trials, at
``time_limit`` seconds, or when the root's gap closes, and takes the action that maximises the
regularised lower bound. Defaults as in the paper: 3 scenarios, 10 iterations, depth 10,
discount 1, and the POMCP-ER rewards.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from lesample.core.belief import Belief
from lesample.domains.grocery import Action
from lesample.methods.base import Decision, MethodContext
from lesample.domains.grocery.pomdp import PackingModel, PackingState
from lesample.methods.particles import ParticleSet
from lesample.loop.world import Observation

DEFAULTS = {"scenarios": 3, "iterations": 10, "depth": 10, "discount": 1.0,
            "regularisation": 0.1, "xi": 0.95, "time_limit": 60.0, "preferred": True,
            "rollout": "informed"}  # informed reads the simulated state's hidden classes; blind not


@dataclass
class _Node:
    states: dict[int, PackingState]  # scenario index -> its state at this node
    depth: int
    lower0: float = 0.0  # l0: the default policy's weighted value
    lower: float = 0.0  # l: regularised lower bound
    upper: float = 0.0  # mu: regularised upper bound
    rho: dict[Action, float] = field(default_factory=dict)
    children: dict[Action, list["_Node"]] = field(default_factory=dict)
    parent: "_Node | None" = None


class DESPOT:
    name = "despot"

    def __init__(self, ctx: MethodContext):
        self.ctx = ctx
        self.options = {**DEFAULTS, **ctx.options}
        self.model = PackingModel(ctx.catalogue.heavy_classes, bool(self.options["preferred"]),
                                  str(self.options["rollout"]))
        self.particles = ParticleSet(int(self.options["scenarios"]), ctx.rng)
        self.searches: list[tuple[int, float]] = []  # (trials, seconds) per decision

    def decide(self, belief: Belief) -> Decision:
        scenarios = self.particles.sync(belief)
        self._seeds = [int(s) for s in self.ctx.rng.integers(2**31, size=len(scenarios))]
        root = self._node({k: self.model.state(belief.graph, p) for k, p in enumerate(scenarios)},
                          0, None)
        trials, seconds = self._search(root)
        self.searches.append((trials, seconds))
        if not root.children:
            self._expand(root)
        best = max(root.children, key=lambda a: self._q(root, a, "lower"))
        return Decision(None, [best], commit=1)  # no hypothesis: nothing to validate

    def _search(self, root: _Node) -> tuple[int, float]:
        limit = self.ctx.deadline.limit(float(self.options["time_limit"]))
        start, trials = time.perf_counter(), 0
        while trials < int(self.options["iterations"]):
            if root.upper - root.lower <= 1e-9:
                break
            self._trial(root)
            trials += 1
            if time.perf_counter() - start >= limit:
                break
        return trials, time.perf_counter() - start

    def _trial(self, root: _Node) -> None:
        node, depth = root, int(self.options["depth"])
        while node.depth < depth and self._excess(node, root) > 0:
            if not node.children:
                self._expand(node)
            action = max(node.children, key=lambda a: self._q(node, a, "upper"))
            node = max(node.children[action], key=lambda b: self._excess(b, root))
        while node is not None:
            self._backup(node)
            node = node.parent

    def _excess(self, node: _Node, root: _Node) -> float:
        weight = len(node.states) / int(self.options["scenarios"])
        return node.upper - node.lower - weight * float(self.options["xi"]) * (root.upper - root.lower)

    def _q(self, node: _Node, action: Action, bound: str) -> float:
        return node.rho[action] + sum(getattr(b, bound) for b in node.children[action])

    def _backup(self, node: _Node) -> None:
        if not node.children:
            return
        node.lower = max(node.lower0, max(self._q(node, a, "lower") for a in node.children))
        node.upper = max(node.lower0, max(self._q(node, a, "upper") for a in node.children))

    def _expand(self, node: _Node) -> None:
        k = int(self.options["scenarios"])
        gamma = float(self.options["discount"]) ** node.depth
        some_state = next(iter(node.states.values()))
        for action in self.model.actions(some_state):
            groups: dict[tuple, dict[int, PackingState]] = {}
            total = 0.0
            for phi, state in node.states.items():
                step = self.model.step(state, action)
                total += gamma * step.reward
                groups.setdefault(step.observation, {})[phi] = step.state
            node.rho[action] = total / k - float(self.options["regularisation"])
            node.children[action] = [self._node(states, node.depth + 1, node)
                                     for states in groups.values()]

    def _node(self, states: dict[int, PackingState], depth: int, parent: _Node | None) -> _Node:
        k, horizon = int(self.options["scenarios"]), int(self.options["depth"])
        gamma = float(self.options["discount"]) ** depth
        left = horizon - depth
        lower = sum(self._rollout(phi, s, depth, left) for phi, s in states.items()) * gamma / k
        upper = sum(self.model.upper_bound(s, left) for s in states.values()) * gamma / k
        return _Node(states, depth, lower, lower, max(lower, upper), parent=parent)

    def _rollout(self, phi: int, state: PackingState, depth: int, steps: int) -> float:
        """The default policy's return from ``state``, its picks drawn from scenario phi's own
        random numbers at this depth (so a scenario is the same in every branch)."""
        rng = np.random.default_rng([self._seeds[phi], depth])
        gamma, value = float(self.options["discount"]), 0.0
        for t in range(steps):
            if self.model.done(state):
                break
            step = self.model.step(state, self.model.rollout_action(state, rng))
            value += gamma ** t * step.reward
            state = step.state
        return value

    def update(self, belief: Belief, action: Action, observation: Observation) -> None:
        """The scenarios are redrawn at the next decision (``ParticleSet.sync``)."""
