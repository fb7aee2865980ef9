"""The crossover experiment: where, if anywhere, does sampling (LESAMPLE) beat the argmax
(FF-Replan)? Paired differences LESAMPLE - FF-Replan in mistakes, wasted actions and total
time, against the share of objects whose top class is wrong (``--wrong-top``), per noise model,
recovery and scene size.

A negative difference favours LESAMPLE; a difference "holds" when its 95 % interval lies
wholly on one side of 0 (stats.py).
"""

from __future__ import annotations

from dataclasses import dataclass

from lesample.report.stats import Interval, mean_ci
from lesample.report.tables import Row

METRICS = ("mistakes", "wasted_actions", "total_time")
A, B = "lesample", "ffreplan"


@dataclass(frozen=True)
class Point:
    model: str
    recovery: str
    items: int
    wrong_top: float
    diffs: dict[str, Interval]  # metric -> LESAMPLE - FF-Replan


def points(data: list[Row]) -> list[Point]:
    """One point per (noise model, recovery, scene size, wrong-top share) that both methods
    ran with a wrong-top share set."""
    groups: dict[tuple, dict[str, dict[tuple, float]]] = {}
    for r in data:
        if r.wrong_top is None or r.method not in (A, B):
            continue
        key = (r.model, r.recovery, int(r.values["items_total"]), r.wrong_top)
        task = (r.scene, r.entropy, r.run, r.seed)
        for metric in METRICS:
            if metric in r.values:
                groups.setdefault(key, {}).setdefault(f"{r.method}:{metric}", {})[task] = \
                    r.values[metric]
    out = []
    for (model, recovery, items, eps), by in sorted(groups.items()):
        diffs = {}
        for metric in METRICS:
            a, b = by.get(f"{A}:{metric}", {}), by.get(f"{B}:{metric}", {})
            diffs[metric] = mean_ci([a[t] - b[t] for t in sorted(a.keys() & b.keys())])
        out.append(Point(model, recovery, items, eps, diffs))
    return out


def table(found: list[Point]) -> str:
    lines = ["| noise | recovery | items | wrong-top | mistakes | wasted actions | total time (s) |",
             "|---|---|---|---|---|---|---|"]
    for p in found:
        cells = [_cell(p.diffs[m]) for m in METRICS]
        lines.append(f"| {p.model} | {p.recovery} | {p.items} | {p.wrong_top:g} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n\n(LESAMPLE - FF-Replan, paired mean [95 % interval], n)"


def _cell(d: Interval) -> str:
    if d.n == 0:
        return "-"
    mark = "**" if d.high < 0 or d.low > 0 else ""
    return f"{mark}{d.mean:+.2f}{mark} [{d.low:+.2f}, {d.high:+.2f}] n={d.n}"


def verdict(found: list[Point]) -> str:
    """The finding in a sentence, with its numbers."""
    if not found:
        return "No crossover data (run the bench with --wrong-top)."
    wins = [p for p in found if p.diffs["wasted_actions"].n and p.diffs["wasted_actions"].high < 0]
    losses = [p for p in found if p.diffs["wasted_actions"].n and p.diffs["wasted_actions"].low > 0]
    where = "; ".join(f"{p.model}/{p.recovery}, {p.items} items, wrong-top {p.wrong_top:g}: "
                      f"{p.diffs['wasted_actions'].mean:+.2f} actions" for p in wins)
    text = (f"Of {len(found)} conditions, LESAMPLE wastes significantly fewer actions than "
            f"FF-Replan in {len(wins)}" + (f" ({where})" if wins else "")
            + f" and significantly more in {len(losses)}; elsewhere the 95 % interval of the "
              "paired difference contains 0.")
    return text
