"""``lesample bench``: the paper's experiment, appended episode by episode to a results file."""

from __future__ import annotations

import sys
import time

import click

from lesample.cli.common import (EXIT_CODES_EPILOG, fd_option, perception_option, sim_option,
                                 world_perception)
from lesample.core.entropy import NOISE_MODELS
from lesample.loop.episode import RECOVERIES
from lesample.methods import METHODS


def _split(value: str | None, known: list[str] | None = None, name: str = "") -> tuple[str, ...]:
    items = tuple(v.strip() for v in (value or "").split(",") if v.strip())
    if known is not None:
        if items == ("all",):
            return tuple(known)
        for item in items:
            if item not in known:
                raise click.BadParameter(f"{item!r} (known: {', '.join(known)})", param_hint=name)
    return items


@click.command(epilog=EXIT_CODES_EPILOG)
@click.option("--methods", default=None, help="Comma-separated methods (default: the paper's five).")
@click.option("--scenes", default=None, help="Comma-separated scenes (default: s1 ... s5).")
@click.option("--preset", type=click.Choice(["table1", "sweep"]), default="sweep",
              show_default=True,
              help="Entropies: table1 = 0.3,0.4,0.5 (Table I); sweep = 0.1 ... 0.9 (Fig. 9; "
                   "it contains table1's).")
@click.option("--entropies", default=None, help="Comma-separated H values (overrides --preset).")
@click.option("--noise", default="confuse", show_default=True,
              help=f"Comma-separated noise models ({', '.join(NOISE_MODELS)}) or 'all'.")
@click.option("--wrong-top", "wrong_tops", default=None,
              help="Comma-separated chances that an object's top two classes swap before "
                   "entropy is added (each a condition of its own; default: the noise model's).")
@click.option("--recovery", "recoveries", default="hold", show_default=True,
              help="Comma-separated recoveries after a failed Validate (hold, put-back) or "
                   "'all'.")
@click.option("--runs", type=click.IntRange(min=1), default=5, show_default=True,
              help="Runs per method, scene, entropy and noise model.")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=900.0,
              show_default=True, help="Episode time limit in seconds (the paper's 15 minutes).")
@sim_option("symbolic")
@perception_option("synthetic")
@fd_option
@click.option("--search", default=None,
              help="Fast Downward search string for every method [default: lazy greedy FF; "
                   "astar(lmcut()) is optimal, affordable up to about 10 items].")
@click.option("--plan-time-limit", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Seconds per plan call (a call that reaches it is a failed decision).")
@click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True,
              help="Local worker processes.")
@click.option("--ray", "ray_address", default=None,
              help="Run on a Ray cluster at this address ('local' starts one here).")
@click.option("--option", "options", multiple=True, metavar="METHOD.KEY=VALUE",
              help="A method budget, e.g. pomcp-er.iterations=100 (JSON value).")
@click.option("-o", "--output", required=True, help="Results file (JSON lines), appended to.")
def bench(methods, scenes, preset, entropies, noise, wrong_tops, recoveries, runs, timeout, sim,
          perception, fd, search, plan_time_limit, workers, ray_address, options,
          output) -> None:
    """Run every method on every task of the protocol, each episode once.

    Each finished episode is appended at once to OUTPUT as one JSON line (the run record with
    its seed, configuration and versions). Rerunning the same command skips the episodes
    OUTPUT already holds, so an interrupted bench loses nothing.

    Example:  lesample bench --noise all --workers 2 -o results/symbolic.jsonl
    """
    from lesample.experiment.protocol import PRESETS, ExperimentProtocol, pending
    from lesample.experiment.results import ResultsFile
    from lesample.loop.planning import PlannerOptions

    perception = world_perception(sim, perception)
    protocol = ExperimentProtocol(runs=runs, timeout=timeout, sim=sim, perception=perception,
                        planner=PlannerOptions(inprocess=fd == "inprocess", search=search,
                                               time_limit=plan_time_limit),
                        noises=_split(noise, list(NOISE_MODELS), "--noise"),
                        wrong_tops=_fractions(wrong_tops, "--wrong-top") or (None,),
                        recoveries=_split(recoveries, list(RECOVERIES), "--recovery"),
                        entropies=tuple(float(h) for h in _split(entropies)) or PRESETS[preset],
                        method_options=_method_options(options))
    if methods:
        protocol.methods = _split(methods, list(METHODS), "--methods")
    if scenes:
        protocol.scenes = _split(scenes)
    results = ResultsFile(output)
    todo = pending(protocol, results.done())
    total = len(protocol.episodes())
    click.echo(f"bench: {total - len(todo)} of {total} episodes already in {output}; "
               f"running {len(todo)}", err=True)
    if todo:
        _run(protocol, todo, results, workers, ray_address)


def _fractions(value: str | None, name: str) -> tuple[float, ...]:
    out = []
    for item in _split(value):
        try:
            number = float(item)
        except ValueError:
            raise click.BadParameter(f"{item!r} is not a number", param_hint=name) from None
        if not 0.0 <= number <= 1.0:
            raise click.BadParameter(f"{item!r} is not in [0, 1]", param_hint=name)
        out.append(number)
    return tuple(out)


def _method_options(options: tuple[str, ...]) -> dict[str, dict]:
    import json

    parsed: dict[str, dict] = {}
    for text in options:
        name, _, value = text.partition("=")
        method, _, key = name.partition(".")
        if method not in METHODS or not key or not value:
            raise click.BadParameter(f"{text!r}: expected METHOD.KEY=VALUE", param_hint="--option")
        try:
            parsed.setdefault(method, {})[key] = json.loads(value)
        except json.JSONDecodeError:
            parsed.setdefault(method, {})[key] = value
    return parsed


def _run(protocol, todo, results, workers: int, ray_address: str | None) -> None:
    from lesample.experiment import backends

    if ray_address:
        stream = backends.run_ray(protocol, todo, ray_address, workers)
    elif workers > 1:
        stream = backends.run_processes(protocol, todo, workers)
    else:
        stream = backends.run_serial(protocol, todo)
    with _progress(len(todo)) as advance:
        for record in stream:
            results.append(record)
            advance(record)


def _describe(record: dict) -> str:
    result = record.get("result")
    what = f"{record['method']} {record['scene']} H={record['entropy']:g} {record['noise']} " \
           f"run {record['run']}"
    if result is None:
        return f"{what}: error: {record.get('error')}"
    return (f"{what}: {'ok' if result['success'] else 'FAIL'}, {result['actions']} actions, "
            f"{result['mistakes']} mistakes, planning {result['planning_time']:.2f} s")


class _progress:
    """A rich progress bar with ETA on a terminal; one plain line per episode otherwise."""

    def __init__(self, total: int):
        self.total, self.count, self.start = total, 0, time.perf_counter()
        self.bar = None

    def __enter__(self):
        if sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)
            self.bar = Progress(TextColumn("bench"), BarColumn(), MofNCompleteColumn(),
                                TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                TextColumn("{task.description}"),
                                console=Console(stderr=True))
            self.bar.__enter__()
            self.task = self.bar.add_task("", total=self.total)
        return self.advance

    def advance(self, record: dict) -> None:
        self.count += 1
        if self.bar is not None:
            self.bar.update(self.task, advance=1, description=f"{record['method']} "
                            f"{record['scene']} H={record['entropy']:g} {record['noise']}")
            return
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.count * (self.total - self.count)
        click.echo(f"[{self.count}/{self.total} {elapsed:.0f}s eta {eta:.0f}s] "
                   f"{_describe(record)}", err=True)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False
