"""The 20-item physical benchmark (issue 9): LESAMPLE and FF-Replan pack the shipped 20-item
scenes s6 ... s10 (9 heavy items, a 3 x 3 box) with the simulated Digit, perceiving through
the trained detector, at H 0.3, 0.4 and 0.5. Targets: at least 95 % of the episodes pack
every item; median wall time per episode at most 60 s.

The task planner is Fast Downward's lazy greedy search with FF (the authors' "ff-lazy",
shared/reference/AUTHORS.md), on the direct SAS+ task, 60 s per call: the loop's default
search, written out so that this benchmark keeps it if the default changes. The results file
is resumable, as bench's.

Run:  nice -n 10 python bench/physical_20.py --runs 2 --workers 2 -o results/physical_20items.jsonl
"""

from __future__ import annotations

import argparse
import statistics
from collections import defaultdict

from lesample.core.scene import LARGE
from lesample.detector.model import ImageDetector
from lesample.experiment.backends import run_processes, run_serial
from lesample.experiment.protocol import PRESETS, ExperimentProtocol, pending
from lesample.experiment.results import ResultsFile
from lesample.loop.perception import DETECTORS
from lesample.loop.planning import PlannerOptions

SEARCH = "lazy_greedy([ff()], preferred=[ff()])"


def summary(records) -> None:
    by = defaultdict(list)
    for rec in records:
        by[rec["method"]].append(rec)
    for name, recs in sorted(by.items()):
        ok = [r for r in recs if r.get("result") and r["result"]["success"]]
        walls = [r["result"]["wall_time"] for r in recs if r.get("result")]
        print(f"{name}: {len(ok)}/{len(recs)} pack every item ({100 * len(ok) / len(recs):.1f} %), "
              f"median wall {statistics.median(walls):.1f} s, max {max(walls):.1f} s")
        for r in recs:
            if r not in ok:
                res = r.get("result") or {}
                print(f"  {r['scene']} H {r['entropy']} run {r['run']}: "
                      f"{r.get('error') or res.get('stop_reason')}: {res.get('arrangement_errors')}")
    every = [r for r in records if r.get("result")]
    ok = sum(r["result"]["success"] for r in every)
    walls = [r["result"]["wall_time"] for r in every]
    print(f"all: {ok}/{len(records)} ({100 * ok / len(records):.1f} %, target >= 95 %), "
          f"median wall {statistics.median(walls):.1f} s (target <= 60 s)")


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=count(1), default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--methods", default="lesample,ffreplan")
    parser.add_argument("--scenes", default=",".join(LARGE))
    parser.add_argument("--perception", default="detector")
    parser.add_argument("--weights", default=None,
                        help="the detector's weights file (default: the shipped ones)")
    parser.add_argument("-o", "--output", default="results/physical_20items.jsonl")
    args = parser.parse_args()
    protocol = ExperimentProtocol(methods=tuple(args.methods.split(",")),
                                  scenes=tuple(args.scenes.split(",")),
                                  entropies=PRESETS["table1"], runs=args.runs, sim="pybullet",
                                  perception=args.perception, weights=args.weights,
                                  planner=PlannerOptions(search=SEARCH, inprocess=True,
                                                         time_limit=60.0))
    results = ResultsFile(args.output)
    if DETECTORS[args.perception].weights:  # episodes of other weights are not mixed in
        results.same_weights(ImageDetector(weights=args.weights).digest)
    todo = pending(protocol, results.done())
    print(f"{len(todo)} episodes to run", flush=True)
    run = run_serial(protocol, todo) if args.workers == 1 else \
        run_processes(protocol, todo, args.workers)
    for k, record in enumerate(run, 1):
        results.append(record)
        res = record.get("result") or {}
        print(f"[{k}/{len(todo)}] {record['method']} {record['scene']} H {record['entropy']} "
              f"run {record['run']}: success {res.get('success')}, wall {res.get('wall_time')}",
              flush=True)
    keys = {s.key for s in protocol.episodes()}
    summary([r for r in results.load() if r.get("key") in keys])


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
