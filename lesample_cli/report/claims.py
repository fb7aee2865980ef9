"""The paper's claims (Section VIII), each checked against bench rows with its numbers.

Methods are compared on the same tasks (the bench gives every method the same seeds): a claim
that A is below B "holds" when the 95 % t interval of the paired differences A - B lies wholly
below 0, "does not hold" when it does not (no significant difference, or the other way), and
is "not enough data" with fewer than ``stats.MIN_PAIRS`` pairs. Each claim prints its means,
the paired interval, the number of pairs and the test.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass

import numpy as np

from lesample.loop.record import RunRecord
from lesample.methods import PAPER_METHODS, label
from lesample.report.stats import MIN_PAIRS, Interval, mean_ci, verdict_less, wilson
from lesample.report.tables import Row, select, stat


@dataclass(frozen=True)
class Claim:
    text: str
    holds: bool | None  # None: the rows needed are missing
    evidence: str


def _m(data: list[Row], method: str, noise: str, metric: str, **where) -> float:
    return stat(select(data, method, noise, **where), metric)[0]


def paired(data: list[Row], a: str, b: str, noise: str, metric: str,
           low_entropy: bool = True, entropy: float | None = None) -> Interval:
    """The paired differences a - b over the tasks both ran (same scene, H, run and seed),
    with their 95 % t interval."""
    def by_task(method):
        return {(r.scene, r.entropy, r.run, r.seed): r.values[metric]
                for r in select(data, method, noise, entropy=entropy, low_entropy=low_entropy)
                if metric in r.values}
    ra, rb = by_task(a), by_task(b)
    return mean_ci([ra[k] - rb[k] for k in sorted(ra.keys() & rb.keys())])


def _fmt(methods: list[str], values: list[float], unit: str = "") -> str:
    return ", ".join(f"{label(m)} {v:.2f}{unit}" for m, v in zip(methods, values))


def _less(diff: Interval, what: str) -> str:
    return f"{what}: {diff} (paired t, 95 %)"


def _least(data, noise, metric, best: str, among: list[str], text: str, unit="") -> Claim:
    """``best`` is below each other method, each by a paired interval wholly below 0."""
    present = [m for m in among if select(data, m, noise, low_entropy=True)]
    if best not in present or len(present) < 2:
        return Claim(text, None, "methods missing")
    values = [_m(data, m, noise, metric, low_entropy=True) for m in present]
    diffs = {m: paired(data, best, m, noise, metric) for m in present if m != best}
    verdicts = [verdict_less(d) for d in diffs.values()]
    holds = None if None in verdicts else all(verdicts)
    evidence = _fmt(present, values, unit) + "; " + "; ".join(
        _less(d, f"{label(best)} - {label(m)}") for m, d in diffs.items())
    return Claim(text, holds, evidence)


def _order(data, noise, metric, hi: str, lo: str, text: str, unit="") -> Claim:
    """``hi`` above ``lo``: the paired interval of lo - hi wholly below 0."""
    if not select(data, hi, noise, low_entropy=True) or not select(data, lo, noise, low_entropy=True):
        return Claim(text, None, "methods missing")
    diff = paired(data, lo, hi, noise, metric)
    a = _m(data, hi, noise, metric, low_entropy=True)
    b = _m(data, lo, noise, metric, low_entropy=True)
    return Claim(text, verdict_less(diff),
                 f"{_fmt([hi, lo], [a, b], unit)}; " + _less(diff, f"{label(lo)} - {label(hi)}"))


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
            wins = sum(int(r.values["success"]) for r in sub)
            lo, hi = wilson(wins, len(sub))
            timed = stat(sub, "timed_out")[0]
            claims.append(Claim(f"{label(method)} does not finish before the 900 s timeout",
                                None if len(sub) < MIN_PAIRS else wins == 0,
                                f"success {wins}/{len(sub)} = {100 * wins / len(sub):.0f}% "
                                f"(Wilson 95 % {100 * lo:.0f}-{100 * hi:.0f}%), "
                                f"timed out {100 * timed:.0f}%"))
    return claims


def sweep_claims(data: list[Row], noise: str) -> list[Claim]:
    hs = sorted({r.entropy for r in select(data, noise=noise)})
    if len(hs) < 3:
        return []
    low, high = hs[0], [h for h in hs if h >= 0.6]
    methods = [m for m in ("lesample", "ffreplan", "bpstream", "despot", "pomcp-er")
               if select(data, m, noise)]
    claims = []
    if "ffreplan" in methods and len(methods) > 1:
        at_low = {m: paired(data, "ffreplan", m, noise, "planning_time", low_entropy=False,
                            entropy=low) for m in methods if m != "ffreplan"}
        verdicts = [verdict_less(d) for d in at_low.values()]
        claims.append(Claim(f"FF-Replan has the least planning time at H={low:g}",
                            None if None in verdicts else all(verdicts),
                            "; ".join(_less(d, f"FF-Replan - {label(m)}")
                                      for m, d in at_low.items())))
    if high and {"ffreplan", "lesample"} <= set(methods):
        diffs = {h: paired(data, "lesample", "ffreplan", noise, "total_time", low_entropy=False,
                           entropy=h) for h in high}
        verdicts = [verdict_less(d) for d in diffs.values()]
        claims.append(Claim("For H >= 0.6, FF-Replan spends more total time than LESAMPLE",
                            None if None in verdicts else all(verdicts),
                            "; ".join(_less(d, f"H={h:g}, LESAMPLE - FF-Replan")
                                      for h, d in diffs.items())))
    if {"bpstream", "lesample"} <= set(methods):
        diffs = {h: paired(data, "lesample", "bpstream", noise, "planning_time",
                           low_entropy=False, entropy=h) for h in hs}
        verdicts = [verdict_less(d) for d in diffs.values()]
        bp = [_m(data, "bpstream", noise, "planning_time", entropy=h) for h in hs]
        le = [_m(data, "lesample", noise, "planning_time", entropy=h) for h in hs]
        claims.append(Claim("BPSTREAM* plans longer than LESAMPLE at every H",
                            None if None in verdicts else all(verdicts),
                            f"ratio {min(np.divide(bp, le)):.1f}x to "
                            f"{max(np.divide(bp, le)):.1f}x; the paired interval is below 0 at "
                            f"{sum(bool(v) for v in verdicts)} of {len(hs)} H values"))
    return claims


def challenger_claims(data: list[Row], noise: str, challenger: str = "weightwise",
                      low_entropy: bool = True) -> list[Claim]:
    """Is ``challenger`` no worse than the best of the paper's methods (the one with the least
    mean), paired, on wasted actions and total time; and strictly better?"""
    rivals = [m for m in PAPER_METHODS if select(data, m, noise, low_entropy=low_entropy)]
    if not select(data, challenger, noise, low_entropy=low_entropy) or not rivals:
        return []
    claims = []
    for metric, unit in (("wasted_actions", ""), ("total_time", " s")):
        means = {m: stat(select(data, m, noise, low_entropy=low_entropy), metric)[0]
                 for m in rivals}
        means = {m: v for m, v in means.items() if v == v}
        if not means:
            continue
        best = min(means, key=means.get)
        diff = paired(data, challenger, best, noise, metric, low_entropy=low_entropy)
        worse = None if diff.n < MIN_PAIRS else diff.low <= 0
        text = f"{label(challenger)} is no worse than the best of the five ({label(best)}) " \
               f"in {metric.replace('_', ' ')}"
        evidence = _less(diff, f"{label(challenger)} - {label(best)}")
        if worse is False and metric == "total_time":  # say where the time went
            parts = {part: paired(data, challenger, best, noise, part, low_entropy=low_entropy)
                     for part in ("planning_time", "execution_time", "actions")}
            evidence += "; of which " + ", ".join(
                f"{part.replace('_', ' ')} {d}" for part, d in parts.items())
        claims.append(Claim(text, worse, evidence))
        claims.append(Claim(f"{label(challenger)} is strictly better than {label(best)} in "
                            f"{metric.replace('_', ' ')}", verdict_less(diff),
                            _less(diff, f"{label(challenger)} - {label(best)}")))
    return claims


def markdown(claims: list[Claim]) -> str:
    mark = {True: "holds", False: "**does not hold**", None: "not enough data"}
    return "\n".join(f"- {c.text}: {mark[c.holds]} ({c.evidence})" for c in claims)


def top_class_errors(records: list[RunRecord]) -> dict[tuple[str, float], tuple[float, float]]:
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
    tasks = {(r.scene, float(r.entropy), r.noise, r.wrong_top, r.seed, r.sim, r.perception)
             for r in records}
    tally: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for scene_name, h, noise, wrong_top, seed, sim, perception in sorted(
            tasks, key=lambda t: (t[0], t[1], t[2], -1 if t[3] is None else t[3], *t[4:])):
        scene = load_scene(scene_name, catalogue)
        world = simulator(sim)(scene)
        try:
            detections = detector(perception)().detect(world)
        finally:
            world.close()
        perception_seed = int(np.random.SeedSequence(seed).generate_state(2)[0])
        belief = belief_from_detections(detections, catalogue, scene.box_slots, h, noise,
                                        perception_seed, wrong_top=wrong_top)
        truth = scene.classes
        for obj in belief.objects:
            p_true = obj.probs[belief.classes.index(truth[obj.id])]
            label = noise if wrong_top is None else f"{noise}+wt{wrong_top:g}"
            tally.setdefault((label, h), []).append(
                (float(belief.top(obj.id) != truth[obj.id]), 1.0 - p_true))
    return {k: (statistics.fmean(a for a, _ in v), statistics.fmean(b for _, b in v))
            for k, v in tally.items()}
