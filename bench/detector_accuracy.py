"""The whole detector (segmenter, classifier, geometry) on renders it was never trained on.

Test scenes come from the ``test`` seed stream of ``lesample.detector.data`` (disjoint from
the training and validation streams), randomised as the training renders are. Each scene is
scored twice, from RGB-D and from RGB alone: instance detection (precision, recall, F1 at mask
IoU 0.5), top-1 accuracy of the matched instances, ECE of their top-1 confidence (15 bins),
supports right, and the milliseconds per 640 x 480 scene of finding, classifying and placing
(the frame given; rendering not counted). A second set of dense scenes (``--dense-items``)
reports the same at the most items the table takes.

    python bench/detector_accuracy.py --scenes 400 --dense-scenes 50 -o docs/perception
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

MODES = {"rgb-d": True, "rgb": False}


def run(detector, split_scenes, label: str) -> dict:
    from lesample.detector.evaluate import _timing, score_render
    from lesample.detector.metrics import Tally

    tallies = {m: Tally(detector.catalogue.names) for m in MODES}
    times = {m: [] for m in MODES}
    items = []
    for scene in split_scenes:
        items.append(len(scene.classes))
        for mode, depth in MODES.items():
            score_render(detector, scene, tallies[mode], depth, times[mode])
    out = {}
    for mode in MODES:
        out[mode] = {**tallies[mode].summary(), **_timing(times[mode])}
        out[mode]["items_per_scene_mean"] = round(sum(items) / max(len(items), 1), 2)
        out[mode]["items_per_scene_max"] = max(items, default=0)
    print(f"{label}: " + json.dumps({m: _headline(out[m]) for m in MODES}), flush=True)
    return out


def _headline(s: dict) -> dict:
    keys = ("true_instances", "detection_precision", "detection_recall", "detection_f1",
            "top1_accuracy", "ece_top1", "supports_right", "supports_right_when_support_found",
            "ms_per_image_median", "ms_per_image_p90", "items_per_scene_mean")
    apart = s.get("detection_lower_items_apart") or {}
    return {**{k: s.get(k) for k in keys}, "f1_lower_items_apart": apart.get("f1")}


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", default=None, help="weights file (default: shipped)")
    parser.add_argument("--scenes", type=count(1), default=400, help="test scenes (3 to 12 items)")
    parser.add_argument("--dense-scenes", type=int, default=50, help="dense test scenes")
    parser.add_argument("--dense-items", type=int, default=20, help="items asked of a dense scene")
    parser.add_argument("--seed", type=int, default=0, help="seed of the test stream")
    parser.add_argument("--threads", type=int, default=2, help="torch threads")
    parser.add_argument("-o", "--output", default="docs/perception",
                        help="folder for results.json and the plots")
    args = parser.parse_args()

    import torch

    from lesample.detector.metrics import draw_confusion, draw_reliability
    from lesample.detector.model import ImageDetector
    from lesample.detector.scenes import scenes
    from lesample.fileio import write_files

    torch.set_num_threads(args.threads)
    detector = ImageDetector(weights=args.weights)
    tick = time.perf_counter()
    results = {"weights": args.weights or "shipped", "seed": args.seed,
               "train_meta": detector.classifier.meta,
               "held_out": run(detector, scenes("test", args.scenes, args.seed), "held-out")}
    if args.dense_scenes:
        # dense scenes: indices after the held-out ones, so no scene is scored twice
        dense = scenes("test", args.dense_scenes, args.seed, start=args.scenes,
                       items=(args.dense_items, args.dense_items + 1))
        results["dense"] = run(detector, dense, "dense")
    results["wall_seconds"] = round(time.perf_counter() - tick, 1)
    out = Path(args.output)
    figures = {}
    for mode in MODES:
        figures[out / f"reliability_{mode}.png"] = draw_reliability(results["held_out"][mode], mode)
        figures[out / f"confusion_{mode}.png"] = draw_confusion(results["held_out"][mode])
    write_files({**figures, out / "results.json": json.dumps(results, indent=2) + "\n"})


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
