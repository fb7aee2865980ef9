"""Where each seen instance is and what it stands on, from depth alone (no classes).

From the instance's world points (its mask back-projected through the depth and the camera):
its position is the centre of the seen points' horizontal extent, at the height of their top;
its bottom is the lowest seen point (of those attached to it, ``_attached``). It stands on
another instance B when B shows surface points just below that bottom and under or beside its
footprint; otherwise on the box floor (with the slot containing its centre,
``layout.slot_at``) when its centre is inside the tote, else on the table. An object resting on a fully hidden one is reported on the table or the box:
what cannot be seen cannot be a support, and it joins the belief when it is uncovered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lesample.detector.camera import Frame, world_points
from lesample.sim import layout

LOW_PCT, TOP_PCT = 2.0, 98.0  # robust lowest / highest seen point
STACK_BELOW = 0.035  # a support's top lies at most this far below the object's bottom ...
STACK_ABOVE = 0.015  # ... or this far above it (depth noise, the edge of a face)
FOOTPRINT_MARGIN = 0.02  # metres around the object's footprint where its support shows
MIN_SUPPORT_POINTS = 6
# an object's bottom this far (metres) above the table or tote floor rests on something: if
# no support passes the tipping test, the best below it without the test (on the validation
# renders with depth, supports right 631 -> 635 of 725 at 0.04, 637 at 0.06, 632 at 0.03)
LIFTED = 0.06
HEIGHT_GAP = 0.01  # metres: points below such a gap are not the instance's (_attached)


@dataclass(frozen=True)
class Seen:
    name: str
    points: np.ndarray  # (N, 3) world
    lo: np.ndarray  # footprint min x, y
    hi: np.ndarray  # footprint max x, y
    bottom: float
    top: float

    @property
    def center(self) -> tuple[float, float, float]:
        x, y = (self.lo + self.hi) / 2
        return float(x), float(y), float((self.bottom + self.top) / 2)


def seen(frame: Frame, k: int) -> Seen:
    pts = _attached(world_points(frame, frame.pixels(k)))
    lo, hi = np.percentile(pts[:, :2], LOW_PCT, axis=0), np.percentile(pts[:, :2], TOP_PCT, axis=0)
    z_lo, z_hi = np.percentile(pts[:, 2], [LOW_PCT, TOP_PCT])
    return Seen(frame.names[k - 1], pts, lo, hi, float(z_lo), float(z_hi))


def _attached(pts: np.ndarray) -> np.ndarray:
    """The points of an instance without those that hang below it across a gap in height:
    a found mask that spills past the item's edge onto the table, or onto the floor far
    below, would put an item stacked on another down on the table. The points from the
    highest gap of more than HEIGHT_GAP below the median height downwards are dropped,
    unless that would drop half of them or more. (An item's visible sides span its height
    without a gap; chosen on the validation renders: supports right with depth 83.8 % ->
    85.6 %.)"""
    z = np.sort(pts[:, 2])
    gaps = np.nonzero(np.diff(z[:len(z) // 2 + 1]) > HEIGHT_GAP)[0]
    if len(gaps) == 0:
        return pts
    keep = pts[:, 2] >= z[gaps[-1] + 1]
    return pts[keep] if np.count_nonzero(keep) > len(pts) // 2 else pts


def _within(point_lo, point_hi, lo, hi) -> bool:
    return bool(np.all(point_lo >= lo - FOOTPRINT_MARGIN) and np.all(point_hi <= hi + FOOTPRINT_MARGIN))


def _support_points(obj: Seen, other: Seen, tipping: bool = True) -> int:
    """How many of ``other``'s points lie just below ``obj``'s bottom, near its footprint;
    none unless ``obj``'s centre is over what is seen of ``other`` (else it would tip), or
    ``other`` is seen only within ``obj``'s footprint (mostly hidden beneath it). An object
    standing in front of ``obj`` hides its lower part but passes neither test."""
    centre = np.array(obj.center[:2])
    if tipping and not (_within(centre, centre, other.lo, other.hi) or
            _within(other.lo, other.hi, obj.lo, obj.hi)):
        return 0
    p = other.points
    near = np.all((p[:, :2] >= obj.lo - FOOTPRINT_MARGIN) & (p[:, :2] <= obj.hi + FOOTPRINT_MARGIN),
                  axis=1)
    level = (p[:, 2] >= obj.bottom - STACK_BELOW) & (p[:, 2] <= obj.bottom + STACK_ABOVE)
    return int(np.count_nonzero(near & level))


IN_BOX_FRACTION = 0.6  # an instance is in the tote when this share of its points is


def in_box(obj: Seen, box_slots: int, box_xy=None) -> bool:
    """Most of the instance's seen points lie inside the walls of the tote for
    ``box_slots`` (the demo tote up to 8, the authors' 3 x 3 at 9), below its rim."""
    tote = layout.tote(box_slots)
    cx, cy, _ = layout.table_to_world(tuple(box_xy) if box_xy is not None else tote.center)
    hx = tote.outer[0] / 2 - layout.BOX_WALL
    hy = tote.outer[1] / 2 - layout.BOX_WALL
    p = obj.points
    inside = (np.abs(p[:, 0] - cx) < hx) & (np.abs(p[:, 1] - cy) < hy)
    return obj.bottom < layout.TABLE_TOP_Z + tote.outer[2] and \
        np.count_nonzero(inside) >= IN_BOX_FRACTION * len(p)


def _stack_candidates(objs: list[Seen], box_slots: int,
                      lifted: bool = False) -> list[tuple[int, str, str]]:
    """(points, object, support) for every pair where the support shows enough surface just
    below the object's bottom; only a lower-topped instance may carry a higher one. With
    ``lifted``, only objects seen clearly above the table or tote floor (``LIFTED``), and
    without the tipping test: such an object rests on something, and the support's seen
    footprint is only what shows of it (often its front, the rest hidden by its load)."""
    out = []
    for obj in objs:
        fixed = layout.box_floor_z() if in_box(obj, box_slots) else layout.TABLE_TOP_Z
        if obj.bottom <= fixed + (LIFTED if lifted else STACK_ABOVE):
            continue
        for other in objs:
            if other.name != obj.name and other.top < obj.top:
                count = _support_points(obj, other, tipping=not lifted)
                if count >= MIN_SUPPORT_POINTS:
                    out.append((count, obj.name, other.name))
    return sorted(out, reverse=True)


def supports(objs: list[Seen], box_slots: int) -> dict[str, tuple[str, int | None]]:
    """Each seen instance's (support, slot), a valid scene graph: one object per support
    (the best-supported claim wins), one object per box slot (the rest move to the nearest
    free slot). Supports cannot form a cycle, as a support's top is below its load's."""
    result: dict[str, tuple[str, int | None]] = {}
    carrying: set[str] = set()
    for candidates in (_stack_candidates(objs, box_slots),
                       _stack_candidates(objs, box_slots, lifted=True)):
        for _, obj, below in candidates:
            if obj not in result and below not in carrying:
                result[obj], _ = (below, None), carrying.add(below)
    taken: set[int] = set()
    for obj in sorted((o for o in objs if o.name not in result), key=lambda o: o.bottom):
        x, y, _ = obj.center
        if not in_box(obj, box_slots) or len(taken) >= box_slots:
            result[obj.name] = ("table", None)
            continue
        slot = layout.slot_at(x, y, box_slots)
        if slot is None or slot in taken:
            slot = _nearest_slot(x, y, box_slots, taken)
        taken.add(slot)
        result[obj.name] = ("box", slot)
    return result


def _nearest_slot(x: float, y: float, box_slots: int, taken: set[int]) -> int:
    centers = layout.slot_centers(box_slots)
    free = [k for k in range(1, box_slots + 1) if k not in taken]
    return min(free, key=lambda k: np.hypot(centers[k - 1][0] - x, centers[k - 1][1] - y))


# --- without depth: supports from image geometry -------------------------------------------

BELOW_GAP = 4  # pixels under an instance's bottom edge where its support shows
UNDER_SHARE = 0.5  # share of the bottom edge that must rest on the support
SPAN_MARGIN = 0.12  # a load's columns lie within its support's, widened by this share


def _bottom_edge(instances: np.ndarray, k: int, v: np.ndarray, u: np.ndarray):
    """Per column of instance ``k``: its lowest row, and the first other label below it."""
    cols = np.unique(u)
    lowest = np.full(instances.shape[1], -1)
    np.maximum.at(lowest, u, v)
    h = instances.shape[0]
    under = []
    for c in cols:
        strip = instances[lowest[c] + 1:min(lowest[c] + 1 + BELOW_GAP, h), c]
        strip = strip[strip != k]
        under.append(int(strip[0]) if len(strip) else 0)
    return cols, lowest[cols], np.array(under, int)


def _surrounds(instances: np.ndarray, j: int, v: np.ndarray, u: np.ndarray) -> bool:
    """Support ``j`` shows left and right of the load's lower rows, or above its top."""
    rows = v >= np.percentile(v, 60)
    lo, hi = u[rows].min(), u[rows].max()
    band = instances[v[rows].min():v[rows].max() + 1]
    left = np.any(band[:, max(lo - BELOW_GAP, 0):lo] == j)
    right = np.any(band[:, hi + 1:hi + 1 + BELOW_GAP] == j)
    above = np.any(instances[max(v.min() - BELOW_GAP, 0):v.min(), lo:hi + 1] == j)
    return bool((left and right) or above)


def image_support(frame: Frame, k: int) -> str | None:
    """The instance ``k`` rests on, from the image alone: the one under most of its bottom
    edge, spanning its columns, and either showing around it or as wide as it (a squared-up
    stack); None for the table or the tote."""
    v, u = frame.pixels(k)
    cols, _, under = _bottom_edge(frame.instances, k, v, u)
    labels, counts = np.unique(under[under > 0], return_counts=True)
    if not len(labels) or counts.max() < UNDER_SHARE * len(cols):
        return None
    j = int(labels[np.argmax(counts)])
    jv, ju = frame.pixels(j)
    width = ju.max() - ju.min() + 1
    margin = SPAN_MARGIN * width
    if u.min() < ju.min() - margin or u.max() > ju.max() + margin:
        return None
    same_width = abs((u.max() - u.min() + 1) - width) <= 0.15 * width
    return frame.names[j - 1] if (same_width or _surrounds(frame.instances, j, v, u)) else None


def image_supports(frame: Frame, objs: list[Seen], box_slots: int) -> dict[str, tuple[str, int | None]]:
    """``supports`` for a frame without measured depth: stacks from the image, the tote from
    where each instance's bottom edge meets the table plane (``objs``' points, from the
    contact depth), one load per support and one object per slot as with depth."""
    index = {name: k for k, name in enumerate(frame.names, 1)}
    names = {o.name for o in objs}
    claims = []
    for obj in objs:
        below = image_support(frame, index[obj.name])
        if below in names:
            claims.append((len(frame.pixels(index[below])[0]), obj.name, below))
    result: dict[str, tuple[str, int | None]] = {}
    carrying: set[str] = set()
    loads = {o for _, o, _ in claims}
    for _, obj, below in sorted(claims, reverse=True):
        if obj not in result and below not in carrying and not (below in loads and
                                                                 result.get(below, ("",))[0] == obj):
            result[obj], _ = (below, None), carrying.add(below)
    rest = supports([o for o in objs if o.name not in result], box_slots)
    return {**result, **rest}
