"""Every registered method finishes a small episode; the belief-space baselines keep to their
budgets; the grocery POMDP's rewards and the particle filters do what the paper says."""

from __future__ import annotations

import numpy as np
import pytest

from lesample.methods import METHODS, MethodContext, method
from lesample.methods.bpstream import ObjectParticles
from lesample.domains.grocery.pomdp import (DONE, R_GOAL, R_PACK, R_VIOLATION,
                                                PackingModel)
from lesample.domains.grocery import Action
from lesample.loop.perception import belief_from_detections
from lesample.loop.planning import TaskPlanner
from lesample.loop.episode import Episode, PerceptionSettings
from lesample.loop.runner import EpisodeConfig, run_episode
from lesample.core.scene import load_scene
from lesample.core.scenegraph import SceneGraph
from lesample.sim.symbolic import SymbolicWorld
from lesample.sim.synthetic import SyntheticDetector

METRICS = ("success", "items_packed", "items_total", "mistakes", "actions", "planning_time",
           "robot_time", "episode_time", "time_per_action", "plan_calls", "decisions")


@pytest.mark.parametrize("name", list(METHODS))
def test_every_method_packs_a_scene(name):
    record = run_episode(EpisodeConfig("s1", 0.3, method=name, noise="confuse", seed=3,
                                       timeout=900))
    result = record.result
    assert set(METRICS) <= set(result)
    assert result["stop_reason"] == "goal reached in the belief"
    assert result["success"] and result["items_packed"] == result["items_total"] == 8
    assert result["actions"] >= 16  # 8 picks and 8 places at least
    assert record.method == name and record.seed == 3 and record.versions


@pytest.mark.parametrize("name", ["pomcp-er", "despot", "bpstream"])
def test_seeded_methods_repeat_exactly(name):
    config = EpisodeConfig("s2", 0.5, method=name, noise="confuse", seed=11)
    first, second = run_episode(config).result, run_episode(config).result
    assert first["trace"] == second["trace"]


def _first_belief(catalogue, scene="s1", entropy=0.4):
    scene = load_scene(scene, catalogue)
    detections = SyntheticDetector().detect(SymbolicWorld(scene))
    return belief_from_detections(detections, catalogue, scene.box_slots, entropy, "confuse", 5)


def _context(catalogue, **options):
    return MethodContext(TaskPlanner(catalogue=catalogue), catalogue,
                         np.random.default_rng(0), options)


@pytest.mark.parametrize("name, budget", [("pomcp-er", 10), ("despot", 4)])
def test_belief_space_methods_keep_the_iteration_budget(catalogue, name, budget):
    """Over a whole episode every decision searches at most the budget, and the budget is
    reached (DESPOT stops early, by design, where the root's bounds already meet)."""
    scene = load_scene("s3", catalogue)
    ctx = _context(catalogue, iterations=budget)
    planner = method(name)(ctx)
    episode = Episode(SymbolicWorld(scene), SyntheticDetector(catalogue), planner, catalogue,
                      PerceptionSettings(0.5, "confuse", 3, scene.box_slots))
    assert episode.run(lambda: 0).success
    trials = [iterations for iterations, _ in planner.searches]
    assert len(trials) >= 16 and max(trials) == budget
    assert all(0 <= t <= budget for t in trials)
    if name == "pomcp-er":
        assert min(trials) == budget  # POMCP has no early stop


@pytest.mark.parametrize("name", ["pomcp-er", "despot"])
def test_belief_space_methods_keep_the_time_budget(catalogue, name):
    """With an unreachable iteration budget the clock stops every search (DESPOT's may stop
    sooner, where the root's bounds meet)."""
    scene = load_scene("s1", catalogue)
    planner = method(name)(_context(catalogue, iterations=10**6, time_limit=0.05,
                                    **({"regularisation": 0.0} if name == "despot" else {})))
    episode = Episode(SymbolicWorld(scene), SyntheticDetector(catalogue), planner, catalogue,
                      PerceptionSettings(0.5, "confuse", 3, scene.box_slots), timeout=10**4)
    episode.run(lambda: 0)
    searches = planner.searches
    assert all(iterations < 10**6 for iterations, _ in searches)
    assert any(iterations >= 1 and seconds >= 0.05 for iterations, seconds in searches)


def _graph():
    return SceneGraph({"a": "hand", "b": "table", "c": "box"}, {"c": 1}, 2)


def test_rewards_of_the_grocery_pomdp(catalogue):
    model = PackingModel(catalogue.heavy_classes)
    heavy, light = "master_chef_can", "pudding_box"
    assert catalogue.is_heavy(heavy) and not catalogue.is_heavy(light)
    state = model.state(_graph(), {"a": heavy, "b": light, "c": heavy})
    packed = model.step(state, Action("pack-heavy", ("a", "slot2")))
    assert packed.reward == R_PACK and packed.observation == (True, None)
    wrong = model.step(model.state(_graph(), {"a": light, "b": light, "c": heavy}),
                       Action("pack-heavy", ("a", "slot2")))
    assert wrong.reward == R_VIOLATION and wrong.state.graph == _graph()
    picked = model.step(packed.state, Action("pick", ("b",)))
    assert picked.observation == (True, light)
    last = model.step(picked.state, Action("pack-light", ("b", "a")))
    assert last.reward == R_PACK + R_GOAL and model.done(last.state)
    assert model.actions(last.state) == [DONE]


def test_preferred_actions_only_pack_by_the_observed_weight(catalogue):
    model = PackingModel(catalogue.heavy_classes)
    state = model.state(_graph(), {"a": "pudding_box", "b": "pudding_box", "c": "sugar_box"})
    assert model.actions(state) == [Action("pack-light", ("a", "c"))]
    everything = PackingModel(catalogue.heavy_classes, preferred=False).actions(state)
    assert everything == [Action("pack-light", ("a", "c")), Action("put-down", ("a",))]
    empty = model.state(_graph().moved("a", "table"), dict(state.classes))
    assert Action("unpack", ("c", "slot1")) in PackingModel(catalogue.heavy_classes,
                                                            preferred=False).actions(empty)


def test_bpstream_particle_filter():
    particles = ObjectParticles(["x", "y", "x", "z"], np.full(4, 0.25))
    particles.observe("x")
    assert particles.weights.tolist() == [0.5, 0.0, 0.5, 0.0]
    particles.observe("w")  # no particle agreed: they all become the observed class
    assert particles.classes == ["w"] * 4 and particles.draw(np.random.default_rng(0)) == "w"


def test_the_blind_rollout_reads_no_hidden_class(catalogue):
    """Two simulated states that differ only in the classes of items not yet seen: the blind
    rollout acts the same in both (the informed one prefers the heavy items)."""
    graph = SceneGraph({"a": "table", "b": "table", "c": "table"}, {}, 2)
    heavy_first = {"a": "pudding_box", "b": "sugar_box", "c": "gelatin_box"}
    light_first = {"a": "sugar_box", "b": "pudding_box", "c": "gelatin_box"}
    blind = PackingModel(catalogue.heavy_classes, rollout="blind")
    informed = PackingModel(catalogue.heavy_classes, rollout="informed")
    for seed in range(20):
        acts = [blind.rollout_action(blind.state(graph, h), np.random.default_rng(seed))
                for h in (heavy_first, light_first)]
        assert acts[0] == acts[1]
    assert {informed.rollout_action(informed.state(graph, heavy_first),
                                    np.random.default_rng(s)).obj for s in range(20)} == {"b"}


def test_bpstream_finds_a_reachable_hypothesis_when_its_particles_have_none():
    """Swap noise at H 0.1: the detector is confidently wrong, BPSTREAM*'s 8 particles per
    object hold only the top class, and they claim more heavy items than there are slots.
    The belief's most probable reachable hypothesis is tried before the ranked enumeration
    (which spent its 1000 tries on classes of the same weights: 32 of 1800 such episodes
    failed with 'no solvable hypothesis')."""
    from lesample.loop.runner import EpisodeConfig, run_episode

    config = EpisodeConfig(scene="s1", entropy=0.1, noise="swap", seed=1776485086,
                           recovery="hold", method="bpstream")
    result = run_episode(config).result
    assert result["success"], result["stop_reason"]
