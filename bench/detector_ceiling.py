"""The segmenter's decoding given perfect maps: how far the instances could go if the network
were never wrong.

For each held-out scene (the ``test`` stream, as ``bench/detector_accuracy.py``) the object,
core and vote maps are made from the simulator's true instances (``segment.targets``,
``segment.centre_offsets``), at the network's output scale (1/2 of the image) and decoded by
the shipped ``segment.instances_from_maps``: connected cores, each object pixel to the
nearest core of its region, instances whose votes meet joined. For comparison: the same at
1/4 (the networks trained until 2026-12-15), the cores alone (the decoding before votes) at
1/4, 1/2 and full resolution, and the votes at full resolution. Scored as the detector
is (mask IoU 0.5 against every true instance of at least 46 visible pixels). What this
misses no training of the network can find: a sliver thinner than an output pixel has no
core of its own and joins its neighbour; without votes, an item seen as two pieces (a can
in front of a box) gives two instances.

    python bench/detector_ceiling.py --scenes 400 -o docs/perception/ceiling.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

# (output scale, fewest output pixels of a core, votes joined within this many output pixels
# or None): the shipped decoding (segment.DECODING at segnet.SCALE_OUT) first, then votes
# within 4 (the perfect votes' own best); the 1/4 decoding shipped until 2026-12-15 and its
# perfect votes' best (2); then cores alone: the same 160 image pixels of core at every
# scale, and a smaller core; and votes at full resolution
CONFIGS = ((2, 8, 10.0), (2, 8, 4.0), (4, 4, 5.0), (4, 4, 2.0), (4, 10, None), (4, 4, None),
           (2, 40, None), (2, 10, None), (1, 160, None), (1, 40, None), (1, 16, 8.0))


def perfect_maps(scene, scale: int) -> tuple[np.ndarray, np.ndarray]:
    """The object and core maps and the votes the network would give if never wrong."""
    from lesample.detector import segment

    inst = scene.frame.instances
    return segment.targets(inst, scale), segment.centre_offsets(inst, scale)


def decode_truth(scene, maps, scale: int, min_core: int, join: float | None) -> np.ndarray:
    from lesample.detector import segment
    from lesample.detector.model import _drop_small

    inst = scene.frame.instances
    h, w = inst.shape
    (obj, core), offsets = maps
    obj_full = np.zeros((h, w), bool)
    obj_full[:h - h % 16, :w - w % 16] = inst[:h - h % 16, :w - w % 16] > 0
    found = segment.instances_from_maps(obj, core, (h, w), obj_full, scale, min_core,
                                        offsets if join else None, join)
    return _drop_small(found.instances)


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=count(1), default=400, help="held-out scenes")
    parser.add_argument("--seed", type=int, default=0, help="seed of the test stream")
    parser.add_argument("-o", "--output", default=None, help="results JSON file")
    args = parser.parse_args()

    from lesample.detector import segment, segnet
    from lesample.fileio import check_output, write_text

    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        check_output(args.output)  # before the work, not after
    from lesample.detector.evaluate import _visible_truth
    from lesample.detector.metrics import Tally, mask_iou, match
    from lesample.detector.scenes import scenes

    rule = segment.DECODING[segnet.SCALE_OUT]
    shipped = (segnet.SCALE_OUT, rule.min_core, rule.join)

    tallies = {c: Tally(("item",)) for c in CONFIGS}
    tick = time.perf_counter()
    for scene in scenes("test", args.scenes, args.seed):
        truth, names = _visible_truth(scene)
        holders = set(scene.support.values())
        sizes = list(np.bincount(truth.ravel(), minlength=len(names) + 1)[1:])
        maps = {scale: perfect_maps(scene, scale) for scale in {c[0] for c in CONFIGS}}
        for config in CONFIGS:
            found = decode_truth(scene, maps[config[0]], *config)
            n = int(found.max())
            pairs = match(mask_iou(found, truth, n, len(names)))
            tallies[config].add(np.ones((n, 1)), [0] * len(names), pairs, sizes,
                                [name in holders for name in names])
    results = {"scenes": args.scenes, "seed": args.seed, "configs": []}
    for (scale, min_core, join), tally in tallies.items():
        s = tally.summary()
        row = {"output_scale": scale, "min_core_output_pixels": min_core, "votes_join": join,
               "shipped": (scale, min_core, join) == shipped,
               **{k: s[k] for k in ("true_instances", "found_instances", "detection_precision",
                                    "detection_recall", "detection_f1")},
               "recall_by_visible_pixels": s["recall_by_visible_pixels"],
               "recall_by_stacking": s["recall_by_stacking"]}
        results["configs"].append(row)
        small = ", ".join(f"{b['pixels_from']}+: {b['recall']}" for b in s["recall_by_visible_pixels"])
        under = s["recall_by_stacking"].get("under_another_item", {}).get("recall")
        votes = f", votes within {join}" if join else ""
        print(f"1/{scale}, core >= {min_core}{votes}: precision {row['detection_precision']}, "
              f"recall {row['detection_recall']}, F1 {row['detection_f1']}  (recall by pixels "
              f"{small}; under another item {under})", flush=True)
    results["wall_seconds"] = round(time.perf_counter() - tick, 1)
    if args.output:
        write_text(args.output, json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
