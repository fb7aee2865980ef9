"""BiRRT (OMPL RRTConnect) planning time per arm motion in the packing scene, with pybullet
collision checking: the motions a pick and a place need (home to above an item, above an
item to above a box slot with the item held, back home), for both arms. Target: median
under 20 ms.

Run:  python bench/motion.py [--scene s1] [--seed 0]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from lesample.core.scene import load_scene
from lesample.sim import layout
from lesample.sim.motion import birrt
from lesample.sim.pybullet_world import PybulletWorld


def goals(world: PybulletWorld, arm) -> list[np.ndarray]:
    """Joints above every item the arm reaches and above every box slot."""
    points = []
    for obj in world.bodies:
        position, _ = world.stage.pose(obj)
        points.append([position[0], position[1], world.stage.aabb(obj)[1][2]])
    points += [[x, y, layout.box_floor_z() + 0.06] for x, y in layout.slot_centers(4)]
    out = []
    for point in points:
        found = next(world.hands.configurations(arm, point), None)
        if found is not None and world.hands.checker(arm).valid(found[0][-1]):
            out.append(found[0][-1])
    world.hands.restore(arm)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="s1")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    world = PybulletWorld(load_scene(args.scene), seed=args.seed)
    times, failed = [], 0
    try:
        for arm in world.robot.arms.values():
            targets = goals(world, arm)
            legs = [(arm.home(), t) for t in targets] + [
                (a, b) for a, b in zip(targets, targets[1:])] + [(t, arm.home()) for t in targets]
            for start, goal in legs:
                tick = time.perf_counter()
                path = birrt(world.hands.checker(arm), start, goal)
                times.append(time.perf_counter() - tick)
                failed += path is None
            world.hands.restore(arm)
    finally:
        world.close()
    ms = sorted(1000 * t for t in times)
    print(f"BiRRT motions: {len(ms)} ({failed} without a path), scene {args.scene}")
    print(f"  median {statistics.median(ms):.1f} ms, p90 {ms[int(0.9 * (len(ms) - 1))]:.1f} ms, "
          f"max {ms[-1]:.1f} ms (target: median < 20 ms)")


if __name__ == "__main__":
    main()
