"""The trained detector on the shipped scenes as the loop first sees them (the head camera
over the physical world after settling): per scene, how many items it detects, its top-1
class accuracy, and whether each detected support matches the truth. It checks that the
shipped weights still perceive the 20-item scenes on their larger table and tote.

Run:  python bench/detector_scenes.py [--scenes s1,...,s10] [--weights W]
"""

from __future__ import annotations

import argparse

import numpy as np

from lesample.core.catalogue import default_catalogue
from lesample.core.scene import LARGE, SHIPPED, load_scene
from lesample.detector.model import ImageDetector
from lesample.sim.static_world import camera_world


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default=",".join(SHIPPED + LARGE))
    parser.add_argument("--weights", default=None,
                        help="the detector's weights file (default: the shipped ones)")
    args = parser.parse_args()
    catalogue = default_catalogue()
    detector = ImageDetector(catalogue, args.weights)
    totals = {}
    for name in args.scenes.split(","):
        scene = load_scene(name, catalogue)
        world = camera_world(scene, catalogue)
        try:
            found = detector.detect(world)
            truth = world.scene()
        finally:
            world.close()
        classes, graph = truth.classes, truth.graph
        top1 = [catalogue.names[int(np.argmax(d.confidences))] == classes.get(d.id) for d in found]
        support = [d.support == graph.support.get(d.id) for d in found]
        size = len(scene.items)
        t = totals.setdefault(size, [0, 0, 0, 0])
        t[0] += len(scene.items)
        t[1] += len(found)
        t[2] += sum(top1)
        t[3] += sum(support)
        print(f"{name}: {len(found)}/{len(scene.items)} detected, top-1 {sum(top1)}/{len(found)}, "
              f"support {sum(support)}/{len(found)}")
    for size, (n, seen, right, sup) in sorted(totals.items()):
        print(f"{size}-item scenes: {seen}/{n} detected, top-1 {100 * right / max(1, seen):.1f} %, "
              f"supports {100 * sup / max(1, seen):.1f} %")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
