"""The camera-based detector: find the instances in the image (``segment``), cut a crop per
instance, classify it with the trained CNN, and place it and find its support from depth.

It sees only pixels, depth (when there is depth) and the camera's parameters. Instances are
found by the project's segmenter, never taken from the simulator. Their *names* are another
matter: the ids a belief uses must be the handles the executor acts on. In a simulated world,
and for our own captures with a sidecar, each found instance takes the id of the item that
covers most of its pixels (as a robot addresses the object it sees by where it is); in a
simulated world one that covers a stack takes its top item's, which a pick there lifts; a second
found instance that resolves to the same item is not reported, and one that resolves to none
is named ``x<k>`` in a capture and not reported in a simulated world (the executor would have
nothing to act on). These names are not used in scoring the detector (``evaluate`` matches
by IoU). Without any reference (a plain camera image) instances are ``d1``,
``d2``, ... in image order. An instance with too few visible pixels is not reported, so an
object hidden under another joins the belief once it is uncovered.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.detector import camera, geometry, heights, segment
from lesample.detector.alike import join_alike
from lesample.detector.camera import Frame
from lesample.detector.crops import crops, min_area
from lesample.detector.inputs import Capture
from lesample.detector.net import load_classifier
from lesample.errors import FormatError
from lesample.loop.perception import Detection
from lesample.sim import layout

NAME_SHARE = 0.5  # a found instance takes an item's id when the item covers this share of it
STACK_SHARE = 0.15  # ... or a stack's top item's, each item of the stack covering this share
UNRESOLVED = "x"  # the id prefix of a found instance that is no item of the reference
# a found instance is not reported when the classifier (weights trained with its "no item"
# output) gives that at least this probability: the robot's arm, a distractor, a patch of
# the table or the tote (chosen on the validation renders: docs/perception.md)
NOT_AN_ITEM = 0.5


def capture(world: Any, size: tuple[int, int] | None = None) -> Frame:
    """The head camera's frame of a pybullet world (anything with ``client`` and ``bodies``),
    from where the robot stands (the world's ``stance``; the home stance if it has none)."""
    if not hasattr(world, "client") or not hasattr(world, "bodies"):
        raise FormatError("the camera detector needs a rendered world (use --sim pybullet)")
    cam = camera.head_camera(size, getattr(world, "stance", None))
    return camera.render(world.client, dict(world.bodies), cam)


class ImageDetector:
    name = "detector"

    def __init__(self, catalogue: Catalogue | None = None, weights: str | None = None):
        self.catalogue = catalogue or default_catalogue()
        self.classifier = load_classifier(weights, self.catalogue.names)
        self.segmenter = self.classifier.segmenter
        self.weights = weights
        self.digest = self.classifier.digest
        if self.segmenter is None:
            raise FormatError("weights hold no segmenter (retrain: lesample train-detector)",
                              source=str(weights or "shipped weights"))

    def detect(self, world: Any) -> list[Detection]:
        """The loop's look: the instances the segmenter finds in the head camera's RGB-D,
        named by the items under them (``_names``); an instance that is no item is not
        reported."""
        shot = capture(world)
        scene = world.scene()
        seen = Capture(shot.rgb, shot.depth, shot.K, shot.T_world_cam, scene.box_slots,
                       reference=shot)
        frame = self.find(seen, resting_on=dict(scene.graph.support))
        return [d for d in self.detect_frame(frame, seen.box_slots)
                if not d.id.startswith(UNRESOLVED)]

    def detect_capture(self, shot: Capture, use_depth: bool = True) -> list[Detection]:
        """One Detection per instance found in ``shot`` (RGB only when ``use_depth`` is off)."""
        return self.detect_frame(self.find(shot, use_depth), shot.box_slots)

    def find(self, shot: Capture, use_depth: bool = True,
             resting_on: dict[str, str] | None = None) -> Frame:
        """The frame of ``shot`` with the instances the segmenter finds (``find_instances``)."""
        return find_instances(self.segmenter, shot, use_depth, resting_on, self.classifier)

    def detect_frame(self, frame: Frame, box_slots: int) -> list[Detection]:
        """One Detection per visible instance of ``frame`` that the classifier takes for an
        item (``NOT_AN_ITEM``)."""
        cuts = crops(frame)
        if not cuts:
            return []
        probs, none = _scores(self.classifier, cuts)
        kept = [(c, row) for c, row, p in zip(cuts, probs, none) if p < NOT_AN_ITEM]
        index = {name: k for k, name in enumerate(frame.names, 1)}
        seen = [geometry.seen(frame, index[c.name]) for c, _ in kept]
        where = geometry.supports(seen, box_slots) if frame.measured else \
            geometry.image_supports(frame, seen, box_slots)
        return [Detection(s.name, tuple(float(v) for v in row), *where[s.name],
                          tuple(round(v, 4) for v in s.center))
                for s, (_, row) in zip(seen, kept)]


class MaskedImageDetector(ImageDetector):
    """The loop's look cut by the simulator's instance masks instead of the segmenter's: the
    classifier and the geometry alone, for comparison with perfect segmentation."""

    name = "detector-masks"

    def detect(self, world: Any) -> list[Detection]:
        return self.detect_frame(capture(world), world.scene().box_slots)


def find_instances(segmenter: segment.Segmenter, shot: Capture, use_depth: bool = True,
                   resting_on: dict[str, str] | None = None, classifier: Any = None) -> Frame:
    """The frame of ``shot`` with the instances ``segmenter`` finds, and depth: measured
    (holes filled from the table plane), or from the table plane alone without depth.
    ``resting_on`` (a simulated world's supports) names a found stack by its top item. With
    ``classifier`` (a ``net.Classifier``) and depth, touching pieces it names alike are one
    (``alike.join_alike``; without depth nothing tells them from an item lying on another
    of its class, and on the held-out renders it cost RGB alone 0.003 of F1)."""
    depth = shot.depth if use_depth else None
    height = heights.height_map(np.nan_to_num(depth, nan=0.0), shot.K) \
        if depth is not None else None
    cut = segmenter.segment(shot.rgb, height)
    found = cut.instances
    if height is not None:
        flat = heights.flat_pixels(height)
        found = heights.split_levels(found, height, flat)
    found = _drop_small(found)
    if classifier is not None and cut.votes is not None and height is not None:
        seen = _frame(shot, found, tuple(f"d{k}" for k in range(1, int(found.max()) + 1)),
                      depth)
        found = _drop_small(join_alike(seen, cut.votes, cut.scale, height,
                                       lambda cuts: _scores(classifier, cuts)[0], flat))
    names, found = _names(found, shot.reference, resting_on)
    return _frame(shot, found, names, depth)


def _frame(shot: Capture, found: np.ndarray, names: tuple[str, ...],
           depth: np.ndarray | None) -> Frame:
    """The frame of the instances ``found`` in ``shot``: with measured ``depth`` (holes
    filled from the table plane), else each instance at its contact depth."""
    measured = depth is not None
    if depth is None:
        depth = contact_depth(found, plane_depth(shot.K, shot.T_world_cam, found.shape))
    elif not np.all(np.isfinite(depth)):
        plane = plane_depth(shot.K, shot.T_world_cam, found.shape)
        depth = np.where(np.isfinite(depth), depth, plane).astype(np.float32)
    return Frame(shot.rgb, depth, found, names, shot.K, shot.T_world_cam,
                 measured=measured)


def _scores(classifier: Any, cuts: list) -> tuple[np.ndarray, np.ndarray]:
    """``classifier.scores`` of a list of crops."""
    return classifier.scores(np.stack([c.patch for c in cuts]),
                             np.stack([c.features for c in cuts]))


def _drop_small(found: np.ndarray) -> np.ndarray:
    """Instances of at least ``min_area`` pixels, renumbered 1 .. n in order of first pixel."""
    counts = np.bincount(found.ravel())
    keep = counts >= min_area(found.size)
    keep[0] = False
    remap = np.zeros(len(counts), np.int32)
    remap[keep] = np.arange(1, int(keep.sum()) + 1)
    return remap[found]


def _names(found: np.ndarray, reference: Frame | None,
           resting_on: dict[str, str] | None = None) -> tuple[tuple[str, ...], np.ndarray]:
    n = int(found.max())
    if reference is None:
        return tuple(f"d{k}" for k in range(1, n + 1)), found
    pairs = np.bincount(found.ravel() * (len(reference.names) + 1) + reference.instances.ravel(),
                        minlength=(n + 1) * (len(reference.names) + 1))
    table = pairs.reshape(n + 1, len(reference.names) + 1)[1:]  # found x reference
    names, claimed, remap = [], {}, np.zeros(n + 1, np.int32)
    for k in np.argsort(-table.sum(axis=1), kind="stable"):  # the largest found first
        best = _handle(table[k], reference.names, resting_on or {})
        if best is not None:
            if best in claimed:
                continue  # a second piece of an item already reported
            claimed[best] = k
            name = reference.names[best - 1]
        else:
            name = f"{UNRESOLVED}{k + 1}"
        names.append(name)
        remap[k + 1] = len(names)
    return tuple(names), remap[found]


def _handle(cover: np.ndarray, names: tuple[str, ...], resting_on: dict[str, str]) -> int | None:
    """The reference item a found instance stands for (index into ``cover``, which counts
    the instance's pixels over each reference item, 0 the background), or None: the item
    covering ``NAME_SHARE`` of it; or, when it covers a stack (items each showing
    ``STACK_SHARE`` of it, together ``NAME_SHARE``, one resting on another), the stack's top
    item, which is what a pick there would lift."""
    total = cover.sum()
    parts = [j for j in range(1, len(cover)) if cover[j] >= STACK_SHARE * total]
    index = {names[j - 1]: j for j in parts}

    def depth(j: int) -> int:  # how many of the parts this one rests on, transitively
        below, seen = resting_on.get(names[j - 1]), 0
        while below in index and seen < len(parts):
            seen += 1
            below = resting_on.get(below)
        return seen

    if parts and sum(cover[j] for j in parts) >= NAME_SHARE * total:
        top = max(parts, key=lambda j: (depth(j), cover[j]))
        if depth(top) > 0 or cover[top] >= NAME_SHARE * total:
            return top
    return None


def plane_depth(K: np.ndarray, T_world_cam: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Depth (metres along the optical axis) at which each pixel's ray meets the table top,
    ``layout.TABLE_TOP_Z`` in the world; far away where it looks above the horizon."""
    h, w = shape
    r = T_world_cam[2, :3]  # world z of the camera's axes
    cols = (r[0] * (np.arange(w) + 0.5 - K[0, 2]) / K[0, 0]).astype(np.float32)
    rows = (r[1] * (np.arange(h) + 0.5 - K[1, 2]) / K[1, 1] + r[2]).astype(np.float32)
    world_dz = rows[:, None] + cols[None, :]  # per unit of depth
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.float32(layout.TABLE_TOP_Z - T_world_cam[2, 3]) / world_dz
    return np.where((z > 0) & np.isfinite(z), z, np.float32(camera.FAR))


def contact_depth(found: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Without depth: each instance at the depth where its lowest pixels meet the table (the
    near edge it stands on), the rest at the table plane."""
    depth = plane.copy()
    rows = np.arange(found.shape[0])[:, None].repeat(found.shape[1], 1)
    for k in range(1, int(found.max()) + 1):
        mask = found == k
        v = rows[mask]
        bottom = mask & (rows >= np.percentile(v, 97))
        depth[mask] = float(np.median(plane[bottom]))
    return depth
