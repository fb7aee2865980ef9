"""The physical stage: table, tote and the scene's items as dynamic bodies, settled by the
physics; and what their poses say, read back as a scene graph and judged against the goal.

Items are created where the scene says (``sim.fixtures.placements``: on the table at
their ``xy``, centred on their support, in their slot), or at the world ``pose`` a previous
run wrote, then the physics runs until they rest, so a stack stands as physics has it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from lesample.sim.quiet import import_pybullet

p = import_pybullet()  # noqa: E305 (without its banner on stderr)

from lesample.core.catalogue import Catalogue, ItemClass
from lesample.core.scene import Scene
from lesample.core.scenegraph import BOX, HAND, TABLE, SceneGraph
from lesample.sim import layout
from lesample.sim.bodies import create_item
from lesample.sim.fixtures import PARKED, box_xy, build_fixtures, placements

DT = 1.0 / 240.0  # pybullet's default step
SETTLE_TIME = 1.0  # s of physics before the episode starts
DROP = 0.002  # m: items are created this far above their support and fall onto it
TOUCH = 0.015  # m: a bottom within this of a top rests on it
REST_SPEED = 0.01  # m/s: slower than this is at rest


@dataclass
class Stage:
    client: int
    fixtures: list[int]  # table first, then the tote's floor and walls
    bodies: dict[str, int]  # item id -> body
    items: dict[str, ItemClass]
    box_slots: int
    box_xy: tuple[float, float]

    @property
    def table_top(self) -> layout.Table:
        return layout.table(self.box_slots)

    @property
    def box_outer(self) -> tuple[float, float, float]:
        return layout.tote(self.box_slots).outer

    @property
    def table(self) -> int:
        return self.fixtures[0]

    @property
    def tote(self) -> list[int]:
        return self.fixtures[1:]

    def aabb(self, obj: str):
        lo, hi = p.getAABB(self.bodies[obj], physicsClientId=self.client)
        return np.array(lo), np.array(hi)

    def pose(self, obj: str):
        pos, orn = p.getBasePositionAndOrientation(self.bodies[obj], physicsClientId=self.client)
        return np.array(pos), orn

    def tote_inner(self):
        """World (x_min, x_max, y_min, y_max) inside the tote's walls."""
        cx, cy, _ = layout.table_to_world(self.box_xy)
        hx = self.box_outer[0] / 2 - layout.BOX_WALL
        hy = self.box_outer[1] / 2 - layout.BOX_WALL
        return cx - hx, cx + hx, cy - hy, cy + hy

    def in_tote(self, x: float, y: float, margin: float = 0.0) -> bool:
        x0, x1, y0, y1 = self.tote_inner()
        return x0 - margin <= x <= x1 + margin and y0 - margin <= y <= y1 + margin

    def step(self, seconds: float, each=None) -> None:
        for _ in range(max(1, int(round(seconds / DT)))):
            p.stepSimulation(physicsClientId=self.client)
            if each is not None:
                each()

    def at_rest(self) -> bool:
        return all(np.linalg.norm(p.getBaseVelocity(b, physicsClientId=self.client)[0])
                   < REST_SPEED for b in self.bodies.values())


def build_stage(client: int, scene: Scene, catalogue: Catalogue) -> Stage:
    tote_xy = box_xy(scene)
    fixtures = build_fixtures(client, tote_xy, scene.box_slots)
    for body in fixtures:
        p.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
    where = placements(scene, catalogue)
    items = {i.id: catalogue[i.cls] for i in scene.items}
    bodies = {}
    for item in scene.items:
        if item.pose is not None:
            position, orientation = item.pose[:3], item.pose[3:]
        else:
            (x, y, z), yaw = where[item.id] or (PARKED, 0.0)
            position, orientation = (x, y, z + DROP), p.getQuaternionFromEuler((0, 0, yaw))
        bodies[item.id] = create_item(client, items[item.id], position, orientation)
        # Items at rest deactivate (Bullet's sleeping: slower than its sleep threshold for
        # 2 s) and wake on contact: a 20-item scene steps twice as fast.
        p.changeDynamics(bodies[item.id], -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,
                         physicsClientId=client)
    return Stage(client, fixtures, bodies, items, scene.box_slots, tote_xy)


def _support_below(stage: Stage, obj: str, held: str | None) -> str:
    lo, hi = stage.aabb(obj)
    centre = stage.pose(obj)[0]
    best, best_top = None, -1.0
    for other in stage.bodies:
        if other in (obj, held):
            continue
        olo, ohi = stage.aabb(other)
        inside = olo[0] <= centre[0] <= ohi[0] and olo[1] <= centre[1] <= ohi[1]
        if inside and abs(ohi[2] - lo[2]) < TOUCH and ohi[2] > best_top:
            best, best_top = other, ohi[2]
    if best is not None:
        return best
    return BOX if stage.in_tote(centre[0], centre[1]) else TABLE


def _nearest_slot(stage: Stage, x: float, y: float) -> int:
    slot = layout.slot_at(x, y, stage.box_slots, stage.box_xy)
    if slot is not None:
        return slot
    centres = slot_centres(stage)
    return 1 + int(np.argmin([np.hypot(x - cx, y - cy) for cx, cy in centres]))


def slot_centres(stage: Stage) -> list[tuple[float, float]]:
    return layout.slot_centers(stage.box_slots, stage.box_xy)


def derive_graph(stage: Stage, held: str | None) -> SceneGraph:
    """The scene graph's structure as the poses show it: what rests on what, which slot.
    Two claims on one support or one slot keep the first (physics rarely makes them)."""
    support, slots = {}, {}
    for obj in stage.bodies:
        below = HAND if obj == held else _support_below(stage, obj, held)
        if below not in (TABLE, BOX, HAND) and below in support.values():
            below = BOX if stage.in_tote(*stage.pose(obj)[0][:2]) else TABLE
        if below == BOX:
            slot = _nearest_slot(stage, *stage.pose(obj)[0][:2])
            if slot in slots.values():
                below = TABLE  # a second item in a taken slot: not a proper packing
            else:
                slots[obj] = slot
        support[obj] = below
    return SceneGraph(support, slots, stage.box_slots)


def physical_errors(stage: Stage, held: str | None) -> list[str]:
    """What is wrong with the physical end state: every item in the tote, heavy items on its
    floor, light items above the heavy ones, nothing fallen out, nothing in the hand. (A
    stack may rise above the rim: the goal says in, not under the lid.)"""
    floor = layout.box_floor_z()
    errors = [f"{held} is still in the hand"] if held else []
    for obj, item in stage.items.items():
        if obj == held:
            continue
        lo, hi = stage.aabb(obj)
        x, y, _ = stage.pose(obj)[0]
        if lo[2] < layout.TABLE_TOP_Z - 0.05:
            errors.append(f"{obj} fell off the table")
        elif not stage.in_tote(x, y) or lo[2] < floor - TOUCH:
            errors.append(f"{obj} is not in the box")
        elif item.heavy and lo[2] > floor + TOUCH:
            errors.append(f"heavy {obj} is not on the box floor")
        elif not item.heavy and lo[2] <= floor + TOUCH:
            errors.append(f"light {obj} is on the box floor")
    return errors
