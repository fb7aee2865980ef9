"""Placement poses sampled on a destination's axis-aligned bounding box (Section VI-D): a free
box slot for pack-heavy, the top of the packed item for pack-light, free table for put-down.

Each sampler yields (x, y, bottom z, yaw) for the held item's centre, the destination's
centre first, then seeded uniform samples; the caller takes the first the arm can reach
without collision (the paper's "first sampled legal placement pose").
"""

from __future__ import annotations

import math

import numpy as np

from lesample.core.catalogue import ItemClass
from lesample.sim import layout
from lesample.sim.stage import Stage, slot_centres

PLACE_SAMPLES = 40  # placement poses sampled per place
MARGIN = 0.015  # m: clearance kept from tote walls and neighbours when sampling places


def _yaws(item: ItemClass, yaw: float, room: tuple[float, float]) -> list[float]:
    """Axis-aligned yaws, nearest to ``yaw`` first, at which ``item`` fits half extents
    ``room``; the item's own yaw for a cylinder."""
    if item.shape == "cylinder":
        return [yaw]
    options = sorted((0.0, math.pi / 2, -math.pi / 2, math.pi),
                     key=lambda a: abs((a - yaw + math.pi) % (2 * math.pi) - math.pi))
    fits = [a for a in options if all(f <= r for f, r in zip(layout.footprint(item, a), room))]
    return fits[:1] or [yaw]


def _in_rect(rng, centre, half, n: int):
    yield centre[0], centre[1]
    for _ in range(n - 1):
        yield tuple(np.asarray(centre) + rng.uniform(-1, 1, 2) * np.maximum(half, 0.0))


def slot_spots(stage: Stage, slot: int, item: ItemClass, yaw: float, rng):
    """Anywhere in the slot's cell where the held item fits."""
    room = np.array(layout.slot_size(stage.box_slots)) / 2 - MARGIN
    yaw = _yaws(item, yaw, tuple(room))[0]
    slack = room - layout.footprint(item, yaw)
    for x, y in _in_rect(rng, slot_centres(stage)[slot - 1], slack, PLACE_SAMPLES):
        yield x, y, layout.box_floor_z(), yaw


def top_spots(stage: Stage, below: str, item: ItemClass, yaw: float, rng):
    """On the top face of ``below`` (its AABB), turned to overhang it least, the held item's
    centre near its middle (within an eighth of its size) and its footprint inside the tote."""
    lo, hi = stage.aabb(below)
    centre, half = (lo[:2] + hi[:2]) / 2, (hi[:2] - lo[:2]) / 8
    yaw = _yaws(item, yaw, tuple((hi[:2] - lo[:2]) / 2))[0]
    fx, fy = layout.footprint(item, yaw)
    x0, x1, y0, y1 = stage.tote_inner()
    for x, y in _in_rect(rng, centre, half, PLACE_SAMPLES):
        if x0 + fx + MARGIN <= x <= x1 - fx - MARGIN and y0 + fy + MARGIN <= y <= y1 - fy - MARGIN:
            yield x, y, hi[2], yaw


def table_spots(stage: Stage, item: ItemClass, yaw: float, held: str, near, rng):
    """Free table anywhere on the table top (the robot walks to reach it), clear of every
    other item and of the tote by MARGIN, the spots nearest ``near`` (world x, y: the
    holding arm's shoulder) first."""
    fx, fy = layout.footprint(item, yaw)
    x0, x1, y0, y1 = stage.tote_inner()
    wall = layout.BOX_WALL + MARGIN
    table = stage.table_top
    (cx, cy), (sx, sy) = table.center, table.size
    boxes = [stage.aabb(o) for o in stage.bodies if o != held]
    boxes.append((np.array([x0 - wall, y0 - wall]), np.array([x1 + wall, y1 + wall])))
    free = []
    for _ in range(PLACE_SAMPLES * 10):
        x = rng.uniform(cx - sx / 2 + fx + MARGIN, cx + sx / 2 - fx - MARGIN)
        y = rng.uniform(cy - sy / 2 + fy + MARGIN, cy + sy / 2 - fy - MARGIN)
        if all(x + fx + MARGIN < lo[0] or x - fx - MARGIN > hi[0] or
               y + fy + MARGIN < lo[1] or y - fy - MARGIN > hi[1] for lo, hi in boxes):
            free.append((x, y))
    free.sort(key=lambda q: np.hypot(q[0] - near[0], q[1] - near[1]))
    return [(x, y, layout.TABLE_TOP_Z, yaw) for x, y in free[:PLACE_SAMPLES]]
