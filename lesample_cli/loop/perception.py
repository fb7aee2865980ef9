"""From detections to a belief: base confidences, then entropy injection to the task's H.

A *detector* looks at the world through a sensor and returns one Detection per visible object:
its confidence vector over the catalogue's classes (normalised), its pose, and its support.
Detectors are registered in ``DETECTORS`` by name; ``synthetic`` is a simulated detector (it
lives in ``sim/`` because it reads the simulator's ground truth, as a sensor model must), and
``detector`` is the trained torch model that looks at rendered images.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable, Protocol, Sequence

import numpy as np

from lesample.core.belief import Belief, ObjectBelief
from lesample.core.catalogue import Catalogue
from lesample.core.entropy import inject
from lesample.core.scenegraph import BOX, TABLE, SceneGraph
from lesample.registry import load


@dataclass(frozen=True)
class Detection:
    id: str
    confidences: tuple[float, ...]  # aligned with the catalogue's class order
    support: str  # "table", "box", or the id of the detected object below
    slot: int | None = None
    pose: tuple[float, ...] | None = None


class Detector(Protocol):
    name: str

    def detect(self, world: Any) -> list[Detection]: ...


@dataclass(frozen=True)
class DetectorEntry:
    factory: str  # "module:attribute" of a class taking no arguments
    help: str
    weights: bool = False  # it also takes ``weights=``, a weights file (``--weights``)


DETECTORS: dict[str, DetectorEntry] = {
    "synthetic": DetectorEntry("lesample.sim.synthetic:SyntheticDetector",
                               "the simulated detector (reads the scene, as a sensor model must)"),
    "detector": DetectorEntry("lesample.detector.model:ImageDetector",
                              "the trained segmenter finds the instances in the head camera's "
                              "RGB-D, the trained CNN names them", weights=True),
    "detector-masks": DetectorEntry("lesample.detector.model:MaskedImageDetector",
                                    "the trained CNN on the head camera's images, cut by the "
                                    "simulator's instance masks (perfect segmentation)",
                                    weights=True),
}


def detector(name: str) -> Callable[..., Detector]:
    return load(DETECTORS, name, "perception")


def anchored(detections: Sequence[Detection], known: set[str] = frozenset()) -> list[Detection]:
    """``detections`` with every support that names neither the table, the box, another of
    them nor an object of ``known`` put on the table: what was not reported cannot be a
    support (a detector that drops a find it could not name may still report what rests on
    it)."""
    ids = set(known) | {d.id for d in detections}
    return [d if d.support in (TABLE, BOX) or d.support in ids else replace(d, support=TABLE)
            for d in detections]


def belief_from_detections(detections: Sequence[Detection], catalogue: Catalogue,
                           box_slots: int, entropy: float, noise: str, seed: int,
                           provenance: dict[str, Any] | None = None,
                           wrong_top: float | None = None) -> Belief:
    """Normalise the confidences, inject entropy until Eq. 1 gives ``entropy``, and attach
    the perceived structure."""
    base = np.array([d.confidences for d in detections], dtype=float).reshape(
        -1, len(catalogue.names))
    probs = inject(base, entropy, noise, seed, wrong_top) if len(detections) else base
    objects = tuple(ObjectBelief(d.id, tuple(float(p) for p in row), d.pose)
                    for d, row in zip(detections, probs))
    graph = SceneGraph({d.id: d.support for d in detections},
                       {d.id: d.slot for d in detections if d.support == BOX and d.slot},
                       box_slots)
    meta = {"target_entropy": entropy, "noise": noise, "seed": seed, **(provenance or {})}
    if wrong_top is not None:
        meta["wrong_top"] = wrong_top
    return Belief(catalogue.names, objects, graph, meta)
