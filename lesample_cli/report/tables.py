"""From bench records to the paper's numbers: Table I, the H sweep, and the checks of its claims.

Metrics per episode (from the runner's result): total time = episode time (planning + motion
planning + robot time, what the 900 s timeout bounds); execution time = motion planning +
robot time; time per action; items packed; mistakes (failed Validate); actions; success.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import Any, Iterable

from lesample.experiment.protocol import PRESETS
from lesample.loop.record import RunRecord
from lesample.report.stats import wilson
from lesample.methods import METHODS, PAPER_METHODS, label

METRICS = ("total_time", "time_per_action", "items_packed", "mistakes", "actions", "success",
           "planning_time", "execution_time")
TABLE1_RANGE = (min(PRESETS["table1"]), max(PRESETS["table1"]))


@dataclass(frozen=True)
class Row:
    method: str
    scene: str
    entropy: float
    noise: str
    run: int
    values: dict[str, float]
    seed: int = 0
    validated: bool = True  # the method's decisions carried hypotheses (mistakes mean something)
    model: str = ""  # the noise model alone; ``noise`` is the whole condition (see condition())
    wrong_top: float | None = None
    recovery: str = "hold"


def condition(record: RunRecord) -> str:
    """The noise condition a record ran under, as the report groups it: the noise model, its
    wrong-top share when one was set, and the recovery when it was not the default."""
    label = record.noise if record.wrong_top is None else f"{record.noise}+wt{record.wrong_top:g}"
    return label if record.recovery == "hold" else f"{label}/{record.recovery}"


def rows(records: Iterable[RunRecord]) -> list[Row]:
    """One row per finished episode (records that carry an error are left out)."""
    out = []
    for rec in records:
        r = rec.result
        if r is None:
            continue
        values = {"total_time": r["episode_time"], "time_per_action": r["time_per_action"],
                  "items_packed": r["items_packed"], "mistakes": r["mistakes"],
                  "actions": r["actions"], "success": float(r["success"]),
                  "planning_time": r["planning_time"],
                  "execution_time": r["motion_time"] + r["robot_time"],
                  "plan_calls": r["plan_calls"], "timed_out": float(r["timed_out"]),
                  "wall_time": r["wall_time"], "decisions": r["decisions"],
                  "items_total": r["items_total"]}
        if r.get("wasted_actions") is not None and r["success"]:  # of packed episodes only
            values["wasted_actions"] = r["wasted_actions"]
        values["put_downs"] = r["put_downs"] if r.get("put_downs") is not None else \
            _put_downs(r.get("trace", []))
        out.append(Row(rec.method, rec.scene, float(rec.entropy), condition(rec),
                       int(rec.run or 0), values, rec.seed, bool(r.get("validated", True)),
                       rec.noise, rec.wrong_top, rec.recovery))
    return out


def _put_downs(trace: list[dict[str, Any]]) -> int:
    """Put-downs in an older record's trace (newer records count them)."""
    return sum(1 for s in trace if s.get("success") and str(s.get("action", "")).startswith("(put-down"))


def mean_sd(values: list[float]) -> tuple[float, float]:
    if not values:
        return float("nan"), float("nan")
    return statistics.fmean(values), statistics.pstdev(values) if len(values) > 1 else 0.0


def select(data: list[Row], method: str | None = None, noise: str | None = None,
           entropy: float | None = None, low_entropy: bool = False) -> list[Row]:
    lo, hi = TABLE1_RANGE
    return [r for r in data if (method is None or r.method == method)
            and (noise is None or r.noise == noise)
            and (entropy is None or abs(r.entropy - entropy) < 1e-9)
            and (not low_entropy or lo - 1e-9 <= r.entropy <= hi + 1e-9)]


def stat(data: list[Row], metric: str) -> tuple[float, float]:
    """Mean and sd of ``metric`` over the rows that have it (older records lack some)."""
    return mean_sd([r.values[metric] for r in data if metric in r.values])


def ordered_methods(data: list[Row]) -> list[str]:
    present = {r.method for r in data}
    return [m for m in PAPER_METHODS if m in present] + sorted(present - set(PAPER_METHODS))


def noises(data: list[Row]) -> list[str]:
    return sorted({r.noise for r in data})


def entropies(data: list[Row]) -> list[float]:
    return sorted({r.entropy for r in data})


def cell(data: list[Row], metric: str, digits: int = 1) -> str:
    mean, sd = stat(data, metric)
    if mean != mean:
        return "-"
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def table1(data: list[Row], noise: str) -> str:
    """Table I for one noise model (H in 0.3-0.5), mean ± sd, beside the paper's numbers."""
    head = ("| Method | n | Total time (s) | paper | Time/action (s) | paper | Items packed | "
            "paper | Mistakes | Wasted actions | Put-downs | Actions | Success (Wilson 95 %) | "
            "Planning (s) | Execution (s) |")
    lines = [head, "|" + "---|" * 15]
    for method in ordered_methods(data):
        sub = select(data, method, noise, low_entropy=True)
        if not sub:
            continue
        paper = METHODS[method].paper_table1 if method in METHODS else None
        ptot, ptpa, pitems = (f"{paper[0]:.1f}" + ("**" if paper[0] >= 900 else ""),
                              f"{paper[1]:.1f}", f"{paper[2]:.1f}") if paper else ("-",) * 3
        wins = sum(int(r.values["success"]) for r in sub)
        lo, hi = wilson(wins, len(sub))
        mistakes = cell(sub, "mistakes", 2) if any(r.validated for r in sub) else "n/a"
        lines.append(f"| {label(method)} | {len(sub)} | {cell(sub, 'total_time')} "
                     f"| {ptot} | {cell(sub, 'time_per_action', 2)} | {ptpa} "
                     f"| {cell(sub, 'items_packed')} | {pitems} | {mistakes} "
                     f"| {cell(sub, 'wasted_actions', 2)} | {cell(sub, 'put_downs', 2)} "
                     f"| {cell(sub, 'actions')} | {100 * wins / len(sub):.0f}% "
                     f"({100 * lo:.0f}-{100 * hi:.0f}%) "
                     f"| {cell(sub, 'planning_time', 2)} | {cell(sub, 'execution_time')} |")
    return "\n".join(lines)


def sweep_table(data: list[Row], noise: str, metric: str, digits: int = 2) -> str:
    hs = entropies(data)
    lines = ["| Method | " + " | ".join(f"H={h:g}" for h in hs) + " |",
             "|---|" + "---|" * len(hs)]
    for method in ordered_methods(data):
        cells = []
        for h in hs:
            mean, _ = stat(select(data, method, noise, entropy=h), metric)
            cells.append("-" if mean != mean else f"{mean:.{digits}f}")
        lines.append(f"| {label(method)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def cost_table(data: list[Row]) -> str:
    """What an episode costs each method on this machine, over every episode of the file."""
    lines = ["| Method | episodes | planning time per episode (s) | planner calls | decisions | "
             "wall time per episode (s) |", "|---|---|---|---|---|---|"]
    for method in ordered_methods(data):
        sub = select(data, method)
        lines.append(f"| {label(method)} | {len(sub)} "
                     f"| {cell(sub, 'planning_time', 3)} | {cell(sub, 'plan_calls')} "
                     f"| {cell(sub, 'decisions')} | {cell(sub, 'wall_time', 3)} |")
    return "\n".join(lines)
