"""What each part of WEIGHTWISE contributes: the method against itself with one part taken away,
and against FF-Replan and LESAMPLE, on the same tasks.

Variants: ``full``; ``no-look`` (certainty 0: every weight is claimed, nothing is looked at
before it is placed); ``no-first`` (the first item packed is whatever the plan says); ``no-learn``
(the detector's confidences as they are); ``no-go-on`` (decide again after every look, even one
that confirms the plan's guess); ``by-class`` is not a variant of its own: FF-Replan
plans for the most probable classes and validates classes. Each variant is its own resumable
results file; the table gives mean wasted actions, mistakes and plan calls, with the paired
difference to ``full`` and its 95 % interval. Run:

    python bench/ablation.py --workers 2 -o results/ablation
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
from pathlib import Path

from lesample.experiment.results import ResultsFile
from lesample.report.stats import mean_ci

VARIANTS = {"full": [], "no-look": ["--option", "weightwise.certainty=0"],
            "no-first": ["--option", "weightwise.first=false"],
            "no-learn": ["--option", "weightwise.learn=false"],
            "no-go-on": ["--option", "weightwise.go_on=false"]}


def run(name: str, extra: list[str], args) -> Path:
    out = Path(args.output) / f"{name}.jsonl"
    methods = "weightwise,ffreplan,lesample" if name == "full" else "weightwise"
    subprocess.run([sys.executable, "-m", "lesample", "bench", "--methods", methods,
                    "--preset", "table1", "--noise", args.noise, "--recovery", "hold,put-back",
                    "--runs", str(args.runs), "--workers", str(args.workers), *extra,
                    "-o", str(out)], check=True)
    return out


def by_task(path: Path, method: str) -> dict[tuple, dict]:
    return {(r.scene, r.entropy, r.noise, r.recovery, r.run): r.result
            for r in ResultsFile(path).runs() if r.method == method and r.result}


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=count(1), default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--noise", default="swap,calibrated,confuse")
    parser.add_argument("-o", "--output", default="results/ablation")
    args = parser.parse_args()
    Path(args.output).mkdir(parents=True, exist_ok=True)
    paths = {name: run(name, extra, args) for name, extra in VARIANTS.items()}
    full = by_task(paths["full"], "weightwise")
    rows = [(name, by_task(path, "weightwise")) for name, path in paths.items()]
    rows += [(m, by_task(paths["full"], m)) for m in ("ffreplan", "lesample")]
    lines = ["| variant | episodes | success | wasted actions | mistakes | plan calls | "
             "planning / episode (s) | wasted - full (paired 95 %) |",
             "|---|---|---|---|---|---|---|---|"]
    for name, results in rows:
        tasks = sorted(results)
        diff = mean_ci([results[t]["wasted_actions"] - full[t]["wasted_actions"]
                        for t in tasks if t in full])
        mean = lambda key: statistics.fmean(float(results[t][key]) for t in tasks)  # noqa: E731
        lines.append(f"| {name} | {len(tasks)} | {100 * mean('success'):.0f}% | "
                     f"{mean('wasted_actions'):.2f} | {mean('mistakes'):.2f} | "
                     f"{mean('plan_calls'):.1f} | {mean('planning_time'):.3f} | {diff} |")
    table = "\n".join(lines)
    (Path(args.output) / "ablation.md").write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
