"""A static pybullet world: the table, the tote and the items of a scene, placed kinematically.

No physics is stepped: each item is put where the scene graph says (on the table at its
``xy``, centred on its support, or in its box slot), so the head camera sees the arrangement
exactly. Actions are carried out by the symbolic simulator and the bodies re-placed after each
one; an item in the hand is parked out of view. It gives the camera-based detector a world to
look at when the physical simulator is not needed. A pick is carried out from wherever the
object truly stands (``StaticWorld._grasp``), so an object resting on one the camera cannot
see can still be picked, and the hidden one is then uncovered.
"""

from __future__ import annotations

from lesample.sim.quiet import import_pybullet

p = import_pybullet()  # without its banner on stderr: a user error stays one line

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.domains.grocery import Action
from lesample.core.scene import Scene
from lesample.loop.world import Observation
from lesample.sim import layout
from lesample.sim.bodies import create_box_body, create_item
from lesample.sim.symbolic import SymbolicWorld

TABLE_RGBA = (0.55, 0.42, 0.30, 1.0)
TOTE_RGBA = (0.20, 0.45, 0.30, 1.0)
PARKED = (0.0, 3.0, 0.2)  # where an item in the hand waits, out of the head camera's view


def build_fixtures(client: int, box_xy=layout.BOX_CENTER) -> list[int]:
    """The table and the open tote (floor and four walls) on it."""
    tx, ty = layout.TABLE_CENTER
    sx, sy = layout.TABLE_SIZE
    t = layout.TABLE_THICKNESS
    ids = [create_box_body(client, (sx / 2, sy / 2, t / 2), (tx, ty, layout.TABLE_TOP_Z - t / 2),
                           TABLE_RGBA)]
    cx, cy, z0 = layout.table_to_world(tuple(box_xy))
    bx, by, bz = layout.BOX_OUTER
    w = layout.BOX_WALL
    panels = [((bx / 2, by / 2, w / 2), (cx, cy, z0 + w / 2)),
              ((w / 2, by / 2, bz / 2), (cx - bx / 2 + w / 2, cy, z0 + bz / 2)),
              ((w / 2, by / 2, bz / 2), (cx + bx / 2 - w / 2, cy, z0 + bz / 2)),
              ((bx / 2, w / 2, bz / 2), (cx, cy - by / 2 + w / 2, z0 + bz / 2)),
              ((bx / 2, w / 2, bz / 2), (cx, cy + by / 2 - w / 2, z0 + bz / 2))]
    ids += [create_box_body(client, half, pos, TOTE_RGBA) for half, pos in panels]
    return ids


def placements(scene: Scene, catalogue: Catalogue) -> dict[str, tuple[tuple, float] | None]:
    """Each item's centre and yaw from the scene graph; None for an item in the hand."""
    graph, out = scene.graph, {}
    slots = layout.slot_centers(scene.box_slots)

    def place(obj: str):
        if obj in out:
            return out[obj]
        item, height = scene.item(obj), catalogue[scene.item(obj).cls].size[2]
        support = graph.support[obj]
        if support == "hand":
            out[obj] = None
        elif item.pose is not None:  # a state written by the physical simulator
            out[obj] = (tuple(item.pose[:3]), _yaw(item.pose[3:7]))
        elif support == "table":
            x, y, z = layout.table_to_world(item.xy or (0.0, 0.0))
            out[obj] = ((x, y, z + height / 2), item.yaw)
        elif support == "box":
            x, y = slots[graph.slot[obj] - 1]
            out[obj] = ((x, y, layout.box_floor_z() + height / 2), 0.0)
        else:
            below = place(support)
            (x, y, z), yaw = below if below else ((*PARKED[:2], PARKED[2]), 0.0)
            top = z + catalogue[scene.item(support).cls].size[2] / 2
            out[obj] = ((x, y, top + height / 2), yaw)
        return out[obj]

    for item in scene.items:
        place(item.id)
    return out


def _yaw(quat) -> float:
    return p.getEulerFromQuaternion(list(quat))[2] if len(quat) == 4 else 0.0


def camera_world(scene: Scene, catalogue: Catalogue | None = None):
    """A world the head camera can look at: the physical simulator when it is installed,
    else this static one."""
    try:
        from lesample.sim.pybullet_world import PybulletWorld
    except ImportError:
        return StaticWorld(scene, catalogue)
    return PybulletWorld(scene, catalogue)


class StaticWorld:
    """A pybullet scene for the camera; the symbolic simulator decides what actions do."""

    name = "static"

    def __init__(self, scene: Scene, catalogue: Catalogue | None = None, **_options):
        self.catalogue = catalogue or default_catalogue()
        self.symbolic = SymbolicWorld(scene, self.catalogue)
        self.client = p.connect(p.DIRECT)
        build_fixtures(self.client, scene.box_xy or layout.BOX_CENTER)
        self.bodies = {i.id: create_item(self.client, self.catalogue[i.cls], PARKED)
                       for i in scene.items}
        self._pose()

    def _pose(self) -> None:
        for obj, where in placements(self.scene(), self.catalogue).items():
            pos, yaw = where if where else (PARKED, 0.0)
            quat = p.getQuaternionFromEuler((0, 0, yaw))
            p.resetBasePositionAndOrientation(self.bodies[obj], pos, quat,
                                              physicsClientId=self.client)

    def execute(self, action: Action) -> Observation:
        obs = self.symbolic.execute(self._grasp(action))
        self._pose()
        return obs

    def _grasp(self, action: Action) -> Action:
        """The hand grasps a clear object from above wherever it stands: a pick that names
        the table for an object resting on an item hidden from the camera (which no belief
        can name) is carried out as the unstack it physically is."""
        if action.name not in ("pick", "unstack"):
            return action
        below = self.symbolic.graph.support.get(action.obj)
        if below == "table":
            return Action("pick", (action.obj,))
        if below not in (None, "box", "hand"):
            return Action("unstack", (action.obj, below))
        return action

    def scene(self) -> Scene:
        return self.symbolic.scene()

    def judge(self) -> list[str]:
        return self.symbolic.judge()

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None
