"""Class-agnostic instance segmentation from pixels: RGB, and depth when there is depth.

A small plain-torch encoder-decoder (``SegNet``) looks at the full-resolution image, each
2 x 2 block of pixels folded into channels (space to depth), so that its layers run at half
resolution but see every pixel; it gives, at quarter resolution, two maps per pixel:
*object* (any grocery item, as opposed to table, tote, robot, distractors and sky) and *core* (how deep inside its own instance the
pixel lies: the distance to the instance's border divided by the instance's largest such
distance, so 1 at the centre of every instance, small or large). Instances are the connected
cores (``CORE`` and above); every object pixel then joins the nearest core of its own
connected object region (a learned split of touching objects, as in the deep watershed
transform of Bai and Urtasun, 2017), and a region with no core is an instance of its own.
The quarter-resolution labels are carried to full resolution and cut by the full-resolution
object map.

Depth, when given, enters as each pixel's height above the table plane, fitted by RANSAC on
the back-projected depth (camera frame, so no camera pose is needed), and a channel saying
that depth is present. Without depth both are zero: one network serves RGB-D and RGB, as it
is trained with the depth channels dropped from a share of its scenes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

IN_CHANNELS = 5  # R, G, B, height above the table (decimetres), depth present
FOLD = 2  # the network folds each FOLD x FOLD block of the image into channels
SCALE_OUT = 4  # image pixels per output pixel
INPUT = "full-fold2"  # the input's layout, recorded with the weights (was half-resolution)
# Chosen on the 120 validation renders with the weights of 2026-12-15 (third session): F1
# with depth / RGB alone 0.876 / 0.833 as before (MIN_CORE 4, no mirror), 0.886 / 0.850 with
# the mirror, 0.895 / 0.857 with MIN_CORE 10. A CORE of 0.40 with depth scored 0.902 there
# but merged stacked items of s1, s4 and s5 in the loop (Table I: 448 of 450, wasted actions
# doubled), so one CORE serves both.
CORE = 0.45  # a core pixel lies this deep inside its instance (0 border .. 1 centre)
OBJECT = 0.5
MIN_CORE = 10  # output pixels of a core
MIN_REGION = 4  # output pixels of an object region with no core that is an instance
HEIGHT_SCALE = 10.0  # metres -> decimetres
PLANE_TOL = 0.012  # metres: the tote's floor (8 mm up) counts as table, for the height map
MIN_PLANE_SHARE = 0.05  # the table holds at least this share of the seen area


def _conv(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return _bn_relu(nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False))


def _bn_relu(conv: nn.Conv2d) -> nn.Sequential:
    return nn.Sequential(conv, nn.BatchNorm2d(conv.out_channels), nn.ReLU(inplace=True))


def fold(x: torch.Tensor) -> torch.Tensor:
    """(N, C, H, W) -> (N, C * 4, H / 2, W / 2): each 2 x 2 block of pixels into channels, in
    ``pixel_unshuffle``'s order (channel c * 4 + 2 * row + column): what ``FoldedConv``'s
    weights are over."""
    n, c, h, w = x.shape
    return x.reshape(n, c, h // FOLD, FOLD, w // FOLD, FOLD).permute(0, 1, 3, 5, 2, 4) \
        .reshape(n, c * FOLD * FOLD, h // FOLD, w // FOLD)


class FoldedConv(nn.Conv2d):
    """A 3 x 3 stride-2 convolution over ``fold(x)``, computed on ``x`` itself as the equal
    6 x 6 stride-4 convolution (folded row 2i + a - 1 holds image rows 4i - 2 + 2a + dy), its
    weights rearranged on the fly: the same parameters and function without the fold's
    strided copy of the image, which took a quarter of a network pass and more of a training
    step."""

    def __init__(self, cin: int, cout: int):
        super().__init__(cin * FOLD ** 2, cout, 3, stride=2, padding=1, bias=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out, k = self.out_channels, FOLD
        weight = self.weight.reshape(out, -1, k, k, 3, 3).permute(0, 1, 4, 2, 5, 3) \
            .reshape(out, -1, 3 * k, 3 * k)  # (out, c, 2a + dy, 2b + dx)
        return nn.functional.conv2d(x, weight, self.bias, stride=2 * k, padding=k)


class SegNet(nn.Module):
    """Input (N, 5, H, W), the image at full resolution, H and W multiples of 16; output
    (N, 2, H/4, W/4) logits: object, core. Each 2 x 2 block of pixels is seen as 20 channels
    (``FoldedConv``: a 1-pixel seam between two items is still there, where an average would
    blur it), then an encoder to 1/16 of the image and a light top-down path back to 1/4
    (feature-pyramid style: the coarse features upsampled and added to a 1x1 projection of
    the finer ones)."""

    def __init__(self, width: int = 12):
        super().__init__()
        w = self.width = width
        self.stem = nn.Sequential(_bn_relu(FoldedConv(IN_CHANNELS, w)), _conv(w, w))  # 1/4
        self.down1 = nn.Sequential(_conv(w, 2 * w, 2), _conv(2 * w, 2 * w))  # 1/8
        self.down2 = nn.Sequential(_conv(2 * w, 4 * w, 2), _conv(4 * w, 4 * w))  # 1/16
        self.top2 = nn.Conv2d(4 * w, 2 * w, 1)
        self.fuse1 = _conv(2 * w, 2 * w)
        self.top1 = nn.Conv2d(2 * w, w, 1)
        self.fuse0 = _conv(w, w)
        self.head = nn.Conv2d(w, 2, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        up = nn.functional.interpolate
        s0 = self.stem(x)
        s1 = self.down1(s0)
        s2 = self.down2(s1)
        f1 = self.fuse1(s1 + up(self.top2(s2), scale_factor=2, mode="nearest"))
        f0 = self.fuse0(s0 + up(self.top1(f1), scale_factor=2, mode="nearest"))
        return self.head(f0)


def for_inference(net: SegNet) -> SegNet:
    """A copy of a trained ``net`` with each batch norm folded into its convolution: the
    same function, fewer passes over the activations."""
    from copy import deepcopy

    from torch.nn.utils.fusion import fuse_conv_bn_eval

    fast = deepcopy(net).eval()
    for block in fast.modules():
        if isinstance(block, nn.Sequential) and len(block) == 3 \
                and isinstance(block[1], nn.BatchNorm2d):
            block[0] = fuse_conv_bn_eval(block[0], block[1])
            block[1] = nn.Identity()
    return fast


# --- the network's input -------------------------------------------------------------------

def fit_table_plane(depth: np.ndarray, K: np.ndarray, rng: np.random.Generator | None = None,
                    iterations: int = 150) -> tuple[np.ndarray, float] | None:
    """The table plane ``n . p = d`` (camera frame, ``n`` pointing towards the camera) fitted
    by RANSAC to the back-projected depth: among the planes facing the camera from above, the
    one holding the largest metric area within ``PLANE_TOL`` (each point weighted by its depth
    squared, so the robot's own torso right under the camera does not win). None when no
    plane holds enough."""
    rng = rng or np.random.default_rng(0)
    pts = _camera_points(depth, K, step=8)
    if len(pts) < 100:
        return None
    area = pts[:, 2] ** 2  # a pixel sees an area growing with depth squared: score metric area
    trios = rng.integers(0, len(pts), size=(iterations, 3))
    first = pts[trios[:, 0]]
    n = np.cross(pts[trios[:, 1]] - first, pts[trios[:, 2]] - first)
    norm = np.linalg.norm(n, axis=1)
    ok = norm >= 1e-9
    n, first = n[ok] / norm[ok, None], first[ok]
    n[n[:, 1] > 0] *= -1  # camera y points down: the table's normal points up, to -y
    facing = n[:, 1] <= -0.3  # else a wall, not a table, seen from above
    n, first = n[facing], first[facing]
    if not len(n):
        return None
    d = np.einsum("ij,ij->i", n, first)
    scores = area @ (np.abs(pts @ n.T - d) < PLANE_TOL)  # every plane's area at once
    k = int(np.argmax(scores))
    if scores[k] < MIN_PLANE_SHARE * area.sum():
        return None
    n, d = n[k], float(d[k])
    inliers = pts[np.abs(pts @ n - d) < PLANE_TOL]
    centre = inliers.mean(axis=0)  # least-squares refinement on the inliers
    _, _, vt = np.linalg.svd(inliers - centre, full_matrices=False)
    n = vt[2] if vt[2][1] < 0 else -vt[2]
    return n, float(n @ centre)


def _camera_points(depth: np.ndarray, K: np.ndarray, step: int = 1) -> np.ndarray:
    h, w = depth.shape
    v, u = np.mgrid[0:h:step, 0:w:step]
    z = depth[::step, ::step]
    ok = np.isfinite(z) & (z > 0.05) & (z < 4.0)
    z, u, v = z[ok], u[ok], v[ok]
    return np.stack([(u + 0.5 - K[0, 2]) * z / K[0, 0], (v + 0.5 - K[1, 2]) * z / K[1, 1], z], 1)


def height_map(depth: np.ndarray, K: np.ndarray) -> np.ndarray | None:
    """Each pixel's height above the fitted table plane, metres (0 where depth is missing);
    None when no table plane is found."""
    plane = fit_table_plane(depth, K)
    if plane is None:
        return None
    n, d = plane
    h, w = depth.shape
    # n . (x, y, z) with x = (u - cx) z / fx, y = (v - cy) z / fy: z times a per-pixel factor
    cols = (n[0] * (np.arange(w, dtype=np.float32) + 0.5 - K[0, 2]) / K[0, 0]).astype(np.float32)
    rows = (n[1] * (np.arange(h, dtype=np.float32) + 0.5 - K[1, 2]) / K[1, 1]).astype(np.float32)
    z = depth.astype(np.float32)
    height = z * (rows[:, None] + cols[None, :] + np.float32(n[2])) - np.float32(d)
    ok = np.isfinite(z) & (z > 0.05) & (z < 4.0)
    return np.where(ok, height, np.float32(0.0))


def net_input(rgb: np.ndarray, height: np.ndarray | None) -> np.ndarray:
    """(5, H, W) float32 at full resolution: RGB in [-1, 1], height above the table
    (decimetres, clipped), depth present; cropped to a multiple of 16 pixels."""
    h, w = rgb.shape[:2]
    h, w = h - h % 16, w - w % 16
    out = np.zeros((IN_CHANNELS, h, w), np.float32)
    out[:3] = np.moveaxis(rgb[:h, :w], 2, 0).astype(np.float32) / 127.5 - 1.0
    if height is not None:
        out[3] = height_channel(height[:h, :w])
        out[4] = 1.0
    return out


def height_channel(height: np.ndarray) -> np.ndarray:
    """The network's height input: metres above the table in decimetres, clipped."""
    return np.clip(height * HEIGHT_SCALE, -0.5, 3.0)


# --- training targets ----------------------------------------------------------------------

def targets(instances: np.ndarray, scale: int = SCALE_OUT) -> np.ndarray:
    """(2, H/scale, W/scale) float32 targets from a full-resolution instance map: object, core
    depth (the network's are at ``SCALE_OUT``)."""
    from scipy import ndimage

    h, w = instances.shape
    h, w = h - h % 16, w - w % 16
    lab = instances[scale // 2:h:scale, scale // 2:w:scale]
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


# --- from the network's maps to instances --------------------------------------------------

@dataclass
class Segmentation:
    instances: np.ndarray  # (H, W) int32, 0 background, k > 0 the k-th found instance
    count: int


def instances_from_maps(obj: np.ndarray, core: np.ndarray, shape: tuple[int, int],
                        obj_full: np.ndarray, scale: int = SCALE_OUT,
                        min_core: int = MIN_CORE) -> Segmentation:
    """Connected cores, each object pixel joined to the nearest core of its own connected
    object region (a region with no core is one instance of its own), at the maps'
    resolution; then carried to ``shape`` and cut by ``obj_full``, the full-resolution
    object map."""
    from scipy import ndimage

    fg = obj > OBJECT
    regions, _ = ndimage.label(fg)
    seeds, n = ndimage.label(fg & (core > CORE))
    sizes = np.bincount(seeds.ravel(), minlength=n + 1)
    seeds[(sizes < min_core)[seeds]] = 0
    low = np.zeros(obj.shape, np.int32)
    count = 0
    for r, box in enumerate(ndimage.find_objects(regions), 1):
        mine = regions[box] == r
        inside = np.where(mine, seeds[box], 0)
        cores = np.unique(inside[inside > 0])
        if len(cores) == 0 and mine.sum() < MIN_REGION:
            continue  # a speck of object with no core: noise
        if len(cores) <= 1:  # one instance: the region (with its core, or none)
            count += 1
            low[box][mine] = count
            continue
        remap = np.zeros(int(cores.max()) + 1, np.int32)
        remap[cores] = np.arange(count + 1, count + 1 + len(cores))
        _, (iy, ix) = ndimage.distance_transform_edt(inside == 0, return_indices=True)
        low[box][mine] = remap[inside[iy, ix]][mine]
        count += len(cores)
    h, w = shape
    rows = np.minimum(np.arange(h) // scale, low.shape[0] - 1)
    cols = np.minimum(np.arange(w) // scale, low.shape[1] - 1)
    full = low[rows][:, cols] * obj_full
    return Segmentation(full.astype(np.int32), count)


def native_bf16() -> bool:
    """Whether this CPU does bfloat16 arithmetic natively (AMX or AVX512-BF16). There the
    segmenter trains, and runs, in bfloat16 autocast on channels-last tensors (a training
    step of 16 crops about 39 against 50 ms in float32 here, 2 threads). Elsewhere it uses
    float32, which gives other weights from the same seed."""
    cpu = torch.cpu
    return any(bool(getattr(cpu, probe, lambda: False)())
               for probe in ("_is_amx_tile_supported", "_is_avx512_bf16_supported"))


class Segmenter:
    """A trained SegNet in eval mode. With ``mirror`` (the default) it also looks at the
    image mirrored left to right and averages the two answers' logits (test-time
    augmentation: on the validation renders F1 0.876 -> 0.886 with depth, 0.833 -> 0.850
    without). With ``bf16`` (the default where ``native_bf16()``) the network runs in
    bfloat16 autocast, as it was trained: on the 120 validation renders the core map moves
    by at most 0.02 and F1 is the same to 0.001."""

    def __init__(self, net: SegNet, meta: dict | None = None, mirror: bool = True,
                 bf16: bool | None = None):
        self.net, self.meta, self.mirror = net.eval(), dict(meta or {}), mirror
        self.bf16 = native_bf16() if bf16 is None else bf16
        self.fast = for_inference(self.net)
        if self.bf16:
            self.fast = self.fast.to(memory_format=torch.channels_last)

    @torch.no_grad()
    def maps(self, rgb: np.ndarray, height: np.ndarray | None) -> tuple[np.ndarray, ...]:
        """Object and core probabilities at quarter resolution, and the object map at full
        resolution (bilinear), for the image's area that is a multiple of 16 pixels. One
        image runs on one thread (faster than two on a shared machine)."""
        x = torch.from_numpy(net_input(rgb, height))[None]
        layout = torch.channels_last if self.bf16 else torch.contiguous_format
        threads = torch.get_num_threads()
        torch.set_num_threads(1)
        try:
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=self.bf16):
                logits = self.fast(x.contiguous(memory_format=layout)).float()
                if self.mirror:  # one pass each: faster here than a batch of two
                    mirrored = x.flip(3).contiguous(memory_format=layout)
                    logits = (logits + self.fast(mirrored).float().flip(3)) / 2
        finally:
            torch.set_num_threads(threads)
        prob = torch.sigmoid(logits)
        h, w = rgb.shape[:2]
        hc, wc = h - h % 16, w - w % 16
        full = nn.functional.interpolate(logits[:, :1], size=(hc, wc), mode="bilinear",
                                         align_corners=False)
        obj_full = np.zeros((h, w), bool)
        obj_full[:hc, :wc] = (full[0, 0] > 0).numpy()
        return prob[0, 0].numpy(), prob[0, 1].numpy(), obj_full

    def segment(self, rgb: np.ndarray, height: np.ndarray | None) -> Segmentation:
        obj, core, obj_full = self.maps(rgb, height)
        return instances_from_maps(obj, core, rgb.shape[:2], obj_full)


# --- with depth: split an instance whose top faces stand at different heights --------------

# FLAT chosen on the 120 validation renders (F1 with depth 0.865 at 0.002, 0.871 at 0.003);
# MIN_FACE 100 with MIN_FACE_SHARE 0.04 scored 0.878 there but broke s5's towers in the loop.
FLAT = 0.003  # metres of height per pixel: below this a pixel is on a horizontal face
LEVEL_GAP = 0.02  # faces this far apart in height are tops of different objects
MIN_FACE = 60  # pixels of a face that counts ...
MIN_FACE_SHARE = 0.08  # ... and this share of its instance


def split_levels(instances: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Each instance whose horizontal faces (pixels where the height barely changes) form
    separate regions at clearly different heights is split, every pixel joining its nearest
    face: a box lying on another of its colour, which the network may see as one."""
    from scipy import ndimage

    gv = np.zeros_like(height)
    gu = np.zeros_like(height)
    gv[1:-1] = np.abs(height[2:] - height[:-2]) / 2
    gu[:, 1:-1] = np.abs(height[:, 2:] - height[:, :-2]) / 2
    flat = np.maximum(gv, gu) < FLAT
    out = instances.copy()
    next_label = int(instances.max()) + 1
    for k, box in enumerate(ndimage.find_objects(instances), 1):
        if box is None:
            continue
        mine = instances[box] == k
        faces, n = ndimage.label(mine & flat[box])
        if n < 2:
            continue
        sizes = np.bincount(faces.ravel())
        levels = [(float(np.median(height[box][faces == f])), f) for f in range(1, n + 1)
                  if sizes[f] >= max(MIN_FACE, MIN_FACE_SHARE * mine.sum())]
        groups = _height_groups(levels)
        if len(groups) < 2:
            continue
        seeds = np.zeros(mine.shape, np.int32)
        for g, members in enumerate(groups, 1):
            seeds[np.isin(faces, members)] = g
        _, (iy, ix) = ndimage.distance_transform_edt(seeds == 0, return_indices=True)
        nearest = seeds[iy, ix]
        region = out[box]
        for g in range(2, len(groups) + 1):
            region[mine & (nearest == g)] = next_label
            next_label += 1
    return out


def _height_groups(levels: list[tuple[float, int]]) -> list[list[int]]:
    groups: list[list[int]] = []
    last = None
    for h, f in sorted(levels):
        if last is None or h - last > LEVEL_GAP:
            groups.append([])
        groups[-1].append(f)
        last = h
    return groups
