"""Real grocery loads (issue 8): every method packs 20 items in the symbolic world; the
belief-space baselines keep their per-decision budgets with models linear in the items; the
redraw of unreachable hypotheses stays cheap with 50 uncertain objects."""

from __future__ import annotations

import numpy as np
import pytest

from lesample.core.generate import SceneSpec, generate
from lesample.core.scene import dump_scene, load_scene
from lesample.domains.grocery.pomdp import PackingModel
from lesample.loop.perception import belief_from_detections
from lesample.loop.planning import TaskPlanner
from lesample.loop.runner import EpisodeConfig, run_episode
from lesample.methods import METHODS, MethodContext, method
from lesample.sim.symbolic import SymbolicWorld
from lesample.sim.synthetic import SyntheticDetector


def scene_file(tmp_path_factory, catalogue, items: int, seed: int) -> str:
    """A generated scene of ``items`` (9 heavy, a 3 x 3 box, stacks up to 3), as a file."""
    scene = generate(SceneSpec(items, 9, (3, 3), 3, seed), catalogue)
    path = tmp_path_factory.mktemp("scenes") / f"s{items}-{seed}.yaml"
    path.write_text(dump_scene(scene))
    return str(path)


@pytest.fixture(scope="module")
def s20(tmp_path_factory, catalogue):
    return scene_file(tmp_path_factory, catalogue, 20, 11)


@pytest.fixture(scope="module")
def s50(tmp_path_factory, catalogue):
    return scene_file(tmp_path_factory, catalogue, 50, 12)


@pytest.mark.parametrize("name", list(METHODS))
def test_every_method_finishes_a_twenty_item_episode(s20, name):
    result = run_episode(EpisodeConfig(s20, 0.4, method=name, seed=2)).result
    assert result["success"], result["stop_reason"]
    assert result["items_packed"] == result["items_total"] == 20
    assert result["actions"] >= 40 and result["failed_decisions"] == 0


def test_a_twenty_item_lesample_episode_takes_a_few_seconds(s20):
    result = run_episode(EpisodeConfig(s20, 0.5, seed=5)).result
    assert result["success"] and result["items_packed"] == 20
    assert result["wall_time"] < 10.0
    assert len(result["plan_call_times"]) == result["plan_calls"] >= 1 + result["mistakes"]


def _belief(path: str, entropy: float, catalogue):
    scene = load_scene(path, catalogue)
    detections = SyntheticDetector().detect(SymbolicWorld(scene))
    return belief_from_detections(detections, catalogue, scene.box_slots, entropy, "confuse", 5)


@pytest.mark.parametrize("name", ["pomcp-er", "despot"])
def test_belief_space_methods_keep_their_time_budget_at_twenty_items(s20, catalogue, name):
    options = {"iterations": 10**6, "time_limit": 0.05}
    if name == "despot":
        options["regularisation"] = 0.0  # so the root's gap does not close early
    ctx = MethodContext(TaskPlanner(catalogue=catalogue), catalogue, np.random.default_rng(0),
                        options)
    planner = method(name)(ctx)
    for _ in range(3):
        decision = planner.decide(_belief(s20, 0.4, catalogue))
        assert len(decision.actions) == 1
    # The time limit, not the iteration cap, ends each search (10**6 iterations would take
    # minutes: about 70 fit in 0.05 s here). The bound on seconds leaves room for a stall of
    # the machine: 0.25 s of slack failed once in a full CI run (0.55 s, one search).
    for iterations, seconds in planner.searches:
        assert iterations < 10**6 and seconds < 0.05 + 2.0


@pytest.mark.parametrize("items", [8, 20, 50])
def test_the_pomdp_offers_actions_linear_in_the_items(catalogue, items):
    """The preferred actions: one pick per clear unpacked item, one pack for the held one;
    never one per subset or ordering of items."""
    scene = generate(SceneSpec(items, min(9, items), (3, 3), 1, 3), catalogue)
    model = PackingModel(catalogue.heavy_classes)
    state = model.state(scene.graph, scene.classes)
    assert len(model.actions(state)) == items  # all on the table, all clear
    picked = model.step(state, model.actions(state)[0]).state
    assert len(model.actions(picked)) <= items


@pytest.mark.parametrize("entropy", [0.7, 0.9])
def test_redrawing_unreachable_hypotheses_stays_cheap_at_fifty_items(s50, catalogue, entropy):
    """At H >= 0.7 on 50 items (9 slots) a plain draw almost never fits the box; the method
    still samples (not the argmax fallback) and calls the planner once."""
    belief = _belief(s50, entropy, catalogue)
    planner = TaskPlanner(catalogue=catalogue)
    lesample = method("lesample")(MethodContext(planner, catalogue, np.random.default_rng(1)))
    decisions = [lesample.decide(belief) for _ in range(3)]
    assert all(d.rejected == 0 for d in decisions) and planner.calls == 3
    assert len({tuple(sorted(d.hypothesis.items())) for d in decisions}) == 3  # drawn, not fixed
    heavy = [sum(c in catalogue.heavy_classes for c in d.hypothesis.values()) for d in decisions]
    assert all(1 <= k <= 9 for k in heavy)
