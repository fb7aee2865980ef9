"""The image path of ``lesample perceive``: a captured frame to a belief (Section VI-A).

The detector's confidence vectors are normalised and entropy is injected until Eq. 1 gives the
task's H (``belief_from_detections``); positions and supports come from depth."""

from __future__ import annotations

from pathlib import Path

from lesample.core.belief import Belief
from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.detector.frame import load_frame, sidecar_path
from lesample.detector.model import ImageDetector
from lesample.errors import FormatError
from lesample.loop.perception import belief_from_detections

MIN_SIDE = 64  # pixels: a smaller image cannot show the table


def belief_from_image(image: str, entropy: float, noise: str, seed: int,
                      weights: str | None = None, catalogue: Catalogue | None = None,
                      wrong_top: float | None = None) -> Belief:
    catalogue = catalogue or default_catalogue()
    detector = ImageDetector(catalogue, weights)
    frame, box_slots = load_frame(image)
    height, width = frame.rgb.shape[:2]
    if min(height, width) < MIN_SIDE:
        raise FormatError(f"image is {width}x{height}; at least {MIN_SIDE} pixels a side needed",
                          source=image)
    detections = detector.detect_frame(frame, box_slots)
    if not detections:
        raise FormatError("no object is visible in the image", source=image)
    provenance = {"perception": detector.name, "image": Path(image).name,
                  "sidecar": sidecar_path(image).name,
                  "weights": str(weights) if weights else "shipped"}
    return belief_from_detections(detections, catalogue, box_slots, entropy, noise, seed,
                                  provenance, wrong_top)
