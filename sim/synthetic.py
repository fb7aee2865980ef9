"""A simulated detector: the true class with high confidence, the rest spread evenly.

It stands in for the trained detector when a fast sweep does not need pixels. It reads the
simulator's ground truth (only a sensor model may), and everything downstream of it sees only
its confidence vectors.
"""

from __future__ import annotations

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.loop.perception import Detection

TRUE_CONFIDENCE = 0.97


class SyntheticDetector:
    name = "synthetic"

    def __init__(self, catalogue: Catalogue | None = None, confidence: float = TRUE_CONFIDENCE):
        self.catalogue = catalogue or default_catalogue()
        self.confidence = confidence

    def detect(self, world) -> list[Detection]:
        """One detection per object of the world's current scene (nothing is hidden)."""
        scene = world.scene() if hasattr(world, "scene") else world
        names = self.catalogue.names
        rest = (1.0 - self.confidence) / (len(names) - 1)
        detections = []
        for item in scene.items:
            conf = tuple(self.confidence if c == item.cls else rest for c in names)
            pose = tuple(item.pose[:3]) if item.pose else None
            detections.append(Detection(item.id, conf, item.on, item.slot, pose))
        return detections
