"""The image path of ``lesample perceive``: a camera's image (and depth, when given) to a
belief (Section VI-A).

The segmenter finds the instances, the classifier's confidence vectors are normalised and
entropy is injected until Eq. 1 gives the task's H (``belief_from_detections``); positions and
supports come from depth, or from the table plane without it."""

from __future__ import annotations

from pathlib import Path

from lesample.core.belief import Belief
from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.detector.inputs import load_capture
from lesample.detector.model import ImageDetector
from lesample.errors import FormatError
from lesample.loop.perception import belief_from_detections

MIN_SIDE = 64  # pixels: a smaller image cannot show the table


def belief_from_image(image: str, entropy: float, noise: str, seed: int,
                      weights: str | None = None, catalogue: Catalogue | None = None,
                      wrong_top: float | None = None, **inputs) -> Belief:
    """``inputs``: ``depth``, ``depth_units``, ``camera_file``, ``intrinsics``, ``box_slots``
    (``inputs.load_capture``)."""
    catalogue = catalogue or default_catalogue()
    detector = ImageDetector(catalogue, weights)
    shot = load_capture(image, **inputs)
    height, width = shot.rgb.shape[:2]
    if min(height, width) < MIN_SIDE:
        raise FormatError(f"image is {width}x{height}; at least {MIN_SIDE} pixels a side needed",
                          source=image)
    detections = detector.detect_capture(shot)
    if not detections:
        raise FormatError("no object is visible in the image", source=image)
    provenance = {"perception": detector.name, "image": Path(image).name,
                  "mode": "rgb-d" if shot.depth is not None else "rgb",
                  **{k: v for k, v in (shot.sources or {}).items() if v},
                  "weights": str(weights) if weights else "shipped"}
    return belief_from_detections(detections, catalogue, shot.box_slots, entropy, noise, seed,
                                  provenance, wrong_top)
