"""Scene files: the true initial arrangement of an episode (only a simulator may read classes).

A scene is YAML::

    format: lesample-scene
    version: 1
    name: s1
    box: {slots: 4}                # box floor slots; optional xy on the table
    items:
      - {id: o1, class: master_chef_can, support: table, xy: [0.10, -0.45], yaw: 0.3}
      - {id: o2, class: pudding_box, support: o1}     # stacked on o1
      - {id: o5, class: sugar_box, support: box, slot: 2}

``support`` (not ``on``, which YAML reads as a boolean) is ``table``, ``box`` (with ``slot``), ``hand``, or another item's id. ``xy`` (table
frame, metres) and ``yaw`` (radians) place items standing on the table; stacked items sit
centred on their support. Scenes written back by a simulator also carry full ``pose``
entries (``[x, y, z, qx, qy, qz, qw]``, world frame) that the physical simulator resumes from.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any

from lesample import problems
from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.core.fields import count, number, numbers, plain, text
from lesample.errors import FormatError
from lesample.fileio import check_header, display_name, load_yaml
from lesample.domains.grocery import NAME
from lesample.core.scenegraph import BOX, TABLE, SceneGraph

FORMAT = "lesample-scene"
VERSION = 1
SHIPPED = ("s1", "s2", "s3", "s4", "s5")


@dataclass(frozen=True)
class SceneItem:
    id: str
    cls: str
    on: str
    slot: int | None = None
    xy: tuple[float, float] | None = None
    yaw: float = 0.0
    pose: tuple[float, ...] | None = None  # world pose written by a physical simulator


@dataclass(frozen=True)
class Scene:
    name: str
    items: tuple[SceneItem, ...]
    box_slots: int
    box_xy: tuple[float, float] | None = None
    extra: dict[str, Any] = field(default_factory=dict)  # simulator-specific state, kept as is

    @property
    def graph(self) -> SceneGraph:
        return SceneGraph({i.id: i.on for i in self.items},
                          {i.id: i.slot for i in self.items if i.on == BOX and i.slot},
                          self.box_slots)

    @property
    def classes(self) -> dict[str, str]:
        return {i.id: i.cls for i in self.items}

    def item(self, obj: str) -> SceneItem:
        return next(i for i in self.items if i.id == obj)


def resolve(scene: str) -> str:
    """A path, or the name of a shipped scene (``s1`` or ``s1.yaml``)."""
    if scene != "-" and not os.path.exists(scene):
        stem = scene[:-5] if scene.endswith(".yaml") else scene
        if stem in SHIPPED:
            return str(problems.path(f"{stem}.yaml"))
    return scene


def load_scene(path: str, catalogue: Catalogue | None = None) -> Scene:
    source = resolve(path)
    scene = parse_scene(load_yaml(source), display_name(source), catalogue)
    return scene


MAX_ITEMS = 64  # items in a scene (the shipped ones have 8)
MAX_SLOTS = 64  # box floor slots
MAX_NAME = 200  # characters of a scene's name
POSE_LENGTH = 7  # x, y, z, qx, qy, qz, qw


def _check_sim(sim: dict, fail) -> None:
    """The simulator state a physical world resumes from (``--state-out`` writes it)."""
    arms = sim.get("arms")
    if arms is not None:
        if not isinstance(arms, dict):
            raise fail("sim.arms: expected a mapping of arm to joint angles")
        for side, q in arms.items():
            if not isinstance(q, list):
                raise fail(f"sim.arms.{side}: expected a list of numbers")
            for v in q:
                number(v, f"sim.arms.{side}", fail)
    if sim.get("held_by", "right") not in ("left", "right"):
        raise fail("sim.held_by: expected left or right")


def _item(entry: Any, index: int, source: str) -> SceneItem:
    def fail(message: str) -> FormatError:
        return FormatError(f"items[{index}]: {message}", source=source)

    if not isinstance(entry, dict):
        raise fail("expected a mapping")
    for key in ("id", "class"):
        if key not in entry:
            raise fail(f"{key}: missing")
    slot, xy, pose = entry.get("slot"), entry.get("xy"), entry.get("pose")
    return SceneItem(
        id=text(entry["id"], "id", fail).lower(), cls=text(entry["class"], "class", fail),
        on=text(entry.get("support"), "support", fail, TABLE).lower(),
        slot=count(slot, "slot", 1, MAX_SLOTS, fail) if slot is not None else None,
        xy=numbers(xy, "xy", 2, fail) if xy is not None else None,  # type: ignore[arg-type]
        yaw=number(entry.get("yaw", 0.0), "yaw", fail),
        pose=numbers(pose, "pose", POSE_LENGTH, fail) if pose is not None else None)


def parse_scene(data: Any, source: str, catalogue: Catalogue | None = None) -> Scene:
    catalogue = catalogue or default_catalogue()
    check_header(data, FORMAT, VERSION, source, "scene file")

    def fail(message: str) -> FormatError:
        return FormatError(message, source=source)

    box = data.get("box") or {}
    if not isinstance(box, dict) or "slots" not in box:
        raise fail("box: expected a mapping with an integer 'slots'")
    slots = count(box["slots"], "box.slots", 0, MAX_SLOTS, fail)
    entries = data.get("items")
    if not isinstance(entries, list) or not entries:
        raise fail("items: expected a non-empty list")
    if len(entries) > MAX_ITEMS:
        raise fail(f"items: {len(entries)} items, at most {MAX_ITEMS}")
    name = text(data.get("name"), "name", fail, os.path.basename(source))
    if len(name) > MAX_NAME:
        raise fail(f"name: longer than {MAX_NAME} characters")
    sim = data.get("sim")
    if sim is not None and not isinstance(sim, dict):
        raise fail("sim: expected a mapping")
    _check_sim(sim or {}, fail)
    items = tuple(_item(e, k, source) for k, e in enumerate(entries))
    ids = [i.id for i in items]
    for item in items:
        if ids.count(item.id) > 1:
            raise fail(f"duplicate item id {item.id!r}")
        if not NAME.match(item.id):
            raise fail(f"item id {item.id!r} must match [a-z][a-z0-9_-]*")
        if item.cls not in catalogue:
            raise fail(f"item {item.id!r}: unknown class {item.cls!r} (known: "
                       f"{', '.join(catalogue.names)})")
    xy = box.get("xy")
    scene = Scene(name=name, items=items, box_slots=slots,
                  box_xy=numbers(xy, "box.xy", 2, fail) if xy is not None else None,  # type: ignore
                  extra=plain(sim or {}, "sim", fail))
    scene.graph.check(source)
    heavy = [i.id for i in items if catalogue.is_heavy(i.cls)]
    if len(heavy) > scene.box_slots:
        raise fail(f"{len(heavy)} heavy items ({', '.join(heavy)}) but only "
                   f"{scene.box_slots} box slots")
    if not heavy and not all(scene.graph.is_packed(i.id) for i in items):
        raise fail("no heavy item: light items can only be packed on top of packed "
                   "items, so the goal is unreachable")
    return scene


def scene_dict(scene: Scene) -> dict[str, Any]:
    items = []
    for item in scene.items:
        entry: dict[str, Any] = {"id": item.id, "class": item.cls, "support": item.on}
        if item.slot is not None:
            entry["slot"] = item.slot
        if item.xy is not None:
            entry["xy"] = [round(v, 6) for v in item.xy]
        if item.yaw:
            entry["yaw"] = round(item.yaw, 6)
        if item.pose is not None:
            entry["pose"] = [round(v, 6) for v in item.pose]
        items.append(entry)
    box: dict[str, Any] = {"slots": scene.box_slots}
    if scene.box_xy is not None:
        box["xy"] = list(scene.box_xy)
    data = {"format": FORMAT, "version": VERSION, "name": scene.name, "box": box, "items": items}
    if scene.extra:
        data["sim"] = scene.extra
    return data


def _flow(value: Any) -> str:
    """One-line YAML (JSON is a subset of YAML 1.2 flow style that PyYAML reads)."""
    return json.dumps(value, separators=(", ", ": "))


def dump_scene(scene: Scene) -> str:
    """YAML text of a scene; flow style per item keeps a scene readable as a table."""
    data = scene_dict(scene)
    head = {k: v for k, v in data.items() if k not in ("items", "sim")}
    lines = [f"{k}: {_flow(v)}" for k, v in head.items()]
    lines.append("items:")
    lines += [f"  - {_flow(entry)}" for entry in data["items"]]
    if "sim" in data:
        lines.append(f"sim: {_flow(data['sim'])}")
    return "\n".join(lines) + "\n"
