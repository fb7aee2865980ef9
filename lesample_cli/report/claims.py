"""The paper's claims (Section VIII), each checked against bench rows with its numbers.

A claim holds when the measured means are ordered as the paper says. Where two methods are
compared on the same tasks (bench gives every method the same seeds), the paired difference
and its standard error say whether the ordering is more than noise.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

import numpy as np

from lesample.methods import label
from lesample.report.tables import Row, select, stat


@dataclass(frozen=True)
class Claim:
    text: str
    holds: bool | None  # None: the rows needed are missing
    evidence: str


def _m(data: list[Row], method: str, noise: str, metric: str, **where) -> float:
    return stat(select(data, method, noise, **where), metric)[0]


def paired(data: list[Row], a: str, b: str, noise: str, metric: str,
           low_entropy: bool = True) -> tuple[float, float, int]:
    """Mean and standard error of (a - b) over the tasks both ran."""
    def by_task(method):
        return {(r.scene, r.entropy, r.run): r.values[metric]
                for r in select(data, method, noise, low_entropy=low_entropy)}
    ra, rb = by_task(a), by_task(b)
    diffs = [ra[k] - rb[k] for k in ra.keys() & rb.keys()]
    if len(diffs) < 2:
        return float("nan"), float("nan"), len(diffs)
    return statistics.fmean(diffs), statistics.stdev(diffs) / math.sqrt(len(diffs)), len(diffs)


def _fmt(methods: list[str], values: list[float], unit: str = "") -> str:
    return ", ".join(f"{label(m)} {v:.2f}{unit}" for m, v in zip(methods, values))


def _least(data, noise, metric, best: str, among: list[str], text: str, unit="") -> Claim:
    present = [m for m in among if select(data, m, noise, low_entropy=True)]
    if best not in present or len(present) < 2:
        return Claim(text, None, "methods missing")
    values = [_m(data, m, noise, metric, low_entropy=True) for m in present]
    mine = values[present.index(best)]
    return Claim(text, all(mine <= v for v in values), _fmt(present, values, unit))


def _order(data, noise, metric, hi: str, lo: str, text: str, unit="", strict=True) -> Claim:
    if not select(data, hi, noise, low_entropy=True) or not select(data, lo, noise, low_entropy=True):
        return Claim(text, None, "methods missing")
    d, se, n = paired(data, hi, lo, noise, metric)
    a = _m(data, hi, noise, metric, low_entropy=True)
    b = _m(data, lo, noise, metric, low_entropy=True)
    holds = a > b if strict else a >= b
    return Claim(text, holds, f"{_fmt([hi, lo], [a, b], unit)}; paired difference "
                              f"{d:+.2f} ± {se:.2f} (s.e., {n} tasks)")


def low_entropy_claims(data: list[Row], noise: str) -> list[Claim]:
    complete = ["lesample", "ffreplan", "bpstream"]
    every = complete + ["despot", "pomcp-er"]
    claims = [
        _least(data, noise, "total_time", "lesample", every,
               "LESAMPLE has the least total time", " s"),
        _least(data, noise, "mistakes", "lesample", complete,
               "LESAMPLE makes the fewest mistakes (of the methods that finish)"),
        _least(data, noise, "actions", "lesample", complete,
               "LESAMPLE needs the fewest actions (of the methods that finish)"),
        _order(data, noise, "mistakes", "ffreplan", "lesample",
               "FF-Replan makes more mistakes than LESAMPLE"),
        _order(data, noise, "planning_time", "bpstream", "lesample",
               "BPSTREAM* plans longer than LESAMPLE", " s"),
        _order(data, noise, "planning_time", "bpstream", "ffreplan",
               "BPSTREAM* plans longer than FF-Replan", " s"),
        _order(data, noise, "mistakes", "ffreplan", "bpstream",
               "BPSTREAM* makes fewer mistakes than FF-Replan"),
    ]
    for method in ("despot", "pomcp-er"):
        sub = select(data, method, noise, low_entropy=True)
        if sub:
            success, timed = stat(sub, "success")[0], stat(sub, "timed_out")[0]
            claims.append(Claim(f"{label(method)} does not finish before the 900 s timeout",
                                success == 0.0, f"success {100 * success:.0f}%, "
                                                f"timed out {100 * timed:.0f}%"))
    return claims


def sweep_claims(data: list[Row], noise: str) -> list[Claim]:
    hs = sorted({r.entropy for r in select(data, noise=noise)})
    if len(hs) < 3:
        return []
    low, high = hs[0], [h for h in hs if h >= 0.6]
    methods = [m for m in ("lesample", "ffreplan", "bpstream", "despot", "pomcp-er")
               if select(data, m, noise)]
    at_low = [_m(data, m, noise, "planning_time", entropy=low) for m in methods]
    claims = [Claim(f"FF-Replan has the least planning time at H={low:g}",
                    "ffreplan" in methods and
                    at_low[methods.index("ffreplan")] <= min(at_low),
                    _fmt(methods, at_low, " s"))]

    def both(m, h):
        return _m(data, m, noise, "planning_time", entropy=h) + \
            _m(data, m, noise, "execution_time", entropy=h)
    if high and {"ffreplan", "lesample"} <= set(methods):
        ff = [both("ffreplan", h) for h in high]
        le = [both("lesample", h) for h in high]
        claims.append(Claim("For H >= 0.6, FF-Replan spends more planning + execution time "
                            "than LESAMPLE", all(f > g for f, g in zip(ff, le)),
                            "; ".join(f"H={h:g}: {f:.1f} vs {g:.1f} s"
                                      for h, f, g in zip(high, ff, le))))
    if {"bpstream", "lesample"} <= set(methods):
        bp = [_m(data, "bpstream", noise, "planning_time", entropy=h) for h in hs]
        le = [_m(data, "lesample", noise, "planning_time", entropy=h) for h in hs]
        claims.append(Claim("BPSTREAM* plans longer than LESAMPLE at every H",
                            all(b > g for b, g in zip(bp, le)),
                            f"ratio {min(np.divide(bp, le)):.1f}x to {max(np.divide(bp, le)):.1f}x"))
    return claims


def markdown(claims: list[Claim]) -> str:
    mark = {True: "holds", False: "**does not hold**", None: "not tested"}
    return "\n".join(f"- {c.text}: {mark[c.holds]} ({c.evidence})" for c in claims)


def top_class_errors(records: list[dict]) -> dict[tuple[str, float], tuple[float, float]]:
    """Per (noise, H): how often the initial belief's most probable class is wrong, and how
    often a weighted draw is (1 - B_i(true class)), over the objects first detected.

    This rebuilds each task's first belief as the episode did and compares it with the scene's
    true classes: an analysis of the noise models, never seen by a method.
    """
    from lesample.core.catalogue import default_catalogue
    from lesample.loop.perception import belief_from_detections, detector
    from lesample.core.scene import load_scene
    from lesample.loop.world import simulator

    catalogue = default_catalogue()
    tasks = {(r["scene"], float(r["entropy"]), r["noise"], int(r["seed"]),
              r.get("sim", "symbolic"), r.get("perception", "synthetic")) for r in records}
    tally: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for scene_name, h, noise, seed, sim, perception in sorted(tasks):
        scene = load_scene(scene_name, catalogue)
        world = simulator(sim)(scene)
        try:
            detections = detector(perception)().detect(world)
        finally:
            world.close()
        perception_seed = int(np.random.SeedSequence(seed).generate_state(2)[0])
        belief = belief_from_detections(detections, catalogue, scene.box_slots, h, noise,
                                        perception_seed)
        truth = scene.classes
        for obj in belief.objects:
            p_true = obj.probs[belief.classes.index(truth[obj.id])]
            tally.setdefault((noise, h), []).append(
                (float(belief.top(obj.id) != truth[obj.id]), 1.0 - p_true))
    return {k: (statistics.fmean(a for a, _ in v), statistics.fmean(b for _, b in v))
            for k, v in tally.items()}
