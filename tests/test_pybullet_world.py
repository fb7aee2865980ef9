"""The physical executor, with real pybullet (DIRECT) and real OMPL: picks and places of every
item class, a stack taken apart, failures as observations, video, resuming, a full episode."""

from __future__ import annotations

import imageio.v2 as imageio
import numpy as np
import pytest

from lesample.domains.grocery import Action
from lesample.loop.runner import EpisodeConfig, run_episode
from lesample.core.scene import Scene, SceneItem, load_scene
from lesample.core.scenegraph import BOX, HAND, TABLE
from lesample.sim.pybullet_world import PybulletWorld

SPOT = (-0.09, -0.45)  # table frame: beside the tote on the robot's right, in reach
FAR = (0.22, -0.66)  # the table's far corner: beyond Digit's 0.73 m arm


def _scene(*items: SceneItem) -> Scene:
    return Scene(name="test", items=items, box_slots=4)


def _act(world: PybulletWorld, text: str):
    return world.execute(Action.parse(text))


def _heavy_classes(catalogue):
    return [c.name for c in catalogue.classes if c.heavy]


def _light_classes(catalogue):
    return [c.name for c in catalogue.classes if not c.heavy]


@pytest.mark.parametrize("cls", ["master_chef_can", "cracker_box", "sugar_box",
                                 "mustard_bottle"])
def test_pick_and_pack_heavy_each_heavy_class(cls, catalogue):
    assert cls in _heavy_classes(catalogue)
    world = PybulletWorld(_scene(SceneItem("a", cls, TABLE, xy=SPOT)))
    try:
        obs = _act(world, "(pick a)")
        assert obs.success, obs.failure
        assert obs.picked_class == cls and obs.graph.support["a"] == HAND
        assert obs.robot_time > 0 and obs.compute_time > 0
        z = world.item_pose("a")[0][2]
        assert z > 0.80 + catalogue[cls].size[2] / 2 + 0.05  # lifted off the table
        obs = _act(world, "(pack-heavy a slot1)")
        assert obs.success, obs.failure
        assert obs.graph.support["a"] == BOX and obs.graph.slot["a"] == 1
        assert world.judge() == []
    finally:
        world.close()


@pytest.mark.parametrize("cls", ["tuna_fish_can", "pudding_box", "gelatin_box",
                                 "potted_meat_can"])
def test_pick_and_pack_light_each_light_class(cls, catalogue):
    assert cls in _light_classes(catalogue)
    base = SceneItem("b", "sugar_box", BOX, slot=1)
    world = PybulletWorld(_scene(base, SceneItem("a", cls, TABLE, xy=SPOT)))
    try:
        assert world.judge() == ["a is not in the box"]
        obs = _act(world, "(pick a)")
        assert obs.success, obs.failure
        assert obs.picked_class == cls
        obs = _act(world, "(pack-light a b)")
        assert obs.success, obs.failure
        assert obs.graph.support["a"] == "b"
        assert world.judge() == []
    finally:
        world.close()


def test_put_down_lands_on_free_table():
    world = PybulletWorld(_scene(SceneItem("a", "pudding_box", TABLE, xy=SPOT),
                                 SceneItem("b", "gelatin_box", "a")))
    try:
        assert _act(world, "(unstack b a)").success
        obs = _act(world, "(put-down b)")
        assert obs.success, obs.failure
        assert obs.graph.support == {"a": TABLE, "b": TABLE}
        (ax, ay, _), (bx, by, _) = world.item_pose("a")[0], world.item_pose("b")[0]
        assert np.hypot(ax - bx, ay - by) > 0.08  # not on top of a, not touching it
    finally:
        world.close()


def test_a_stack_is_taken_apart_and_packed():
    """A heavy bottle on a light can: the bottle to the floor, the can on top of it."""
    world = PybulletWorld(load_scene("s1"), seed=1)
    try:
        assert world.graph.support["o7"] == "o6"  # the stack stood up through the settling
        for text in ("(unstack o7 o6)", "(pack-heavy o7 slot1)", "(pick o6)",
                     "(pack-light o6 o7)"):
            obs = _act(world, text)
            assert obs.success, f"{text}: {obs.failure}"
        assert obs.graph.support["o6"] == "o7" and obs.graph.slot["o7"] == 1
        errors = world.judge()
        assert "o6 is not in the box" not in errors and "o7 is not in the box" not in errors
    finally:
        world.close()


def test_unreachable_object_is_a_failed_action_not_an_exception():
    world = PybulletWorld(_scene(SceneItem("a", "sugar_box", TABLE, xy=FAR)))
    try:
        obs = _act(world, "(pick a)")
        assert not obs.success and obs.failure.startswith("cannot pick a")
        assert obs.graph.support["a"] == TABLE and obs.picked_class is None
    finally:
        world.close()


def test_preconditions_are_checked_with_the_true_weights():
    world = PybulletWorld(_scene(SceneItem("a", "gelatin_box", TABLE, xy=SPOT),
                                 SceneItem("b", "sugar_box", TABLE, xy=(-0.09, 0.45))))
    try:
        assert _act(world, "(pick a)").success
        obs = _act(world, "(pack-heavy a slot1)")
        assert not obs.success and "light" in obs.failure
        assert not _act(world, "(pick b)").success  # the hand is full
    finally:
        world.close()


def test_scene_round_trip_resumes_from_poses():
    world = PybulletWorld(_scene(SceneItem("a", "sugar_box", TABLE, xy=SPOT)))
    try:
        assert _act(world, "(pick a)").success
        assert _act(world, "(pack-heavy a slot2)").success
        saved = world.scene()
    finally:
        world.close()
    item = saved.item("a")
    assert item.on == BOX and item.slot == 2 and item.pose is not None
    again = PybulletWorld(saved)
    try:
        assert again.graph.support == {"a": BOX} and again.graph.slot == {"a": 2}
        assert np.allclose(again.item_pose("a")[0], item.pose[:3], atol=0.01)
    finally:
        again.close()


def test_video_and_snapshot_are_written(tmp_path):
    video, snap = tmp_path / "run.mp4", tmp_path / "box.png"
    world = PybulletWorld(_scene(SceneItem("a", "tuna_fish_can", TABLE, xy=SPOT)),
                          record=str(video), snapshot=str(snap))
    try:
        assert _act(world, "(pick a)").success
    finally:
        world.close()
    frames = [frame for frame in imageio.get_reader(str(video))]  # (its len() is inf)
    assert len(frames) > 10 and frames[0].ndim == 3
    assert not np.array_equal(frames[0], frames[-1])  # the arm moved
    image = imageio.imread(str(snap))
    assert image.shape[:2] == (480, 480) and image.std() > 1


@pytest.mark.slow
def test_full_episode_packs_every_item_physically():
    record = run_episode(EpisodeConfig(scene="s1", entropy=0.1, sim="pybullet", timeout=300))
    result = record.result
    assert result["success"], result["arrangement_errors"]
    assert result["items_packed"] == 8 and result["arrangement_errors"] == []
    assert result["robot_time"] > 0 and result["motion_time"] > 0
