"""The detector from the far side of the table, against the home side, on the same scenes.

The networks are trained on views jittered about the home stance's head camera only, but the
loop's camera moves with the robot, which also stands at the far side. Each scene is rendered
twice from one jittered camera: as drawn, and turned half round the table's centre (eye and
target mirrored through it; the robot's body stays at home, so it is seen across the table).
Both are scored with depth, as ``bench/detector_accuracy.py`` scores them.

    python bench/detector_far_side.py --scenes 100 --start 200
"""

from __future__ import annotations

import argparse
import json

KEYS = ("detection_f1", "detection_precision", "detection_recall", "top1_accuracy",
        "ece_top1", "supports_right", "true_instances")


def turned(jittered):
    """``jittered`` (a function rng -> CameraPose) with each pose turned by pi about the
    table's centre."""
    from lesample.detector import camera
    from lesample.sim import layout

    cx, cy = layout.TABLE_CENTER

    def mirror(p):
        return 2 * cx - p[0], 2 * cy - p[1], p[2]

    def pose(rng):
        cam = jittered(rng)
        return camera.CameraPose(mirror(cam.eye), mirror(cam.target), cam.fov, cam.size)

    return pose


def main() -> None:
    from lesample.cli import count

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=count(1), default=100)
    ap.add_argument("--start", type=count(0), default=200, help="first scene of the stream")
    ap.add_argument("--split", choices=("val", "test"), default="val", help="seed stream")
    ap.add_argument("--seed", type=count(0), default=0)
    args = ap.parse_args()

    from lesample.detector.data import jittered_camera
    from lesample.detector.scenes import scenes
    from lesample.detector.evaluate import evaluate_renders
    from lesample.detector.model import ImageDetector

    detector = ImageDetector()
    for side, pose in (("home", jittered_camera), ("far", turned(jittered_camera))):
        rendered = scenes(args.split, args.scenes, args.seed, start=args.start, pose=pose)
        found = evaluate_renders(detector, rendered)
        print(f"{side}: {json.dumps({k: found[k] for k in KEYS})}", flush=True)


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
