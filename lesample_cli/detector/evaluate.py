"""The whole detector scored on labelled images: held-out renders (masks, classes and supports
known), or a user's VOC / COCO data set (boxes and classes known).

A true instance is one with at least ``min_pixels`` visible (what the detector is asked to
see); a found instance matches a true one at IoU >= 0.5 (mask IoU on renders, box IoU on a
data set), one to one, best first. Supports are checked on matched instances: the expected
support is the true one when it is itself seen, else the table or the tote under the stack
(what cannot be seen cannot be a support). A support that is seen but not found is counted
apart too, so that the geometry's share of the wrong supports shows.
"""

from __future__ import annotations

import statistics
import time
from typing import Iterable

import numpy as np

from lesample.detector.crops import min_pixels
from lesample.detector.datasets import Labelled
from lesample.detector.inputs import Capture, load_capture
from lesample.detector.metrics import Tally, box_iou, mask_iou, match
from lesample.detector.model import ImageDetector
from lesample.detector.scenes import Rendered


def _visible_truth(scene: Rendered) -> tuple[np.ndarray, list[str]]:
    """The true instance map with only instances seen well enough, relabelled 1..n."""
    frame = scene.frame
    counts = np.bincount(frame.instances.ravel(), minlength=len(frame.names) + 1)
    keep = [k for k in range(1, len(frame.names) + 1) if counts[k] >= min_pixels(frame)]
    remap = np.zeros(len(frame.names) + 1, np.int32)
    remap[keep] = np.arange(1, len(keep) + 1)
    return remap[frame.instances], [frame.names[k - 1] for k in keep]


def _expected_support(scene: Rendered, name: str, seen: set[str]) -> str:
    below = scene.support[name]
    if below in ("table", "box") or below in seen:
        return below
    while below not in ("table", "box"):
        below = scene.support[below]
    return below


def score_render(detector: ImageDetector, scene: Rendered, tally: Tally, use_depth: bool,
                 times: list[float]) -> None:
    f = scene.frame
    shot = Capture(f.rgb, f.depth, f.K, f.T_world_cam, scene.box_slots)
    tick = time.perf_counter()
    found = detector.find(shot, use_depth)
    detections = detector.detect_frame(found, scene.box_slots)
    times.append(1000 * (time.perf_counter() - tick))
    truth, true_names = _visible_truth(scene)
    index = {name: k for k, name in enumerate(found.names, 1)}
    reported = [index[d.id] for d in detections]
    sub = np.zeros(len(found.names) + 1, np.int32)
    sub[reported] = np.arange(1, len(reported) + 1)
    iou = mask_iou(sub[found.instances], truth, len(reported), len(true_names))
    pairs = match(iou)
    classes = detector.catalogue.names
    probs = np.array([d.confidences for d in detections]).reshape(-1, len(classes))
    sizes = np.bincount(truth.ravel(), minlength=len(true_names) + 1)[1:]
    holders = set(scene.support.values())
    tally.add(probs, [classes.index(scene.classes[n]) for n in true_names], pairs, list(sizes),
              [n in holders for n in true_names])
    to_true = {detections[fi].id: true_names[ti] for fi, ti in pairs}
    seen, found_true = set(true_names), set(to_true.values())
    for fi, ti in pairs:
        d = detections[fi]
        got = d.support if d.support in ("table", "box") else to_true.get(d.support, "?")
        want = _expected_support(scene, true_names[ti], seen)
        tally.supports_total += 1
        tally.supports_right += got == want
        tally.supports_unfound += want not in ("table", "box") and want not in found_true


def evaluate_renders(detector: ImageDetector, scenes: Iterable[Rendered],
                     use_depth: bool = True) -> dict:
    tally, times = Tally(detector.catalogue.names), []
    for scene in scenes:
        score_render(detector, scene, tally, use_depth, times)
    return {**tally.summary(), **_timing(times)}


def evaluate_dataset(detector: ImageDetector, items: Iterable[Labelled], **inputs) -> dict:
    """Box-level scores on a labelled data set (RGB, and depth when ``inputs`` give it)."""
    tally, times = Tally(detector.catalogue.names), []
    for item in items:
        shot = load_capture(item.image, **inputs)
        tick = time.perf_counter()
        frame = detector.find(shot, use_depth=shot.depth is not None)
        detections = detector.detect_frame(frame, shot.box_slots)
        times.append(1000 * (time.perf_counter() - tick))
        index = {name: k for k, name in enumerate(frame.names, 1)}
        boxes = np.array([_bbox(frame.instances == index[d.id]) for d in detections]).reshape(-1, 4)
        probs = np.array([d.confidences for d in detections]).reshape(-1, len(detector.catalogue.names))
        areas = np.prod(item.boxes[:, 2:] - item.boxes[:, :2], axis=1) if len(item.boxes) else []
        tally.add(probs, list(item.labels), match(box_iou(boxes, item.boxes)), list(areas))
    return {**tally.summary(), **_timing(times)}


def _bbox(mask: np.ndarray) -> tuple[float, float, float, float]:
    v, u = np.nonzero(mask)
    return float(u.min()), float(v.min()), float(u.max() + 1), float(v.max() + 1)


def _timing(times: list[float]) -> dict:
    if not times:
        return {}
    return {"ms_per_image_median": round(statistics.median(times), 1),
            "ms_per_image_p90": round(float(np.percentile(times, 90)), 1)}
