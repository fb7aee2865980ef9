"""The item catalogue: grocery classes with their shape, size, mass, colour and weight attribute.

One data file (``domains/catalogue.yaml``) feeds planning, simulation and perception, so the
heavy/light attribute the planner reasons with is the one the simulator's masses imply.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from lesample.domains import grocery
from lesample.errors import FormatError
from lesample.fileio import load_yaml

SHAPES = ("box", "cylinder")


@dataclass(frozen=True)
class ItemClass:
    name: str
    ycb_id: str
    shape: str
    size: tuple[float, float, float]  # metres, resting pose, [x, y, z]
    mass: float  # kg
    rgba: tuple[float, float, float, float]
    heavy: bool
    label_rgba: tuple[float, float, float, float] | None = None

    @property
    def attribute(self) -> str:
        return "heavy" if self.heavy else "light"


@dataclass(frozen=True)
class Catalogue:
    classes: tuple[ItemClass, ...]
    heavy_min_mass: float

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.classes)

    def __getitem__(self, name: str) -> ItemClass:
        for item in self.classes:
            if item.name == name:
                return item
        raise KeyError(name)

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def is_heavy(self, name: str) -> bool:
        return self[name].heavy

    @functools.cached_property
    def heavy_classes(self) -> frozenset[str]:
        """Asked for on every hypothesis drawn: computed once."""
        return frozenset(c.name for c in self.classes if c.heavy)


def _parse_class(entry: dict, threshold: float, source: str) -> ItemClass:
    where = f"class {entry.get('name', '?')!r}"
    try:
        size = tuple(float(v) for v in entry["size"])
        rgba = tuple(float(v) for v in entry["rgba"])
        mass = float(entry["mass"])
        item = ItemClass(
            name=str(entry["name"]),
            ycb_id=str(entry.get("ycb_id", "")),
            shape=str(entry["shape"]),
            size=size,  # type: ignore[arg-type]
            mass=mass,
            rgba=rgba,  # type: ignore[arg-type]
            heavy=mass >= threshold,
            label_rgba=tuple(float(v) for v in entry["label_rgba"]) if entry.get("label_rgba") else None,  # type: ignore[arg-type]
        )
    except (KeyError, TypeError, ValueError) as err:
        raise FormatError(f"{where}: missing or bad field ({err})", source=source) from None
    if item.shape not in SHAPES or len(size) != 3 or len(rgba) != 4 or mass <= 0:
        raise FormatError(f"{where}: shape must be box|cylinder, size 3 numbers, "
                          "rgba 4 numbers, mass > 0", source=source)
    return item


def load_catalogue(path: str | os.PathLike | None = None) -> Catalogue:
    """Read a catalogue file; the shipped one when ``path`` is None."""
    source = str(path or grocery.CATALOGUE_YAML)
    data = load_yaml(source)
    if not isinstance(data, dict) or data.get("format") != "lesample-catalogue":
        raise FormatError("not a lesample catalogue (format: lesample-catalogue)", source=source)
    threshold = float(data.get("heavy_min_mass_kg", 0.4))
    classes = tuple(_parse_class(e, threshold, source) for e in data.get("classes") or [])
    names = [c.name for c in classes]
    if len(set(names)) != len(names) or len(names) < 2:
        raise FormatError("class names must be unique, and at least two", source=source)
    return Catalogue(classes=classes, heavy_min_mass=threshold)


@functools.cache
def default_catalogue() -> Catalogue:
    return load_catalogue()
