"""Where things stand in the physical world (world frame: metres, z up, the floor at z = 0,
the robot's pelvis above the origin, facing +x).

Scene files place items in the *table frame*: origin at the centre of the table top, x away
from the robot, y to its left. The tote's floor is divided into a grid of equal slots, one
per heavy item, numbered row by row from the robot's right.
"""

from __future__ import annotations

import math

# The robot: Digit's pelvis stands about 1.00 m above the floor (shared/reference/FACTS.md).
PELVIS_HEIGHT = 1.00

# The table: a counter in front of the robot. Digit's arms are short (0.376 + 0.354 m,
# FACTS.md) and reach a shell about 0.45 to 0.77 m from the shoulder (1.40 m high), so the
# counter stands close and low (0.80 m): its near edge 0.12 m in front of the pelvis, the
# tote's slots and the table items within about 0.5 m of a shoulder (sim/digit.py).
TABLE_TOP_Z = 0.80
TABLE_CENTER = (0.37, 0.0)  # world x, y of the table top's centre
TABLE_SIZE = (0.50, 1.40)  # extent along x and y
TABLE_THICKNESS = 0.04

# The tote: a common Digit demo tote's footprint, 0.597 x 0.394 m (FACTS.md), long side along
# y, but half its 0.305 m height: Digit's wristless forearm leans in over the wall when it
# reaches the items beside the tote, and a 0.305 m wall is in its way.
BOX_CENTER = (-0.02, 0.0)  # table frame: world (0.35, 0), near wall 0.15 m from the pelvis
BOX_OUTER = (0.394, 0.597, 0.15)  # x, y, z
BOX_WALL = 0.008


def table_to_world(xy: tuple[float, float]) -> tuple[float, float, float]:
    """A table-frame point to the world point on the table top."""
    return (TABLE_CENTER[0] + xy[0], TABLE_CENTER[1] + xy[1], TABLE_TOP_Z)


def box_floor_z() -> float:
    return TABLE_TOP_Z + BOX_WALL


def slot_grid(n_slots: int) -> tuple[int, int]:
    """Rows (along x) and columns (along y) of the slot grid."""
    rows = 1 if n_slots <= 2 else 2
    return rows, math.ceil(n_slots / rows)


def slot_centers(n_slots: int) -> list[tuple[float, float]]:
    """World x, y of each slot's centre, slot 1 first."""
    rows, cols = slot_grid(n_slots)
    cx, cy, _ = table_to_world(BOX_CENTER)
    inner_x, inner_y = BOX_OUTER[0] - 2 * BOX_WALL, BOX_OUTER[1] - 2 * BOX_WALL
    centers = []
    for k in range(n_slots):
        r, c = divmod(k, cols)
        centers.append((cx - inner_x / 2 + (r + 0.5) * inner_x / rows,
                        cy - inner_y / 2 + (c + 0.5) * inner_y / cols))
    return centers


def slot_size(n_slots: int) -> tuple[float, float]:
    rows, cols = slot_grid(n_slots)
    return ((BOX_OUTER[0] - 2 * BOX_WALL) / rows, (BOX_OUTER[1] - 2 * BOX_WALL) / cols)


def slot_at(x: float, y: float, n_slots: int) -> int | None:
    """The slot whose cell contains world point (x, y), or None outside the box floor."""
    sx, sy = slot_size(n_slots)
    for k, (cx, cy) in enumerate(slot_centers(n_slots), 1):
        if abs(x - cx) <= sx / 2 and abs(y - cy) <= sy / 2:
            return k
    return None


# The head camera: near the top of Digit's torso (about 1.52 m, FACTS.md), looking down at
# the table in front.
HEAD_CAMERA_EYE = (0.05, 0.0, 1.60)
HEAD_CAMERA_TARGET = (0.37, 0.0, TABLE_TOP_Z)
HEAD_CAMERA_FOV = 75.0  # vertical field of view, degrees
IMAGE_SIZE = (640, 480)  # width, height
