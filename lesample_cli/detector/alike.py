"""Joining the pieces of one item that the classifier names alike.

The segmenter cuts a large item in two where its core map has two peaks, most often a
cracker box with another item lying on it: its visible ring around that item becomes two
pieces whose votes (``segment.join_by_votes``) miss each other's by more than the join
radius. On the 400 held-out renders with depth, 103 of the 219 finds that matched no item
were such second pieces before this join (docs/perception-log.md, "Pieces named alike"). A larger radius
alone joins two items as often as two pieces; what tells them apart is the classifier.
Two found instances are one when

* they touch (within ``TOUCH`` pixels at the maps' scale),
* their pixels vote for centres less than ``RADIUS`` output pixels apart,
* the classifier's top class is the same for each and for the two together (each at
  least ``SURE``), and
* the two together have one level of horizontal faces (``heights.face_levels``: an item
  lying on another of its class is two).

``model.find_instances`` joins so only with depth (without it nothing tells two pieces
from an item lying on another of its class).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np

from lesample.detector import heights
from lesample.detector.camera import Frame
from lesample.detector.crops import crop_instance

TOUCH = 1  # output pixels between two instances that touch
RADIUS = 15.0  # output pixels between the centres two pieces vote for (join_by_votes: 10)
SURE = 0.5  # the top class's least probability, for each piece and for the two together


def touching(instances: np.ndarray, within: int = TOUCH) -> set[tuple[int, int]]:
    """The pairs (a, b), a < b, of instances with pixels at most ``within`` apart (in rows
    and columns both) in ``instances`` (labels)."""
    pairs: set[tuple[int, int]] = set()
    h, w = instances.shape
    for dy in range(0, within + 1):
        for dx in range(-within, within + 1):
            if dy == 0 and dx <= 0:
                continue
            a = instances[:h - dy, max(0, -dx):w - max(0, dx)]
            b = instances[dy:, max(0, dx):w - max(0, -dx)]
            meet = (a != b) & (a > 0) & (b > 0)
            lo, hi = np.minimum(a[meet], b[meet]), np.maximum(a[meet], b[meet])
            pairs.update(zip(lo.tolist(), hi.tolist()))
    return pairs


def voted_centres(low: np.ndarray, votes: np.ndarray, labels: set[int]) -> dict[int, np.ndarray]:
    """The median over each of ``labels``' output pixels (``low``, the instances at the
    votes' scale) of the centre its pixels vote for (row, column, output pixels); none for
    an instance with no output pixel."""
    rows, cols = np.mgrid[:low.shape[0], :low.shape[1]]
    out = {}
    for k in labels:
        mine = low == k
        if mine.any():
            out[k] = np.array([np.median(rows[mine] + votes[0][mine]),
                               np.median(cols[mine] + votes[1][mine])])
    return out


def _window(boxes: list, a: int, b: int) -> tuple[slice, slice]:
    """The smallest window holding both instances' boxes (``ndimage.find_objects``')."""
    ba, bb = boxes[a - 1], boxes[b - 1]
    return tuple(slice(min(p.start, q.start), max(p.stop, q.stop)) for p, q in zip(ba, bb))


def join_alike(frame: Frame, votes: np.ndarray, scale: int, height: np.ndarray | None,
               classify: Callable[[list], np.ndarray],
               flat: np.ndarray | None = None) -> np.ndarray:
    """``frame``'s instances with the pieces named alike joined (the module's rules),
    renumbered 1..n in label order. ``classify`` gives the confidence vectors of a list of
    crops; ``flat`` is ``heights.flat_pixels(height)`` when the caller has it."""
    from scipy import ndimage

    from lesample.detector.segment import sampled

    found = frame.instances
    low = sampled(found, scale)[:votes.shape[1], :votes.shape[2]]
    pairs = sorted(touching(low))
    if not pairs:
        return found
    centres = voted_centres(low, votes, {k for pair in pairs for k in pair})
    close = [(a, b) for a, b in pairs if a in centres and b in centres
             and np.linalg.norm(centres[a] - centres[b]) < RADIUS]
    if not close:
        return found
    boxes = ndimage.find_objects(found)
    both = {pair: _window(boxes, *pair) for pair in close}
    if height is not None:  # the cheap test first: one level of faces
        flat = heights.flat_pixels(height) if flat is None else flat
        close = [(a, b) for a, b in close if len(heights.face_levels(
            np.isin(found[both[a, b]], (a, b)), height[both[a, b]], flat[both[a, b]])[1]) <= 1]
    cut = {k: crop_instance(frame, k) for k in {k for pair in close for k in pair}}
    together = {}
    for a, b in close:
        if cut[a] is not None and cut[b] is not None:
            union = np.zeros(found.shape, np.int32)
            window = both[a, b]
            union[window] = np.isin(found[window], (a, b))
            together[a, b] = crop_instance(replace(frame, instances=union, names=("joined",)), 1)
    pieces = sorted(k for k, c in cut.items() if c is not None)
    pairs_cut = [pair for pair, c in together.items() if c is not None]
    if not pairs_cut:
        return found
    probs = classify([cut[k] for k in pieces] + [together[pair] for pair in pairs_cut])
    alone = dict(zip(pieces, probs))
    joined = dict(zip(pairs_cut, probs[len(pieces):]))
    parent = list(range(int(found.max()) + 1))

    def root(k: int) -> int:
        while parent[k] != k:
            k = parent[k]
        return k

    for a, b in pairs_cut:
        kind = int(np.argmax(alone[a]))
        if all(int(np.argmax(p)) == kind and p[kind] >= SURE
               for p in (alone[a], alone[b], joined[a, b])):
            parent[root(a)] = root(b)
    roots = np.array([root(k) for k in range(len(parent))])
    _, label = np.unique(roots, return_inverse=True)  # the background's root 0 stays 0
    return label.reshape(roots.shape)[found].astype(np.int32)
