"""A full physical LESAMPLE episode, headless: a simulated Digit packs the 8 groceries of a
scene in pybullet (BiRRT arm motions, suction grasps), timed on the wall clock, with the
simulated robot time per action beside the paper's 11.5 s per action (Table I, LESAMPLE,
which includes its planning). Target: under 30 s of wall time.

Run:  python bench/physical_episode.py [--scene s1] [--entropy 0.3] [--runs 3] [--timeout 120]
"""

from __future__ import annotations

import argparse
import statistics

from lesample.loop.runner import EpisodeConfig, run_episode

PAPER_TIME_PER_ACTION = 11.5  # s, Table I, LESAMPLE at H 0.3-0.5


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="s1")
    parser.add_argument("--entropy", type=float, default=0.3)
    parser.add_argument("--runs", type=count(1), default=3)
    parser.add_argument("--timeout", type=float, default=120.0,
                        help="episode time limit, s (the paper's is 900; a place that keeps "
                             "failing is retried until it)")
    args = parser.parse_args()
    rows = []
    for seed in range(args.runs):
        r = run_episode(EpisodeConfig(scene=args.scene, entropy=args.entropy, seed=seed,
                                      sim="pybullet", timeout=args.timeout)).result
        per_action = r["robot_time"] / max(1, r["actions"])
        rows.append((r["wall_time"], per_action, r["time_per_action"]))
        print(f"seed {seed}: success {r['success']}, packed {r['items_packed']}/8, "
              f"{r['actions']} actions ({r['failed_actions']} failed, {r['mistakes']} mistakes), "
              f"wall {r['wall_time']:.1f} s, robot {r['robot_time']:.1f} s "
              f"({per_action:.2f} s/action), motion planning {r['motion_time']:.1f} s, "
              f"task planning {r['planning_time']:.1f} s")
    wall, robot, total = (statistics.median(c) for c in zip(*rows))
    print(f"median wall {wall:.1f} s (target < 30 s); median robot time per action "
          f"{robot:.2f} s, episode time per action {total:.2f} s "
          f"(paper: {PAPER_TIME_PER_ACTION} s per action)")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
