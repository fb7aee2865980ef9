"""``lesample loop``: the full LESAMPLE loop (Algorithm 1) on a scene."""

from __future__ import annotations

from pathlib import Path

import click
from rich.console import Console

from lesample.cli.common import (MAX_SECONDS, OUTPUT, PLANNER_CODES, Finite, detector_weights,
                                 entropy_option, exit_codes, fd_option, method_option, noise_option,
                                 perception_option, recovery_option, seed_option, sim_option,
                                 view_options, weights_option, world_options, world_perception,
                                 wrong_top_option)
from lesample.errors import GoalNotReached
from lesample.fileio import STDIO, dump_json, write_text
from lesample.loop.planning import PlannerOptions


@click.command(epilog=exit_codes(14, 31, 42, 43, *PLANNER_CODES))
@click.option("--scene", required=True, help="Scene YAML, or a shipped scene (s1 ... s5).")
@entropy_option()
@method_option()
@noise_option
@wrong_top_option
@recovery_option
@seed_option
@sim_option("pybullet")
@perception_option(None)
@weights_option
@click.option("--timeout", type=Finite(min=0, min_open=True, max=MAX_SECONDS), default=900.0,
              show_default=True,
              help="Seconds of episode time (planning + motion planning + robot time), and of "
                   "wall time: no plan call runs past it.")
@click.option("--plan-time-limit", type=Finite(min=0, min_open=True, max=MAX_SECONDS),
              default=None,
              help="Seconds per plan call; a call that reaches it is a failed decision "
                   "(recorded in the run record), and the loop goes on.")
@click.option("--translator", type=click.Choice(["direct", "fd"]), default="direct",
              show_default=True,
              help="direct: the grocery task written as SAS+ by lesample; fd: Fast Downward's "
                   "translator on the PDDL problem (the same optimal costs, slower).")
@click.option("--json-out", type=OUTPUT, default=None,
              help="Write the run record (JSON) here; '-' for stdout (the summary then goes "
                   "to stderr).")
@click.option("--calibration", type=OUTPUT, default=None, metavar="FILE",
              help="weightwise: start from the detector calibration in FILE (if it exists) and "
                   "write the updated one back after every pick.")
@click.option("--search", default=None, help="Fast Downward search string.")
@click.option("--alias", default=None, help="Fast Downward alias instead of --search.")
@click.option("--planner", "driver", default=None, help="A fast-downward.py to use.")
@fd_option
@view_options
@click.option("--quiet", "-q", is_flag=True, help="Only the summary.")
def loop(scene: str, entropy: float, method: str, noise: str, wrong_top: float | None,
         recovery: str, seed: int, sim: str, perception: str | None, weights: str | None,
         timeout: float,
         plan_time_limit: float | None, translator: str, json_out: str | None,
         calibration: str | None, search: str | None, alias: str | None, driver: str | None,
         fd: str, gui: bool, record: str | None, snapshot: str | None, quiet: bool) -> None:
    """Pack a scene with a method, replanning after every failed Validate.

    Perceive, sample, plan (Fast Downward), execute and validate, update the belief, replan,
    until every object is packed or the timeout; then the world judges the arrangement.
    Exit 0 when the goal holds in the true world, 14 when it does not.

    \b
    Examples:
      lesample loop --scene s1 --entropy 0.4 --seed 1 --json-out run.json
      lesample loop --scene s1 --entropy 0.4 --sim symbolic -q --json-out - | python -m json.tool
      lesample loop --scene s3 --entropy 0.4 --noise swap --recovery put-back --method weightwise
    """
    from lesample.cli.view import LoopView, summary_table
    from lesample.loop.runner import EpisodeConfig, run_episode

    perception = world_perception(sim, perception)
    detector_weights(perception, weights)
    sim_options = world_options(sim, gui=gui, record=record, snapshot=snapshot, seed=seed)
    planner = PlannerOptions(search=search, alias=alias, driver=driver,
                             inprocess=fd == "inprocess", time_limit=plan_time_limit,
                             translator=translator)
    config = EpisodeConfig(scene=scene, entropy=entropy, method=method, noise=noise, seed=seed,
                           wrong_top=wrong_top, recovery=recovery, sim=sim,
                           perception=perception, weights=weights, timeout=timeout,
                           planner=planner,
                           sim_options=sim_options,
                           method_options=_calibration_options(method, calibration))
    if quiet:
        record_ = run_episode(config)
    else:
        with LoopView(Console(stderr=True), f"{method} on {scene}  H = {entropy}") as view:
            record_ = run_episode(config, on_event=view)  # the view is on screen first
    if json_out:
        write_text(json_out, dump_json(record_.to_dict()))
    # data on stdout, people on stderr: the summary goes to stdout only when it is alone there
    Console(stderr=json_out == STDIO).print(summary_table(record_))
    result = record_.result
    if not result["success"]:
        raise GoalNotReached(f"{result['items_packed']} of {result['items_total']} items "
                             f"packed; {result['stop_reason']}", source=scene)


def _calibration_options(method: str, calibration: str | None) -> dict:
    if calibration is None:
        return {}
    if method != "weightwise":
        raise click.UsageError("--calibration is for --method weightwise (it learns one)")
    return {"calibration": calibration if Path(calibration).is_file() else None,
            "save": calibration}
