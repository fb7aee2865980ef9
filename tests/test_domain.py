"""The grocery domain's semantics, checked with the real Fast Downward, and every plan for
every shipped scene replayed to the goal."""

import numpy as np
import pytest

from lesample.domains import grocery
from lesample import fd_wrapper
from lesample.errors import UnsolvableError
from lesample.domains.grocery import (Action, apply, arrangement_errors, feasible, goal_reached,
                                  problem_pddl,
                                  read_hypothesis, violation)
from lesample.loop.perception import belief_from_detections
from lesample.core.sampling import sample
from lesample.core.scene import SHIPPED, load_scene
from lesample.core.scenegraph import SceneGraph
from lesample.sim.synthetic import SyntheticDetector
from lesample.domains.grocery.optimal import fewest_actions
from tests.pddl_facts import goal_facts, init_facts

DOMAIN = grocery.DOMAIN_PDDL
HEAVY = {"master_chef_can", "cracker_box", "sugar_box", "mustard_bottle"}


def solve(tmp_path, problem: str):
    path = tmp_path / "problem.pddl"
    path.write_text(problem)
    return [Action.parse(a) for a in fd_wrapper.plan(DOMAIN, path).actions]


def with_goal(problem: str, goal: str) -> str:
    return problem.split("(:goal")[0] + f"(:goal {goal}))\n"


def two_stack():
    # o2 (light) rests on o1 (heavy) on the table
    return SceneGraph({"o1": "table", "o2": "o1"}, {}, 2), {"o1": "sugar_box", "o2": "gelatin_box"}


def test_unstacking_frees_the_support(tmp_path):
    graph, hyp = two_stack()
    plan = solve(tmp_path, with_goal(problem_pddl(graph, hyp, HEAVY), "(holding o1)"))
    assert [a.name for a in plan] == ["unstack", "put-down", "pick"]
    for action in plan:
        assert violation(graph, action, {"o1": True, "o2": False}, strict=True) is None
        graph = apply(graph, action)
    assert graph.held == "o1" and graph.support["o2"] == "table"


def test_a_light_item_cannot_go_on_the_box_floor(tmp_path):
    graph = SceneGraph({"o1": "hand"}, {}, 2)
    problem = with_goal(problem_pddl(graph, {"o1": "tuna_fish_can"}, HEAVY), "(at-slot o1 slot1)")
    with pytest.raises(UnsolvableError):
        solve(tmp_path, problem)
    heavy = with_goal(problem_pddl(graph, {"o1": "sugar_box"}, HEAVY), "(at-slot o1 slot1)")
    assert [a.name for a in solve(tmp_path, heavy)] == ["pack-heavy"]


def test_only_light_items_go_on_a_packed_light_item(tmp_path):
    # o1 heavy on the floor, o2 light on it, o3 in hand
    graph = SceneGraph({"o1": "box", "o2": "o1", "o3": "hand"}, {"o1": 1}, 2)
    light = problem_pddl(graph, {"o1": "sugar_box", "o2": "tuna_fish_can", "o3": "gelatin_box"}, HEAVY)
    assert [str(a) for a in solve(tmp_path, with_goal(light, "(on o3 o2)"))] == ["(pack-light o3 o2)"]
    heavy = problem_pddl(graph, {"o1": "sugar_box", "o2": "tuna_fish_can", "o3": "cracker_box"}, HEAVY)
    with pytest.raises(UnsolvableError):
        solve(tmp_path, with_goal(heavy, "(on o3 o2)"))


def test_problem_round_trip_gives_back_the_scene_graph(catalogue):
    scene = load_scene("s3")
    text = problem_pddl(scene.graph, scene.classes, catalogue.heavy_classes)
    facts = init_facts(text)
    assert "(on o2 o1)" in facts and "(on o3 o2)" in facts and "(on-table o1)" in facts
    assert "(clear o3)" in facts and "(clear o1)" not in facts and "(handempty)" in facts
    assert {f"(slot-free slot{k})" for k in range(1, 5)} <= facts
    assert ("(heavy o2)" in facts) and ("(light o1)" in facts)
    assert goal_facts(text) == {f"(packed o{k})" for k in range(1, 9)}
    assert read_hypothesis(text) == scene.classes


@pytest.mark.parametrize("name", SHIPPED)
def test_every_plan_for_sampled_hypotheses_replays_to_the_goal(tmp_path, name, catalogue):
    scene = load_scene(name)
    detections = SyntheticDetector(catalogue).detect(scene)
    belief = belief_from_detections(detections, catalogue, scene.box_slots, 0.9, "smooth", 7)
    rng = np.random.default_rng(0)
    solved = 0
    for _ in range(6):
        hyp = sample(belief, rng)
        heavy = {o: c in catalogue.heavy_classes for o, c in hyp.items()}
        if not feasible(scene.graph, heavy):  # proving these unsolvable exhausts the space;
            continue  # feasible() itself is checked against the planner below
        plan = solve(tmp_path, problem_pddl(scene.graph, hyp, catalogue.heavy_classes))
        graph = scene.graph
        for action in plan:
            assert violation(graph, action, heavy, strict=True) is None, action
            graph = apply(graph, action)
        assert goal_reached(graph) and arrangement_errors(graph, heavy) == []
        solved += 1
    assert solved >= 1


def test_the_world_grasps_an_object_whose_support_was_misperceived():
    graph = SceneGraph({"o1": "table", "o2": "o1"}, {}, 2)  # o2 really rests on o1
    believed_pick = Action("pick", ("o2",))  # a plan that thought o2 stood on the table
    assert violation(graph, believed_pick, {"o1": True, "o2": False}, strict=True)
    assert violation(graph, believed_pick, {"o1": True, "o2": False}) is None
    after = apply(graph, believed_pick)
    assert after.held == "o2" and after.is_clear("o1")


@pytest.mark.parametrize("graph, exact", [
    (SceneGraph({"a": "table", "b": "table", "c": "table"}, {}, 2), True),
    (SceneGraph({"a": "table", "b": "a", "c": "b"}, {}, 1), True),
    (SceneGraph({"a": "box", "b": "table", "c": "hand"}, {"a": 1}, 2), True),
    (SceneGraph({"a": "box", "b": "a", "c": "table"}, {"a": 1}, 1), False),
], ids=["flat", "tower", "one-packed", "packed-stack"])
def test_feasible_agrees_with_the_planner(tmp_path, graph, exact):
    """Every weight assignment of a small scene: where feasible() says solvable, Fast Downward,
    searching exhaustively, finds a plan; and it finds none where feasible() says no, except
    when a hypothesis puts a heavy item already packed on top of another (the goal, "every
    item packed", holds for it as it is; feasible() still wants it a floor slot)."""
    objs = sorted(graph.objects)
    for bits in range(2 ** len(objs)):
        heavy = {o: bool(bits >> k & 1) for k, o in enumerate(objs)}
        hyp = {o: "sugar_box" if heavy[o] else "gelatin_box" for o in objs}
        path = tmp_path / f"p{bits}.pddl"
        path.write_text(problem_pddl(graph, hyp, HEAVY))
        try:
            fd_wrapper.plan_inprocess(DOMAIN, path, search="astar(blind())")
            solvable = True
        except UnsolvableError:
            solvable = False
        heavy_on_top = any(heavy[o] and graph.is_packed(o) and graph.support[o] != "box"
                           for o in objs)
        if exact or not heavy_on_top:
            assert feasible(graph, heavy) == solvable, heavy
        else:
            assert solvable or not feasible(graph, heavy), heavy


def _random_scene(rng: np.random.Generator) -> tuple[SceneGraph, dict[str, bool]]:
    """A small scene with stacks on the table, maybe a held item and packed stacks."""
    n = int(rng.integers(2, 7))
    objs = [f"o{k}" for k in range(1, n + 1)]
    heavy = {o: bool(rng.random() < 0.5) for o in objs}
    heavy[objs[int(rng.integers(n))]] = True
    slots = sum(heavy.values()) + int(rng.integers(0, 2))
    support, slot, tops, free = {}, {}, [], list(range(1, slots + 1))
    for o in objs:
        roll = rng.random()
        if roll < 0.15 and "hand" not in support.values():
            support[o] = "hand"
        elif roll < 0.3 and heavy[o] and free:
            support[o], slot[o] = "box", free.pop(0)
            tops.append(o)
        elif roll < 0.6 and tops and not heavy[o] or (roll < 0.6 and tops and
                                                      not any(support.get(t) == "box" for t in tops)):
            below = tops.pop(int(rng.integers(len(tops))))
            support[o] = below
            tops.append(o)
        else:
            support[o] = "table"
            tops.append(o)
    return SceneGraph(support, slot, slots), heavy


def test_fewest_actions_is_what_an_optimal_planner_finds(tmp_path, catalogue):
    """The closed form of the wasted-actions yardstick against A* with LM-cut (optimal), on
    every shipped scene and on random small ones."""
    cases = [(load_scene(n).graph, {o: c in catalogue.heavy_classes
                                     for o, c in load_scene(n).classes.items()}) for n in SHIPPED]
    rng = np.random.default_rng(4)
    cases += [_random_scene(rng) for _ in range(40)]
    checked = 0
    for k, (graph, heavy) in enumerate(cases):
        fewest = fewest_actions(graph, heavy)
        if fewest is None:
            continue
        hyp = {o: "sugar_box" if heavy[o] else "gelatin_box" for o in graph.objects}
        path = tmp_path / f"p{k}.pddl"
        path.write_text(problem_pddl(graph, hyp, HEAVY))
        optimal = fd_wrapper.plan_inprocess(DOMAIN, path, search="astar(lmcut())")
        assert fewest == len(optimal.actions), (graph, heavy, optimal.actions)
        checked += 1
    assert checked >= 30
