"""The Markdown report of a bench results file: Table I, the H sweep, the claims, the figures."""

from __future__ import annotations

from pathlib import Path

from lesample.loop.record import RunRecord
from lesample.report import claims as claims_mod
from lesample.report import crossover
from lesample.report.tables import (cost_table, entropies, noises, ordered_methods, rows,
                                    sweep_table, table1)

NOTE = """\
Times are those the runner records: *planning* is wall-clock time deciding on this machine
(Fast Downward calls included), *execution* is motion planning plus simulated robot time
(the symbolic simulator charges a nominal 10 s per action and plans no motion), *total* is
their sum, which the timeout bounds. Mean ± population standard deviation over the
episodes; success rates with their Wilson 95 % interval. *Wasted actions* are a method's
actions minus the fewest that pack the true scene (the same yardstick for every method);
*put-downs* count the picks that had to go back to the table. Mistakes (failed Validates)
are "n/a" for POMCP-ER and DESPOT: they plan in belief space and commit to no hypothesis.
The paper's numbers (Table I) are from pybullet with BiRRT motion planning, so absolute
times are not comparable; orderings are."""

ANALYSIS = """\
Under the `calibrated` noise model the true class is drawn from the belief itself. Then an
object's chance of a mistake is 1 - max_c B_i(c) for the argmax (FF-Replan) and
1 - sum_c B_i(c)^2 for a weighted draw (LESAMPLE), and max_c p >= sum_c p^2 for every
distribution: determinising minimises each object's expected mistakes, so FF-Replan should
make no more mistakes than LESAMPLE. The paper's ordering (LESAMPLE fewer) can only come from
a noise that ranks a wrong class first more often than its probabilities say: `smooth`
never does (the top class stays the detector's), `confuse` does for the objects whose mass it
moves. The table below gives, per noise model and H, how often the initial belief's most
probable class is wrong (the argmax's mistake rate) and the mean 1 - B_i(true class) (a
weighted draw's)."""


CROSSOVER = """\
LESAMPLE minus FF-Replan on the same tasks, against the share of objects whose top class is
wrong (`--wrong-top`, the top two confidences swapped before entropy is added). Negative
favours LESAMPLE; bold marks a 95 % interval wholly on one side of 0. With `hold` a mistake
keeps the item in the hand and packs it where it belongs; with `put-back` it goes down on the
table and must be picked again (two extra actions), as in the paper's authors' code."""


def protocol_sentence(records: list[RunRecord]) -> str:
    """What was run, read from the records themselves."""
    data = rows(records)
    runs = sorted({r.run or 0 for r in records})
    sims = sorted({r.sim for r in records})
    items = sorted({int(r.values["items_total"]) for r in data})
    weights = sorted({r.versions.get("detector_weights") for r in records} - {None})
    seen_by = f" (detector weights {', '.join(weights)})" if weights else ""
    return (f"Protocol as run: methods {', '.join(ordered_methods(data))}; scenes "
            f"{', '.join(sorted({r.scene for r in records}))} ({'/'.join(map(str, items))} items); "
            f"H {', '.join(f'{h:g}' for h in entropies(data))}; conditions "
            f"{', '.join(noises(data))}; {len(runs)} run(s) per task; simulator "
            f"{', '.join(sims)}, perception {', '.join(sorted({r.perception for r in records}))}"
            f"{seen_by}.")


def bench_command(records: list[RunRecord], output: str) -> str:
    """The ``lesample bench`` command line that asks for exactly these episodes."""
    data = rows(records)
    config = next((r.config for r in records if r.config), {})
    runs = 1 + max((r.run or 0 for r in records), default=0)
    wrong_tops = sorted({r.wrong_top for r in records if r.wrong_top is not None})
    recoveries = sorted({r.recovery for r in records})
    parts = ["lesample bench", f"--methods {','.join(ordered_methods(data))}",
             f"--scenes {','.join(sorted({r.scene for r in records}))}",
             f"--entropies {','.join(f'{h:g}' for h in entropies(data))}",
             f"--noise {','.join(sorted({r.noise for r in records}))}", f"--runs {runs}"]
    if wrong_tops:
        parts.append(f"--wrong-top {','.join(f'{e:g}' for e in wrong_tops)}")
    if recoveries != ["hold"]:
        parts.append(f"--recovery {','.join(recoveries)}")
    parts += [
             f"--timeout {config.get('timeout', 900):g}", f"--sim {config.get('sim', 'symbolic')}",
             f"--perception {config.get('perception', 'synthetic')}",
             *([f"--weights {config['weights']}"] if config.get("weights") else []),
             f"--fd {'inprocess' if config.get('planner', {}).get('inprocess') else 'driver'}",
             f"-o {output}"]
    return " ".join(parts)


def _error_table(records: list[RunRecord]) -> str:
    rates = claims_mod.top_class_errors(records)
    hs = sorted({h for _, h in rates})
    lines = ["| noise | " + " | ".join(f"H={h:g}" for h in hs) + " |", "|---|" + "---|" * len(hs)]
    for noise in sorted({n for n, _ in rates}):
        cells = [f"{rates[(noise, h)][0]:.2f} / {rates[(noise, h)][1]:.2f}"
                 if (noise, h) in rates else "-" for h in hs]
        lines.append(f"| {noise} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n\n(argmax wrong / weighted draw wrong, per object)"


def document(records: list[RunRecord], source: str, figures: list[Path],
             command: str | None = None) -> str:
    data = rows(records)
    errors = [r for r in records if r.result is None]
    out = ["# LESAMPLE and the baselines: the paper's experiment (Section VIII)", "",
           f"Results: `{source}`, {len(data)} episodes"
           + (f", {len(errors)} that ended in an error (left out)" if errors else "") + ".", "",
           protocol_sentence(records), "",
           "Made with:", "", "```", command or bench_command(records, source),
           f"lesample report {source} -o <dir>", "```", "", NOTE, "",
           "## What an episode costs (all episodes, this machine)", "", cost_table(data), ""]
    for noise in noises(data):
        out += [f"## Table I, noise model `{noise}` (H in 0.3-0.5)", "", table1(data, noise), "",
                "Claims of Section VIII, H in 0.3-0.5:", "",
                claims_mod.markdown(claims_mod.low_entropy_claims(data, noise)), ""]
        challenger = claims_mod.challenger_claims(data, noise, low_entropy=False)
        if challenger:
            out += ["WEIGHTWISE against the best of the five, every H of this condition:", "",
                    claims_mod.markdown(challenger), ""]
        sweep = claims_mod.sweep_claims(data, noise)
        if sweep:
            out += [f"### The H sweep, noise `{noise}` (cf. Fig. 9)", "",
                    "Planning time (s):", "", sweep_table(data, noise, "planning_time"), "",
                    "Mistakes:", "", sweep_table(data, noise, "mistakes"), "",
                    "Total time (s):", "", sweep_table(data, noise, "total_time", 1), "",
                    claims_mod.markdown(sweep), ""]
    found = crossover.points(data)
    if found:
        out += ["## Where does sampling beat the argmax? (the crossover)", "", CROSSOVER, "",
                crossover.verdict(found), "", crossover.table(found), ""]
    out += ["## Which class does the noise rank first?", "", ANALYSIS, "", _error_table(records),
            "", "## Figures", ""]
    out += [f"![{p.stem}]({p.name})" for p in figures]
    return "\n".join(out) + "\n"
