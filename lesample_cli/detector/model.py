"""The camera-based detector: render the head camera, cut a crop per visible instance, classify
it with the trained CNN, and place it and find its support from depth.

It sees only pixels, depth and class-agnostic instance masks: the ids it reports are the
segmentation's instance ids (stable across looks), and an instance with too few visible pixels
is not reported at all, so an object hidden under another joins the belief only once it is
uncovered.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.detector import camera, geometry
from lesample.detector.camera import Frame
from lesample.detector.crops import crops
from lesample.detector.net import load_classifier
from lesample.errors import FormatError
from lesample.loop.perception import Detection


def capture(world: Any, size: tuple[int, int] | None = None) -> Frame:
    """The head camera's frame of a pybullet world (anything with ``client`` and ``bodies``)."""
    if not hasattr(world, "client") or not hasattr(world, "bodies"):
        raise FormatError("the camera detector needs a rendered world (use --sim pybullet)")
    return camera.render(world.client, dict(world.bodies), camera.head_camera(size))


class ImageDetector:
    name = "detector"

    def __init__(self, catalogue: Catalogue | None = None, weights: str | None = None):
        self.catalogue = catalogue or default_catalogue()
        self.classifier = load_classifier(weights, self.catalogue.names)

    def detect(self, world: Any) -> list[Detection]:
        return self.detect_frame(capture(world), world.scene().box_slots)

    def detect_frame(self, frame: Frame, box_slots: int) -> list[Detection]:
        """One Detection per visible instance of ``frame``."""
        cuts = crops(frame)
        if not cuts:
            return []
        probs = self.classifier.probabilities(np.stack([c.patch for c in cuts]),
                                              np.stack([c.features for c in cuts]))
        index = {name: k for k, name in enumerate(frame.names, 1)}
        seen = [geometry.seen(frame, index[c.name]) for c in cuts]
        where = geometry.supports(seen, box_slots)
        return [Detection(s.name, tuple(float(v) for v in row), *where[s.name],
                          tuple(round(v, 4) for v in s.center))
                for s, row in zip(seen, probs)]
