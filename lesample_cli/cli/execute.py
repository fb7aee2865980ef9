"""``lesample execute``: run a plan on the true world, validating after every pick."""

from __future__ import annotations

import os

import click

from lesample.core.catalogue import default_catalogue
from lesample.cli.common import (OUTPUT, SEED, exit_codes, output_option, sim_option,
                                 view_options, world_options)
from lesample.errors import ActionFailed, FileError, FormatError, ValidationFailed
from lesample.loop.execution import ExecutionReport, execute_plan
from lesample.fileio import display_name, dump_json, read_text, write_files
from lesample.domains.grocery import Action, read_hypothesis
from lesample.core.scene import dump_scene, load_scene
from lesample.loop.world import simulator
from lesample.fd_wrapper import read_plan


def _actions(plan_path: str, text: str) -> list[Action]:
    actions = []
    for number, step in enumerate(read_plan(text, display_name(plan_path)), 1):
        try:
            actions.append(Action.parse(step))
        except ValueError as err:
            raise FormatError(f"step {number}: {err}", source=display_name(plan_path)) from None
    return actions


def _outcome(report: ExecutionReport, plan: str) -> None:
    """How execution stopped, as the one line a non-zero exit prints."""
    if report.stopped is None:
        return
    step, last = len(report.observations), report.observations[-1]
    rest = f"; {len(report.remaining)} actions not run"
    if report.stopped == "validation":
        expected = (report.hypothesis or {}).get(Action.parse(last.action).obj)
        raise ValidationFailed(f"step {step} {last.action}: Validate false: saw "
                               f"{last.picked_class}, the hypothesis said {expected}{rest}",
                               source=plan)
    raise ActionFailed(f"step {step} {last.action} failed in the world: {last.failure}{rest}",
                       source=plan)


@click.command(epilog=exit_codes(12, 13, 31, 32, 42, 43))
@click.argument("plan_path", metavar="PLAN")
@click.option("--state", "state_path", required=True,
              help="The true world: a scene YAML (or s1 ... s5), or a --state-out file.")
@sim_option("pybullet", help="The simulator that executes the plan. ")
@click.option("--problem", "problem_path", default=None,
              help="Read the sampled hypothesis from this problem instead of the plan.")
@output_option(help="Observation JSON ('-' for stdout).")
@click.option("--state-out", type=OUTPUT, default=None,
              help="Write the world after execution (scene YAML).")
@view_options
@click.option("--seed", type=SEED, default=0, show_default=True,
              help="Seed of the simulator's samplers (pybullet).")
def execute(plan_path: str, state_path: str, sim: str, problem_path: str | None, output: str,
            state_out: str | None, gui: bool, record: str | None, snapshot: str | None,
            seed: int) -> None:
    """Execute PLAN on the world in --state, in order.

    After every pick the observation gives the picked object's true class; execution stops at
    the first action whose observation contradicts the sampled hypothesis (Validate is False,
    exit 12) or that cannot be carried out in the true world (exit 13).

    \b
    Example:  lesample execute plan.txt --state s1 -o observation.json --state-out next.yaml
    """
    if state_out and os.path.realpath(state_out) == os.path.realpath(output):
        raise FileError("the same file for -o and --state-out",
                        source=display_name(state_out, output=True))
    text = read_text(plan_path)
    hypothesis = read_hypothesis(read_text(problem_path) if problem_path else text)
    catalogue = default_catalogue()
    scene = load_scene(state_path, catalogue)
    options = world_options(sim, gui=gui, record=record, snapshot=snapshot, seed=seed)
    world = simulator(sim)(scene, **options)
    try:
        report = execute_plan(world, _actions(plan_path, text), hypothesis)
        final = world.scene()
    finally:
        world.close()
    outputs = {output: dump_json(report.to_dict())}
    if state_out:
        outputs[state_out] = dump_scene(final)
    write_files(outputs)  # both or neither
    _outcome(report, display_name(plan_path))
