"""BiRRT (OMPL RRTConnect) planning time per arm motion in the packing scenes, with pybullet
collision checking: the motions a pick and a place need (home to above an item, above an
item to above a box slot, back home), for both arms, from the home stance, over the
scenes given; the distribution per scene size (8-item s1 ... s5, 20-item s6 ... s10).
Target: median under 20 ms at 20 items.

Run:  python bench/motion.py [--scenes s1,s2,...] [--seed 0]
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
    stage = world.stage
    points += [[x, y, layout.box_floor_z() + 0.06]
               for x, y in layout.slot_centers(stage.box_slots, stage.box_xy)]
    out = []
    for point in points:
        found = next(world.hands.configurations(arm, point), None)
        if found is not None and world.hands.checker(arm).valid(found[0][-1]):
            out.append(found[0][-1])
    world.hands.restore(arm)
    return out


def motion_times(scene: str, seed: int) -> tuple[list[float], int, int]:
    """Each motion's planning time, how many found no path, and how many were straight (the
    segment itself free: no RRTConnect search)."""
    world = PybulletWorld(load_scene(scene), seed=seed)
    times, failed, straight = [], 0, 0
    try:
        for arm in world.robot.arms.values():
            targets = goals(world, arm)
            legs = [(arm.home(), t) for t in targets] + [
                (a, b) for a, b in zip(targets, targets[1:])] + [(t, arm.home()) for t in targets]
            checker = world.hands.checker(arm)
            for start, goal in legs:
                straight += checker.edge_valid(start, goal)
                checker.valid(start)
                tick = time.perf_counter()
                path = birrt(checker, start, goal)
                times.append(time.perf_counter() - tick)
                failed += path is None
            world.hands.restore(arm)
    finally:
        world.close()
    return times, failed, straight


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="s1,s2,s3,s4,s5,s6,s7,s8,s9,s10")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    by_size: dict[int, list[float]] = {}
    for scene in args.scenes.split(","):
        times, failed, straight = motion_times(scene, args.seed)
        ms = sorted(1000 * t for t in times)
        by_size.setdefault(len(load_scene(scene).items), []).extend(ms)
        print(f"{scene}: {len(ms)} motions ({failed} without a path, {straight} straight), median "
              f"{statistics.median(ms):.1f} ms, p90 {ms[int(0.9 * (len(ms) - 1))]:.1f} ms, "
              f"max {ms[-1]:.1f} ms")
    for size, ms in sorted(by_size.items()):
        ms.sort()
        q = [ms[int(f * (len(ms) - 1))] for f in (0.1, 0.25, 0.5, 0.75, 0.9)]
        print(f"{size} items: {len(ms)} motions; p10 {q[0]:.1f}, p25 {q[1]:.1f}, median "
              f"{q[2]:.1f}, p75 {q[3]:.1f}, p90 {q[4]:.1f}, max {ms[-1]:.1f} ms "
              f"(target: median <= 20 ms at 20 items)")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
