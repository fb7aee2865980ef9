"""Generated scenes: N grocery items, K of them heavy, in stacks up to M high on the table,
for a box with R x C floor slots (the paper's authors ran 20 items, 9 heavy, and a 3 x 3 box).

A generated scene is solvable by construction: the grocery goal is reachable exactly when no
more items are heavy than the box has floor slots and, if any item is light, at least one is
heavy (a light item rests only on a packed item); ``check_spec`` rejects anything else.
Stacks mix weights freely (a heavy item on a light one is the hard case). Each stack's bottom
item gets an ``xy`` on the table beside the box, on a grid that thins as the stacks multiply:
a symbolic world needs only that xy is on the table; beyond a dozen stacks footprints overlap,
so a physical world would need its own layout.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from lesample.core.catalogue import Catalogue
from lesample.core.scene import Scene, SceneItem
from lesample.core.scenegraph import TABLE
from lesample.errors import BadArgument

MAX_ITEMS = 50
MAX_STACK = 4
MAX_SIDE = 5  # rows and columns of box slots: up to 5 x 5
MAX_SLOTS = MAX_SIDE * MAX_SIDE


@dataclass(frozen=True)
class SceneSpec:
    items: int
    heavy: int
    grid: tuple[int, int]  # rows x columns of box floor slots
    stack: int  # the highest a stack may be
    seed: int = 0

    @property
    def slots(self) -> int:
        return self.grid[0] * self.grid[1]


@dataclass(frozen=True)
class TableArea:
    """Where stacks may stand (table frame, metres): a band of x, and bands of y beside the
    box; the defaults are the shipped table's, left and right of the tote."""
    x: tuple[float, float] = (-0.20, 0.20)
    y_bands: tuple[tuple[float, float], ...] = ((-0.66, -0.36), (0.36, 0.66))


def parse_slots(text: str) -> tuple[int, int]:
    """``--slots``: ``RxC`` (rows x columns) or a count ``S`` (one row of S)."""
    match = re.fullmatch(r"\s*(\d+)\s*(?:[xX]\s*(\d+))?\s*", str(text))
    if not match:
        raise BadArgument(f"--slots {text!r}: expected a count (9) or rows x columns (3x3)")
    if not match.group(2):
        return _as_grid(int(match.group(1)))
    rows, cols = int(match.group(1)), int(match.group(2))
    if not (1 <= rows <= MAX_SIDE and 1 <= cols <= MAX_SIDE):
        raise BadArgument(f"--slots {text!r}: rows and columns must be 1..{MAX_SIDE} "
                          f"(at most {MAX_SLOTS} slots)")
    return rows, cols


def _as_grid(slots: int) -> tuple[int, int]:
    """A count of slots as the squarest grid of exactly that many (9: 3 x 3, 7: 1 x 7)."""
    if not 1 <= slots <= MAX_SLOTS:
        raise BadArgument(f"--slots {slots}: must be 1..{MAX_SLOTS}")
    rows = max(r for r in range(1, math.isqrt(slots) + 1) if slots % r == 0)
    return rows, slots // rows


def check_spec(spec: SceneSpec) -> None:
    """Raise BadArgument (one line) unless the spec gives a valid, solvable scene."""
    if not 1 <= spec.items <= MAX_ITEMS:
        raise BadArgument(f"--items {spec.items}: must be 1..{MAX_ITEMS}")
    if not 1 <= spec.stack <= MAX_STACK:
        raise BadArgument(f"--stacks {spec.stack}: the highest stack must be 1..{MAX_STACK}")
    if spec.seed < 0:
        raise BadArgument(f"--seed {spec.seed}: must be >= 0")
    top = min(spec.items, spec.slots)
    if not 1 <= spec.heavy <= top:
        raise BadArgument(f"--heavy {spec.heavy}: must be 1..{top} (at least one heavy item "
                          f"for the light ones to rest on, at most one per box slot, "
                          f"{spec.slots} here, and at most --items)")


def generate(spec: SceneSpec, catalogue: Catalogue, area: TableArea = TableArea(),
             name: str | None = None) -> Scene:
    """A random scene for ``spec`` (seeded): classes, stacks, and table positions."""
    check_spec(spec)
    rng = np.random.default_rng(spec.seed)
    heavy = sorted(catalogue.heavy_classes)
    light = [c for c in catalogue.names if c not in catalogue.heavy_classes]
    classes = [heavy[int(k)] for k in rng.integers(len(heavy), size=spec.heavy)]
    classes += [light[int(k)] for k in rng.integers(len(light), size=spec.items - spec.heavy)]
    order = rng.permutation(spec.items)
    heights = _heights(spec.items, spec.stack, rng)
    spots = table_spots(len(heights), area)
    items, k = [], 0
    for height, xy in zip(heights, spots):
        below = TABLE
        for level in range(height):
            obj = f"o{k + 1}"
            items.append(SceneItem(obj, classes[int(order[k])], below,
                                   xy=xy if level == 0 else None))
            below, k = obj, k + 1
    return Scene(name or f"generated-{spec.items}-{spec.seed}", tuple(items), spec.slots,
                 box_grid=spec.grid)


def _heights(items: int, stack: int, rng: np.random.Generator) -> list[int]:
    """Stack heights, each uniform in 1..stack, the last cut to fit ``items``."""
    heights: list[int] = []
    while sum(heights) < items:
        heights.append(min(int(rng.integers(1, stack + 1)), items - sum(heights)))
    return heights


def table_spots(count: int, area: TableArea = TableArea()) -> list[tuple[float, float]]:
    """``count`` table positions on a grid over the area's bands, as sparse as fits."""
    per_band = math.ceil(count / len(area.y_bands))
    (x0, x1) = area.x
    width = max(y1 - y0 for y0, y1 in area.y_bands)
    cols = max(1, math.ceil(math.sqrt(per_band * width / (x1 - x0))))
    rows = math.ceil(per_band / cols)
    spots = []
    for y0, y1 in area.y_bands:
        for r in range(rows):
            for c in range(cols):
                spots.append((round(x0 + (r + 0.5) * (x1 - x0) / rows, 4),
                              round(y0 + (c + 0.5) * (y1 - y0) / cols, 4)))
    # alternate the bands, so that few stacks use both sides of the box
    band = rows * cols
    mixed = [spots[b * band + i] for i in range(band) for b in range(len(area.y_bands))]
    return mixed[:count]
