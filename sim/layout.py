"""Where things stand in the physical world (world frame: metres, z up, the floor at z = 0,
the robot's home stance with its pelvis above the origin, facing +x).

Scene files place items in the *table frame*: origin on the table top 0.37 m in front of the
home stance (the centre of the shipped scenes' 0.5 x 1.4 m table), x away from the robot, y
to its left. The tote's floor is a grid of equal slots, one per heavy item, numbered row by
row from the robot's right; the tote is sized by its slots (``tote``) and the table by the
tote (``table``): up to 8 slots the common Digit demo tote on the shipped table, beyond that
a larger tote on a deeper, longer table that the robot walks around (sim/stance.py).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from lesample.core.catalogue import ItemClass

# The robot: Digit's pelvis stands about 1.00 m above the floor (shared/reference/FACTS.md).
PELVIS_HEIGHT = 1.00

# The table: a counter in front of the robot. Digit's arms are short (0.376 + 0.354 m,
# FACTS.md) and reach a shell about 0.45 to 0.77 m from the shoulder (1.40 m high), so the
# counter stands close and low (0.80 m): its near edge 0.12 m in front of the pelvis, the
# tote's slots and the table items within about 0.5 m of a shoulder (sim/digit.py).
TABLE_TOP_Z = 0.80
TABLE_CENTER = (0.37, 0.0)  # world x, y of the table frame's origin (the shipped table's centre)
TABLE_SIZE = (0.50, 1.40)  # extent along x and y of the shipped table (up to 8 slots)
TABLE_THICKNESS = 0.04
TABLE_NEAR = TABLE_CENTER[0] - TABLE_SIZE[0] / 2  # world x of every table's near edge
TABLE_RIM = 0.06  # m of table kept beyond a grown tote's near and far walls
LONG_TABLE = 2.00  # m: the length of a grown tote's table (items stay inside the camera's view)

# The tote: a common Digit demo tote's footprint, 0.597 x 0.394 m (FACTS.md), long side along
# y, but half its 0.305 m height: Digit's wristless forearm leans in over the wall when it
# reaches the items beside the tote, and a 0.305 m wall is in its way.
BOX_CENTER = (-0.02, 0.0)  # table frame: world (0.35, 0), near wall 0.15 m from the pelvis
BOX_OUTER = (0.394, 0.597, 0.15)  # x, y, z
BOX_WALL = 0.008
SLOT_CLEARANCE = 0.0155  # m: a slot cell is the largest footprint plus this on every side
# (the demo tote's 2 x 2 cells exactly; 0.5 mm more than sim/placement.py's MARGIN)


@dataclass(frozen=True)
class Tote:
    center: tuple[float, float]  # table frame
    outer: tuple[float, float, float]
    rows: int  # along x
    cols: int  # along y

    @property
    def cell(self) -> tuple[float, float]:
        return ((self.outer[0] - 2 * BOX_WALL) / self.rows,
                (self.outer[1] - 2 * BOX_WALL) / self.cols)


@dataclass(frozen=True)
class Table:
    center: tuple[float, float]  # world x, y of the table top's centre
    size: tuple[float, float]

    def contains(self, x: float, y: float, hx: float = 0.0, hy: float = 0.0) -> bool:
        """Whether a footprint of half extents (hx, hy) at world (x, y) lies on the table."""
        return (abs(x - self.center[0]) + hx <= self.size[0] / 2 and
                abs(y - self.center[1]) + hy <= self.size[1] / 2)


def slot_grid(n_slots: int) -> tuple[int, int]:
    """Rows (along x) and columns (along y) of the slot grid: one row up to 2 slots, two up
    to 8, three beyond (9 slots: the authors' 3 x 3 Box(3), AUTHORS.md)."""
    rows = 1 if n_slots <= 2 else 2 if n_slots <= 8 else 3
    return rows, math.ceil(n_slots / rows)


@functools.cache
def largest_footprint() -> tuple[float, float]:
    """The smallest cell that holds every catalogue item (resting pose, turned to fit):
    (short side, long side) maxima over the classes."""
    from lesample.core.catalogue import default_catalogue

    sides = [sorted(c.size[:2]) for c in default_catalogue().classes]
    return max(s[0] for s in sides), max(s[1] for s in sides)


@functools.cache
def tote(n_slots: int) -> Tote:
    """The tote for ``n_slots``: a grid of cells that fit the largest footprint (the cracker
    box, 158 x 210 mm, FACTS.md) with SLOT_CLEARANCE, short side along x; never smaller than
    the demo tote."""
    rows, cols = slot_grid(n_slots)
    short, long_ = largest_footprint()
    need = (rows * (short + 2 * SLOT_CLEARANCE) + 2 * BOX_WALL,
            cols * (long_ + 2 * SLOT_CLEARANCE) + 2 * BOX_WALL)
    outer = (max(BOX_OUTER[0], round(need[0], 4)), max(BOX_OUTER[1], round(need[1], 4)),
             BOX_OUTER[2])
    if outer[0] <= BOX_OUTER[0]:
        return Tote(BOX_CENTER, outer, rows, cols)
    centre_x = TABLE_NEAR + TABLE_RIM + outer[0] / 2 - TABLE_CENTER[0]
    return Tote((round(centre_x, 4), 0.0), outer, rows, cols)


@functools.cache
def table(n_slots: int) -> Table:
    """The table for ``n_slots``: the shipped one while the demo tote suffices, else one deep
    enough for the tote and TABLE_RIM either side, LONG_TABLE long, the same near edge."""
    outer = tote(n_slots).outer
    if outer[0] <= BOX_OUTER[0]:
        return Table(TABLE_CENTER, TABLE_SIZE)
    depth = round(outer[0] + 2 * TABLE_RIM, 4)
    return Table((TABLE_NEAR + depth / 2, 0.0), (depth, LONG_TABLE))


def table_to_world(xy: tuple[float, float]) -> tuple[float, float, float]:
    """A table-frame point to the world point on the table top."""
    return (TABLE_CENTER[0] + xy[0], TABLE_CENTER[1] + xy[1], TABLE_TOP_Z)


def box_floor_z() -> float:
    return TABLE_TOP_Z + BOX_WALL


def slot_centers(n_slots: int, box_xy: tuple[float, float] | None = None
                 ) -> list[tuple[float, float]]:
    """World x, y of each slot's centre, slot 1 first (the tote at ``box_xy``, table frame,
    or at its layout place)."""
    t = tote(n_slots)
    cx, cy, _ = table_to_world(tuple(box_xy) if box_xy is not None else t.center)
    sx, sy = t.cell
    x0, y0 = cx - t.rows * sx / 2, cy - t.cols * sy / 2
    return [(x0 + (r + 0.5) * sx, y0 + (c + 0.5) * sy)
            for r, c in (divmod(k, t.cols) for k in range(n_slots))]


def slot_size(n_slots: int) -> tuple[float, float]:
    return tote(n_slots).cell


def slot_at(x: float, y: float, n_slots: int, box_xy=None) -> int | None:
    """The slot whose cell contains world point (x, y), or None outside the box floor."""
    sx, sy = slot_size(n_slots)
    for k, (cx, cy) in enumerate(slot_centers(n_slots, box_xy), 1):
        if abs(x - cx) <= sx / 2 and abs(y - cy) <= sy / 2:
            return k
    return None


# The head camera: near the top of Digit's torso (about 1.52 m, FACTS.md) at the home stance,
# looking down at the table in front. It is on the torso, so it moves and turns with the robot
# when the robot walks to another stance (detector/camera.py, head_camera).
HEAD_CAMERA_EYE = (0.05, 0.0, 1.60)
HEAD_CAMERA_TARGET = (0.37, 0.0, TABLE_TOP_Z)
HEAD_CAMERA_FOV = 75.0  # vertical field of view, degrees
IMAGE_SIZE = (640, 480)  # width, height


def footprint(item: "ItemClass", yaw: float) -> tuple[float, float]:
    """Half extents along x and y of ``item`` turned by ``yaw`` (the table and the tote's
    placements and the scene layout share it)."""
    sx, sy, _ = item.size
    if item.shape == "cylinder":
        return sx / 2, sy / 2
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    return (c * sx + s * sy) / 2, (s * sx + c * sy) / 2
