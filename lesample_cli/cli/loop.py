"""``lesample loop``: the full LESAMPLE loop (Algorithm 1) on a scene."""

from __future__ import annotations

import click
from rich.console import Console

from lesample.cli.common import (MAX_SECONDS, OUTPUT, PLANNER_CODES, Finite, entropy_option,
                                 exit_codes,
                                 fd_option, method_option, noise_option, perception_option,
                                 seed_option, sim_option, view_options, world_options,
                                 world_perception)
from lesample.errors import GoalNotReached
from lesample.fileio import STDIO, dump_json, write_text
from lesample.loop.planning import PlannerOptions


def _run(scene, entropy, method, noise, seed, sim, perception, timeout, planner, sim_options,
         view) -> dict:
    from lesample.loop.runner import EpisodeConfig, run_episode

    config = EpisodeConfig(scene=scene, entropy=entropy, method=method, noise=noise, seed=seed,
                           sim=sim, perception=perception, timeout=timeout, planner=planner,
                           sim_options=sim_options)
    return run_episode(config, on_event=view)


@click.command(epilog=exit_codes(14, 31, 42, *PLANNER_CODES))
@click.option("--scene", required=True, help="Scene YAML, or a shipped scene (s1 ... s5).")
@entropy_option()
@method_option()
@noise_option
@seed_option
@sim_option("pybullet")
@perception_option(None)
@click.option("--timeout", type=Finite(min=0, min_open=True, max=MAX_SECONDS), default=900.0,
              show_default=True,
              help="Seconds of episode time (planning + motion planning + robot time).")
@click.option("--json-out", type=OUTPUT, default=None,
              help="Write the run record (JSON) here; '-' for stdout (the summary then goes "
                   "to stderr).")
@click.option("--search", default=None, help="Fast Downward search string.")
@click.option("--alias", default=None, help="Fast Downward alias instead of --search.")
@click.option("--planner", "driver", default=None, help="A fast-downward.py to use.")
@fd_option
@view_options
@click.option("--quiet", "-q", is_flag=True, help="Only the summary.")
def loop(scene: str, entropy: float, method: str, noise: str, seed: int, sim: str,
         perception: str | None, timeout: float, json_out: str | None, search: str | None,
         alias: str | None, driver: str | None, fd: str, gui: bool, record: str | None,
         snapshot: str | None, quiet: bool) -> None:
    """Pack a scene with a method, replanning after every failed Validate.

    Perceive, sample, plan (Fast Downward), execute and validate, update the belief, replan,
    until every object is packed or the timeout; then the world judges the arrangement.
    Exit 0 when the goal holds in the true world, 14 when it does not.

    \b
    Examples:
      lesample loop --scene s1 --entropy 0.4 --seed 1 --json-out run.json
      lesample loop --scene s1 --entropy 0.4 --sim symbolic -q --json-out - | python -m json.tool
    """
    from lesample.cli.view import LoopView, summary_table

    perception = world_perception(sim, perception)
    sim_options = world_options(sim, gui=gui, record=record, snapshot=snapshot, seed=seed)
    planner = PlannerOptions(search=search, alias=alias, driver=driver,
                             inprocess=fd == "inprocess")
    console = Console(stderr=True)
    title = f"{method} on {scene}  H = {entropy}"
    if quiet:
        record_ = _run(scene, entropy, method, noise, seed, sim, perception, timeout, planner,
                       sim_options, None)
    else:
        with LoopView(console, title) as view:  # on screen before the heavy imports
            record_ = _run(scene, entropy, method, noise, seed, sim, perception, timeout,
                           planner, sim_options, view)
    if json_out:
        write_text(json_out, dump_json(record_))
    # data on stdout, people on stderr: the summary goes to stdout only when it is alone there
    Console(stderr=json_out == STDIO).print(summary_table(record_))
    result = record_["result"]
    if not result["success"]:
        raise GoalNotReached(f"{result['items_packed']} of {result['items_total']} items "
                             f"packed; {result['stop_reason']}", source=scene)
