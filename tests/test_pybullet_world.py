"""The physical executor, with real pybullet (DIRECT) and real OMPL: picks and places of every
item class, a stack taken apart, failures as observations, video, resuming, a full episode."""

from __future__ import annotations

import os
import subprocess
import sys

import imageio.v2 as imageio
import numpy as np
import pytest

from dataclasses import replace

from lesample import errors
from lesample.detector.net import weights_digest
from lesample.domains.grocery import Action
from lesample.errors import FormatError, NoDisplay
from lesample.loop.runner import EpisodeConfig, run_episode
from lesample.core.scene import LARGE, Scene, SceneItem, load_scene
from lesample.loop.planning import PlannerOptions
from lesample.core.scenegraph import BOX, HAND, TABLE
from lesample.sim import layout, stance
from lesample.sim.bodies import create_box_body
from lesample.sim.pybullet_world import PybulletWorld
from lesample.sim.scene_layout import check_layout, generate, physical_layout
from lesample.sim.stage import slot_centres

SPOT = (-0.09, -0.45)  # table frame: beside the tote on the robot's right, in reach
FAR = (0.15, -0.60)  # near the table's far corner: beyond reach from the home stance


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


def test_an_item_beyond_reach_is_picked_after_a_stance_change():
    """Out of both arms' reach from home (a failed pick there), so the robot walks."""
    world = PybulletWorld(_scene(SceneItem("a", "sugar_box", TABLE, xy=FAR)))
    try:
        arm = world.robot.arms["right"]
        contact = world.stage.pose("a")[0] + [0, 0, 0.03]
        assert next(world.hands.configurations(arm, contact), None) is None  # not from home
        obs = _act(world, "(pick a)")
        assert obs.success, obs.failure
        assert world.hands.walks == 1 and world.hands.stance != stance.HOME
        assert obs.robot_time > stance.walk_time(stance.HOME, world.hands.stance,
                                                 world.stage.table_top)
        obs = _act(world, "(pack-heavy a slot1)")  # back within reach of the tote
        assert obs.success, obs.failure
        assert world.judge() == []
    finally:
        world.close()


def test_failed_action_is_an_observation_not_an_exception():
    world = PybulletWorld(_scene(SceneItem("a", "sugar_box", TABLE, xy=SPOT)))
    try:
        obs = _act(world, "(pack-heavy a slot1)")  # the hand is empty
        assert not obs.success and obs.failure and obs.graph.support["a"] == TABLE
    finally:
        world.close()


def test_off_table_scene_is_rejected_naming_the_item():
    with pytest.raises(FormatError, match=r"item o5 at xy \[0.90, -0.55\] is off the table"):
        PybulletWorld(_scene(SceneItem("o1", "sugar_box", TABLE, xy=SPOT),
                             SceneItem("o5", "pudding_box", TABLE, xy=(0.9, -0.55))))
    with pytest.raises(FormatError, match="item o1 .* inside it"):
        PybulletWorld(_scene(SceneItem("o1", "sugar_box", TABLE, xy=(0.0, 0.1))))


def test_a_place_into_a_blocked_slot_succeeds_in_another():
    """Slot 1 holds an obstacle the world's scene graph does not know (a fallen lid): no
    pose of slot 1 is free, so the item goes to the nearest free slot, and says so."""
    world = PybulletWorld(_scene(SceneItem("a", "sugar_box", TABLE, xy=SPOT)))
    try:
        x, y = slot_centres(world.stage)[0]
        create_box_body(world.client, (0.08, 0.12, 0.05), (x, y, 0.86), (1, 1, 1, 1))
        assert _act(world, "(pick a)").success
        obs = _act(world, "(pack-heavy a slot1)")
        assert obs.success, obs.failure
        assert obs.graph.support["a"] == BOX and obs.graph.slot["a"] != 1
    finally:
        world.close()


def test_a_place_no_slot_can_take_names_every_slot_tried_as_refused():
    """Every slot holds an obstacle: the place fails, the item stays in the hand, and the
    observation names each packing action tried, which the planner will then avoid."""
    world = PybulletWorld(_scene(SceneItem("a", "sugar_box", TABLE, xy=SPOT)))
    try:
        for x, y in slot_centres(world.stage):
            create_box_body(world.client, (0.08, 0.12, 0.05), (x, y, 0.86), (1, 1, 1, 1))
        assert _act(world, "(pick a)").success
        obs = _act(world, "(pack-heavy a slot1)")
        assert not obs.success and obs.graph.support["a"] == "hand"
        assert obs.refused[0] == "(pack-heavy a slot1)" and len(obs.refused) >= 2
        assert all(r.startswith("(pack-heavy a slot") for r in obs.refused)
        assert len(set(obs.refused)) == len(obs.refused)
        assert obs.to_dict()["refused"] == list(obs.refused)
    finally:
        world.close()


def test_nine_slot_tote_takes_nine_heavy_items():
    """The authors' 3 x 3 box (AUTHORS.md): every cell holds the largest item, the cracker
    box (FACTS.md), and a 9-slot tote is packed with 9 heavy items, physically."""
    heavy = ["cracker_box", "master_chef_can", "sugar_box", "mustard_bottle"] * 3
    scene = generate("nine", n_items=9, n_heavy=9, slots=9, stacks=0, seed=3)
    scene = replace(scene, items=tuple(replace(i, cls=heavy[k]) for k, i in enumerate(scene.items)))
    scene = physical_layout(scene, seed=3)
    cell = layout.tote(9).cell
    assert (layout.tote(9).rows, layout.tote(9).cols) == (3, 3)
    assert min(cell) >= 0.158 + 0.03 and max(cell) >= 0.210 + 0.03
    world = PybulletWorld(scene, seed=0)
    try:
        for k, item in enumerate(scene.items, 1):
            obs = _act(world, f"(pick {item.id})")
            assert obs.success, obs.failure
            obs = _act(world, f"(pack-heavy {item.id} slot{k})")
            assert obs.success, obs.failure
        assert sorted(world.graph.slot.values()) == list(range(1, 10))
        assert world.judge() == []
    finally:
        world.close()


def test_gui_without_a_display_is_a_one_line_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(NoDisplay, match="--gui needs a display"):
        PybulletWorld(_scene(SceneItem("a", "sugar_box", TABLE, xy=SPOT)), gui=True)
    assert NoDisplay.exit_code == errors.NO_DISPLAY and errors.NO_DISPLAY in errors.EXIT_CODES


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


@pytest.mark.parametrize("name", LARGE)
def test_large_scenes_are_the_authors_size_on_the_table_within_reach(name, catalogue):
    scene = load_scene(name)
    check_layout(scene, catalogue)  # raises, naming the item, if one stands where it cannot
    heavy = [i for i in scene.items if catalogue.is_heavy(i.cls)]
    assert len(scene.items) == 20 and len(heavy) == 9 and scene.box_slots == 9


@pytest.mark.slow
def test_a_20_item_episode_packs_every_item_physically():
    """s6 (20 items, 9 heavy, a 3 x 3 box), perceived by the trained detector, packed by
    LESAMPLE with the authors' lazy greedy FF search."""
    record = run_episode(EpisodeConfig(
        scene="s6", entropy=0.4, seed=1, sim="pybullet", perception="detector",
        planner=PlannerOptions(search="lazy_greedy([ff()], preferred=[ff()])", inprocess=True,
                               time_limit=60.0)))
    result = record.result
    assert result["success"], (result["stop_reason"], result["arrangement_errors"])
    assert result["items_packed"] == 20 and result["arrangement_errors"] == []
    assert record.versions["detector_weights"] == weights_digest()  # which weights perceived


@pytest.mark.slow
def test_full_episode_packs_every_item_physically():
    record = run_episode(EpisodeConfig(scene="s1", entropy=0.1, sim="pybullet", timeout=300))
    result = record.result
    assert result["success"], result["arrangement_errors"]
    assert result["items_packed"] == 8 and result["arrangement_errors"] == []
    assert result["robot_time"] > 0 and result["motion_time"] > 0


def test_cli_rejects_an_off_table_scene_and_a_gui_without_display(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: lesample-scene\nversion: 1\nname: bad\nbox: {slots: 4}\nitems:\n"
                   "  - {id: o1, class: sugar_box, support: table, xy: [-0.09, -0.45]}\n"
                   "  - {id: o5, class: pudding_box, support: table, xy: [0.9, -0.55]}\n")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-m", "lesample", "loop", "--scene", str(bad),
                           "--entropy", "0.3", "--perception", "synthetic", "--quiet"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == errors.FORMAT_ERROR, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "item o5 at xy [0.90, -0.55] is off the table" in lines[0]
    proc = subprocess.run([sys.executable, "-m", "lesample", "loop", "--scene", "s1",
                           "--entropy", "0.3", "--perception", "synthetic", "--gui", "--quiet"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == errors.NO_DISPLAY, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "--gui needs a display" in lines[0]
