"""The grocery SAS+ task written directly (domains/grocery/sas.py) against Fast Downward's own
translation of the PDDL problem, with the real planner: the same optimal costs and verdicts on
random states and hypotheses, and every plan replays to the goal under the PDDL's rules."""

from __future__ import annotations

import pytest

from lesample import fd_wrapper
from lesample.domains import grocery
from lesample.domains.grocery import apply, goal_reached, problem_pddl, sas, violation
from lesample.errors import UnsolvableError
from tests.grocery_states import random_state

OPTIMAL = "astar(lmcut())"


def replay(graph, actions, heavy):
    """The plan's end state, each step checked against domain.pddl's preconditions."""
    for action in actions:
        why = violation(graph, action, heavy, strict=True)
        assert why is None, f"{action}: {why}"
        graph = apply(graph, action)
    return graph


def direct(graph, hypothesis, catalogue, search):
    heavy = {o: c in catalogue.heavy_classes for o, c in hypothesis.items()}
    result = fd_wrapper.search_sas(sas.sas_task(graph, heavy), search=search, time_limit=60)
    actions = sas.plan(graph, result.actions)
    assert goal_reached(replay(graph, actions, heavy))
    return actions


def translated(graph, hypothesis, catalogue, search, tmp_path):
    path = tmp_path / "p.pddl"
    path.write_text(problem_pddl(graph, hypothesis, catalogue.heavy_classes))
    return fd_wrapper.plan_inprocess(grocery.DOMAIN_PDDL, path, search=search, time_limit=60)


@pytest.mark.parametrize("block", range(4))
def test_optimal_costs_equal_the_translators_on_random_states(block, catalogue, tmp_path):
    for seed in range(15 * block, 15 * block + 15):
        graph, hypothesis = random_state(catalogue, seed, items=5 + seed % 4, slots=2 + seed % 3)
        ours = len(direct(graph, hypothesis, catalogue, OPTIMAL))
        theirs = translated(graph, hypothesis, catalogue, OPTIMAL, tmp_path)
        assert ours == theirs.cost == len(theirs.actions), (seed, graph, hypothesis)


def test_default_search_plans_are_never_longer_than_on_the_translation(catalogue, tmp_path):
    """Measured on 150 random states: equal in 142, shorter in 8 (docs/scale.md)."""
    longer = []
    for seed in range(60, 100):
        graph, hypothesis = random_state(catalogue, seed, items=5 + seed % 4, slots=2 + seed % 3)
        ours = len(direct(graph, hypothesis, catalogue, None))
        theirs = len(translated(graph, hypothesis, catalogue, None, tmp_path).actions)
        if ours > theirs:
            longer.append((seed, ours, theirs))
    assert longer == []


def test_twenty_item_states_plan_and_replay(catalogue, tmp_path):
    for seed in range(5):
        graph, hypothesis = random_state(catalogue, 500 + seed, items=20, slots=9)
        ours = direct(graph, hypothesis, catalogue, None)
        theirs = translated(graph, hypothesis, catalogue, None, tmp_path)
        assert len(ours) <= len(theirs.actions) + 2


def test_unsolvable_is_unsolvable_both_ways(catalogue, tmp_path):
    graph, _ = random_state(catalogue, 3, items=6, slots=2, steps=0)
    too_heavy = {o: "sugar_box" for o in graph.objects}  # six heavy items, two slots
    search = "astar(blind())"
    with pytest.raises(UnsolvableError):
        direct(graph, too_heavy, catalogue, search)
    with pytest.raises(UnsolvableError):
        translated(graph, too_heavy, catalogue, search, tmp_path)


def test_a_light_item_goes_on_the_top_of_the_stack_it_was_packed_on():
    from lesample.core.scenegraph import SceneGraph

    graph = SceneGraph({"a": "box", "b": "a", "c": "hand"}, {"a": 2}, 2)
    assert sas.stack_top(graph, 2) == "b" and sas.stack_top(graph, 1) is None
    actions = sas.plan(graph, ["(pack-light c @2)"])
    assert [str(a) for a in actions] == ["(pack-light c b)"]
    with pytest.raises(ValueError):
        sas.plan(graph, ["(pack-light c @1)"])


def test_the_lower_bound_is_the_optimal_length_on_random_states(catalogue, tmp_path):
    """plan_length_bound never exceeds A*'s optimal length, and meets it on most states."""
    from lesample.domains.grocery import plan_length_bound

    met = 0
    for seed in range(100, 130):
        graph, hypothesis = random_state(catalogue, seed, items=5 + seed % 4, slots=2 + seed % 3)
        heavy = {o: c in catalogue.heavy_classes for o, c in hypothesis.items()}
        optimal = len(direct(graph, hypothesis, catalogue, OPTIMAL))
        bound = plan_length_bound(graph, heavy)
        assert bound <= optimal, (seed, bound, optimal)
        met += bound == optimal
    assert met >= 20


@pytest.mark.parametrize("name", ["s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10"])
def test_the_default_plan_spreads_light_items_over_the_heavy_ones(name, catalogue):
    """Three layers in all, as the authors' box (AUTHORS.md): light on heavy, then light on
    light; never a tower of every light item on one slot."""
    from lesample.core.scene import load_scene
    from lesample.loop.planning import TaskPlanner

    scene = load_scene(name)
    plan = TaskPlanner(catalogue=catalogue).solve(scene.graph, {i.id: i.cls for i in scene.items})
    on = {a.args[0]: a.args[1] for a in plan if a.name == "pack-light"}

    def light_below(obj: str) -> int:
        return 0 if obj not in on else 1 + light_below(on[obj])

    assert on and max(light_below(o) for o in on) <= 2
