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
from lesample.errors import FormatError
from lesample.fileio import check_header, display_name, load_yaml
from lesample.domains.grocery import NAME
from lesample.core.scenegraph import BOX, TABLE, SceneGraph

FORMAT = "lesample-scene"
VERSION = 1
SHIPPED = ("s1", "s2", "s3", "s4", "s5")  # the paper's size: 8 items, a 4-slot box
LARGE = ("s6", "s7", "s8", "s9", "s10")  # the authors' experiment size: 20 items, 3 x 3 box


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
        if stem in SHIPPED + LARGE:
            return str(problems.path(f"{stem}.yaml"))
    return scene


def load_scene(path: str, catalogue: Catalogue | None = None) -> Scene:
    source = resolve(path)
    scene = parse_scene(load_yaml(source), display_name(source), catalogue)
    return scene


def _item(entry: Any, index: int, source: str) -> SceneItem:
    if not isinstance(entry, dict):
        raise FormatError(f"items[{index}]: expected a mapping", source=source)
    try:
        obj = str(entry["id"]).lower()
        on = str(entry.get("support", TABLE)).lower()
        xy = entry.get("xy")
        pose = entry.get("pose")
        return SceneItem(
            id=obj, cls=str(entry["class"]), on=on,
            slot=int(entry["slot"]) if entry.get("slot") is not None else None,
            xy=(float(xy[0]), float(xy[1])) if xy is not None else None,
            yaw=float(entry.get("yaw", 0.0)),
            pose=tuple(float(v) for v in pose) if pose is not None else None)
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise FormatError(f"items[{index}]: missing or bad field ({err})", source=source) from None


def parse_scene(data: Any, source: str, catalogue: Catalogue | None = None) -> Scene:
    catalogue = catalogue or default_catalogue()
    check_header(data, FORMAT, VERSION, source, "scene file")
    box = data.get("box") or {}
    if not isinstance(box, dict) or not isinstance(box.get("slots"), int):
        raise FormatError("box: expected a mapping with an integer 'slots'", source=source)
    entries = data.get("items")
    if not isinstance(entries, list) or not entries:
        raise FormatError("items: expected a non-empty list", source=source)
    items = tuple(_item(e, k, source) for k, e in enumerate(entries))
    ids = [i.id for i in items]
    for item in items:
        if ids.count(item.id) > 1:
            raise FormatError(f"duplicate item id {item.id!r}", source=source)
        if not NAME.match(item.id):
            raise FormatError(f"item id {item.id!r} must match [a-z][a-z0-9_-]*", source=source)
        if item.cls not in catalogue:
            raise FormatError(f"item {item.id!r}: unknown class {item.cls!r} (known: "
                              f"{', '.join(catalogue.names)})", source=source)
    xy = box.get("xy")
    scene = Scene(name=str(data.get("name", os.path.basename(source))), items=items,
                  box_slots=box["slots"], box_xy=(float(xy[0]), float(xy[1])) if xy else None,
                  extra=dict(data.get("sim") or {}))
    scene.graph.check(source)
    heavy = [i.id for i in items if catalogue.is_heavy(i.cls)]
    if len(heavy) > scene.box_slots:
        raise FormatError(f"{len(heavy)} heavy items ({', '.join(heavy)}) but only "
                          f"{scene.box_slots} box slots", source=source)
    if not heavy and not all(scene.graph.is_packed(i.id) for i in items):
        raise FormatError("no heavy item: light items can only be packed on top of packed "
                          "items, so the goal is unreachable", source=source)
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
