"""The physical simulator: a Digit-like robot with suction cups packs the groceries in pybullet
(Section VI-D of the paper), behind the Executor protocol of lesample.loop.world.

Each action is checked against the true world first (grocery.violation with the true
weights, as the symbolic simulator does), then carried out physically: BiRRT arm motions,
suction grasps from the simulator's object poses, placements sampled on the destination's
bounding box. The observation's scene graph is read back from the physical poses. Its
robot_time is the simulated duration of the motions; its compute_time the wall time spent on
inverse kinematics, placement sampling and motion planning.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import replace
from typing import Callable

from lesample.sim.quiet import import_pybullet

p = import_pybullet()

import numpy as np  # noqa: E402  (after the quiet pybullet import, which must come first)

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.domains.grocery import Action, slot_number, violation
from lesample.core.scene import Scene
from lesample.core.scenegraph import BOX, HAND, TABLE
from lesample.errors import NoDisplay
from lesample.loop.world import Observation
from lesample.sim import digit, layout, placement
from lesample.sim import stance as stances
from lesample.sim.actions import Hands
from lesample.sim.motion import seed_ompl
from lesample.sim.recording import Recorder, write_snapshot
from lesample.sim.scene_layout import check_layout
from lesample.sim.stage import DT, SETTLE_TIME, build_stage, derive_graph, physical_errors

# Who names the item in the hand: (object id, true class) -> class. The paper's Validate
# sees the true class; a noisy in-hand classifier can be passed instead.
Identify = Callable[[str, str], str]


ALTERNATIVES = 3  # other free slots, or other clear packed tops, tried when a place fails
LOOKOUT_SPAN = 0.2  # m: the stances this far to either side of home are lookouts too


def true_class(obj: str, cls: str) -> str:
    return cls


def connect(gui: bool) -> int:
    """A pybullet client: a window with ``gui``, else headless. NoDisplay (one line, its
    own exit code) where there is no display to open a window on."""
    if gui and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or
                                                         os.environ.get("WAYLAND_DISPLAY")):
        raise NoDisplay("--gui needs a display and DISPLAY is not set (record a video with "
                        "--record instead)")
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise NoDisplay("--gui: pybullet could not open a window on this display")
    return client


class PybulletWorld:
    name = "pybullet"

    def __init__(self, scene: Scene, catalogue: Catalogue | None = None, *, gui: bool = False,
                 record: str | None = None, snapshot: str | None = None, seed: int = 0,
                 identify: Identify = true_class):
        self.catalogue = catalogue or default_catalogue()
        check_layout(scene, self.catalogue)
        self.initial, self.classes = scene, scene.classes
        self.heavy = {o: self.catalogue.is_heavy(c) for o, c in self.classes.items()}
        self.snapshot, self.identify, self.gui = snapshot, identify, gui
        self.client = None
        self.client = connect(gui)
        p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        p.setTimeStep(DT, physicsClientId=self.client)
        seed_ompl(seed)
        self.robot = digit.build_digit(self.client)
        self.stage = build_stage(self.client, scene, self.catalogue)
        self.bodies = self.stage.bodies
        self.rng = np.random.default_rng(seed)
        self.recorder = Recorder(self.client, record, DT) if record else None
        self.hands = Hands(self.stage, self.robot, self.rng, on_step=self._on_step)
        self._resume(scene)
        self.hands.dwell(SETTLE_TIME)
        self.hands.robot_time = 0.0
        self.graph = derive_graph(self.stage, self.held)

    def _on_step(self) -> None:
        if self.recorder is not None:
            self.recorder.tick()
        if self.gui:
            time.sleep(DT)

    def _resume(self, scene: Scene) -> None:
        """Arm joints, and an item in the hand, as a previous run's scene left them."""
        for side, q in (scene.extra.get("arms") or {}).items():
            if side in self.hands.q and len(q) == 4:
                self.hands.q[side] = np.clip(np.array(q, float), -digit.LIMITS, digit.LIMITS)
        held = next((i.id for i in scene.items if i.on == HAND), None)
        if held is None:
            return
        arm = self.robot.arms[scene.extra.get("held_by", "right")]
        self.hands._hold()
        contact, _ = digit.cup_pose(self.client, arm)
        height = self.catalogue[self.classes[held]].size[2]
        p.resetBasePositionAndOrientation(self.bodies[held], contact - [0, 0, height / 2],
                                          [0, 0, 0, 1], physicsClientId=self.client)
        self.hands._attach(held, arm, height)

    @property
    def held(self) -> str | None:
        return self.hands.grip.obj if self.hands.grip is not None else None

    def item_pose(self, obj: str):
        """World position and orientation (quaternion x, y, z, w) of item ``obj``."""
        pos, orn = p.getBasePositionAndOrientation(self.bodies[obj], physicsClientId=self.client)
        return tuple(pos), tuple(orn)

    # ---- Executor -------------------------------------------------------------------
    def execute(self, action: Action) -> Observation:
        why = violation(self.graph, action, self.heavy)
        if why is not None:
            return Observation(str(action), False, failure=why, graph=self.graph)
        obj = action.obj
        refused: tuple[str, ...] = ()
        if action.is_pick:
            outcome, done = self.hands.pick(obj), action
        else:
            outcome, done, refused = self._place(action)
        self.graph = derive_graph(self.stage, self.held)
        failure = outcome.failure
        expected = self._expected(done)
        if failure is None and (self.graph.support[obj], self.graph.slot.get(obj)) != expected:
            failure = (f"{obj} ended on {self.graph.support[obj]}, not on {expected[0]}"
                       + (f" slot {expected[1]}" if expected[1] else ""))
        seen = self.identify(obj, self.classes[obj]) if action.is_pick and failure is None else None
        return Observation(str(action), failure is None, picked_class=seen, failure=failure,
                           robot_time=outcome.robot_time, compute_time=outcome.compute_time,
                           graph=self.graph, refused=refused)

    def _place(self, action: Action):
        """Place as ``action`` says, or, where no pose of its destination can be reached
        without collision from any stance, at up to ALTERNATIVES other destinations of the
        same kind (another free slot, another clear packed top; nearest first): the
        observation's scene graph then says where the item went. Returns the outcome and
        the action carried out, and the packing actions found unreachable (each destination
        tried in vain; never a put-down, which has no destination to avoid)."""
        reasons, spent, tried = [], [0.0, 0.0], []
        for done in self._destinations(action):
            outcome = self.hands.place(self._spots(done), self._surface(done))
            spent[0] += outcome.robot_time
            spent[1] += outcome.compute_time
            if outcome.success:
                return replace(outcome, robot_time=spent[0], compute_time=spent[1]), done, ()
            reasons.append(outcome.failure)
            tried.append(str(done))
        failure = reasons[0] + (f"; nor at {len(reasons) - 1} other destinations"
                                if len(reasons) > 1 else "")
        refused = tuple(tried) if action.name in ("pack-heavy", "pack-light") else ()
        return (replace(outcome, failure=failure, robot_time=spent[0], compute_time=spent[1]),
                action, refused)

    def _destinations(self, action: Action) -> list[Action]:
        obj, graph = action.obj, self.graph
        if action.name == "pack-heavy":
            taken = set(graph.slot.values())
            want = slot_number(action.args[1])
            centres = layout.slot_centers(self.stage.box_slots, self.stage.box_xy)
            free = [k for k in range(1, self.stage.box_slots + 1) if k not in taken and k != want]
            free.sort(key=lambda k: np.hypot(*np.subtract(centres[k - 1], centres[want - 1])))
            return [action] + [Action("pack-heavy", (obj, f"slot{k}")) for k in free[:ALTERNATIVES]]
        if action.name == "pack-light":
            target = self.stage.pose(action.args[1])[0]
            tops = [o for o in graph.support if o not in (obj, action.args[1])
                    and graph.is_packed(o) and graph.is_clear(o)]
            tops.sort(key=lambda o: float(np.linalg.norm(self.stage.pose(o)[0][:2] - target[:2])))
            return [action] + [Action("pack-light", (obj, o)) for o in tops[:ALTERNATIVES]]
        return [action]

    @staticmethod
    def _expected(action: Action) -> tuple[str, int | None]:
        if action.is_pick:
            return HAND, None
        return {"put-down": (TABLE, None),
                "pack-heavy": (BOX, slot_number(action.args[-1]) if action.name == "pack-heavy"
                               else None)}.get(action.name, (action.args[-1], None))

    def _surface(self, action: Action) -> int:
        """The body a placed item comes to rest on."""
        return {"put-down": self.stage.table, "pack-heavy": self.stage.tote[0]}.get(
            action.name) or self.bodies[action.args[-1]]

    def _spots(self, action: Action):
        obj = action.obj
        item = self.catalogue[self.classes[obj]]
        yaw = p.getEulerFromQuaternion(self.hands.grip.held.orientation)[2]
        if action.name == "pack-heavy":
            slot = slot_number(action.args[1])
            return placement.slot_spots(self.stage, slot, item, yaw, self.rng)
        if action.name == "pack-light":
            return placement.top_spots(self.stage, action.args[1], item, yaw, self.rng)
        shoulder = self.hands.grip.arm.shoulder
        return placement.table_spots(self.stage, item, yaw, obj, shoulder[:2], self.rng)

    @property
    def stance(self):
        """Where the robot stands now (sim/stance.py): its head camera looks from here."""
        return self.hands.stance

    def lookouts(self) -> list[stances.Stance]:
        """Where the robot looks from before it calls the task done: the home stance, whose
        view the episode began with, then the near-side stances beside it."""
        beside = [s for s in self.hands.stances
                  if not s.far and s != stances.HOME and abs(s.y - stances.HOME.y) <= LOOKOUT_SPAN]
        return [stances.HOME] + sorted(beside, key=lambda s: (abs(s.y), s.y))

    def walk_to(self, where: stances.Stance) -> float:
        """Walk to ``where`` with empty hands (every arm brought home first; after a place
        it is there already): the robot time it took."""
        before = self.hands.robot_time
        for arm in self.robot.arms.values():
            if not np.allclose(self.hands.q[arm.side], arm.home()):
                self.hands.go_home(arm)
        if where != self.hands.stance:
            self.hands.walk(where)
        return self.hands.robot_time - before

    def scene(self) -> Scene:
        items = []
        for item in self.initial.items:
            pos, orn = self.item_pose(item.id)
            on = self.graph.support[item.id]
            tx, ty = pos[0] - layout.TABLE_CENTER[0], pos[1] - layout.TABLE_CENTER[1]
            items.append(replace(item, on=on, slot=self.graph.slot.get(item.id),
                                 xy=(tx, ty) if on == TABLE else None,
                                 yaw=p.getEulerFromQuaternion(orn)[2], pose=(*pos, *orn)))
        extra = dict(self.initial.extra)
        extra["arms"] = {s: [round(float(v), 6) for v in q] for s, q in self.hands.q.items()}
        extra.pop("held_by", None)
        if self.hands.grip is not None:
            extra["held_by"] = self.hands.grip.arm.side
        return replace(self.initial, items=tuple(items), extra=extra)

    def judge(self) -> list[str]:
        return physical_errors(self.stage, self.held)

    def close(self) -> None:
        if self.client is None:
            return
        try:
            if self.recorder is not None:
                self.recorder.close()
            if self.snapshot:
                write_snapshot(self.client, self.snapshot, self.stage.box_xy, self.stage.box_slots)
        finally:
            if p.isConnected(self.client):
                p.disconnect(self.client)
            self.client = None
