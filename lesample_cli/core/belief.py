"""The belief over scene graphs (Section VI-A): per detected object a distribution over classes.

B(Psi) is approximated as the product of independent per-object beliefs B_i(c); the structure
(supports, box slots, the item in hand) is taken as perceived deterministically, as the paper
assumes. The file format (JSON)::

    {"format": "lesample-belief", "version": 1,
     "classes": ["master_chef_can", ...],          # the catalogue's class order
     "entropy": 0.4,                                # Eq. 1, recomputed on every write
     "box": {"slots": 4},
     "objects": [{"id": "o1",
                  "probs": {"master_chef_can": 0.91, ...},   # >= 0, sum to 1 (1e-6)
                  "support": "table" | "box" | "hand" | "<object id>",
                  "slot": 2,                                 # only when support is box
                  "pose": [x, y, z],                         # metres, or null
                  "observed": false}],                       # class seen in the hand
     "provenance": {...}}                           # how it was made: perception, noise, seed
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.core.entropy import belief_entropy, object_entropies
from lesample.core.fields import count, flag, number, plain, text
from lesample.domains.grocery.pddl import NAME
from lesample.errors import FormatError
from lesample.fileio import check_header, display_name, dump_json, load_json
from lesample.core.scenegraph import BOX, SceneGraph

FORMAT = "lesample-belief"
VERSION = 1
SUM_TOL = 1e-6
ENTROPY_TOL = 1e-4


@dataclass(frozen=True)
class ObjectBelief:
    id: str
    probs: tuple[float, ...]  # aligned with Belief.classes
    pose: tuple[float, ...] | None = None
    observed: bool = False


@dataclass(frozen=True)
class Belief:
    classes: tuple[str, ...]
    objects: tuple[ObjectBelief, ...]
    graph: SceneGraph
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([o.probs for o in self.objects], dtype=float).reshape(-1, len(self.classes))

    @property
    def entropy(self) -> float:
        """Eq. 1 over the detected objects."""
        return belief_entropy(self.matrix)

    def object_entropy(self) -> dict[str, float]:
        return dict(zip((o.id for o in self.objects), object_entropies(self.matrix).tolist()))

    def ids(self) -> tuple[str, ...]:
        return tuple(o.id for o in self.objects)

    def __getitem__(self, obj: str) -> ObjectBelief:
        return next(o for o in self.objects if o.id == obj)

    def top(self, obj: str) -> str:
        return self.classes[int(np.argmax(self[obj].probs))]

    def collapse(self, obj: str, cls: str) -> "Belief":
        """The update after seeing ``obj`` in the hand: its belief becomes one-hot on ``cls``."""
        probs = tuple(1.0 if c == cls else 0.0 for c in self.classes)
        objects = tuple(replace(o, probs=probs, observed=True) if o.id == obj else o
                        for o in self.objects)
        return replace(self, objects=objects)

    def with_graph(self, graph: SceneGraph) -> "Belief":
        return replace(self, graph=graph)

    def with_object(self, new: ObjectBelief, support: str, slot: int | None = None) -> "Belief":
        """A newly detected object joins the belief (it was hidden until now)."""
        slots = dict(self.graph.slot)
        if support == BOX:
            slots[new.id] = int(slot)  # type: ignore[arg-type]
        graph = SceneGraph({**self.graph.support, new.id: support}, slots, self.graph.box_slots)
        return replace(self, objects=self.objects + (new,), graph=graph)


def class_probs(belief: Belief) -> dict[str, dict[str, float]]:
    """Each object's distribution as class -> probability."""
    return {o.id: dict(zip(belief.classes, o.probs)) for o in belief.objects}


def belief_dict(belief: Belief) -> dict[str, Any]:
    objects = []
    for obj in belief.objects:
        entry: dict[str, Any] = {
            "id": obj.id,
            "probs": {c: round(p, 12) for c, p in zip(belief.classes, obj.probs)},
            "support": belief.graph.support[obj.id]}
        if obj.id in belief.graph.slot:
            entry["slot"] = belief.graph.slot[obj.id]
        entry["pose"] = [round(v, 6) for v in obj.pose] if obj.pose is not None else None
        entry["observed"] = obj.observed
        objects.append(entry)
    return {"format": FORMAT, "version": VERSION, "classes": list(belief.classes),
            "entropy": round(belief.entropy, 9), "box": {"slots": belief.graph.box_slots},
            "objects": objects, "provenance": belief.provenance}


def dump_belief(belief: Belief) -> str:
    return dump_json(belief_dict(belief))


MAX_OBJECTS = 64
MAX_SLOTS = 64


def _object(entry: Any, k: int, classes: tuple[str, ...],
            source: str) -> tuple[ObjectBelief, str, Any]:
    def fail(message: str) -> FormatError:
        return FormatError(f"objects[{k}]: {message}", source=source)

    if not isinstance(entry, dict) or "id" not in entry or not isinstance(entry.get("probs"), dict):
        raise fail("expected a mapping with 'id' and 'probs'")
    obj = text(entry["id"], "id", fail)
    if not NAME.match(obj):
        raise fail(f"id {obj!r} must match [a-z][a-z0-9_-]*")
    unknown = set(entry["probs"]) - set(classes)
    if unknown:
        raise fail(f"unknown class {sorted(unknown)[0]!r} in probs")
    probs = tuple(number(entry["probs"].get(c, 0.0), f"probs.{c}", fail) for c in classes)
    pose = entry.get("pose")
    if pose is not None and (not isinstance(pose, list) or not 1 <= len(pose) <= 7):
        raise fail("pose: expected a list of up to 7 numbers")
    pose = tuple(number(v, "pose", fail) for v in pose) if pose is not None else None
    if any(p < 0 for p in probs):
        raise fail(f"object {obj!r}: probabilities must be finite and non-negative")
    total = sum(probs)
    if abs(total - 1.0) > SUM_TOL:
        raise fail(f"object {obj!r}: probabilities sum to {total:.9f}, not 1")
    if abs(total - 1.0) > 1e-9:  # within the tolerance, but not within numpy's: renormalise
        probs = tuple(p / total for p in probs)
    slot = entry.get("slot")
    slot = count(slot, "slot", 1, MAX_SLOTS, fail) if slot is not None else None
    belief = ObjectBelief(obj, probs, pose, flag(entry.get("observed"), "observed", fail))
    return belief, text(entry.get("support"), "support", fail, "table"), slot


def parse_belief(data: Any, source: str, catalogue: Catalogue | None = None) -> Belief:
    catalogue = catalogue or default_catalogue()
    check_header(data, FORMAT, VERSION, source, "belief file")

    def fail(message: str) -> FormatError:
        return FormatError(message, source=source)

    classes = data.get("classes")
    if not isinstance(classes, list) or not classes or not all(isinstance(c, str) for c in classes):
        raise fail("classes: expected a non-empty list of class names")
    classes = tuple(classes)
    unknown = [c for c in classes if c not in catalogue]
    if unknown:
        raise fail(f"classes: unknown class {unknown[0]!r}")
    if len(set(classes)) != len(classes):
        raise fail("classes: a class is listed twice")
    entries = data.get("objects")
    if not isinstance(entries, list):
        raise fail("objects: expected a list")
    if len(entries) > MAX_OBJECTS:
        raise fail(f"objects: {len(entries)} objects, at most {MAX_OBJECTS}")
    box = data.get("box") or {}
    if not isinstance(box, dict):
        raise fail("box: expected a mapping with 'slots'")
    slots = count(box.get("slots", 0), "box.slots", 0, MAX_SLOTS, fail)
    provenance = data.get("provenance") or {}
    if not isinstance(provenance, dict):
        raise fail("provenance: expected a mapping")
    provenance = plain(provenance, "provenance", fail)
    parsed = [_object(e, k, classes, source) for k, e in enumerate(entries)]
    ids = [o.id for o, _, _ in parsed]
    if len(set(ids)) != len(ids):
        raise fail("duplicate object id")
    graph = SceneGraph({o.id: s for o, s, _ in parsed},
                       {o.id: sl for o, s, sl in parsed if s == BOX and sl is not None}, slots)
    graph.check(source)
    belief = Belief(classes, tuple(o for o, _, _ in parsed), graph, provenance)
    recorded = data.get("entropy")
    if recorded is not None:
        recorded = number(recorded, "entropy", fail)
        if abs(recorded - belief.entropy) > ENTROPY_TOL:
            raise fail(f"recorded entropy {recorded} differs from Eq. 1 of its "
                       f"probabilities ({belief.entropy:.6f})")
    return belief


def load_belief(path: str, catalogue: Catalogue | None = None) -> Belief:
    return parse_belief(load_json(path), display_name(path), catalogue)
