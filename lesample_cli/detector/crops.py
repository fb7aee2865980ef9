"""Instance crops for the classifier: a square patch around each instance mask, resized to
CROP x CROP, with the mask as a fourth channel, and three metric size features from depth.
Pixels of other instances and of the background are blacked out, so an item half hidden
under another is judged by what is seen of it, not by the item on top.

Pure numpy (no torch, no pybullet): the same code cuts training crops and inference crops.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lesample.detector.camera import Frame

CROP = 32  # pixels per side of the network's input
PAD = 0.15  # the square patch extends this fraction beyond the mask's bounding box
MIN_PIXELS_FRACTION = 1.5e-4  # an instance smaller than this share of the image is not seen
N_FEATURES = 3


@dataclass(frozen=True)
class Crop:
    name: str  # the instance's id
    patch: np.ndarray  # (CROP, CROP, 4) uint8: RGB and the instance mask (0 or 255)
    features: np.ndarray  # (N_FEATURES,) float32, metres
    pixels: int


def min_pixels(frame: Frame) -> int:
    return min_area(frame.instances.size)


def min_area(image_pixels: int) -> int:
    """The fewest pixels an instance has to be seen with, in an image of ``image_pixels``."""
    return max(8, int(MIN_PIXELS_FRACTION * image_pixels))


def _resize(patch: np.ndarray) -> np.ndarray:
    """Area-average ``patch`` (h, w, c) to CROP x CROP (nearest pick when it is smaller)."""
    h, w = patch.shape[:2]
    rows = np.minimum((np.arange(CROP * 4) * h) // (CROP * 4), h - 1)
    cols = np.minimum((np.arange(CROP * 4) * w) // (CROP * 4), w - 1)
    fine = patch[rows][:, cols].astype(np.float32)
    return fine.reshape(CROP, 4, CROP, 4, -1).mean(axis=(1, 3))


def _square(v: np.ndarray, u: np.ndarray) -> tuple[int, int, int, int]:
    cy, cx = (v.min() + v.max()) / 2, (u.min() + u.max()) / 2
    half = max(v.max() - v.min(), u.max() - u.min(), 4) * (0.5 + PAD)
    return int(cy - half), int(cy + half) + 1, int(cx - half), int(cx + half) + 1


def _padded(image: np.ndarray, top: int, bottom: int, left: int, right: int) -> np.ndarray:
    """image[top:bottom, left:right], zero outside the image."""
    h, w = image.shape[:2]
    out = np.zeros((bottom - top, right - left) + image.shape[2:], dtype=image.dtype)
    t, b, l, r = max(top, 0), min(bottom, h), max(left, 0), min(right, w)
    out[t - top:b - top, l - left:r - left] = image[t:b, l:r]
    return out


def features(frame: Frame, v: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Metric size of what is seen: bounding-box width and height, and sqrt of the area,
    each converted from pixels to metres at the instance's median depth."""
    metres_per_pixel = float(np.median(frame.depth[v, u])) / frame.K[0, 0]
    return np.array([(u.max() - u.min() + 1), (v.max() - v.min() + 1), np.sqrt(len(v))],
                    dtype=np.float32) * metres_per_pixel


def crop_instance(frame: Frame, k: int) -> Crop | None:
    """The crop of instance ``k``, or None when too little of it is visible."""
    v, u = frame.pixels(k)
    if len(v) < min_pixels(frame):
        return None
    box = _square(v, u)
    mine = _padded(frame.instances, *box) == k
    rgb = _padded(frame.rgb, *box) * mine[..., None]  # only the instance's own pixels
    patch = _resize(np.concatenate([rgb, mine[..., None].astype(np.uint8) * 255], axis=2))
    return Crop(frame.names[k - 1], np.clip(patch + 0.5, 0, 255).astype(np.uint8),
                features(frame, v, u), len(v))


def crops(frame: Frame) -> list[Crop]:
    """Every visible instance's crop, in instance order."""
    out = (crop_instance(frame, k) for k in range(1, len(frame.names) + 1))
    return [c for c in out if c is not None]
