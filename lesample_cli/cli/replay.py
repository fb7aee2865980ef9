"""``lesample replay``: a run record's actions again, in the physical world, to a video."""

from __future__ import annotations

import math

import click

from lesample.cli.common import OUTPUT, exit_codes


def _steps(record: dict, source: str) -> list[dict]:
    """The trace's steps that move the robot: its actions, and its walks to a stance for a
    last look ({"look": [x, y, yaw]}); a failed decision ({"decision": ...}) is no step."""
    from lesample.errors import FormatError

    trace = (record.get("result") or {}).get("trace")
    if not isinstance(trace, list) or not all(isinstance(s, dict) for s in trace):
        raise FormatError("result.trace: expected a list of steps (mappings)", source=source)
    steps = [s for s in trace if "decision" not in s]
    if not all(isinstance(s.get("action"), str) or _stance(s) for s in steps):
        raise FormatError("result.trace: expected each step to have an 'action' or a 'look' "
                          "of three finite numbers", source=source)
    return steps


def _stance(step: dict):
    """The stance a look step walked to, or None when it names none."""
    from lesample.sim.stance import Stance

    where = step.get("look")
    if not (isinstance(where, list) and len(where) == 3 and
            all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in where)):
        return None
    return Stance(*map(float, where))


@click.command(epilog=exit_codes(31, 42))
@click.argument("record_path", metavar="RECORD")
@click.option("--record", "video", type=OUTPUT, required=True,
              help="The video to write, .mp4 or .gif.")
def replay(record_path: str, video: str) -> None:
    """Replay the actions of RECORD (from 'lesample loop --json-out') in the physical world
    and record them, each frame with an overlay: the step, the action, the mistakes so far.

    The world is rebuilt from the record's scene and seed; a step that now comes out
    differently from the record (a physical action is not bit-for-bit repeatable across
    machines) is named on stderr, and the replay goes on.

    \b
    Example:  lesample loop --scene s1 --entropy 0.4 --json-out run.json
              lesample replay run.json --record run.mp4
    """
    from lesample.core.scene import load_scene
    from lesample.domains.grocery import Action
    from lesample.errors import FormatError
    from lesample.fileio import check_header, display_name, load_json
    from lesample.sim.pybullet_world import PybulletWorld

    source = display_name(record_path)
    record = load_json(record_path)
    check_header(record, "lesample-run", 1, source, "run record")
    steps = _steps(record, source)
    try:
        actions = [Action.parse(s["action"]) if "action" in s else None for s in steps]
    except ValueError as err:
        raise FormatError(f"result.trace: {err}", source=source) from None
    seed = record.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise FormatError("seed: expected an integer >= 0", source=source)
    scene = load_scene(str(record.get("scene_path") or record.get("scene")))
    world = PybulletWorld(scene, record=video, seed=seed)
    mistakes, diverged = 0, []
    try:
        for k, (action, step) in enumerate(zip(actions, steps), 1):
            world.recorder.overlay = f"step {k}/{len(actions)}  {action or 'walk, look'}  " \
                                     f"mistakes {mistakes}"
            if action is None:
                world.walk_to(_stance(step))
                continue
            obs = world.execute(action)
            mistakes += step.get("valid") is False
            if obs.success != step.get("success"):
                diverged.append(k)
    finally:
        world.close()
    if diverged:
        click.echo(f"replay: steps {', '.join(map(str, diverged[:10]))} came out differently "
                   "from the record", err=True)
    click.echo(f"replay: {len(actions)} steps to {video}", err=True)
