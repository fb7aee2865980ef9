"""Test-time variants of the segmenter, scored on the validation renders: the image enlarged
before the look (``--zoom``), and the maps of several trainings averaged (``--ensemble``).

Both ask whether the lower items of stacks, the segmenter's one failure, are a matter of
how it looks rather than of what it learnt: a closer look gives a strip under the item on
top more output pixels, and an ensemble averages out what one training got wrong by chance.
The classifier and geometry are those of ``--weights`` (default: the shipped ones).

Run:  python bench/detector_variants.py [--scenes 120] [--zoom 1,1.25]
                                        [--ensemble shipped,W1,shipped+W1]
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np


class Zoomed:
    """A segmenter that looks at the image (and height) enlarged by ``factor``, its
    instances carried back to the image's own pixels."""

    def __init__(self, segmenter, factor: float):
        self.segmenter, self.factor = segmenter, factor

    def segment(self, rgb: np.ndarray, height: np.ndarray | None):
        import torch

        from lesample.detector.segment import Segmentation

        if self.factor == 1:
            return self.segmenter.segment(rgb, height)
        h, w = rgb.shape[:2]
        size = (int(round(h * self.factor / 16)) * 16, int(round(w * self.factor / 16)) * 16)
        image = torch.from_numpy(rgb).permute(2, 0, 1)[None].float()
        big = torch.nn.functional.interpolate(image, size=size, mode="bilinear", align_corners=False)
        big_rgb = big[0].permute(1, 2, 0).round().clamp(0, 255).byte().numpy()
        # the height by nearest neighbour, so that its steps stay one pixel wide
        big_height = None if height is None else _resampled(height, size)
        found = self.segmenter.segment(big_rgb, big_height)
        return Segmentation(_resampled(found.instances, (h, w)), found.count)


class Averaged:
    """The decoding of the mean of several segmenters' logits (each with its mirror)."""

    def __init__(self, segmenters: list):
        self.segmenters = segmenters
        scales = {s.net.scale for s in segmenters}
        if len(scales) != 1:
            raise SystemExit(f"segmenters of different output scales {sorted(scales)}")
        self.scale = scales.pop()

    def segment(self, rgb: np.ndarray, height: np.ndarray | None):
        from lesample.detector.segment import decode, maps_from_logits

        mean = sum(s.logits(rgb, height) for s in self.segmenters) / len(self.segmenters)
        return decode(maps_from_logits(mean, rgb.shape[:2], self.scale), rgb.shape[:2])


def _resampled(a: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """``a`` carried to ``size`` by nearest neighbour (pixel centres)."""
    rows = np.minimum(((np.arange(size[0]) + 0.5) * a.shape[0] / size[0]).astype(int), a.shape[0] - 1)
    cols = np.minimum(((np.arange(size[1]) + 0.5) * a.shape[1] / size[1]).astype(int), a.shape[1] - 1)
    return a[rows][:, cols]


def score(detector, scenes: list) -> dict:
    from lesample.detector.evaluate import score_render
    from lesample.detector.metrics import Tally

    out = {}
    for mode, depth in (("rgb-d", True), ("rgb", False)):
        tally, times = Tally(detector.catalogue.names), []
        for scene in scenes:
            score_render(detector, scene, tally, depth, times)
        s = tally.summary()
        out[mode] = {"f1": s["detection_f1"], "precision": s["detection_precision"],
                     "recall": s["detection_recall"],
                     "lower_items": s["recall_by_stacking"]["under_another_item"]["recall"],
                     "top1": s["top1_accuracy"], "supports": s["supports_right"],
                     "ms_median": round(float(np.median(times)), 1)}
    return out


def factors(text: str) -> list[float]:
    """An argparse type: comma-separated enlargements, each a finite number above 0."""
    try:
        out = [float(z) for z in text.split(",") if z]
    except ValueError:
        out = []
    if not out or not all(math.isfinite(z) and z > 0 for z in out):
        raise argparse.ArgumentTypeError(
            f"expected finite numbers above 0, comma-separated, got {text!r}")
    return out


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", default=None, help="classifier's weights (default: shipped)")
    parser.add_argument("--scenes", type=count(1), default=120, help="validation scenes")
    parser.add_argument("--zoom", type=factors, default=[],
                        help="enlargements to try, comma-separated (1 is the plain look)")
    parser.add_argument("--ensemble", default="",
                        help="segmenters to average, comma-separated sets of weights files "
                             "joined by '+' ('shipped' for the shipped weights)")
    args = parser.parse_args()

    import torch

    from lesample.detector.model import ImageDetector
    from lesample.detector.net import load_classifier
    from lesample.detector.scenes import scenes

    torch.set_num_threads(2)
    detector = ImageDetector(weights=args.weights)
    own = detector.segmenter
    variants = {f"zoom {z}": Zoomed(own, z) for z in args.zoom}
    for members in filter(None, args.ensemble.split(",")):
        variants[members] = Averaged([own if m == "shipped" and args.weights is None
                                      else load_classifier(None if m == "shipped" else m).segmenter
                                      for m in members.split("+")])
    if not variants:
        variants["plain"] = own
    validation = list(scenes("val", args.scenes, 0))
    for label, segmenter in variants.items():
        detector.segmenter = segmenter
        print(json.dumps({"variant": label, **score(detector, validation)}), flush=True)


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
