"""Scenes on a real table: where a scene's items may stand, and a generator of physical
layouts for symbolic scenes.

``check_layout`` rejects, with one line naming the item, a scene whose table items stand off
the table, on the tote, or where no stance's arm reaches them (sim/stance.py, sim/digit.py).
``physical_layout`` gives a symbolic scene (items and supports, no positions) positions on
the table: within reach from some stance, inside the head camera's view, clear of the tote
and of each other (GAP between footprints), each stack centred on its base, its base
turned to a quarter yaw; ``generate`` draws such a scene (the authors' experiment size:
20 items, 9 heavy, a 3 x 3 box, 1 to 4 two-item stacks, AUTHORS.md).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from lesample.core.catalogue import Catalogue, ItemClass, default_catalogue
from lesample.core.scene import Scene, SceneItem
from lesample.core.scenegraph import TABLE
from lesample.errors import FormatError
from lesample.sim import layout, stance

GAP = 0.03  # m between two stacks' footprints on the table (room for the cup's approach)
OVERHANG = 0.02  # m a side: the most an item may stand out over the one it rests on
PHYSICAL_SLOTS = 9  # the largest tote the physical world is built for (the authors' 3 x 3)
TOTE_GAP = 0.03  # m between a table item and the tote's outer wall
VIEW_MARGIN = 12  # pixels: a footprint corner keeps this far inside the head camera's image


def reachable(point, n_slots: int) -> bool:
    """Whether some stance's arm puts its cup on ``point`` (world) from above, within the
    approach cone, inside the joint limits (kinematics only: no collision check)."""
    return any(stance.reaches(where, point) for where in stance.stances(layout.table(n_slots)))


def _stack_height(scene: Scene, base: str, catalogue: Catalogue) -> float:
    height, obj = 0.0, base
    above = {i.on: i.id for i in scene.items}
    while obj is not None:
        height += catalogue[scene.item(obj).cls].size[2]
        obj = above.get(obj)
    return height


def _tote_rect(scene: Scene):
    tote = layout.tote(scene.box_slots)
    cx, cy, _ = layout.table_to_world(tuple(scene.box_xy) if scene.box_xy else tote.center)
    return cx, cy, tote.outer[0] / 2 + TOTE_GAP, tote.outer[1] / 2 + TOTE_GAP


def layout_error(scene: Scene, item: SceneItem, catalogue: Catalogue) -> str | None:
    """What is wrong with where table item ``item`` stands, or None."""
    x, y, z = layout.table_to_world(item.xy or (0.0, 0.0))
    hx, hy = layout.footprint(catalogue[item.cls], item.yaw)
    table = layout.table(scene.box_slots)
    where = f"item {item.id} at xy [{item.xy[0]:.2f}, {item.xy[1]:.2f}]" if item.xy else \
        f"item {item.id} (no xy)"
    if not table.contains(x, y, hx, hy):
        (tx, _), (sx, sy) = table.center, table.size
        return (f"{where} is off the table (its top spans table-frame x "
                f"{tx - sx / 2 - layout.TABLE_CENTER[0]:.2f} .. "
                f"{tx + sx / 2 - layout.TABLE_CENTER[0]:.2f}, y {-sy / 2:.2f} .. {sy / 2:.2f})")
    bx, by, bhx, bhy = _tote_rect(scene)
    if abs(x - bx) < bhx + hx - TOTE_GAP and abs(y - by) < bhy + hy - TOTE_GAP:
        return f"{where} stands on the tote's wall or inside it (support: table)"
    top = z + _stack_height(scene, item.id, catalogue) + 0.008
    if not reachable((x, y, top), scene.box_slots):
        return f"{where} is out of the robot's reach from every stance"
    return None


def check_layout(scene: Scene, catalogue: Catalogue | None = None) -> None:
    """Raise FormatError, naming the first item that stands where it cannot (see module)."""
    catalogue = catalogue or default_catalogue()
    for item in scene.items:
        if item.on == TABLE and item.pose is None:
            why = layout_error(scene, item, catalogue)
            if why:
                raise FormatError(why, source=f"scene {scene.name}")


def in_view(points) -> bool:
    """Whether every world point projects inside the head camera's image (VIEW_MARGIN)."""
    eye, target = np.array(layout.HEAD_CAMERA_EYE), np.array(layout.HEAD_CAMERA_TARGET)
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    w, h = layout.IMAGE_SIZE
    focal = (h / 2) / math.tan(math.radians(layout.HEAD_CAMERA_FOV) / 2)
    for pt in points:
        v = np.asarray(pt, float) - eye
        depth = v @ f
        if depth <= 0:
            return False
        px, py = w / 2 + focal * (v @ r) / depth, h / 2 - focal * (v @ u) / depth
        if not (VIEW_MARGIN <= px <= w - VIEW_MARGIN and VIEW_MARGIN <= py <= h - VIEW_MARGIN):
            return False
    return True


def physical_layout(scene: Scene, seed: int = 0, catalogue: Catalogue | None = None,
                    tries: int = 4000) -> Scene:
    """``scene`` with an ``xy`` and a ``yaw`` for every item standing on the table (see the
    module); FormatError when they do not fit. The largest stacks are placed first."""
    catalogue = catalogue or default_catalogue()
    rng = np.random.default_rng(seed)
    table = layout.table(scene.box_slots)
    (cx, cy), (sx, sy) = table.center, table.size
    above = {i.on: i.id for i in scene.items}
    bases = [i for i in scene.items if i.on == TABLE]

    def stack(base: SceneItem) -> list[SceneItem]:
        out, obj = [base], above.get(base.id)
        while obj is not None:
            out.append(scene.item(obj))
            obj = above.get(obj)
        return out

    bases.sort(key=lambda b: -max(np.prod(catalogue[i.cls].size[:2]) for i in stack(b)))
    placed, out = [], {}
    for base in bases:
        items = stack(base)
        for _ in range(tries):
            yaw = float(rng.choice([0.0, math.pi / 2]))
            hx = max(layout.footprint(catalogue[i.cls], yaw)[0] for i in items)
            hy = max(layout.footprint(catalogue[i.cls], yaw)[1] for i in items)
            x = rng.uniform(cx - sx / 2 + hx + 0.01, cx + sx / 2 - hx - 0.01)
            y = rng.uniform(cy - sy / 2 + hy + 0.01, cy + sy / 2 - hy - 0.01)
            if any(abs(x - px) < hx + phx + GAP and abs(y - py) < hy + phy + GAP
                   for px, py, phx, phy in placed):
                continue
            xy = (round(x - layout.TABLE_CENTER[0], 3), round(y - layout.TABLE_CENTER[1], 3))
            trial = replace(base, xy=xy, yaw=yaw)
            probe = replace(scene, items=tuple(trial if i.id == base.id else i
                                               for i in scene.items))
            if layout_error(probe, trial, catalogue):
                continue
            top = layout.TABLE_TOP_Z + _stack_height(scene, base.id, catalogue)
            corners = [(x + a * hx, y + b * hy, z) for a in (-1, 1) for b in (-1, 1)
                       for z in (layout.TABLE_TOP_Z, top)]
            if not in_view(corners):
                continue
            placed.append((x, y, hx, hy))
            out[base.id] = trial
            break
        else:
            raise FormatError(f"no free, reachable, visible table spot for item {base.id}",
                              source=f"scene {scene.name}")
    return replace(scene, items=tuple(out.get(i.id, i) for i in scene.items))


def generate(name: str, n_items: int = 20, n_heavy: int = 9, slots: int = 9, stacks: int = 2,
             seed: int = 0, catalogue: Catalogue | None = None) -> Scene:
    """A random scene of ``n_items`` on the table, ``n_heavy`` of them heavy, with ``stacks``
    two-item stacks whose top is no wider than its base plus 2 cm a side (so it stands),
    laid out by ``physical_layout``. The classes repeat (the catalogue has 4 of each)."""
    catalogue = catalogue or default_catalogue()
    rng = np.random.default_rng(seed)
    heavy = [c.name for c in catalogue.classes if c.heavy]
    light = [c.name for c in catalogue.classes if not c.heavy]
    classes = list(rng.choice(heavy, n_heavy)) + list(rng.choice(light, n_items - n_heavy))
    rng.shuffle(classes)
    ids = [f"o{k + 1}" for k in range(n_items)]
    support = {o: TABLE for o in ids}
    free = list(ids)
    for _ in range(stacks):
        for _ in range(200):
            top, base = rng.choice(free, 2, replace=False)
            t, b = catalogue[classes[ids.index(top)]], catalogue[classes[ids.index(base)]]
            if fits_on(t, b):
                support[str(top)] = str(base)
                free = [o for o in free if o not in (top, base)]
                break
    items = tuple(SceneItem(o, str(classes[k]), support[o]) for k, o in enumerate(ids))
    return physical_layout(Scene(name, items, slots), seed, catalogue)


def tote_mismatch(slots: int, grid: tuple[int, int] | None = None) -> str | None:
    """Why the physical world has no tote of ``slots`` slots in a ``grid``, or None."""
    if slots > PHYSICAL_SLOTS:
        return f"the physical world's tote has at most {PHYSICAL_SLOTS} slots"
    rows, cols = layout.slot_grid(slots)
    if grid is not None and tuple(grid) != (rows, cols):
        return f"the physical tote for {slots} slots is {rows}x{cols}"
    return None


def fits_on(top: ItemClass, base: ItemClass) -> bool:
    """Whether ``top`` stands on ``base``: sorted side by sorted side, no more than OVERHANG
    wider a side."""
    return all(t <= b + 2 * OVERHANG for t, b in zip(sorted(top.size[:2]), sorted(base.size[:2])))


def stable_stacks(scene: Scene, catalogue: Catalogue) -> Scene:
    """``scene`` with each table stack reordered largest footprint at the bottom, and split
    (the rest standing on the table) where an item would not stand on the one below it."""
    above = {i.on: i.id for i in scene.items}
    support = {}
    for base in (i for i in scene.items if i.on == TABLE):
        stack, obj = [], base.id
        while obj is not None:
            stack.append(scene.item(obj))
            obj = above.get(obj)
        stack.sort(key=lambda i: -float(np.prod(catalogue[i.cls].size[:2])))
        below = None
        for item in stack:
            fits = below is not None and fits_on(catalogue[item.cls], catalogue[below.cls])
            support[item.id] = below.id if fits else TABLE
            below = item
    items = tuple(replace(i, on=support.get(i.id, i.on), xy=None, yaw=0.0)
                  if i.id in support else i for i in scene.items)
    return replace(scene, items=items)


def settles_as_written(scene: Scene) -> bool:
    """Whether the physical world, once it has settled ``scene``, reads back its own scene
    graph with nothing fallen (the physical simulator, from the registry: it imports this
    module to check a scene's layout)."""
    from lesample.loop.world import simulator

    world = simulator("pybullet")(scene)
    try:
        return world.graph == scene.graph and not [e for e in world.judge() if "fell" in e]
    finally:
        world.close()


def physical_scene(scene: Scene, seed: int, catalogue: Catalogue | None = None,
                   attempts: int = 20) -> tuple[Scene, int]:
    """A physical version of the symbolic ``scene``: stacks that stand (``stable_stacks``),
    laid out by ``physical_layout``, and kept only when ``settles_as_written``; the layout
    seeds are ``seed``, ``seed + 1``, ... Returns the scene and the layout seed used;
    FormatError when no attempt stands or fits."""
    catalogue = catalogue or default_catalogue()
    why = tote_mismatch(scene.box_slots, scene.box_grid)
    if why:
        raise FormatError(why, source=f"scene {scene.name}")
    stacked = stable_stacks(scene, catalogue)
    why = "no layout was tried"
    for layout_seed in range(seed, seed + attempts):
        try:
            laid = physical_layout(stacked, layout_seed, catalogue)
        except FormatError as err:
            why = str(err).split(": ", 1)[-1]
            continue
        if settles_as_written(laid):
            return laid, layout_seed
        why = "a stack did not stand in the simulator"
    raise FormatError(f"no physical layout in {attempts} tries ({why})",
                      source=f"scene {scene.name}")
