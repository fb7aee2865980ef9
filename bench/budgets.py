"""What the belief-space baselines cost and achieve at 10, 100 and 1000 iterations a decision,
with the preferred actions and without, with a rollout that reads no hidden class.

Each configuration runs as its own ``lesample bench`` results file (resumable), on the paper's
protocol narrowed to H = 0.4; the table gives success with its Wilson interval, items packed,
wasted actions, planning time per decision and per episode, and total time. Run:

    python bench/budgets.py --runs 2 --workers 2 -o results/budgets
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
from pathlib import Path

from lesample.experiment.results import ResultsFile
from lesample.report.stats import wilson

ITERATIONS = (10, 100, 1000)


def configurations(methods: list[str], iterations: list[int]) -> list[tuple[str, int, bool]]:
    return [(m, k, p) for m in methods for p in (True, False) for k in iterations]


def run(method: str, iterations: int, preferred: bool, args) -> Path:
    out = Path(args.output) / f"{method}-{iterations}-{'preferred' if preferred else 'all'}.jsonl"
    command = [sys.executable, "-m", "lesample", "bench", "--methods", method,
               "--entropies", args.entropies, "--noise", args.noise, "--runs", str(args.runs),
               "--workers", str(args.workers), "--timeout", str(args.timeout),
               "--option", f"{method}.iterations={iterations}",
               "--option", f"{method}.preferred={'true' if preferred else 'false'}",
               "--option", f"{method}.rollout=\"blind\"", "-o", str(out)]
    subprocess.run(command, check=True)
    return out


def row(method: str, iterations: int, preferred: bool, path: Path) -> str:
    runs = [r for r in ResultsFile(path).runs() if r.result]
    results = [r.result for r in runs]
    wins = sum(bool(r["success"]) for r in results)
    lo, hi = wilson(wins, len(results))
    wasted = [r["wasted_actions"] for r in results if r.get("wasted_actions") is not None]
    per_decision = [r["planning_time"] / max(r["decisions"], 1) for r in results]
    wasted_cell = f"{statistics.fmean(wasted):.1f}" if wasted else "-"
    return (f"| {method} | {iterations} | {'yes' if preferred else 'no'} | {len(results)} | "
            f"{100 * wins / len(results):.0f}% ({100 * lo:.0f}-{100 * hi:.0f}%) | "
            f"{statistics.fmean(r['items_packed'] for r in results):.1f} | {wasted_cell} | "
            f"{statistics.fmean(per_decision):.3f} | "
            f"{statistics.fmean(r['planning_time'] for r in results):.2f} | "
            f"{statistics.fmean(r['episode_time'] for r in results):.0f} |")


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=count(1), default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--entropies", default="0.4")
    parser.add_argument("--noise", default="confuse")
    parser.add_argument("--timeout", type=float, default=900.0)
    parser.add_argument("--methods", default="pomcp-er,despot")
    parser.add_argument("--iterations", default=",".join(map(str, ITERATIONS)))
    parser.add_argument("-o", "--output", default="results/budgets")
    args = parser.parse_args()
    Path(args.output).mkdir(parents=True, exist_ok=True)
    lines = ["| method | iterations | preferred actions | episodes | success (Wilson 95 %) | "
             "items packed | wasted actions | planning s / decision | planning s / episode | "
             "total time (s) |", "|---|---|---|---|---|---|---|---|---|---|"]
    print("\n".join(lines), flush=True)
    methods, budgets = args.methods.split(","), [int(k) for k in args.iterations.split(",")]
    done = Path(args.output) / "budgets.md"
    if done.exists():  # keep the rows of an earlier, interrupted run
        lines = done.read_text().splitlines()
    for method, iterations, preferred in configurations(methods, budgets):
        if any(ln.startswith(f"| {method} | {iterations} | {'yes' if preferred else 'no'} |")
               for ln in lines):
            continue
        lines.append(row(method, iterations, preferred, run(method, iterations, preferred, args)))
        print(lines[-1], flush=True)
        (Path(args.output) / "budgets.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
