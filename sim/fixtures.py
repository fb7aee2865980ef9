"""What every pybullet world of the grocery scene shares: the table and the open tote, sized
by the scene's slots (sim/layout.py), and where a scene graph puts each item. The static
world, the physical stage and the detector's training renders all build from here."""

from __future__ import annotations

import pybullet as p

from lesample.core.catalogue import Catalogue
from lesample.core.scene import Scene
from lesample.sim import layout
from lesample.sim.bodies import create_box_body

TABLE_RGBA = (0.55, 0.42, 0.30, 1.0)
TOTE_RGBA = (0.20, 0.45, 0.30, 1.0)
PARKED = (0.0, 3.0, 0.2)  # where an item in the hand waits, out of the head camera's view


def box_xy(scene: Scene) -> tuple[float, float]:
    """The tote's centre (table frame): the scene's, or its layout place."""
    return tuple(scene.box_xy) if scene.box_xy else layout.tote(scene.box_slots).center


def build_fixtures(client: int, box_xy=None, n_slots: int = 4) -> list[int]:
    """The table and the open tote (floor and four walls) on it, for ``n_slots``."""
    table = layout.table(n_slots)
    tote = layout.tote(n_slots)
    (tx, ty), (sx, sy) = table.center, table.size
    t = layout.TABLE_THICKNESS
    ids = [create_box_body(client, (sx / 2, sy / 2, t / 2), (tx, ty, layout.TABLE_TOP_Z - t / 2),
                           TABLE_RGBA)]
    cx, cy, z0 = layout.table_to_world(tuple(box_xy) if box_xy is not None else tote.center)
    bx, by, bz = tote.outer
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
    slots = layout.slot_centers(scene.box_slots, box_xy(scene))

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
