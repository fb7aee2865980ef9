"""Grocery packing as a POMDP, for the belief-space baselines (POMCP-ER and DESPOT).

A state is the observed structure (a SceneGraph) plus one class per object; only the classes
are hidden. Transitions are ``grocery.apply`` guarded by ``grocery.violation`` with the state's
weights: an action that breaks a packing condition (a light item on the box floor, a heavy one
on another item) fails and changes nothing. The observation is (success, class seen in the hand
after a pick), as the robot's executor reports it. Episodic rewards (Section VIII, POMCP-ER):
+10 when an item is packed, +100 when the arrangement then satisfies the goal, -10 when an
action would violate it.

Domain knowledge narrows the action set, as Silver & Veness (NIPS 2010) prescribe with
preferred actions: packed items are never unpacked; the held item (whose class has been
observed) is offered only the packs its weight allows, and put-down only when it cannot be
packed (packing it then is never worse); the box floor's slots are interchangeable, so only
the first free slot is offered. What is left to decide is the order of the picks.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import AbstractSet, Mapping

import numpy as np

from lesample.domains.grocery import Action, apply, arrangement_errors, slot_name, violation
from lesample.core.scenegraph import BOX, TABLE, SceneGraph

R_PACK, R_GOAL, R_VIOLATION = 10.0, 100.0, -10.0
ROLLOUTS = ("informed", "blind")
DONE = Action("done", ())  # the only action once everything is packed (absorbing, reward 0)


@dataclass(frozen=True)
class PackingState:
    graph: SceneGraph
    classes: tuple[tuple[str, str], ...]  # (object id, class), sorted by id

    @property
    def key(self) -> tuple:
        return (tuple(sorted(self.graph.support.items())), tuple(sorted(self.graph.slot.items())),
                self.classes)

    def cls(self, obj: str) -> str:
        return self._class_of[obj]

    @functools.cached_property
    def _class_of(self) -> dict[str, str]:
        return dict(self.classes)


@dataclass(frozen=True)
class Step:
    state: PackingState
    observation: tuple[bool, str | None]
    reward: float


class PackingModel:
    """The generative model G(s, a) -> (s', o, r) and the action sets, over one catalogue."""

    def __init__(self, heavy_classes: AbstractSet[str], preferred: bool = True,
                 rollout: str = "informed"):
        if rollout not in ROLLOUTS:
            raise ValueError(f"unknown rollout {rollout!r} (known: {', '.join(ROLLOUTS)})")
        self.heavy_classes = heavy_classes
        self.preferred = preferred  # False: (nearly) every possible action, to measure the narrowing
        self.rollout = rollout

    def state(self, graph: SceneGraph, hypothesis: Mapping[str, str]) -> PackingState:
        return PackingState(graph, tuple(sorted(hypothesis.items())))

    def heavy(self, state: PackingState) -> dict[str, bool]:
        return {o: c in self.heavy_classes for o, c in state.classes}

    def done(self, state: PackingState) -> bool:
        return all(state.graph.is_packed(o) for o in state.graph.objects)

    def step(self, state: PackingState, action: Action) -> Step:
        if action == DONE:
            return Step(state, (True, None), 0.0)
        heavy = self.heavy(state)
        if violation(state.graph, action, heavy) is not None:
            return Step(state, (False, None), R_VIOLATION)
        graph = apply(state.graph, action)
        nxt = PackingState(graph, state.classes)
        seen = state.cls(action.obj) if action.is_pick else None
        reward = 0.0
        if action.name in ("pack-heavy", "pack-light"):
            reward = R_PACK
            if self.done(nxt) and not arrangement_errors(graph, heavy):
                reward += R_GOAL
        return Step(nxt, (True, seen), reward)

    def actions(self, state: PackingState) -> list[Action]:
        """The preferred actions in ``state``; they depend only on what has been observed
        (the structure, and the class of the item in the hand)."""
        if not self.preferred:
            return _all_actions(state, self.heavy_classes)
        return self._preferred_actions(state)

    def _preferred_actions(self, state: PackingState) -> list[Action]:
        graph = state.graph
        held = graph.held
        if held is None:
            picks = [_pick(graph, o) for o in graph.objects
                     if graph.is_clear(o) and not graph.is_packed(o)]
            return picks or [DONE]
        return self._places(state, held) or [Action("put-down", (held,))]

    def _places(self, state: PackingState, held: str) -> list[Action]:
        graph = state.graph
        if state.cls(held) in self.heavy_classes:
            free = graph.free_slots()
            return [Action("pack-heavy", (held, slot_name(free[0])))] if free else []
        return [Action("pack-light", (held, y)) for y in graph.objects
                if y != held and graph.is_packed(y) and graph.is_clear(y)]

    def rollout_action(self, state: PackingState, rng: np.random.Generator) -> Action:
        """The default policy: pack what is held if its weight allows, else put it down; with
        an empty hand, pick a random clear item. ``informed`` picks heavy ones first while the
        floor has room, reading the simulated state's classes of items not yet seen; ``blind``
        reads only what a robot would have observed (the held item's class)."""
        graph = state.graph
        options = self._preferred_actions(state)
        if graph.held is not None or self.rollout == "blind":
            return options[0] if graph.held is not None else \
                options[int(rng.integers(len(options)))]
        heavy = [a for a in options if a != DONE and state.cls(a.obj) in self.heavy_classes]
        if heavy and graph.free_slots():
            options = heavy
        return options[int(rng.integers(len(options)))]

    def upper_bound(self, state: PackingState, depth: int) -> float:
        """An optimistic value of ``state`` with ``depth`` steps left: every item packed as
        fast as one pick and one place each allow, and the goal bonus if that fits."""
        unpacked = [o for o in state.graph.objects if not state.graph.is_packed(o)]
        needed = 2 * len(unpacked) - (1 if state.graph.held is not None else 0)
        packs = min(len(unpacked), (depth + 1) // 2)
        return R_PACK * packs + (R_GOAL if unpacked and needed <= depth else 0.0)


def _pick(graph: SceneGraph, obj: str) -> Action:
    below = graph.support[obj]
    if below == TABLE:
        return Action("pick", (obj,))
    if below == BOX:
        return Action("unpack", (obj, slot_name(graph.slot[obj])))
    return Action("unstack", (obj, below))


def _all_actions(state: PackingState, heavy_classes: AbstractSet[str]) -> list[Action]:
    """Every action whose preconditions hold, except packs that the held item's observed
    weight rules out (they would fail at no cost in time and stall the episode)."""
    graph = state.graph
    held = graph.held
    if held is None:
        picks = [_pick(graph, o) for o in graph.objects if graph.is_clear(o)]
        return picks or [DONE]
    if state.cls(held) in heavy_classes:
        places = [Action("pack-heavy", (held, slot_name(s))) for s in graph.free_slots()]
    else:
        places = [Action("pack-light", (held, y)) for y in graph.objects
                  if y != held and graph.is_packed(y) and graph.is_clear(y)]
    return places + [Action("put-down", (held,))]
