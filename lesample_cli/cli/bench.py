"""``lesample bench``: the paper's experiment, appended episode by episode to a results file."""

from __future__ import annotations

import sys
import time

import click

from lesample.cli.common import (MAX_SECONDS, OUTPUT, Finite, detector_weights, exit_codes,
                                 fd_option, list_option, perception_option, sim_option,
                                 weights_option, world_perception)
from lesample.core.entropy import NOISE_MODELS
from lesample.errors import LesampleError
from lesample.loop.episode import RECOVERIES
from lesample.methods import METHODS


class SceneName(click.ParamType):
    """A scene the bench can run: a shipped name or a scene file, loaded (and so checked)
    before the first episode starts."""

    name = "scene"

    def convert(self, value, param, ctx):
        from lesample.core.scene import load_scene

        try:
            load_scene(value)
        except LesampleError as err:
            self.fail(str(err), param, ctx)
        return value


@click.command(epilog=exit_codes(31, 41, 42))
@list_option("--methods", item=click.Choice(list(METHODS)),
             help="Methods to run, or 'all' (default: the paper's five).")
@list_option("--scenes", item=SceneName(),
             help="Scenes: shipped names or files (default: s1 ... s5).")
@click.option("--preset", type=click.Choice(["table1", "sweep"]), default="sweep",
              show_default=True,
              help="Entropies: table1 = 0.3,0.4,0.5 (Table I); sweep = 0.1 ... 0.9 (Fig. 9; "
                   "it contains table1's).")
@list_option("--entropies", item=Finite(0.0, 1.0), help="H values in [0, 1] (overrides --preset).")
@list_option("--noise", item=click.Choice(list(NOISE_MODELS)), default=("confuse",),
             help=f"Noise models ({', '.join(NOISE_MODELS)}) or 'all' [default: confuse].")
@list_option("--wrong-top", "wrong_tops", item=Finite(0.0, 1.0),
             help="Chances that an object's top two classes swap before entropy is added, each "
                  "a condition of its own [default: the noise model's].")
@list_option("--recovery", "recoveries", item=click.Choice(list(RECOVERIES)), default=("hold",),
             help="Recoveries after a failed Validate (hold, put-back) or 'all' [default: hold].")
@click.option("--runs", type=click.IntRange(min=1, max=10_000), default=5, show_default=True,
              help="Runs per method, scene, entropy and noise model.")
@click.option("--timeout", type=Finite(min=0, min_open=True, max=MAX_SECONDS), default=900.0,
              show_default=True, help="Episode time limit in seconds (the paper's 15 minutes).")
@sim_option("symbolic")
@perception_option("synthetic")
@weights_option
@fd_option
@click.option("--search", default=None,
              help="Fast Downward search string for every method [default: lazy greedy FF; "
                   "astar(lmcut()) is optimal, affordable up to about 10 items].")
@click.option("--plan-time-limit", type=Finite(min=0, min_open=True, max=MAX_SECONDS),
              default=None,
              help="Seconds per plan call (a call that reaches it is a failed decision).")
@click.option("--workers", type=click.IntRange(min=1, max=256), default=1, show_default=True,
              help="Local worker processes.")
@click.option("--ray", "ray_address", default=None,
              help="Run on a Ray cluster at this address ('local' starts one here).")
@click.option("--option", "options", multiple=True, metavar="METHOD.KEY=VALUE",
              help="A method budget, e.g. pomcp-er.iterations=100 (JSON value).")
@click.option("-o", "--output", type=OUTPUT, required=True,
              help="Results file (JSON lines), appended to; a file that is not one is refused.")
def bench(methods, scenes, preset, entropies, noise, wrong_tops, recoveries, runs, timeout, sim,
          perception, weights, fd, search, plan_time_limit, workers, ray_address, options,
          output) -> None:
    """Run every method on every task of the protocol, each episode once.

    Each finished episode is appended at once to OUTPUT as one JSON line (the run record with
    its seed, configuration and versions). Rerunning the same command skips the episodes
    OUTPUT already holds, so an interrupted bench loses nothing. Episodes perceived with
    other detector weights (each record names its weights' digest) are not mixed into one
    OUTPUT: that is an error.

    \b
    Examples:
      lesample bench --noise all --workers 2 -o results/symbolic.jsonl
      lesample bench --methods lesample,ffreplan --scenes s1 --entropies 0.3 -o r.jsonl
    """
    from lesample.experiment.protocol import PRESETS, ExperimentProtocol, pending
    from lesample.experiment.results import ResultsFile
    from lesample.loop.planning import PlannerOptions

    perception = world_perception(sim, perception)
    digest = detector_weights(perception, weights)
    protocol = ExperimentProtocol(runs=runs, timeout=timeout, sim=sim, perception=perception,
                        weights=weights,
                        planner=PlannerOptions(inprocess=fd == "inprocess", search=search,
                                               time_limit=plan_time_limit),
                        noises=noise, wrong_tops=wrong_tops or (None,), recoveries=recoveries,
                        entropies=entropies or PRESETS[preset],
                        method_options=_method_options(options))
    if methods:
        protocol.methods = methods
    if scenes:
        protocol.scenes = scenes
    results = ResultsFile(output)
    if digest is not None:
        results.same_weights(digest)
    todo = pending(protocol, results.done())
    total = len(protocol.episodes())
    click.echo(f"bench: {total - len(todo)} of {total} episodes already in {output}; "
               f"running {len(todo)}", err=True)
    if todo:
        _run(protocol, todo, results, workers, ray_address)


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
    with _progress(todo, workers) as advance:
        for record in stream:
            results.append(record)
            advance(record)


def _name(spec) -> str:
    return f"{spec.method} {spec.scene} H={spec.entropy:g} {spec.noise} run {spec.run}"


def _describe(record: dict) -> str:
    result = record.get("result")
    what = f"{record['method']} {record['scene']} H={record['entropy']:g} {record['noise']} " \
           f"run {record['run']}"
    if result is None:
        return f"{what}: error: {record.get('error')}"
    return (f"{what}: {'ok' if result['success'] else 'FAIL'}, {result['actions']} actions, "
            f"{result['mistakes']} mistakes, planning {result['planning_time']:.2f} s")


class _progress:
    """A rich progress bar with ETA on a terminal, naming the episode that runs now (the
    oldest one not finished: in order, the next one the workers took); one plain line per
    finished episode otherwise; a summary line at the end either way."""

    def __init__(self, todo: list, workers: int = 1):
        self.todo, self.workers = list(todo), workers
        self.total, self.start = len(self.todo), time.perf_counter()
        self.finished: set[str] = set()
        self.counts = {"succeeded": 0, "failed": 0, "errors": 0}
        self.bar = None

    @property
    def count(self) -> int:
        return len(self.finished)

    def running(self) -> str:
        left = [s for s in self.todo if s.key not in self.finished]
        if not left:
            return "done"
        more = min(len(left), self.workers) - 1
        return f"running {_name(left[0])}" + (f" (+{more} more)" if more > 0 else "")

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
            self.task = self.bar.add_task(self.running(), total=self.total)
        return self.advance

    def advance(self, record: dict) -> None:
        self.finished.add(record.get("key"))
        result = record.get("result")
        self.counts["errors" if result is None else
                    "succeeded" if result.get("success") else "failed"] += 1
        if self.bar is not None:
            self.bar.update(self.task, advance=1, description=self.running())
            return
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.count * (self.total - self.count)
        click.echo(f"[{self.count}/{self.total} {elapsed:.0f}s eta {eta:.0f}s] "
                   f"{_describe(record)}", err=True)

    def summary(self) -> str:
        c = self.counts
        return (f"bench: {self.count} of {self.total} episodes done in "
                f"{time.perf_counter() - self.start:.0f} s: {c['succeeded']} succeeded, "
                f"{c['failed']} failed, {c['errors']} errors")

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        click.echo(self.summary(), err=True)
        return False
