"""The ``lesample`` command: one module per subcommand, imported only when it runs.

Errors: library code raises LesampleError (which carries its exit code); here, and only here,
it becomes one line on stderr and the process's exit status. SIGTERM and SIGHUP are raised as
exceptions, as Ctrl-C is, so that every command ends its planner processes on the way out
(exit 130, as for Ctrl-C).
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import NoReturn

import click

from lesample import __version__
from lesample.errors import FILE_ERROR, INTERNAL_ERROR, INTERRUPTED, LesampleError, one_line

SUBCOMMANDS = {
    "capture": "lesample.cli.capture:capture",
    "perceive": "lesample.cli.perceive:perceive",
    "sample": "lesample.cli.sample:sample",
    "plan": "lesample.cli.plan:plan",
    "execute": "lesample.cli.execute:execute",
    "update": "lesample.cli.update:update",
    "loop": "lesample.cli.loop:loop",
    "replay": "lesample.cli.replay:replay",
    "show": "lesample.cli.show:show",
    "bench": "lesample.cli.bench:bench",
    "report": "lesample.cli.report:report",
    "train-detector": "lesample.cli.train_detector:train_detector",
    "scene": "lesample.cli.scene:scene",
    "evaluate-detector": "lesample.cli.evaluate_detector:evaluate_detector",
}

HELP = {
    "capture": "Render the head camera: RGB PNG plus depth/mask/camera sidecar (.npz).",
    "perceive": "Scene to belief JSON: detect objects, inject entropy (Eq. 1).",
    "sample": "Belief to PDDL problem: draw one scene-graph hypothesis.",
    "plan": "Solve a PDDL problem with Fast Downward.",
    "execute": "Run a plan on the (simulated) world, validating after every pick.",
    "update": "Fold an observation into a belief: seen classes collapse, the structure moves.",
    "loop": "The full LESAMPLE loop (Algorithm 1) on a scene.",
    "replay": "Replay a run record in the physical world, to a video with an overlay.",
    "show": "A picture of a scene (PNG), without running it.",
    "bench": "The paper's experiment: every method on every task, to a results file.",
    "report": "Results file to a Markdown report with Table I and the figures.",
    "train-detector": "Train the image detector on pybullet renders (reproducible from a seed).",
    "scene": "Scene files: 'scene generate' writes a random solvable scene (up to 50 items).",
    "evaluate-detector": "Score the detector on labelled images: P/R per class, confusion, ECE.",
}


def fail(message: str, code: int, kind: str = "error") -> NoReturn:
    """The one line a non-zero exit prints, and the exit."""
    click.echo(f"lesample: {kind}: {one_line(message)}", err=True)
    sys.exit(code)


class LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(SUBCOMMANDS)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name not in SUBCOMMANDS:
            return None
        module, attr = SUBCOMMANDS[name].split(":")
        return getattr(importlib.import_module(module), attr)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        with formatter.section("Commands"):
            formatter.write_dl([(name, HELP.get(name, "")) for name in SUBCOMMANDS])

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        """click's main, but a bad command line is one line too (exit 2), like every error."""
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode, **extra)
        try:
            code = super().main(args, prog_name, complete_var, False, **extra)
        except click.exceptions.NoArgsIsHelpError as err:
            err.show()
            sys.exit(err.exit_code)
        except click.ClickException as err:
            where = f"{err.ctx.command_path}: " if getattr(err, "ctx", None) else ""
            hint = f" (see '{err.ctx.command_path} --help')" if getattr(err, "ctx", None) else ""
            fail(f"{where}{err.format_message()}{hint}", err.exit_code)
        except click.Abort:
            fail("interrupted", INTERRUPTED)
        sys.exit(code if isinstance(code, int) else 0)

    def invoke(self, ctx: click.Context):
        with errors_as_exit():
            return super().invoke(ctx)


@contextmanager
def errors_as_exit() -> Iterator[None]:
    """Inside: a user's error is its one line and exit code, a signal exit 130, and anything
    else (a bug) one line and exit 1, unless LESAMPLE_DEBUG asks for the traceback."""
    from lesample.fd_wrapper.process import Terminated, raise_on_termination

    raise_on_termination()
    try:
        yield
    except LesampleError as err:
        fail(str(err), err.exit_code, err.kind)
    except Terminated as err:
        fail(f"interrupted ({err})", INTERRUPTED)
    except KeyboardInterrupt:
        fail("interrupted", INTERRUPTED)
    except BrokenPipeError:
        sys.exit(0)
    except (click.exceptions.Exit, click.ClickException, click.Abort):
        raise
    except OSError as err:  # a path the user named that cannot be read or written
        if os.environ.get("LESAMPLE_DEBUG"):
            raise
        where = f"{err.filename}: " if err.filename else ""
        fail(f"{where}{err.strerror or err}", FILE_ERROR)
    except Exception as err:  # a bug: one line unless asked for the traceback
        if os.environ.get("LESAMPLE_DEBUG"):
            raise
        fail(f"internal error: {type(err).__name__}: {err} (LESAMPLE_DEBUG=1 shows the "
             "traceback; please report it)", INTERNAL_ERROR)


def count(least: int) -> Callable[[str], int]:
    """An argparse type for a benchmark script: an integer of at least ``least`` (else
    argparse's one-line error, exit 2)."""
    import argparse

    def parse(text: str) -> int:
        if not text.lstrip("-").isdigit() or int(text) < least:
            raise argparse.ArgumentTypeError(f"expected an integer >= {least}, got {text!r}")
        return int(text)
    return parse


def script(entry: Callable[[], object]) -> NoReturn:
    """Run a benchmark script's ``main`` as the CLI runs a subcommand: its errors are one
    line and an exit code (see ``errors_as_exit``), never a traceback."""
    with errors_as_exit():
        code = entry()
    sys.exit(code if isinstance(code, int) else 0)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="lesample")
def main() -> None:
    """LESAMPLE: pack groceries under low-entropy perception (Adu-Bredu et al., RA-L 2021).

    Each stage reads and writes files ('-' is stdin/stdout), so they compose in the shell:

      lesample perceive --scene s1 --entropy 0.4 -o - | lesample sample - -o - | lesample plan - -o plan.txt

    Exit codes: see the README ("Exit codes") or any subcommand's --help.
    """
