"""``lesample loop``: the full LESAMPLE loop (Algorithm 1) on a scene."""

from __future__ import annotations

import click
from rich.console import Console

from lesample import errors
from lesample.cli.common import (EXIT_CODES_EPILOG, entropy_option, noise_option,
                                     seed_option)
from lesample.fileio import dump_json, write_text
from lesample.methods import METHODS
from lesample.loop.perception import DETECTORS
from lesample.loop.planning import PlannerOptions
from lesample.loop.world import SIMULATORS


@click.command(epilog=EXIT_CODES_EPILOG)
@click.option("--scene", required=True, help="Scene YAML, or a shipped scene (s1 ... s5).")
@entropy_option()
@click.option("--method", type=click.Choice(list(METHODS)), default="lesample",
              show_default=True)
@noise_option
@seed_option
@click.option("--sim", type=click.Choice(list(SIMULATORS)), default="pybullet",
              show_default=True)
@click.option("--perception", type=click.Choice(list(DETECTORS)), default=None,
              help="detector: the trained model on the head camera's images (the default with "
                   "--sim pybullet); synthetic: the simulated detector (the default, and the only "
                   "choice, with --sim symbolic, which renders no images).")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=900.0,
              show_default=True,
              help="Seconds of episode time (planning + motion planning + robot time), and of "
                   "wall time: no plan call runs past it.")
@click.option("--plan-time-limit", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Seconds per plan call; a call that reaches it is a failed decision "
                   "(recorded in the run record), and the loop goes on.")
@click.option("--translator", type=click.Choice(["direct", "fd"]), default="direct",
              show_default=True,
              help="direct: the grocery task written as SAS+ by lesample; fd: Fast Downward's "
                   "translator on the PDDL problem (the same optimal costs, slower).")
@click.option("--json-out", default=None, help="Write the run record (JSON) here.")
@click.option("--search", default=None, help="Fast Downward search string.")
@click.option("--alias", default=None, help="Fast Downward alias instead of --search.")
@click.option("--planner", "driver", default=None, help="A fast-downward.py to use.")
@click.option("--fd", type=click.Choice(["inprocess", "driver"]), default="inprocess",
              show_default=True,
              help="inprocess: FD's translator in this process, its search binary as a "
                   "subprocess; driver: a fast-downward.py call per plan. Same plans.")
@click.option("--gui", is_flag=True, help="pybullet: open the simulator's window.")
@click.option("--record", default=None, help="pybullet: record a video (.mp4 or .gif).")
@click.option("--snapshot", default=None, help="pybullet: a PNG of the final box.")
@click.option("--quiet", "-q", is_flag=True, help="Only the summary.")
def loop(scene: str, entropy: float, method: str, noise: str, seed: int, sim: str,
         perception: str | None, timeout: float, plan_time_limit: float | None,
         translator: str, json_out: str | None, search: str | None, alias: str | None,
         driver: str | None, fd: str, gui: bool, record: str | None, snapshot: str | None,
         quiet: bool) -> None:
    """Pack a scene with a method, replanning after every failed Validate.

    Perceive, sample, plan (Fast Downward), execute and validate, update the belief, replan,
    until every object is packed or the timeout; then the world judges the arrangement.
    Exit 0 when the goal holds in the true world, 14 when it does not.

    Example:  lesample loop --scene s1 --entropy 0.4 --seed 1 --json-out run.json
    """
    from lesample.cli.view import LoopView, summary_table
    from lesample.loop.runner import EpisodeConfig, run_episode

    if perception is None:
        perception = "detector" if sim == "pybullet" else "synthetic"
    if perception == "detector" and sim != "pybullet":
        raise click.UsageError("--perception detector needs --sim pybullet (images)")
    sim_options = {"gui": gui, "record": record, "snapshot": snapshot, "seed": seed} \
        if sim == "pybullet" else {}
    config = EpisodeConfig(scene=scene, entropy=entropy, method=method, noise=noise, seed=seed,
                           sim=sim, perception=perception, timeout=timeout,
                           planner=PlannerOptions(search=search, alias=alias, driver=driver,
                                                  inprocess=fd == "inprocess",
                                                  time_limit=plan_time_limit,
                                                  translator=translator),
                           sim_options=sim_options)
    console = Console(stderr=True)
    title = f"{method} on {scene}  H = {entropy}"
    if quiet:
        record_ = run_episode(config)
    else:
        with LoopView(console, title) as view:
            record_ = run_episode(config, on_event=view)
    if json_out:
        write_text(json_out, dump_json(record_))
    Console().print(summary_table(record_))
    if not record_["result"]["success"]:
        click.get_current_context().exit(errors.GOAL_NOT_REACHED)
