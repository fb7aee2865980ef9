"""Class-agnostic instance segmentation from pixels: RGB, and depth when there is depth.

A small plain-torch encoder-decoder (``segnet.SegNet``) looks at the full-resolution
image, each 2 x 2 block of pixels folded into channels (space to depth), so that its layers
run at half resolution but see every pixel; from its features at quarter resolution it
gives, at half resolution (``SCALE_OUT``; quarter for the networks trained until
2026-12-15), four maps: *object* (any grocery item, as opposed to table, tote, robot,
distractors and sky), *core* (how deep inside its own instance the pixel lies: the distance
to the instance's border divided by the instance's largest such distance, so 1 at the
centre of every instance, small or large) and a *vote*, the offset from the pixel to the
centroid of its instance's visible pixels (as the centre votes of Panoptic-DeepLab, Cheng et
al., 2020). Instances are the connected cores (``CORE`` and above); every object pixel then
joins the nearest core of its own connected object region (a learned split of touching
objects, as in the deep watershed transform of Bai and Urtasun, 2017), and a region with no
core is an instance of its own. Instances whose pixels vote for one centre are then one: the
pieces of an item that another in front cuts apart, the fragments of a core that broke. The
labels are carried to full resolution and cut by the full-resolution object map.

Depth, when given, enters as each pixel's height above the table plane (``heights``: fitted
by RANSAC on the back-projected depth, in the camera frame, so no camera pose is needed) and
a channel saying that depth is present. Without depth both are zero: one network serves
RGB-D and RGB, as it is trained with the depth channels dropped from a share of its scenes.

This module holds the maps, made from true instances (the training targets) and read back
into instances (the decoding), and ``Segmenter``, a trained network that reads an image's
maps and decodes them. The network is in ``segnet``, the heights in ``heights``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import torch
from torch import nn

from lesample.detector.segnet import (BF16, SCALE_OUT, SegNet, for_inference, native_bf16,
                                      net_input, trained_precision)

# Chosen on the 120 validation renders with the weights of 2026-12-15 (third session): F1
# with depth / RGB alone 0.876 / 0.833 as before (MIN_CORE 4, no mirror), 0.886 / 0.850 with
# the mirror, 0.895 / 0.857 with MIN_CORE 10. A CORE of 0.40 with depth scored 0.902 there
# but merged stacked items of s1, s4 and s5 in the loop (Table I: 448 of 450, wasted actions
# doubled), so one CORE serves both.
CORE = 0.45  # a core pixel lies this deep inside its instance (0 border .. 1 centre)
OBJECT = 0.5
MIN_CORE = 160  # image pixels of a core (decoded by cores alone): 10 output pixels at 1/4
VOTE_NORM_PX = 32.0  # image pixels: the network's vote channels are the offset over this
# The votes' decoding at 1/4, chosen on the 120 validation renders with the weights of
# 2026-12-15 (fifth session), F1 with depth / RGB alone: cores alone (MIN_CORE) 0.888 /
# 0.851; with votes, join 2: 0.885 / 0.847, 3: 0.889 / 0.850, 4: 0.895 / 0.858, 5: 0.898 /
# 0.858, 6: 0.900 / 0.856; FRAGMENT 0.3 / 0.5 / 0.8 at join 5: 0.896 / 0.898 / 0.898. With
# perfect maps (bench/detector_ceiling.py) the guard costs nothing and the can in front of
# a box needs it (tests/test_detector.py). At 1/2 (sixth session) the same image distance
# (join 10 = 20 image pixels) and coreless region (16 = 64 image pixels), a core of 32 image
# pixels (8) against 64: set before the network was scored; on the validation renders 0.901 /
# 0.867, join 8: 0.900 / 0.870, join 12: 0.905 / 0.854, cores of 4: 0.903 / 0.865.
FRAGMENT = 0.5  # what may join an instance that votes for its own core: below this share of it
# The class maps' decoding (``label_by_class``), chosen on the 120 validation renders in short
# trainings (2026-12-18): a pixel's class counts where its top class has CLASS_SURE; a
# coreless region of one class is an instance of its own at CLASS_REGION_SURE on average;
# two instances' votes may join them only if their mean class vectors' cosine exceeds
# CLASS_SAME (pieces of one item, where the class maps are unsure of it, still join)
CLASS_SURE = 0.8
CLASS_REGION_SURE = 0.9
CLASS_SAME = 0.2



@dataclass(frozen=True)
class Decoding:
    """How the maps of one output scale become instances, in output pixels."""

    min_core: int  # pixels of a core when votes join the fragments a small core makes
    join: float  # distance between two instances' votes below which they may be one
    min_region: int  # pixels of an object region with no core that is an instance


DECODING = {4: Decoding(min_core=4, join=5.0, min_region=4),
            2: Decoding(min_core=8, join=10.0, min_region=16)}


def decoding(scale: int) -> Decoding:
    """``DECODING``'s rule for a network's output scale; for another scale (maps made some
    other way, as the ceiling benchmark's) the half-resolution rule's image distances and
    areas in that scale's pixels."""
    if scale in DECODING:
        return DECODING[scale]
    half = DECODING[2]
    return Decoding(max(1, round(half.min_core * 4 / scale ** 2)), half.join * 2 / scale,
                    max(1, round(half.min_region * 4 / scale ** 2)))


def vote_norm(scale: int) -> float:
    """Output pixels at ``scale`` that a vote channel's unit stands for."""
    return VOTE_NORM_PX / scale



# --- training targets ----------------------------------------------------------------------

def sampled(instances: np.ndarray, scale: int) -> np.ndarray:
    """The instance label at the centre of each output pixel."""
    h, w = instances.shape
    h, w = h - h % 16, w - w % 16
    return instances[scale // 2:h:scale, scale // 2:w:scale]


def targets(instances: np.ndarray, scale: int = SCALE_OUT) -> np.ndarray:
    """(2, H/scale, W/scale) float32 targets from a full-resolution instance map: object, core
    depth (the network's are at ``SCALE_OUT``)."""
    from scipy import ndimage

    lab = sampled(instances, scale)
    out = np.zeros((2,) + lab.shape, np.float32)
    out[0] = lab > 0
    # a pixel's distance to the nearest pixel of another label (its own instance's border)
    edge = np.zeros(lab.shape, bool)
    edge[:, 1:] |= lab[:, 1:] != lab[:, :-1]
    edge[:, :-1] |= lab[:, 1:] != lab[:, :-1]
    edge[1:] |= lab[1:] != lab[:-1]
    edge[:-1] |= lab[1:] != lab[:-1]
    dist = ndimage.distance_transform_edt(~edge) + 1.0
    dist[lab == 0] = 0.0
    if lab.max() > 0:
        peak = ndimage.maximum(dist, lab, index=np.arange(lab.max() + 1))
        peak = np.asarray(peak, dtype=np.float64)
        out[1] = np.where(lab > 0, dist / np.maximum(peak[lab], 1.0), 0.0)
    return out


def class_targets(instances: np.ndarray, classes: np.ndarray, scale: int = SCALE_OUT
                  ) -> np.ndarray:
    """(H/scale, W/scale) uint8: 1 + the class index of the item at each output pixel (the
    class of instance k is ``classes[k - 1]``), 0 off the items."""
    table = np.concatenate([[0], np.asarray(classes, np.int64) + 1]).astype(np.uint8)
    return table[sampled(instances, scale)]


def centre_offsets(instances: np.ndarray, scale: int = SCALE_OUT) -> np.ndarray:
    """(2, H/scale, W/scale) float32: from each object pixel to the centroid of its instance's
    visible pixels (rows, columns; output pixels), 0 off the objects. Every piece of an item
    that something in front cuts apart points at the same place: its vote for the item."""
    lab = sampled(instances, scale)
    n = int(lab.max())
    rows, cols = np.mgrid[:lab.shape[0], :lab.shape[1]].astype(np.float64)
    count = np.maximum(np.bincount(lab.ravel(), minlength=n + 1), 1)
    out = np.zeros((2,) + lab.shape, np.float32)
    for axis, at in enumerate((rows, cols)):
        centre = np.bincount(lab.ravel(), at.ravel(), minlength=n + 1) / count
        out[axis] = np.where(lab > 0, centre[lab] - at, 0.0)
    return out


# --- from the network's maps to instances --------------------------------------------------

@dataclass
class Segmentation:
    instances: np.ndarray  # (H, W) int32, 0 background, k > 0 the k-th found instance
    count: int
    # the network's votes (``Maps.votes``: output pixels, at ``scale``), when it gives them
    votes: np.ndarray | None = None
    scale: int = SCALE_OUT


def instances_from_maps(obj: np.ndarray, core: np.ndarray, shape: tuple[int, int],
                        obj_full: np.ndarray, scale: int = SCALE_OUT,
                        min_core: int | None = None, votes: np.ndarray | None = None,
                        join: float | None = None,
                        classes: np.ndarray | None = None) -> Segmentation:
    """Connected cores, each object pixel joined to the nearest core of its own connected
    object region (a region with no core is one instance of its own), at the maps'
    resolution; with ``votes`` (``centre_offsets``' maps), instances whose pixels vote for
    centres less than ``join`` output pixels apart are one. With ``classes`` (the class maps'
    probabilities, (K, h, w)) the regions are those of one class (``label_by_class``) and
    votes join only instances of a like class (``like_classes``). Then carried to ``shape``
    and cut by ``obj_full``, the full-resolution object map. ``min_core`` and ``join`` are in
    output pixels; by default ``DECODING``'s for ``scale`` (``MIN_CORE`` without votes)."""
    rule = decoding(scale)
    if min_core is None:
        min_core = round(MIN_CORE / scale ** 2) if votes is None else rule.min_core
    if classes is None:
        low, count = label_maps(obj, core, min_core, rule.min_region)
    else:
        low, count = label_by_class(obj, core, classes, min_core, rule.min_region)
    if votes is not None:
        same = None if classes is None else like_classes(low, count, classes)
        low, count = join_by_votes(low, count, votes, core, rule.join if join is None else join,
                                   same)
    return Segmentation(to_full(low, shape, obj_full, scale), count)


def like_classes(low: np.ndarray, count: int, classes: np.ndarray) -> np.ndarray:
    """(count, count) bool: whether two instances' mean class vectors have a cosine over
    ``CLASS_SAME``."""
    from scipy import ndimage

    if count == 0:
        return np.zeros((0, 0), bool)
    index = np.arange(1, count + 1)
    mean = np.stack([ndimage.mean(c, low, index) for c in classes], axis=1)
    unit = mean / np.maximum(np.linalg.norm(mean, axis=1, keepdims=True), 1e-9)
    return unit @ unit.T > CLASS_SAME


def join_by_votes(low: np.ndarray, count: int, votes: np.ndarray, core: np.ndarray,
                  join: float = DECODING[SCALE_OUT].join,
                  same: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Instances (labels 1..count) whose pixels' votes (pixel plus offset, the median over
    each instance) lie less than ``join`` output pixels apart are one instance: the pieces
    of an item cut apart by another in front of it, and the fragments of one whose core
    broke in two. Not when the centre they vote for is in the core of one of the two and the
    other is more than a ``FRAGMENT`` of it: a can in front of the middle of a box, whose
    pieces vote for the can's centre; a box lying centred on a larger one, whose visible
    ring votes for the middle of the box on top. With ``same`` ((count, count) bool), only
    the pairs it allows. Labels renumbered 1..n."""
    from scipy import ndimage
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    if count < 2:
        return low, count
    rows, cols = np.mgrid[:low.shape[0], :low.shape[1]]
    index = np.arange(1, count + 1)
    at = np.stack([ndimage.median(rows + votes[0], low, index),
                   ndimage.median(cols + votes[1], low, index)], axis=1)
    close = np.linalg.norm(at[:, None] - at[None], axis=2) < join
    if same is not None:
        close &= same
    sizes = np.bincount(low.ravel(), minlength=count + 1)[1:]
    for a, b in zip(*np.nonzero(np.triu(close, 1))):
        r, c = np.round((at[a] + at[b]) / 2).astype(int)
        inside = 0 <= r < low.shape[0] and 0 <= c < low.shape[1]
        if inside and low[r, c] in (a + 1, b + 1) and core[r, c] > CORE:
            held = low[r, c] - 1  # votes for its own core: an item by itself
            other = a if held == b else b
            if sizes[other] >= FRAGMENT * sizes[held]:  # too big to be a fragment of it
                close[a, b] = close[b, a] = False
    _, group = connected_components(csr_matrix(close), directed=False)
    relabel = np.concatenate([[0], group + 1]).astype(np.int32)
    return relabel[low], int(group.max()) + 1


def label_maps(obj: np.ndarray, core: np.ndarray, min_core: int,
               min_region: int = DECODING[SCALE_OUT].min_region) -> tuple[np.ndarray, int]:
    """The instances at the maps' resolution (``instances_from_maps``): labels 1..count."""
    from scipy import ndimage

    fg = obj > OBJECT
    regions, _ = ndimage.label(fg)
    seeds = _cores(fg, core, min_core)
    low = np.zeros(obj.shape, np.int32)
    count = 0
    for r, box in enumerate(ndimage.find_objects(regions), 1):
        mine = regions[box] == r
        inside = np.where(mine, seeds[box], 0)
        cores = np.unique(inside[inside > 0])
        if len(cores) == 0 and mine.sum() < min_region:
            continue  # a speck of object with no core: noise
        count = _share_out(low, box, mine, inside, cores, count)
    return low, count


def _cores(fg: np.ndarray, core: np.ndarray, min_core: int) -> np.ndarray:
    """The connected cores (``CORE`` and above) of at least ``min_core`` pixels, labelled."""
    from scipy import ndimage

    seeds, n = ndimage.label(fg & (core > CORE))
    sizes = np.bincount(seeds.ravel(), minlength=n + 1)
    seeds[(sizes < min_core)[seeds]] = 0
    return seeds


def _share_out(low: np.ndarray, box: tuple[slice, slice], mine: np.ndarray,
               inside: np.ndarray, cores: np.ndarray, count: int) -> int:
    """A region (``mine`` within ``box``) labelled in ``low``: every pixel joins its nearest
    core of ``cores`` (the core labels ``inside`` it), the instances numbered from
    ``count + 1``; with one core or none the region is one instance. The new count."""
    from scipy import ndimage

    if len(cores) <= 1:
        low[box][mine] = count + 1
        return count + 1
    remap = np.zeros(int(cores.max()) + 1, np.int32)
    remap[cores] = np.arange(count + 1, count + 1 + len(cores))
    _, (iy, ix) = ndimage.distance_transform_edt(inside == 0, return_indices=True)
    low[box][mine] = remap[inside[iy, ix]][mine]
    return count + len(cores)


def label_by_class(obj: np.ndarray, core: np.ndarray, classes: np.ndarray, min_core: int,
                   min_region: int = DECODING[SCALE_OUT].min_region) -> tuple[np.ndarray, int]:
    """``label_maps`` over the regions of one class: the object pixels whose top class is
    sure (``CLASS_SURE``) fall into connected regions of one class each, and the cores
    inside a region share it out; a coreless region of a class sure on average
    (``CLASS_REGION_SURE``) is an instance of its own. So the strip of an item under another
    of a different class is found even where the core map runs over it. The object pixels
    left (unsure, or in a small or unsure coreless region) join the nearest instance of
    their object region; an object region with none is one when large enough, as in
    ``label_maps``."""
    from scipy import ndimage

    top, sure = classes.argmax(0), classes.max(0)
    fg = obj > OBJECT
    seeds = _cores(fg, core, min_core)
    low = np.zeros(obj.shape, np.int32)
    count = 0
    for k in range(len(classes)):
        regions, _ = ndimage.label(fg & (top == k) & (sure >= CLASS_SURE))
        for r, box in enumerate(ndimage.find_objects(regions), 1):
            mine = regions[box] == r
            inside = np.where(mine, seeds[box], 0)
            cores = np.unique(inside[inside > 0])
            if len(cores) == 0 and (mine.sum() < min_region
                                    or sure[box][mine].mean() < CLASS_REGION_SURE):
                continue  # left to the nearest instance, below
            count = _share_out(low, box, mine, inside, cores, count)
    regions, _ = ndimage.label(fg)
    left = fg & (low == 0)
    if left.any() and count:
        _, (iy, ix) = ndimage.distance_transform_edt(low == 0, return_indices=True)
        near = left & (regions[iy, ix] == regions)
        low[near] = low[iy[near], ix[near]]
    rest, m = ndimage.label(fg & (low == 0))
    for j in np.nonzero(np.bincount(rest.ravel(), minlength=m + 1)[1:] >= min_region)[0] + 1:
        count += 1
        low[rest == j] = count
    return low, count


def to_full(low: np.ndarray, shape: tuple[int, int], obj_full: np.ndarray,
            scale: int = SCALE_OUT) -> np.ndarray:
    """Labels at the maps' resolution carried to ``shape``, cut by the full-resolution
    object map."""
    h, w = shape
    rows = np.minimum(np.arange(h) // scale, low.shape[0] - 1)
    cols = np.minimum(np.arange(w) // scale, low.shape[1] - 1)
    return (low[rows][:, cols] * obj_full).astype(np.int32)


class Segmenter:
    """A trained SegNet in eval mode. With ``mirror`` (the default) it also looks at the
    image mirrored left to right and averages the two answers' logits (test-time
    augmentation: on the validation renders F1 0.876 -> 0.886 with depth, 0.833 -> 0.850
    without). With ``bf16`` the network runs in bfloat16 autocast: by default where the CPU
    has it natively and the weights were trained so (``meta["seg_precision"]``; weights
    that do not say were), so a network runs in the precision it was trained in. Either
    way little moves: on the 120 validation renders the core map by at most 0.02, F1 by
    under 0.001."""

    def __init__(self, net: SegNet, meta: dict | None = None, mirror: bool = True,
                 bf16: bool | None = None):
        self.net, self.meta, self.mirror = net.eval(), dict(meta or {}), mirror
        self.bf16 = native_bf16() and trained_precision(self.meta) == BF16 \
            if bf16 is None else bf16
        self.fast = for_inference(self.net)
        if self.bf16:
            self.fast = self.fast.to(memory_format=torch.channels_last)

    @torch.no_grad()
    def logits(self, rgb: np.ndarray, height: np.ndarray | None) -> torch.Tensor:
        """The network's (1, outputs, H/s, W/s) logits for the image's area that is a
        multiple of 16 pixels, averaged with the mirror image's. One image runs on one
        thread (faster than two on a shared machine)."""
        x = torch.from_numpy(net_input(rgb, height, self.net.inputs))[None]
        layout = torch.channels_last if self.bf16 else torch.contiguous_format
        threads = torch.get_num_threads()
        torch.set_num_threads(1)
        try:
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=self.bf16):
                out = self.fast(x.contiguous(memory_format=layout)).float()
                if self.mirror:  # one pass each: faster here than a batch of two
                    mirrored = self.fast(x.flip(3).contiguous(memory_format=layout)).float().flip(3)
                    if self.net.outputs >= 4:  # weights from before the votes have 2 outputs
                        mirrored[:, 3].neg_()  # a vote to the left, seen mirrored
                    out = (out + mirrored) / 2
        finally:
            torch.set_num_threads(threads)
        return out

    def maps(self, rgb: np.ndarray, height: np.ndarray | None) -> "Maps":
        """Object and core probabilities, the votes and the class maps' probabilities (for
        a network that has them) at the network's output scale, and the object map at full
        resolution (bilinear)."""
        return maps_from_logits(self.logits(rgb, height), rgb.shape[:2], self.net.scale)

    def segment(self, rgb: np.ndarray, height: np.ndarray | None) -> Segmentation:
        return decode(self.maps(rgb, height), rgb.shape[:2])


def decode(m: "Maps", shape: tuple[int, int]) -> Segmentation:
    """The instances of an image of ``shape`` from its maps (``instances_from_maps``), with
    the votes."""
    found = instances_from_maps(m.obj, m.core, shape, m.obj_full, m.scale, votes=m.votes,
                                classes=m.classes)
    return Segmentation(found.instances, found.count, m.votes, m.scale)


def maps_from_logits(out: torch.Tensor, shape: tuple[int, int], scale: int) -> "Maps":
    """``Maps`` from a network's (1, outputs, h, w) logits over an image of ``shape``:
    object and core probabilities, the votes (with 4 outputs or more) in output pixels, the
    class maps' probabilities (beyond 4), and the object map carried to full resolution
    (bilinear; False on the rows and columns past a multiple of 16)."""
    prob = torch.sigmoid(out[:, :2])
    h, w = shape
    hc, wc = h - h % 16, w - w % 16
    full = nn.functional.interpolate(out[:, :1], size=(hc, wc), mode="bilinear",
                                     align_corners=False)
    obj_full = np.zeros((h, w), bool)
    obj_full[:hc, :wc] = (full[0, 0] > 0).numpy()
    outputs = out.shape[1]
    votes = (out[0, 2:4] * vote_norm(scale)).numpy() if outputs >= 4 else None
    classes = torch.softmax(out[0, 4:], 0).numpy() if outputs > 4 else None
    return Maps(prob[0, 0].numpy(), prob[0, 1].numpy(), obj_full, votes, scale, classes)


class Maps(NamedTuple):
    obj: np.ndarray  # (H/s, W/s) probability of an object, s the output scale
    core: np.ndarray  # (H/s, W/s) core depth, 0 .. 1
    obj_full: np.ndarray  # (H, W) bool, the object map at full resolution
    votes: np.ndarray | None  # (2, H/s, W/s) offsets to the centre, output pixels; or None
    scale: int  # image pixels per output pixel
    classes: np.ndarray | None = None  # (K, H/s, W/s) class probabilities of the item there
