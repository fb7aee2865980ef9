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
from lesample.loop.world import Observation, simulator
from lesample.sim.bodies import create_item
from lesample.sim.fixtures import PARKED, box_xy, build_fixtures, placements
from lesample.sim.symbolic import SymbolicWorld

__all__ = ["StaticWorld", "build_fixtures", "camera_world"]  # build_fixtures: sim.fixtures'


def camera_world(scene: Scene, catalogue: Catalogue | None = None):
    """A world the head camera can look at: the physical simulator when it is installed,
    else this static one."""
    try:
        physical = simulator("pybullet")
    except ImportError:  # OMPL missing: the physical world cannot be built
        return StaticWorld(scene, catalogue)
    return physical(scene, catalogue)


class StaticWorld:
    """A pybullet scene for the camera; the symbolic simulator decides what actions do."""

    name = "static"

    def __init__(self, scene: Scene, catalogue: Catalogue | None = None, **_options):
        self.catalogue = catalogue or default_catalogue()
        self.symbolic = SymbolicWorld(scene, self.catalogue)
        self.client = p.connect(p.DIRECT)
        build_fixtures(self.client, box_xy(scene), scene.box_slots)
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
