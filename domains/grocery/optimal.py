"""The fewest actions that pack a scene whose classes are known: the yardstick of the wasted-
actions metric (a method's actions minus these, on the true scene).

For this domain the optimum has a closed form. Every unpacked item needs a pick and a place
(only the place if it is already in the hand). Once anything is packed, every clear item can go
straight into the box: a heavy one onto a free floor slot (a valid scene has enough), a light
one onto the top of a packed stack. Before that, a light item has nowhere to go but the table:
if nothing is packed and no heavy item can be reached, the lights above the most reachable
heavy item must each be put down and picked again (two extra actions each), as must a light
item held in the hand. ``tests/test_domain.py`` checks the formula against Fast Downward's
optimal A* on every shipped scene and on random small ones.
"""

from __future__ import annotations

from typing import Mapping

from lesample.core.scenegraph import BOX, HAND, TABLE, SceneGraph


def fewest_actions(graph: SceneGraph, heavy: Mapping[str, bool]) -> int | None:
    """The length of an optimal plan from ``graph`` to the goal given the true weights, or None
    where the closed form does not apply (a light item on a floor slot, a heavy item packed on
    top of another, more heavy items than free slots): then ask an optimal planner."""
    objs = list(graph.objects)
    if any(graph.support[o] == BOX and not heavy[o] for o in objs):
        return None
    if any(heavy[o] and graph.is_packed(o) and graph.support[o] != BOX for o in objs):
        return None
    unpacked = [o for o in objs if not graph.is_packed(o)]
    if sum(1 for o in unpacked if heavy[o]) > len(graph.free_slots()):
        return None
    actions = sum(1 if graph.support[o] == HAND else 2 for o in unpacked)
    if any(graph.is_packed(o) for o in objs) or not unpacked:
        return actions
    held = graph.held
    if held is not None and heavy[held]:
        return actions
    detours = 1 if held is not None else 0  # a light item in the hand must go down first
    lights_above = [_lights_above_first_heavy(graph, heavy, top)
                    for top in objs if graph.is_clear(top) and graph.support[top] != HAND]
    reachable = [n for n in lights_above if n is not None]
    if not reachable:
        return None  # no heavy item at all: the goal is unreachable
    return actions + 2 * (detours + min(reachable))


def _lights_above_first_heavy(graph: SceneGraph, heavy: Mapping[str, bool], top: str) -> int | None:
    """Going down the stack from its clear ``top``: how many light items lie above its first
    heavy item (None when the stack holds none)."""
    lights, item = 0, top
    while item not in (TABLE, BOX, HAND):
        if heavy[item]:
            return lights
        lights += 1
        item = graph.support[item]
    return None
