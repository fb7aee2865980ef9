"""Fuzz every command in-process with generated inputs (tests/fuzzing.py) and count the runs
that break a promise of the CLI: an internal error (exit 1 or a traceback), an undocumented
exit code, other than one line on stderr, a changed input, a file left behind.

    python bench/fuzz.py --cases 10000 [--seed 0] [--only sample,update]

Prints the count per command and per kind of problem, and the first examples of each; exits
1 when any internal error was found.
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("LESAMPLE_FUZZ", "1")

from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import seed as hypothesis_seed  # noqa: E402

from tests import fuzzing  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", default=None, help="comma-separated case kinds")
    parser.add_argument("--show", type=int, default=3, help="examples shown per problem kind")
    args = parser.parse_args()
    kinds = args.only.split(",") if args.only else list(fuzzing.CASES)
    strategy = fuzzing.cases(kinds)
    runs, problems = collections.Counter(), collections.Counter()
    examples: dict[str, list[str]] = collections.defaultdict(list)
    internal = 0
    start = time.perf_counter()
    fuzzing.base()

    @settings(max_examples=args.cases, database=None, deadline=None, derandomize=False,
              phases=[Phase.generate], suppress_health_check=list(HealthCheck))
    @given(strategy)
    def one(case):
        nonlocal internal
        runs[case.command] += 1
        found = fuzzing.run_case(case)
        for problem in found:
            kind = problem.split(":")[0]
            problems[(case.command, kind)] += 1
            if len(examples[kind]) < args.show:
                examples[kind].append(f"{case.describe()}\n      -> {problem}")
        internal += any(p.startswith(("internal error", "exception escaped")) for p in found)
        total = sum(runs.values())
        if total % 500 == 0:
            print(f"  {total} cases, {sum(problems.values())} problems, "
                  f"{time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)

    hypothesis_seed(args.seed)(one)()
    total = sum(runs.values())
    print(f"fuzz: {total} cases in {time.perf_counter() - start:.0f} s; "
          f"{internal} internal errors; {sum(problems.values())} problems in all")
    for command, count in sorted(runs.items()):
        mine = {k: v for (c, k), v in problems.items() if c == command}
        print(f"  {command:10} {count:6} cases  " + (", ".join(f"{k}: {v}" for k, v in mine.items())
                                                    or "no problems"))
    codes = collections.Counter(fuzzing.LAST_CODES)
    print("  exit codes: " + ", ".join(f"{c}: {n}" for c, n in sorted(codes.items())))
    for kind, shown in examples.items():
        print(f"\n{kind}:")
        for line in shown:
            print(f"  {line}")
    return 1 if internal else 0


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
