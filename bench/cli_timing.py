"""Wall time of `lesample plan` on an 8-item problem and of a symbolic `lesample loop`
episode at H = 0.4, per call, as a user runs them (a new process each time).

Run:  python bench/cli_timing.py [--runs 10]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

from lesample import problems

LESAMPLE = [sys.executable, "-m", "lesample"]


def timed(argv: list[str], runs: int) -> list[float]:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return times


def report(name: str, times: list[float]) -> None:
    print(f"{name}: median {statistics.median(times):.3f} s, min {min(times):.3f}, "
          f"max {max(times):.3f} ({len(times)} runs)")


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=count(1), default=10)
    runs = parser.parse_args().runs
    example = str(problems.path("example.pddl"))
    report("lesample plan (8 items)", timed(LESAMPLE + ["plan", example, "-o", "/dev/null"], runs))
    loops = []
    for seed in range(runs):
        start = time.perf_counter()
        subprocess.run(LESAMPLE + ["loop", "--scene", f"s{seed % 5 + 1}", "--entropy", "0.4",
                                   "--seed", str(seed), "--sim", "symbolic", "-q"],
                       check=True, capture_output=True)
        loops.append(time.perf_counter() - start)
    report("lesample loop --sim symbolic, H = 0.4 (s1..s5)", loops)


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
