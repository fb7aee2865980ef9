"""Options and helpers the subcommands share."""

from __future__ import annotations

import math
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import click

from lesample.core.entropy import NOISE_MODELS
from lesample.errors import FileError, FormatError
from lesample.fileio import STDIO, check_output, read_text
from lesample.loop.perception import DETECTORS
from lesample.loop.world import SIMULATORS, simulator_options
from lesample.methods import METHODS
from lesample.registry import choices_help

EXIT_WORDS = {0: "ok", 2: "bad command line", 10: "unsolvable", 11: "no plan",
              12: "validation failed", 13: "action failed", 14: "goal not reached",
              20: "time limit", 21: "memory limit", 30: "file error", 31: "format error",
              32: "PDDL error", 40: "planner not found", 41: "planner error",
              42: "missing optional package", 43: "no display for --gui", 130: "interrupted"}


def exit_codes(*codes: int) -> str:
    """A command's epilog: only the exit codes it can return (every command can return 0, 2,
    30 and 130, and 1 for a bug)."""
    wanted = sorted({0, 2, 30, 130, *codes})
    return "Exit codes: " + "; ".join(f"{c} {EXIT_WORDS[c]}" for c in wanted) + \
        " (1: a bug, please report it)."


PLANNER_CODES = (10, 11, 20, 21, 32, 40, 41)
EXIT_CODES_EPILOG = exit_codes(*EXIT_WORDS)


class Finite(click.FloatRange):
    """A float in a range that is a number: nan and inf are refused, not compared."""

    name = "finite float"

    def convert(self, value, param, ctx):
        number = click.FLOAT.convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return super().convert(number, param, ctx)


SEED = click.IntRange(0, 2 ** 32 - 1)
MAX_SECONDS = 10 ** 7  # about 4 months: a limit beyond it is a typo (and overflows a timer)


class OutputPath(click.ParamType):
    """An output file, judged before any work starts (lesample.fileio.check_output): a bad
    one is a file error (exit 30) naming it, never a traceback after the work is done."""

    name = "path"

    def convert(self, value, param, ctx):
        if value is not None:
            check_output(value)
        return value


OUTPUT = OutputPath()


class OutputFolder(click.ParamType):
    """An output folder, judged before any work starts: ``-`` or a path that is a file (or
    under one) is a file error (exit 30) naming it. ``probe`` is a file the command writes
    there, checked as an output file."""

    name = "folder"

    def __init__(self, probe: str):
        self.probe = probe

    def convert(self, value, param, ctx):
        if value is None:
            return value
        if value == "":
            raise FileError("empty folder name", source="''")
        if value == STDIO:  # '-' is stdout everywhere else: never a folder called '-'
            raise FileError("writes a folder, not stdout", source=STDIO)
        if os.path.exists(value) and not os.path.isdir(value):
            raise FileError("is a file, expected a folder", source=value)
        check_output(Path(value) / self.probe)
        return value


class ListOf(click.ParamType):
    """A repeatable option whose values may also be comma lists: ``--scenes s1 --scenes s2``
    and ``--scenes s1,s2`` are the same; ``all`` is every choice."""

    def __init__(self, item: click.ParamType):
        self.item = item
        self.name = f"list of {item.name}"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        items = [v.strip() for v in str(value).split(",") if v.strip()]
        if isinstance(self.item, click.Choice) and items == ["all"]:
            return tuple(self.item.choices)
        if not items:
            self.fail("expected one or more comma-separated values", param, ctx)
        return tuple(self.item.convert(v, param, ctx) for v in items)


def list_option(*names: str, item: click.ParamType, help: str, default=None):
    """``ListOf(item)``, repeatable; the value is one flat tuple (empty when not given)."""

    def flatten(ctx, param, values):
        flat = tuple(v for group in values or () for v in group)
        return flat or (default if default is not None else ())

    return click.option(*names, type=ListOf(item), multiple=True, callback=flatten,
                        help=help + " Repeat the option or give a comma list.")


def entropy_option(required: bool = True):
    return click.option("--entropy", "-H", type=Finite(0.0, 1.0), required=required,
                        help="Target perceptual entropy H of Eq. 1, in [0, 1].")


noise_option = click.option("--noise", type=click.Choice(NOISE_MODELS), default="confuse",
                            show_default=True,
                            help="How entropy is added: smooth keeps the ranking, confuse moves "
                                 "mass to random wrong classes, calibrated draws the true class "
                                 "from the belief, swap swaps the top two classes of a share "
                                 "--wrong-top of the objects, then smooths.")
wrong_top_option = click.option("--wrong-top", type=Finite(0.0, 1.0), default=None,
                                help="The chance that an object's top two confidences swap "
                                     "before entropy is added (default 0.5 for --noise swap, 0 "
                                     "otherwise).")
recovery_option = click.option("--recovery", type=click.Choice(["hold", "put-back"]),
                               default="hold", show_default=True,
                               help="After a failed Validate: hold keeps the item in the hand "
                                    "and replans; put-back puts it down on free table first, "
                                    "as the paper's authors did (it must be picked again).")
seed_option = click.option("--seed", type=SEED, default=0, show_default=True,
                           help="Seed of every random choice.")


def method_option(default: str = "lesample"):
    return click.option("--method", type=click.Choice(list(METHODS)), default=default,
                        show_default=True, help="The planning method. " + choices_help(METHODS))


def sim_option(default: str, help: str = "The world the plan runs in. "):
    return click.option("--sim", type=click.Choice(list(SIMULATORS)), default=default,
                        show_default=True, help=help + choices_help(SIMULATORS))


def perception_option(default: str | None):
    return click.option("--perception", type=click.Choice(list(DETECTORS)), default=default,
                        show_default=default is not None,
                        help="How the scene is perceived (default: the simulator's own; an "
                             "image detector needs a simulator that renders). "
                             + choices_help(DETECTORS))


_WEIGHTED = " or ".join(n for n, e in DETECTORS.items() if e.weights)  # take --weights
weights_option = click.option(
    "--weights", default=None, metavar="FILE",
    help=f"The image detector's weights (default: the shipped ones); with --perception "
         f"{_WEIGHTED}.")


def detector_weights(perception: str, weights: str | None) -> str | None:
    """The digest of the weights ``perception`` will use (None for a perception without
    weights), the file loaded and checked first, so a bad one is one error before any
    episode; ``--weights`` with a perception that takes none is a usage error."""
    if not DETECTORS[perception].weights:
        if weights is not None:
            raise click.UsageError(f"--weights needs --perception {_WEIGHTED}")
        return None
    from lesample.detector.model import ImageDetector

    return ImageDetector(weights=weights).digest


fd_option = click.option("--fd", type=click.Choice(["inprocess", "driver"]), default="inprocess",
                         show_default=True,
                         help="inprocess: the task prepared in this process (the grocery task "
                              "written as SAS+ directly, another domain through FD's "
                              "translator) and only FD's search binary run; driver: a "
                              "fast-downward.py call per plan. Same plans.")


def view_options(command):
    """--gui, --record and --snapshot: how a physical simulator shows an episode."""
    command = click.option("--snapshot", type=OUTPUT, default=None,
                           help="A PNG of the final box (a physical simulator).")(command)
    command = click.option("--record", type=OUTPUT, default=None,
                           help="Record a video, .mp4 or .gif (a physical simulator).")(command)
    return click.option("--gui", is_flag=True,
                        help="Open the simulator's window (needs a display).")(command)


def world_perception(sim: str, perception: str | None) -> str:
    """The perception for ``sim`` (its registry entry's default when None); one the
    simulator cannot feed is a usage error."""
    entry = SIMULATORS[sim]
    perception = perception or entry.perception
    if perception not in entry.perceptions:
        raise click.UsageError(f"--perception {perception} needs --sim "
                               + " or ".join(n for n, e in SIMULATORS.items()
                                             if perception in e.perceptions))
    return perception


def world_options(sim: str, **given) -> dict:
    """The options of ``given`` that ``sim`` takes; one set that it does not take is a usage
    error (``--record`` with the symbolic world would silently write nothing)."""
    try:
        return simulator_options(sim, **given)
    except ValueError as err:
        raise click.UsageError(str(err)) from None


def output_option(default: str = STDIO, help: str = "Output file ('-' for stdout).",
                  required: bool = False):
    if required:  # no default at all: click (8.3+) takes an explicit None for a value
        return click.option("-o", "--output", type=OUTPUT, required=True, help=help)
    return click.option("-o", "--output", type=OUTPUT, default=default, show_default=True,
                        help=help)


@contextmanager
def as_path(path: str, suffix: str, text: str | None = None) -> Iterator[str]:
    """A real file for ``path``: stdin ('-', whose ``text`` may have been read already) is
    copied to a temporary file first."""
    if path != STDIO:
        if not Path(path).exists():
            read_text(path)  # raises the FileError that names the file
        yield path
        return
    text = read_text(STDIO) if text is None else text
    if not text.strip():
        raise FormatError("empty input", source="<stdin>")
    fd, tmp = tempfile.mkstemp(suffix=suffix, prefix="lesample-stdin-")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        yield tmp
    finally:
        os.unlink(tmp)
